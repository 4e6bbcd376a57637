#include "client/cli_options.h"

#include <charconv>
#include <cstdlib>
#include <string_view>

namespace unfold::cli {
namespace {

// Flags that carry a job option, by flag name -> request key.
const std::map<std::string_view, std::string> kOptionFlags = {
    {"--method", "method"}, {"--boundary", "boundary"}, {"--resolution", "resolution"},
    {"--padding", "padding"}, {"--uv-set", "uv_set"},  {"--format", "format"},
    {"--rotation", "rotation"}, {"--mip-levels", "mip_levels"}, {"--block-align", "block_align"},
    {"--segmentation", "segmentation"}, {"--compression", "compression"}, {"--hard-angle", "hard_angle"},
    {"--max-stretch", "max_stretch"}, {"--max-charts", "max_charts"},
    {"--max-chart-aspect", "max_chart_aspect"}, {"--merge-charts", "merge_charts"},
    {"--draco-position-bits", "draco_position_bits"}, {"--draco-normal-bits", "draco_normal_bits"},
    {"--draco-uv-bits", "draco_uv_bits"},
    {"--texels-per-unit", "texels_per_unit"}, {"--pages", "pages"}, {"--atlas", "atlas"},
    {"--seams", "seams"},
};

// A whole decimal integer in [low, high].
Result<int> parse_int(std::string_view flag, std::string_view value, int low, int high) {
  int parsed = 0;
  const auto [end, ec] = std::from_chars(value.data(), value.data() + value.size(), parsed);
  if (ec != std::errc() || end != value.data() + value.size() || parsed < low || parsed > high)
    return fail(Errc::invalid_argument, "option '" + std::string(flag) + "' needs an integer in " +
                                            std::to_string(low) + ".." + std::to_string(high) + ", not '" +
                                            std::string(value) + "'");
  return parsed;
}

Status apply_flag(Command& command, std::string_view flag, const std::string& value) {
  if (flag == "-o" || flag == "--output")
    command.output = value;
  else if (flag == "--metrics")
    command.metrics = value;
  else if (flag == "--metrics-dir")
    command.metrics_dir = value;
  else if (flag == "--server")
    command.server = value;
  else if (flag == "--api-key")
    command.api_key = value;
  else if (flag == "--retries") {
    auto n = parse_int(flag, value, 0, 100);
    if (!n) return std::unexpected(n.error());
    command.retries = *n;
  } else if (flag == "--jobs" || flag == "-j") {
    auto n = parse_int(flag, value, 1, 64);
    if (!n) return std::unexpected(n.error());
    command.jobs = *n;
  } else if (flag == "--threads") {
    auto n = parse_int(flag, value, 0, 256);
    if (!n) return std::unexpected(n.error());
    command.threads = *n;
  } else if (auto it = kOptionFlags.find(flag); it != kOptionFlags.end())
    command.options[it->second] = value;
  else
    return fail(Errc::invalid_argument, "unknown option '" + std::string(flag) + "' (see unfold --help)");
  return {};
}

}  // namespace

const char* usage() {
  return R"(unfold — UV atlases for glTF/GLB/Draco meshes

Usage:
  unfold submit IN... -o OUT [--metrics M] [--server URL] [--api-key KEY] [client options] [job options]
  unfold local  IN... -o OUT [--metrics M] [client options] [job options]

  submit   upload each IN to an unfold-server, wait for the job (progress on stderr), download the result
  local    run the same pipeline in this process, no server needed

IN is a .glb, a .gltf (external buffers are resolved next to it in local mode) or a .drc file.
With one IN, OUT is the file that receives the UV-augmented glTF (GLB unless --format gltf).
With several, OUT is a directory (created if missing) and each result is OUT/<stem>.glb (.gltf with
--format gltf), <stem> being the input's file name without its extension; two inputs with the same
stem are a usage error. --metrics then also names a directory, receiving <stem>.metrics.json.

Options:
  -o, --output PATH    where to write the result (required): a file, or a directory with several inputs
  --metrics PATH       also write the metrics JSON (distortion, packing, timings) there
  --metrics-dir DIR    write the metrics of every input to DIR/<stem>.metrics.json (one input or many)
  --server URL         the server for submit (default http://127.0.0.1:8080)
  --api-key KEY        send `Authorization: Bearer KEY` (default: $UNFOLD_API_KEY when set)
  --retries N          retry each request up to N times, 0..100 (default 5), on 502/503/504 and on connection
                       failures, waiting Retry-After when the server sends it, else 0.1 s doubling up to 5 s
  -j, --jobs N         process N files at once, 1..64 (default 1)
  --threads N          local mode: unfold one file's charts on N threads, 0..256 (default 0 = the hardware
                       concurrency); the result is byte-identical for any N. With -j, the files share them.
  --json               print one JSON object per input on stdout (a line each, in completion order):
                       {"input","output","metrics"?,"job"? (submit),"state","error"? {"code","message"},
                        "summary"? (the metrics document's summary)}
  --quiet              no progress line
  -h, --help           this text

Job options (the same names and ranges as the HTTP API, see proto/schemas/options.schema.json):
  --method NAME        flattening method: bff (default), hybrid, lscm, scp, arap, slim, abf, cetm, circle_patterns
                       (free boundary), tutte, floater, harmonic (boundary fixed to a convex shape; tutte and
                       floater never flip)
  --boundary SHAPE     circle (default) or square: the fixed boundary of tutte, floater and harmonic;
                       free (default), disk or rectangle for bff
  --segmentation MODE  auto (default: grown charts) or none (one chart per connected component, cut
                       where topology requires and through cone vertices on closed genus-0 parts)
  --seams KINDS        input seams that always become chart boundaries: none (default), uv0 (TEXCOORD_0
                       seams), normals (hard-normal splits), materials (always true), or a comma list
                       such as uv0,normals
  --hard-angle DEG     edges sharper than this always become seams (default 89)
  --max-stretch X      the gate splits charts whose L2 stretch exceeds X (default 1.25)
  --max-charts N       merge small charts until at most N remain where possible (default 0: no limit)
  --max-chart-aspect X cut flattened charts longer than X times their width across their length before
                       packing, 0 or 2..1000 (default 8; 0: never)
  --merge-charts BOOL  true (default): merge small charts into a neighbour when the union still passes
                       the quality gate; false: keep the gate's charts
  --resolution N       atlas resolution in texels, 16..8192 (default 1024)
  --padding N          empty texels between charts and from the border, 0..64 (default 2)
  --rotation MODE      turns the packer may give charts: none, 90 (0/90 degrees), any (default; 16 angles
                       plus the minimum-area-box angle)
  --mip-levels N       keep charts `padding` apart down to mip level N, 0..8 (default 0; origins on 2^N)
  --block-align BOOL   true: chart origins on 4x4 texel blocks (default false)
  --texels-per-unit X  fixed texel density (texels per world unit at --resolution) instead of filling the
                       square; charts spill onto further pages, too-large charts are scaled down
  --pages MODE         udim (default: page p in u [p, p+1)) or separate (every page in [0,1], page per
                       chart in the metrics)
  --atlas SCOPE        primitive (default), mesh or file: which primitives share one atlas
  --uv-set auto|N      write the UVs to TEXCOORD_N; auto = the first free set (default auto)
  --format glb|gltf    output container (default glb; gltf embeds the buffer as a data URI)
  --compression MODE   auto (default: Draco inputs come back Draco-compressed), none, or draco
                       (KHR_draco_mesh_compression for every primitive without morph targets)
  --draco-position-bits N, --draco-normal-bits N, --draco-uv-bits N
                       Draco quantization, 4..24 (defaults 16, 12, 20; a Draco input's grid is kept)

Environment: UNFOLD_API_KEY   the API key when --api-key is not given.

Exit status: 0 when every input succeeded; 1 when a job or a transfer fails for any input; 2 on a usage
error. Each failure is one line on stderr naming its input (`unfold: IN: reason`).
)";
}

Result<Command> parse_command_line(int argc, const char* const* argv) {
  Command command;
  if (argc < 2) return command;
  const std::string_view verb = argv[1];
  if (verb == "-h" || verb == "--help" || verb == "help") return command;
  if (verb == "submit")
    command.mode = Mode::submit;
  else if (verb == "local")
    command.mode = Mode::local;
  else
    return fail(Errc::invalid_argument, "unknown command '" + std::string(verb) + "' (use submit or local)");

  for (int i = 2; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "-h" || arg == "--help") return Command{};
    if (arg == "--quiet") {
      command.quiet = true;
    } else if (arg == "--json") {
      command.json = true;
    } else if (arg.starts_with("-") && arg.size() > 1) {
      if (i + 1 >= argc)
        return fail(Errc::invalid_argument, "option '" + std::string(arg) + "' needs a value");
      UNFOLD_RETURN_IF_ERROR(apply_flag(command, arg, argv[++i]));
    } else {
      command.inputs.emplace_back(arg);
    }
  }
  if (command.inputs.empty()) return fail(Errc::invalid_argument, "missing input file (see unfold --help)");
  if (command.output.empty()) return fail(Errc::invalid_argument, "missing -o OUT (see unfold --help)");
  if (command.api_key.empty())
    if (const char* key = std::getenv("UNFOLD_API_KEY")) command.api_key = key;
  if (command.api_key.find_first_of("\r\n") != std::string::npos)
    return fail(Errc::invalid_argument, "the API key must not contain line breaks");
  return command;
}

}  // namespace unfold::cli
