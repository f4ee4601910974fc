#include "studies/files/validator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "optimizers/nearest_names.hpp"

namespace beamride::studies {

using nlohmann::json;
using opt::did_you_mean;

namespace {

const std::string kNonFinitePrefix = kNonFiniteMarker;

bool is_non_finite_marker(const json& v, std::string* literal = nullptr) {
  if (!v.is_string()) return false;
  const auto& s = v.get_ref<const std::string&>();
  if (s.rfind(kNonFinitePrefix, 0) != 0) return false;
  if (literal) *literal = s.substr(kNonFinitePrefix.size());
  return true;
}

std::string type_name(const json& v) {
  if (is_non_finite_marker(v)) return "a non-finite number";
  switch (v.type()) {
    case json::value_t::null:
      return "null";
    case json::value_t::boolean:
      return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
      return "an integer";
    case json::value_t::number_float:
      return "a number";
    case json::value_t::string:
      return "a string";
    case json::value_t::array:
      return "an array";
    case json::value_t::object:
      return "an object";
    default:
      return "a value";
  }
}

bool has_type(const json& v, const std::string& t) {
  if (t == "null") return v.is_null();
  if (t == "boolean") return v.is_boolean();
  if (t == "integer") {
    if (v.is_number_integer()) return true;
    if (!v.is_number_float()) return false;
    // 2^53: beyond it a float no longer tells which integer was written.
    const double x = v.get<double>();
    return std::isfinite(x) && std::floor(x) == x && std::fabs(x) <= 9007199254740992.0;
  }
  if (t == "number") return v.is_number();
  if (t == "string") return v.is_string() && !is_non_finite_marker(v);
  if (t == "array") return v.is_array();
  if (t == "object") return v.is_object();
  return false;
}

std::string escape_pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

// A literal JSON does not have (NaN, Infinity) or a number beyond a double's range (1e400).
InputIssue non_finite_issue(const std::string& path, const std::string& literal) {
  const bool word = literal.find_first_of("aAiI") != std::string::npos;
  if (word) return {path, "a number (" + literal + " is not a number JSON allows)", literal};
  return {path, "a number a double can hold (at most about 1.8e308 in magnitude)", literal};
}

// Every marker of doc at its JSON pointer.
void find_non_finite(const json& v, const std::string& path, std::vector<InputIssue>& out) {
  std::string literal;
  if (is_non_finite_marker(v, &literal)) {
    out.push_back(non_finite_issue(path, literal));
  } else if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i) find_non_finite(v[i], path + "/" + std::to_string(i), out);
  } else if (v.is_object()) {
    for (const auto& [key, value] : v.items())
      find_non_finite(value, path + "/" + escape_pointer_token(key), out);
  }
}

std::string number_text(const json& v) {
  if (v.is_number_integer()) return v.dump();
  std::ostringstream os;
  os.precision(15);
  os << v.get<double>();
  return os.str();
}

// -1, 0 or 1 as a < b, a == b, a > b: integers exactly (signed against unsigned too), otherwise as
// doubles.
int compare_numbers(const json& a, const json& b) {
  if (a.is_number_integer() && b.is_number_integer()) {
    const bool neg_a = !a.is_number_unsigned() && a.get<std::int64_t>() < 0;
    const bool neg_b = !b.is_number_unsigned() && b.get<std::int64_t>() < 0;
    if (neg_a != neg_b) return neg_a ? -1 : 1;
    if (neg_a) {
      const auto x = a.get<std::int64_t>(), y = b.get<std::int64_t>();
      return x < y ? -1 : x > y ? 1 : 0;
    }
    const auto x = a.get<std::uint64_t>(), y = b.get<std::uint64_t>();
    return x < y ? -1 : x > y ? 1 : 0;
  }
  const double x = a.get<double>(), y = b.get<double>();
  return x < y ? -1 : x > y ? 1 : 0;
}

bool is_name(const std::string& s) {
  auto alnum = [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9');
  };
  if (s.empty() || !alnum(s[0])) return false;
  for (char c : s)
    if (!alnum(c) && c != '_' && c != '.' && c != '-') return false;
  return true;
}

