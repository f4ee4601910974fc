// The registry of study kinds. A new kind is one folder studies/kinds/<kind>/ and one line here.
#include <map>
#include <memory>

#include "studies/contract/kind.hpp"

namespace beamride::studies {

std::unique_ptr<StudyKind> make_scaling_theory_kind();
std::unique_ptr<StudyKind> make_optimizer_benchmark_kind();
std::unique_ptr<StudyKind> make_optics_kind();
std::unique_ptr<StudyKind> make_flight_kind();
std::unique_ptr<StudyKind> make_reference_area_scaling_kind();
std::unique_ptr<StudyKind> make_single_pulse_kind();
std::unique_ptr<StudyKind> make_datamap_kind();
std::unique_ptr<StudyKind> make_pulse_design_kind();
std::unique_ptr<StudyKind> make_aero_kind();

namespace {
const std::map<std::string, std::unique_ptr<StudyKind>>& kinds() {
  static const auto registry = [] {
    std::map<std::string, std::unique_ptr<StudyKind>> m;
    auto add = [&](std::unique_ptr<StudyKind> k) { m.emplace(k->name(), std::move(k)); };
    add(make_scaling_theory_kind());
    add(make_optimizer_benchmark_kind());
    add(make_optics_kind());
    add(make_flight_kind());
    add(make_reference_area_scaling_kind());
    add(make_single_pulse_kind());
    add(make_datamap_kind());
    add(make_pulse_design_kind());
    add(make_aero_kind());
    return m;
  }();
  return registry;
}
}  // namespace

const StudyKind* find_kind(const std::string& name) {
  auto it = kinds().find(name);
  return it == kinds().end() ? nullptr : it->second.get();
}

std::vector<std::string> kind_names() {
  std::vector<std::string> out;
  for (const auto& [name, _] : kinds()) out.push_back(name);
  return out;
}

}  // namespace beamride::studies
