#include "job_store.h"

#include <algorithm>
#include <array>
#include <fstream>
#include <random>
#include <system_error>

namespace unfold::server {
namespace fs = std::filesystem;
namespace {

//! The names a client may cause us to write; anything else is a bug in the caller.
bool is_known_file(std::string_view name) {
  return name == "input.bin" || name == "options.json" || name == "status.json" || name == "result.glb" ||
         name == "result.gltf" || name == "metrics.json" || name == "request.json";
}

Status write_file_atomically(const fs::path& path, std::span<const char> bytes) {
  fs::path temporary = path;
  temporary += ".tmp";
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) return fail(Errc::internal, "cannot create " + temporary.string());
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.flush();
    if (!out) return fail(Errc::internal, "cannot write " + temporary.string());
  }
  std::error_code ec;
  fs::rename(temporary, path, ec);
  if (ec) return fail(Errc::internal, "cannot rename " + temporary.string() + ": " + ec.message());
  return {};
}

Status write_json(const fs::path& path, const nlohmann::json& value) {
  const std::string text = value.dump(2) + "\n";
  return write_file_atomically(path, std::span<const char>(text.data(), text.size()));
}

//! Reads the whole file in one call: a result of a few hundred KiB read a character at a time through
//! istreambuf_iterator cost the synchronous route 2 ms.
Result<std::string> read_text(const fs::path& path) {
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return fail(Errc::internal, "cannot open " + path.filename().string());
  const std::streamoff size = in.tellg();
  if (size < 0) return fail(Errc::internal, "cannot size " + path.filename().string());
  std::string text(static_cast<std::size_t>(size), '\0');
  in.seekg(0);
  in.read(text.data(), size);
  if (!in) return fail(Errc::internal, "cannot read " + path.filename().string());
  return text;
}

Result<nlohmann::json> read_json(const fs::path& path) {
  auto text = read_text(path);
  if (!text) return std::unexpected(text.error());
  auto value = nlohmann::json::parse(*text, nullptr, /*allow_exceptions=*/false);
  if (value.is_discarded()) return fail(Errc::internal, path.filename().string() + " is not valid JSON");
  return value;
}

}  // namespace

std::string new_job_id() {
  std::random_device device;
  std::uniform_int_distribution<unsigned> byte(0, 255);
  static constexpr char kHex[] = "0123456789abcdef";
  std::string id(32, '0');
  for (std::size_t i = 0; i < 16; ++i) {
    const unsigned value = byte(device);
    id[2 * i] = kHex[value >> 4];
    id[2 * i + 1] = kHex[value & 15];
  }
  return id;
}

bool is_valid_job_id(std::string_view id) {
  if (id.size() != 32) return false;
  for (const char c : id)
    if (!((c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'))) return false;
  return true;
}

Result<JobStore> JobStore::open(const fs::path& root) {
  std::error_code ec;
  fs::create_directories(root, ec);
  if (ec || !fs::is_directory(root))
    return fail(Errc::internal, "cannot create the data directory " + root.string() + ": " + ec.message());
  return JobStore(root);
}

Result<fs::path> JobStore::job_dir(std::string_view id) const {
  if (!is_valid_job_id(id)) return fail(Errc::invalid_argument, "not a job id");
  return root_ / std::string(id);
}

Status JobStore::create(std::string_view id, std::span<const std::uint8_t> input,
                        const nlohmann::json& options, const nlohmann::json& status) const {
  return create(id, input, options, status, nlohmann::json::object());
}

std::vector<std::string> JobStore::job_ids() const {
  std::vector<std::string> ids;
  std::error_code ec;
  for (fs::directory_iterator it(root_, ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (is_valid_job_id(name) && it->is_directory()) ids.push_back(name);
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

Status JobStore::create(std::string_view id, std::span<const std::uint8_t> input,
                        const nlohmann::json& options, const nlohmann::json& status,
                        const nlohmann::json& request) const {
  auto dir = job_dir(id);
  if (!dir) return std::unexpected(dir.error());
  std::error_code ec;
  if (!fs::create_directory(*dir, ec))
    return fail(Errc::internal, "cannot create the job folder: " + (ec ? ec.message() : "it exists"));
  Status written = write_file_atomically(
      *dir / "input.bin", std::span<const char>(reinterpret_cast<const char*>(input.data()), input.size()));
  if (written) written = write_json(*dir / "options.json", options);
  if (written) written = write_json(*dir / "request.json", request);
  if (written) written = write_json(*dir / "status.json", status);  // last: its presence marks a whole job
  if (!written) remove(id);
  return written;
}

void JobStore::remove(std::string_view id) const {
  auto dir = job_dir(id);
  if (!dir) return;
  std::error_code ec;
  fs::remove_all(*dir, ec);
}

Status JobStore::write_status(std::string_view id, const nlohmann::json& status) const {
  auto dir = job_dir(id);
  if (!dir) return std::unexpected(dir.error());
  return write_json(*dir / "status.json", status);
}

Status JobStore::write_result(std::string_view id, std::string_view result_name,
                              std::span<const std::uint8_t> output, const nlohmann::json& metrics) const {
  auto dir = job_dir(id);
  if (!dir) return std::unexpected(dir.error());
  if (!is_known_file(result_name)) return fail(Errc::internal, "unexpected result name");
  UNFOLD_RETURN_IF_ERROR(write_json(*dir / "metrics.json", metrics));
  return write_file_atomically(
      *dir / std::string(result_name),
      std::span<const char>(reinterpret_cast<const char*>(output.data()), output.size()));
}

Result<std::vector<std::uint8_t>> JobStore::read_input(std::string_view id) const {
  auto dir = job_dir(id);
  if (!dir) return std::unexpected(dir.error());
  const fs::path path = *dir / "input.bin";
  std::error_code ec;
  const auto size = fs::file_size(path, ec);
  if (ec) return fail(Errc::internal, "cannot stat input.bin: " + ec.message());
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!in) return fail(Errc::internal, "cannot read input.bin");
  return bytes;
}

Result<StoredResult> JobStore::read_result(std::string_view id) const {
  auto dir = job_dir(id);
  if (!dir) return std::unexpected(dir.error());
  for (const char* name : {"result.glb", "result.gltf"}) {
    if (!fs::exists(*dir / name)) continue;
    auto bytes = read_text(*dir / name);
    if (!bytes) return std::unexpected(bytes.error());
    return StoredResult{name, std::move(*bytes)};
  }
  return fail(Errc::internal, "the job has no result file");
}

Result<nlohmann::json> JobStore::read_metrics(std::string_view id) const {
  auto dir = job_dir(id);
  if (!dir) return std::unexpected(dir.error());
  return read_json(*dir / "metrics.json");
}

Result<nlohmann::json> JobStore::read_status(std::string_view id) const {
  auto dir = job_dir(id);
  if (!dir) return std::unexpected(dir.error());
  return read_json(*dir / "status.json");
}

Result<nlohmann::json> JobStore::read_options(std::string_view id) const {
  auto dir = job_dir(id);
  if (!dir) return std::unexpected(dir.error());
  return read_json(*dir / "options.json");
}

Result<nlohmann::json> JobStore::read_request(std::string_view id) const {
  auto dir = job_dir(id);
  if (!dir) return std::unexpected(dir.error());
  if (!fs::exists(*dir / "request.json")) return nlohmann::json::object();
  return read_json(*dir / "request.json");
}

}  // namespace unfold::server
