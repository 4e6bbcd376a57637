#pragma once
//! The shared corpus (../shared/corpus): tests that use it skip cleanly when it is absent.

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <gtest/gtest.h>

namespace unfold::corpus {

//! The corpus root, or nullopt when the directory does not exist.
std::optional<std::filesystem::path> root();

//! The bytes of a corpus file (path relative to the root); empty when absent.
std::vector<std::uint8_t> read(const std::string& relative_path);

//! All bytes of any file.
std::vector<std::uint8_t> read_file(const std::filesystem::path& path);

//! Path to uvjudge.mjs, or nullopt when it or `node` is missing.
std::optional<std::filesystem::path> uvjudge();

}  // namespace unfold::corpus

//! Skips the current test when the corpus file is absent.
#define UNFOLD_REQUIRE_CORPUS_FILE(rel)                                                 \
  do {                                                                                  \
    if (!::unfold::corpus::root() || !std::filesystem::exists(*::unfold::corpus::root() / (rel))) \
      GTEST_SKIP() << "corpus file " << (rel) << " not found";                          \
  } while (false)
