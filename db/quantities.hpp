// What a study kind declares it records: each metric (a number or a text) and each series by name,
// with its unit and a one-line meaning. The recorder refuses a name its kind does not declare, the
// report prints the list as a legend and `beamride metrics --describe KIND` lists it; a report
// reads only declared names (docs/architecture.md, "The kind contract").
//
// A name may be a pattern where names are per axis or numbered: `{x|y|z}` matches one of the
// alternatives, `{n}` one or more digits, `{name}` one or more letters, digits, '_' or '.'
// (`dU_{x|y|z}_mps`, `best.g{n}`, `reference.{name}`).
#pragma once

#include <string>
#include <vector>

namespace beamride::db {

struct Quantity {
  enum class Type { number, text, series };
  Type type = Type::number;
  std::string name;  // or a pattern
  std::string unit;  // "" when dimensionless or a text
  std::string description;
};

std::string to_string(Quantity::Type t);  // "number", "text", "series"

// True when name is `pattern` or one of the names the pattern stands for.
bool name_matches(const std::string& pattern, const std::string& name);

class Quantities {
 public:
  Quantities() = default;
  Quantities(std::vector<Quantity> list) : list_(std::move(list)) {}  // NOLINT: a list is a catalogue
  // The declaration of a recorded name of that type, or nullptr when it has none.
  const Quantity* find(Quantity::Type type, const std::string& name) const;
  const std::vector<Quantity>& list() const { return list_; }

 private:
  std::vector<Quantity> list_;
};

}  // namespace beamride::db
