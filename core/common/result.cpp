#include "common/result.h"

namespace unfold {

std::string_view errc_name(Errc code) {
  switch (code) {
    case Errc::invalid_argument: return "invalid_argument";
    case Errc::malformed_input: return "malformed_input";
    case Errc::unsupported: return "unsupported";
    case Errc::unprocessable: return "unprocessable";
    case Errc::too_large: return "too_large";
    case Errc::cancelled: return "cancelled";
    case Errc::timeout: return "timeout";
    case Errc::internal: return "internal";
  }
  return "internal";
}

}  // namespace unfold
