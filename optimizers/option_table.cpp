#include "optimizers/option_table.hpp"

#include <algorithm>
#include <sstream>

#include "optimizers/nearest_names.hpp"

namespace beamride::opt {

using nlohmann::json;

Option& Option::require() {
  info.required = true;
  info.default_value = nullptr;
  info.default_text = "required";
  return *this;
}

const Option* Kind::find(const std::string& option) const {
  for (const auto& o : options)
    if (o.info.name == option) return &o;
  return nullptr;
}

std::string describe(const json& v) {
  if (v.is_null()) return "null";
  std::string s = v.dump();
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  if (v.is_object()) return "an object " + s;
  if (v.is_array()) return "an array " + s;
  if (v.is_string()) return "the string " + s;
  if (v.is_boolean()) return "the boolean " + s;
  return s;
}

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const auto& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::string expected_of(const OptionInfo& o) {
  if (!o.choices.empty()) {
    if (o.choices.size() > 12)
      return "one of the " + std::to_string(o.choices.size()) + " names listed by `beamride optimizers`";
    std::vector<std::string> q;
    for (const auto& c : o.choices) q.push_back("\"" + c + "\"");
    return "one of " + join(q);
  }
  std::ostringstream s;
  s << (o.type == "integer"  ? "an integer"
        : o.type == "number" ? "a number"
        : o.type == "object" ? "an object"
                             : "a string");
  if (o.minimum) s << (o.exclusive_minimum ? " > " : " >= ") << *o.minimum;
  if (o.maximum) s << (o.minimum ? " and <= " : " <= ") << *o.maximum;
  return s.str();
}

namespace {

bool has_type(const OptionInfo& o, const json& v) {
  if (o.type == "integer") return v.is_number_integer();
  if (o.type == "number") return v.is_number() && std::isfinite(v.get<double>());
  if (o.type == "string") return v.is_string();
  if (o.type == "object") return v.is_object();
  return false;
}

bool in_range(const OptionInfo& o, double x) {
  if (o.minimum && (o.exclusive_minimum ? !(x > *o.minimum) : !(x >= *o.minimum))) return false;
  return !o.maximum || x <= *o.maximum;
}

}  // namespace

void check_option(const Option& option, const json& v, const std::string& path) {
  const OptionInfo& o = option.info;
  if (v.is_null() && o.default_value.is_null() && !o.required)
    return;  // null = "none" where that is the default
  bool ok = has_type(o, v);
  if (ok && v.is_number()) ok = in_range(o, v.get<double>());
  if (ok && !o.choices.empty())
    ok = std::find(o.choices.begin(), o.choices.end(), v.get<std::string>()) != o.choices.end();
  if (!ok) {
    const std::string near =
        v.is_string() && !o.choices.empty() ? did_you_mean(v.get<std::string>(), o.choices) : "";
    throw SpecError(path, option.expected.empty() ? expected_of(o) : option.expected, describe(v) + near);
  }
  if (option.also_check) option.also_check(v, path);
}

json option_schema(const OptionInfo& o, const std::string& kind) {
  json p;
  if (o.name == "kind")
    p["const"] = kind;
  else if (!o.choices.empty())
    p["enum"] = o.choices;
  else
    p["type"] = o.type;
  if (o.minimum) p[o.exclusive_minimum ? "exclusiveMinimum" : "minimum"] = *o.minimum;
  if (o.maximum) p["maximum"] = *o.maximum;
  if (!o.default_value.is_null() && o.name != "kind") p["default"] = o.default_value;
  p["description"] = o.description + (o.default_text.empty() ? "" : " (default: " + o.default_text + ")");
  return p;
}

}  // namespace beamride::opt
