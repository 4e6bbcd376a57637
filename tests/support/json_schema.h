#pragma once
//! A small JSON Schema (2020-12) validator for the keyword subset proto/ uses: type, properties, required,
//! additionalProperties, items, enum, minimum, maximum, $ref/$defs, oneOf, anyOf, const, pattern,
//! description. Tests use it to check server output against the contract; other keywords are ignored.

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace unfold::testing {

//! The violations of `instance` against `schema`, each "<JSON pointer into the instance>: <what>"; empty when
//! valid. "$ref" may point into the same schema ("#/$defs/x") or at an embedded proto document by a name
//! relative to `base_path` (the schema's own path under proto/, e.g. "schemas/job_status.schema.json"), with
//! an optional "#/pointer" fragment. Without a base path, names are tried as given and under "schemas/".
std::vector<std::string> validate(const nlohmann::json& schema, const nlohmann::json& instance,
                                  std::string_view base_path = {});

//! validate() against the embedded proto document at `path` (e.g. "schemas/metrics.schema.json"); a missing
//! or unparsable document is itself reported as a violation.
std::vector<std::string> validate_against(std::string_view path, const nlohmann::json& instance);

}  // namespace unfold::testing
