#include "client/cli_options.h"

#include <string_view>

namespace unfold::cli {
namespace {

// Flags that carry a job option, by flag name -> request key.
const std::map<std::string_view, std::string> kOptionFlags = {
    {"--method", "method"}, {"--resolution", "resolution"}, {"--padding", "padding"},
    {"--uv-set", "uv_set"}, {"--format", "format"},
};

Status apply_flag(Command& command, std::string_view flag, const std::string& value) {
  if (flag == "-o" || flag == "--output") command.output = value;
  else if (flag == "--metrics") command.metrics = value;
  else if (flag == "--server") command.server = value;
  else if (auto it = kOptionFlags.find(flag); it != kOptionFlags.end()) command.options[it->second] = value;
  else return fail(Errc::invalid_argument, "unknown option '" + std::string(flag) + "' (see unfold --help)");
  return {};
}

}  // namespace

const char* usage() {
  return R"(unfold — UV atlases for glTF/GLB/Draco meshes

Usage:
  unfold submit IN -o OUT [--metrics M.json] [--server URL] [job options]
  unfold local  IN -o OUT [--metrics M.json] [job options]

  submit   upload IN to an unfold-server, wait for the job (progress on stderr), download the result
  local    run the same pipeline in this process, no server needed

IN is a .glb, a .gltf (external buffers are resolved next to it in local mode) or a .drc file.
OUT receives the UV-augmented glTF (GLB unless --format gltf).

Options:
  -o, --output FILE    where to write the result (required)
  --metrics FILE       also write the metrics JSON (distortion, packing, timings) there
  --server URL         the server for submit (default http://127.0.0.1:8080)
  --quiet              no progress line
  -h, --help           this text

Job options (the same names and ranges as the HTTP API, see proto/schemas/options.schema.json):
  --method NAME        flattening method: lscm (default lscm)
  --resolution N       atlas resolution in texels, 16..8192 (default 1024)
  --padding N          empty texels between charts and from the border, 0..64 (default 2)
  --uv-set auto|N      write the UVs to TEXCOORD_N; auto = the first free set (default auto)
  --format glb|gltf    output container (default glb; gltf embeds the buffer as a data URI)

Exit status: 0 on success; 1 when the job or a transfer fails; 2 on a usage error. Errors are one line on stderr.
)";
}

Result<Command> parse_command_line(int argc, const char* const* argv) {
  Command command;
  if (argc < 2) return command;
  const std::string_view verb = argv[1];
  if (verb == "-h" || verb == "--help" || verb == "help") return command;
  if (verb == "submit") command.mode = Mode::submit;
  else if (verb == "local") command.mode = Mode::local;
  else return fail(Errc::invalid_argument, "unknown command '" + std::string(verb) + "' (use submit or local)");

  for (int i = 2; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg == "-h" || arg == "--help") return Command{};
    if (arg == "--quiet") {
      command.quiet = true;
    } else if (arg.starts_with("-") && arg.size() > 1) {
      if (i + 1 >= argc) return fail(Errc::invalid_argument, "option '" + std::string(arg) + "' needs a value");
      UNFOLD_RETURN_IF_ERROR(apply_flag(command, arg, argv[++i]));
    } else if (command.input.empty()) {
      command.input = arg;
    } else {
      return fail(Errc::invalid_argument, "unexpected argument '" + std::string(arg) + "'");
    }
  }
  if (command.input.empty()) return fail(Errc::invalid_argument, "missing input file (see unfold --help)");
  if (command.output.empty()) return fail(Errc::invalid_argument, "missing -o OUT (see unfold --help)");
  return command;
}

}  // namespace unfold::cli
