#pragma once
//! The API contract documents, embedded at build time from proto/.

#include <string_view>

namespace unfold::proto {

//! The text of a document by its path under proto/ ("openapi.json", "schemas/metrics.schema.json", ...);
//! empty when there is no such document.
std::string_view document(std::string_view path);

}  // namespace unfold::proto
