#include "support/json_schema.h"

#include <cmath>
#include <map>
#include <memory>
#include <regex>

#include "proto/documents.h"

namespace unfold::testing {
namespace {

using nlohmann::json;

//! A schema node together with the document it lives in, so that relative $refs resolve.
struct Located {
  const json* schema;
  std::string document;  //!< path under proto/, or empty for the caller's schema
};

class Validator {
 public:
  Validator(const json& root, std::string base) : root_(&root), base_(std::move(base)) {}

  void check(const Located& at, const json& instance, const std::string& pointer, int depth) {
    if (depth > 64) return report(pointer, "$ref nesting too deep (a cycle?)");
    const json& schema = *at.schema;
    if (schema.is_boolean()) {
      if (!schema.get<bool>()) report(pointer, "no value is allowed here");
      return;
    }
    if (!schema.is_object()) return report(pointer, "the schema is not an object");
    if (auto ref = schema.find("$ref"); ref != schema.end()) check_ref(at, *ref, instance, pointer, depth);
    if (auto type = schema.find("type"); type != schema.end()) check_type(*type, instance, pointer);
    if (auto e = schema.find("enum"); e != schema.end()) check_enum(*e, instance, pointer);
    if (auto c = schema.find("const"); c != schema.end() && *c != instance)
      report(pointer, "must equal " + c->dump());
    if (instance.is_number()) check_range(schema, instance, pointer);
    if (instance.is_string()) check_pattern(schema, instance, pointer);
    if (instance.is_object()) check_object(at, instance, pointer, depth);
    if (instance.is_array()) check_items(at, instance, pointer, depth);
    if (auto any = schema.find("anyOf"); any != schema.end())
      check_any_of(at, *any, instance, pointer, depth);
    if (auto one = schema.find("oneOf"); one != schema.end())
      check_one_of(at, *one, instance, pointer, depth);
  }

  std::vector<std::string> take() { return std::move(violations_); }

 private:
  void report(const std::string& pointer, const std::string& what) {
    violations_.push_back((pointer.empty() ? std::string("(root)") : pointer) + ": " + what);
  }

  Located child(const Located& at, const json& schema) const { return {&schema, at.document}; }

  static bool is_integer(const json& value) {
    if (value.is_number_integer()) return true;
    if (!value.is_number_float()) return false;
    const double d = value.get<double>();
    return std::isfinite(d) && std::floor(d) == d;
  }

  static bool has_type(std::string_view type, const json& value) {
    if (type == "object") return value.is_object();
    if (type == "array") return value.is_array();
    if (type == "string") return value.is_string();
    if (type == "boolean") return value.is_boolean();
    if (type == "null") return value.is_null();
    if (type == "number") return value.is_number();
    if (type == "integer") return is_integer(value);
    return false;
  }

  void check_type(const json& type, const json& instance, const std::string& pointer) {
    if (type.is_string()) {
      if (!has_type(type.get<std::string>(), instance))
        report(pointer, "must be of type " + type.get<std::string>() + ", got " + instance.type_name());
      return;
    }
    for (const json& option : type)
      if (option.is_string() && has_type(option.get<std::string>(), instance)) return;
    report(pointer, "must be one of the types " + type.dump() + ", got " + instance.type_name());
  }

  void check_enum(const json& values, const json& instance, const std::string& pointer) {
    for (const json& value : values)
      if (value == instance) return;
    report(pointer, instance.dump() + " is not one of " + values.dump());
  }

  void check_range(const json& schema, const json& instance, const std::string& pointer) {
    const double value = instance.get<double>();
    if (auto lo = schema.find("minimum"); lo != schema.end() && lo->is_number() && value < lo->get<double>())
      report(pointer, instance.dump() + " is below the minimum " + lo->dump());
    if (auto hi = schema.find("maximum"); hi != schema.end() && hi->is_number() && value > hi->get<double>())
      report(pointer, instance.dump() + " is above the maximum " + hi->dump());
  }

  void check_pattern(const json& schema, const json& instance, const std::string& pointer) {
    auto pattern = schema.find("pattern");
    if (pattern == schema.end() || !pattern->is_string()) return;
    try {
      const std::regex re(pattern->get<std::string>(), std::regex::ECMAScript);
      if (!std::regex_search(instance.get<std::string>(), re))
        report(pointer, instance.dump() + " does not match " + pattern->dump());
    } catch (const std::regex_error&) {
      report(pointer, "the schema's pattern " + pattern->dump() + " is not a valid regex");
    }
  }