class Validator {
 public:
  explicit Validator(const json& root) : root_(root) {}
  std::vector<InputIssue> issues;

  void check(const json& schema, const json& v, const std::string& path) {
    if (schema.is_boolean()) {
      if (!schema.get<bool>()) issues.push_back({path, "no value here", describe(v)});
      return;
    }
    if (!schema.is_object()) return;
    std::string literal;
    if (is_non_finite_marker(v, &literal)) {
      issues.push_back(non_finite_issue(path, literal));
      return;
    }
    if (v.is_number_float() && !std::isfinite(v.get<double>())) {
      issues.push_back({path, "a finite number", describe(v)});
      return;
    }
    if (auto it = schema.find("$ref"); it != schema.end()) {
      check(resolve(it->get<std::string>(), path), v, path);
    }
    if (auto it = schema.find("type"); it != schema.end()) {
      std::vector<std::string> types;
      if (it->is_string())
        types.push_back(it->get<std::string>());
      else
        for (const auto& t : *it) types.push_back(t.get<std::string>());
      bool ok = false;
      for (const auto& t : types) ok = ok || has_type(v, t);
      if (!ok) {
        std::string expected;
        for (std::size_t i = 0; i < types.size(); ++i) expected += (i ? " or " : "") + article(types[i]);
        issues.push_back({path, expected, type_name(v) + " " + describe(v)});
        return;  // the other keywords would only repeat the same problem
      }
    }
    if (auto it = schema.find("const"); it != schema.end() && v != *it)
      issues.push_back({path, describe(*it), describe(v)});
    if (auto it = schema.find("enum"); it != schema.end()) {
      bool ok = false;
      for (const auto& e : *it) ok = ok || e == v;
      if (!ok) {
        std::string expected = "one of ";
        std::vector<std::string> names;
        for (std::size_t i = 0; i < it->size(); ++i) {
          expected += (i ? ", " : "") + describe((*it)[i]);
          if ((*it)[i].is_string()) names.push_back((*it)[i].get<std::string>());
        }
        issues.push_back(
            {path, expected, describe(v) + (v.is_string() ? did_you_mean(v.get<std::string>(), names) : "")});
      }
    }
    if (v.is_number()) check_number(schema, v, path);
    if (v.is_string()) check_string(schema, v.get<std::string>(), path);
    if (v.is_array()) check_array(schema, v, path);
    if (v.is_object()) check_object(schema, v, path);
    check_combinators(schema, v, path);
  }

 private:
  const json& root_;

  static std::string article(const std::string& t) {
    if (t == "integer" || t == "array" || t == "object") return "an " + t;
    if (t == "null") return "null";
    return "a " + t;
  }

  const json& resolve(const std::string& ref, const std::string& path) {
    if (ref.rfind("#", 0) != 0)
      throw std::logic_error("schema $ref '" + ref + "' at " + path + " is not local");
    const json::json_pointer ptr(ref.substr(1));
    if (!root_.contains(ptr)) throw std::logic_error("schema $ref '" + ref + "' does not resolve");
    return root_.at(ptr);
  }

  void check_number(const json& s, const json& v, const std::string& path) {
    const bool integer_only = s.contains("type") && s.at("type") == "integer";
    const auto bound = [&](const char* key, int fails_when, bool strict, const json* implicit) {
      const auto it = s.find(key);
      const json* b = it != s.end() ? &*it : implicit;
      if (!b) return;
      const int c = compare_numbers(v, *b);
      if (c == fails_when || (strict && c == 0))
        issues.push_back({path,
                          std::string(integer_only ? "an integer " : "a number ") +
                              (fails_when < 0 ? (strict ? "> " : ">= ") : (strict ? "< " : "<= ")) +
                              number_text(*b),
                          number_text(v)});
    };
    static const json int_min = std::numeric_limits<std::int32_t>::min();
    static const json int_max = std::numeric_limits<std::int32_t>::max();
    const bool bounded_below = s.contains("minimum") || s.contains("exclusiveMinimum");
    const bool bounded_above = s.contains("maximum") || s.contains("exclusiveMaximum");
    bound("minimum", -1, false, integer_only && !bounded_below ? &int_min : nullptr);
    bound("maximum", 1, false, integer_only && !bounded_above ? &int_max : nullptr);
    bound("exclusiveMinimum", -1, true, nullptr);
    bound("exclusiveMaximum", 1, true, nullptr);
  }

