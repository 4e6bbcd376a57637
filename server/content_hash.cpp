#include "content_hash.h"

#include <openssl/evp.h>

#include <memory>

namespace unfold::server {
namespace {

std::string length_prefix(std::size_t size) { return std::to_string(size) + ":"; }

}  // namespace

std::string content_hash(std::span<const std::uint8_t> input, std::string_view canonical_options) {
  std::unique_ptr<EVP_MD_CTX, decltype(&EVP_MD_CTX_free)> ctx(EVP_MD_CTX_new(), &EVP_MD_CTX_free);
  unsigned char digest[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  const std::string input_prefix = length_prefix(input.size());
  const std::string options_prefix = length_prefix(canonical_options.size());
  if (!ctx || EVP_DigestInit_ex(ctx.get(), EVP_sha256(), nullptr) != 1 ||
      EVP_DigestUpdate(ctx.get(), input_prefix.data(), input_prefix.size()) != 1 ||
      EVP_DigestUpdate(ctx.get(), input.data(), input.size()) != 1 ||
      EVP_DigestUpdate(ctx.get(), options_prefix.data(), options_prefix.size()) != 1 ||
      EVP_DigestUpdate(ctx.get(), canonical_options.data(), canonical_options.size()) != 1 ||
      EVP_DigestFinal_ex(ctx.get(), digest, &length) != 1)
    return {};  // no hash: the caller then skips idempotency
  static constexpr char kHex[] = "0123456789abcdef";
  std::string out;
  for (unsigned int i = 0; i < length; ++i) {
    out += kHex[digest[i] >> 4];
    out += kHex[digest[i] & 15];
  }
  return out;
}

bool constant_time_equal(std::string_view a, std::string_view b) {
  if (a.size() != b.size()) return false;
  unsigned char diff = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    diff |= static_cast<unsigned char>(a[i]) ^ static_cast<unsigned char>(b[i]);
  return diff == 0;
}

}  // namespace unfold::server
