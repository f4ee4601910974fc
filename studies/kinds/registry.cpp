// The registry of study kinds: every kind of the table studies/contract/kinds.def.
#include <map>
#include <memory>

#include "studies/contract/kind.hpp"

namespace beamride::studies {

#define BEAMRIDE_KIND(name, report, command) std::unique_ptr<StudyKind> make_##name##_kind();
#include "studies/contract/kinds.def"
#undef BEAMRIDE_KIND

namespace {
const std::map<std::string, std::unique_ptr<StudyKind>>& kinds() {
  static const auto registry = [] {
    std::map<std::string, std::unique_ptr<StudyKind>> m;
    auto add = [&](std::unique_ptr<StudyKind> k) { m.emplace(k->name(), std::move(k)); };
#define BEAMRIDE_KIND(name, report, command) add(make_##name##_kind());
#include "studies/contract/kinds.def"
#undef BEAMRIDE_KIND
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