  void check_object(const Located& at, const json& instance, const std::string& pointer, int depth) {
    const json& schema = *at.schema;
    if (auto required = schema.find("required"); required != schema.end())
      for (const json& key : *required)
        if (key.is_string() && !instance.contains(key.get<std::string>()))
          report(pointer, "missing required property '" + key.get<std::string>() + "'");
    const auto properties = schema.find("properties");
    const auto additional = schema.find("additionalProperties");
    for (const auto& [key, value] : instance.items()) {
      const std::string where = pointer + "/" + escape(key);
      if (properties != schema.end() && properties->contains(key)) {
        check(child(at, (*properties)[key]), value, where, depth + 1);
      } else if (additional != schema.end()) {
        if (additional->is_boolean() && !additional->get<bool>())
          report(where, "property '" + key + "' is not allowed");
        else if (additional->is_object())
          check(child(at, *additional), value, where, depth + 1);
      }
    }
  }

  void check_items(const Located& at, const json& instance, const std::string& pointer, int depth) {
    auto items = at.schema->find("items");
    if (items == at.schema->end()) return;
    for (std::size_t i = 0; i < instance.size(); ++i)
      check(child(at, *items), instance[i], pointer + "/" + std::to_string(i), depth + 1);
  }

  std::size_t count_matches(const Located& at, const json& branches, const json& instance, int depth) {
    std::size_t matches = 0;
    for (const json& branch : branches) {
      Validator probe(*root_, base_);
      probe.documents_ = documents_;
      probe.check(child(at, branch), instance, "", depth + 1);
      if (probe.violations_.empty()) ++matches;
    }
    return matches;
  }

  void check_any_of(const Located& at, const json& branches, const json& instance, const std::string& pointer,
                    int depth) {
    if (count_matches(at, branches, instance, depth) == 0)
      report(pointer, "matches none of the anyOf branches");
  }

  void check_one_of(const Located& at, const json& branches, const json& instance, const std::string& pointer,
                    int depth) {
    const std::size_t matches = count_matches(at, branches, instance, depth);
    if (matches != 1)
      report(pointer, "must match exactly one oneOf branch, matches " + std::to_string(matches));
  }

  void check_ref(const Located& at, const json& ref, const json& instance, const std::string& pointer,
                 int depth) {
    if (!ref.is_string()) return report(pointer, "$ref is not a string");
    const std::string text = ref.get<std::string>();
    const auto hash = text.find('#');
    const std::string name = text.substr(0, hash);
    const std::string fragment = hash == std::string::npos ? "" : text.substr(hash + 1);
    Located target{nullptr, at.document};
    const json* document = nullptr;
    if (name.empty()) {
      document = at.document.empty() ? root_ : load(at.document);
    } else {
      target.document = resolve(at.document.empty() ? base_ : at.document, name);
      document = target.document.empty() ? nullptr : load(target.document);
    }
    if (!document) return report(pointer, "cannot resolve $ref " + text);
    try {
      target.schema = fragment.empty() ? document : &document->at(json::json_pointer(fragment));
    } catch (const json::exception&) {
      return report(pointer, "cannot resolve $ref " + text);
    }
    check(target, instance, pointer, depth + 1);
  }

  //! The embedded document that `name` names relative to the document at `from`, or "" when none.
  static std::string resolve(const std::string& from, const std::string& name) {
    const auto slash = from.rfind('/');
    const std::string dir = slash == std::string::npos ? "" : from.substr(0, slash + 1);
    for (const std::string& candidate : {dir + name, name, "schemas/" + name})
      if (!proto::document(candidate).empty()) return candidate;
    return "";
  }

  const json* load(const std::string& path) {
    if (auto it = documents_->find(path); it != documents_->end()) return &it->second;
    json parsed = json::parse(proto::document(path), nullptr, /*allow_exceptions=*/false);
    if (parsed.is_discarded()) return nullptr;
    return &documents_->emplace(path, std::move(parsed)).first->second;
  }

  static std::string escape(const std::string& key) {
    std::string out;
    for (const char c : key) {
      if (c == '~')
        out += "~0";
      else if (c == '/')
        out += "~1";
      else
        out += c;
    }
    return out;
  }

  const json* root_;
  std::string base_;
  std::shared_ptr<std::map<std::string, json>> documents_ = std::make_shared<std::map<std::string, json>>();
  std::vector<std::string> violations_;
};

}  // namespace

std::vector<std::string> validate(const json& schema, const json& instance, std::string_view base_path) {
  Validator validator(schema, std::string(base_path));
  validator.check({&schema, ""}, instance, "", 0);
  return validator.take();
}

std::vector<std::string> validate_against(std::string_view path, const json& instance) {
  const std::string_view text = proto::document(path);
  if (text.empty()) return {"(schema): no embedded document " + std::string(path)};
  const json schema = json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (schema.is_discarded()) return {"(schema): " + std::string(path) + " is not valid JSON"};
  return validate(schema, instance, path);
}

}  // namespace unfold::testing