  void check_string(const json& s, const std::string& x, const std::string& path) {
    std::size_t length = 0;  // in code points, as JSON Schema counts
    for (unsigned char c : x) length += (c & 0xC0) != 0x80;
    if (auto it = s.find("minLength"); it != s.end() && length < it->get<std::size_t>())
      issues.push_back({path,
                        "a string of at least " + std::to_string(it->get<std::size_t>()) + " characters",
                        describe(json(x))});
    if (auto it = s.find("maxLength"); it != s.end() && length > it->get<std::size_t>())
      issues.push_back({path, "a string of at most " + std::to_string(it->get<std::size_t>()) + " characters",
                        "a string of " + std::to_string(length) + " characters"});
    if (s.contains("pattern"))
      throw std::logic_error("schema keyword 'pattern' at " + path + " is not supported (use \"format\")");
    if (auto it = s.find("format"); it != s.end()) {
      if (*it != "name")
        throw std::logic_error("schema format " + it->dump() + " at " + path + " is not supported");
      if (!is_name(x))
        issues.push_back(
            {path, "a name: a letter or digit, then letters, digits, '_', '.' or '-'", describe(json(x))});
    }
  }

  void check_array(const json& s, const json& v, const std::string& path) {
    if (auto it = s.find("minItems"); it != s.end() && v.size() < it->get<std::size_t>())
      issues.push_back({path, "an array of at least " + std::to_string(it->get<std::size_t>()) + " items",
                        std::to_string(v.size()) + " items"});
    if (auto it = s.find("maxItems"); it != s.end() && v.size() > it->get<std::size_t>())
      issues.push_back({path, "an array of at most " + std::to_string(it->get<std::size_t>()) + " items",
                        std::to_string(v.size()) + " items"});
    if (auto it = s.find("uniqueItems"); it != s.end() && it->get<bool>()) {
      // Equal as JSON values (1 and 1.0 are equal): a value given twice, e.g. an angle computed twice.
      std::map<json, std::size_t> first_at;
      for (std::size_t i = 0; i < v.size(); ++i) {
        auto [at, inserted] = first_at.emplace(v[i], i);
        if (!inserted) {
          issues.push_back({path + "/" + std::to_string(i), "an array of distinct items",
                            describe(v[i]) + ", already item " + std::to_string(at->second)});
          break;
        }
      }
    }
    std::size_t first = 0;
    if (auto it = s.find("prefixItems"); it != s.end()) {
      for (; first < it->size() && first < v.size(); ++first)
        check((*it)[first], v[first], path + "/" + std::to_string(first));
    }
    if (auto it = s.find("items"); it != s.end())
      for (std::size_t i = first; i < v.size(); ++i) check(*it, v[i], path + "/" + std::to_string(i));
  }

  void check_object(const json& s, const json& v, const std::string& path) {
    if (auto it = s.find("required"); it != s.end())
      for (const auto& key : *it)
        if (!v.contains(key.get<std::string>()))
          issues.push_back({path + "/" + escape_pointer_token(key.get<std::string>()),
                            "a value (required field)", "nothing"});
    const json* props = nullptr;
    if (auto it = s.find("properties"); it != s.end()) props = &*it;
    const auto additional = s.find("additionalProperties");
    for (const auto& [key, value] : v.items()) {
      const std::string sub = path + "/" + escape_pointer_token(key);
      if (props && props->contains(key)) {
        check((*props)[key], value, sub);
      } else if (additional != s.end()) {
        if (additional->is_boolean() && !additional->get<bool>()) {
          std::string expected = "no field '" + key + "'";
          std::vector<std::string> known;
          if (props && !props->empty()) {
            expected += " (known fields: ";
            for (const auto& [k, _] : props->items()) {
              expected += (known.empty() ? "" : ", ") + k;
              known.push_back(k);
            }
            expected += ")";
          }
          issues.push_back({sub, expected, "unknown field" + did_you_mean(key, known)});
        } else if (additional->is_object()) {
          check(*additional, value, sub);
        }
      }
    }
  }

