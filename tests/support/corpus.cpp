#include "support/corpus.h"

#include <cstdlib>
#include <fstream>
#include <iterator>

namespace unfold::corpus {

std::optional<std::filesystem::path> root() {
  std::filesystem::path dir = UNFOLD_CORPUS_DIR;
  if (const char* env = std::getenv("UNFOLD_CORPUS_DIR")) dir = env;
  std::error_code ec;
  if (!std::filesystem::is_directory(dir, ec)) return std::nullopt;
  return dir;
}

std::vector<std::uint8_t> read_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return {};
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<std::uint8_t> read(const std::string& relative_path) {
  auto dir = root();
  if (!dir) return {};
  return read_file(*dir / relative_path);
}

std::optional<std::filesystem::path> uvjudge() {
  std::filesystem::path path = UNFOLD_UVJUDGE;
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) return std::nullopt;
  if (std::system("node --version > /dev/null 2>&1") != 0) return std::nullopt;
  return path;
}

}  // namespace unfold::corpus
