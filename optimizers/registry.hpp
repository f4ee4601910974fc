// Optimizers built from their JSON spec ({"kind": "ga", …}, {"kind": "nlopt", "algorithm": …},
// {"kind": "ipopt", …}), the listing of every kind and option for `beamride optimizers`, and the
// JSON Schema of a spec (the optimizer.schema.json that study kinds' schemas refer to). All three
// come from one table, registry.cpp, where each option is declared once (option_table.hpp).
//
// Options every kind takes set the Budget: max_evals, max_time_s, target.
#pragma once

#include <nlohmann/json.hpp>

#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "optimizers/optimizer.hpp"

namespace beamride::opt {

// A bad spec: the JSON pointer of the offending value, what was expected and what was found.
// The studies layer turns it into an InputError.
class SpecError : public std::runtime_error {
 public:
  SpecError(std::string path, std::string expected, std::string found);
  std::string path, expected, found;
};

struct OptionInfo {
  std::string name;
  std::string type;              // integer | number | string | object
  nlohmann::json default_value;  // null when there is none (then default_text says what happens)
  std::string description;
  std::vector<std::string> choices;  // allowed strings, when limited
  std::optional<double> minimum, maximum;
  bool exclusive_minimum = false;
  std::string default_text;  // for the listing when default_value is null
  bool required = false;
};

struct KindInfo {
  std::string kind;
  std::string description;
  std::vector<OptionInfo> options;  // "kind" and the budget options included
};

const std::vector<KindInfo>& optimizer_kinds();

// Validates a spec; path is the JSON pointer of the spec in its document (e.g.
// "/variants/2/optimizer"). Throws SpecError for the first problem found.
void check_optimizer_spec(const nlohmann::json& spec, const std::string& path = "");

// Builds the optimizer of a valid spec, with its budget set from max_evals, max_time_s, target.
std::unique_ptr<Optimizer> make_optimizer(const nlohmann::json& spec, const std::string& path = "");

// True when the spec's optimizer takes inequality constraints itself (ga: feasibility first; ipopt;
// the NLopt algorithms NLopt takes them for); false for the others (dlib), which need a penalty.
bool takes_constraints(const nlohmann::json& spec);

// The JSON Schema (draft 2020-12) of a spec, generated from optimizer_kinds().
nlohmann::json optimizer_spec_schema();

}  // namespace beamride::opt