  void check_combinators(const json& s, const json& v, const std::string& path) {
    if (auto it = s.find("allOf"); it != s.end())
      for (const auto& sub : *it) check(sub, v, path);
    // The issues of the closest alternative: one that takes the value's shape and fails only inside
    // it (an array of numbers with an item out of range or repeated) before one that refuses the
    // value itself ("a number, found an array"); then the fewest issues.
    auto count_valid = [&](const json& list, std::vector<InputIssue>* best) {
      std::size_t valid = 0;
      std::pair<bool, std::size_t> closest{true, SIZE_MAX};
      for (const auto& sub : list) {
        Validator inner(root_);
        inner.check(sub, v, path);
        if (inner.issues.empty()) {
          ++valid;
          continue;
        }
        const bool at_value = std::any_of(inner.issues.begin(), inner.issues.end(),
                                          [&](const InputIssue& i) { return i.path == path; });
        const std::pair<bool, std::size_t> rank{at_value, inner.issues.size()};
        if (rank < closest) {
          closest = rank;
          *best = inner.issues;
        }
      }
      return valid;
    };
    if (auto it = s.find("anyOf"); it != s.end()) {
      std::vector<InputIssue> best;
      if (count_valid(*it, &best) == 0) issues.insert(issues.end(), best.begin(), best.end());
    }
    if (auto it = s.find("oneOf"); it != s.end()) {
      std::vector<InputIssue> best;
      const std::size_t n = count_valid(*it, &best);
      if (n == 0)
        issues.insert(issues.end(), best.begin(), best.end());
      else if (n > 1)
        issues.push_back({path, "a value matching exactly one alternative", describe(v)});
    }
    if (auto it = s.find("if"); it != s.end()) {
      Validator inner(root_);
      inner.check(*it, v, path);
      if (inner.issues.empty()) {
        if (auto t = s.find("then"); t != s.end()) check(*t, v, path);
      } else if (auto e = s.find("else"); e != s.end()) {
        check(*e, v, path);
      }
    }
  }
};

}  // namespace

std::string describe(const json& v) {
  std::string literal;
  if (is_non_finite_marker(v, &literal)) return literal;
  std::string s = v.dump();
  // Markers inside an array or object are shown as the literal that was written.
  const std::string quoted = "\"\\u0001" + kNonFinitePrefix.substr(1);
  for (std::size_t at; (at = s.find(quoted)) != std::string::npos;) {
    const std::size_t end = s.find('"', at + quoted.size());
    s = s.substr(0, at) + s.substr(at + quoted.size(), end - at - quoted.size()) + s.substr(end + 1);
  }
  if (s.size() > 60) s = s.substr(0, 57) + "...";
  return s;
}

std::vector<InputIssue> validate(const json& schema, const json& doc, const std::string& base_path,
                                 const json* root) {
  // A literal that is not JSON is reported where it is, and alone: the schema's alternatives
  // (a number or an array of numbers) would only describe the value around it.
  std::vector<InputIssue> non_finite;
  find_non_finite(doc, base_path, non_finite);
  if (!non_finite.empty()) return non_finite;
  Validator v(root ? *root : schema);
  v.check(schema, doc, base_path);
  return std::move(v.issues);
}

void validate_or_throw(const json& schema, const json& doc, const std::string& source) {
  auto issues = validate(schema, doc);
  if (!issues.empty()) throw InputError(source, std::move(issues));
}

}  // namespace beamride::studies
