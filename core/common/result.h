#pragma once
//! Errors as values: every fallible core function returns Result<T>; nothing throws across the core API.

#include <expected>
#include <string>
#include <string_view>
#include <utility>

namespace unfold {

//! What went wrong, coarse enough for the server to map to an HTTP status in one place.
enum class Errc {
  invalid_argument,  //!< an option is out of range or of the wrong type
  malformed_input,   //!< the bytes are not a readable glTF/GLB/Draco file
  unsupported,       //!< a format or required extension we do not handle
  unprocessable,     //!< a valid file that cannot be unwrapped (no triangles, NaN positions, ...)
  too_large,         //!< a size limit was exceeded
  cancelled,         //!< the run context was cancelled
  timeout,           //!< the run context's deadline passed
  internal,          //!< a bug or a third-party failure we did not expect
};

std::string_view errc_name(Errc code);

struct Error {
  Errc code = Errc::internal;
  std::string message;  //!< one line, names the problem
  std::string pointer;  //!< JSON pointer into the input document where it applies, else empty
};

template <class T>
using Result = std::expected<T, Error>;

using Status = Result<void>;

inline std::unexpected<Error> fail(Errc code, std::string message, std::string pointer = {}) {
  return std::unexpected<Error>(Error{code, std::move(message), std::move(pointer)});
}

}  // namespace unfold

//! Propagates the error of an expression returning Result<void>.
#define UNFOLD_RETURN_IF_ERROR(expr)                                     \
  do {                                                                   \
    if (auto unfold_status_ = (expr); !unfold_status_)                   \
      return std::unexpected<::unfold::Error>(unfold_status_.error());   \
  } while (false)
