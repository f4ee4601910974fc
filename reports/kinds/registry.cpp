// The report sections of the study kinds of the table studies/contract/kinds.def: each kind whose
// line says `sections` defines <kind>_sections in reports/kinds/<kind>.cpp.
#include "reports/report.hpp"

namespace beamride::reports {

#define BEAMRIDE_SECTIONS_sections(name) \
  void name##_sections(const db::ReadOnlyDatabase&, const std::vector<StudyInfo>&, Report&);
#define BEAMRIDE_SECTIONS_none(name)
#define BEAMRIDE_KIND(name, report, command) BEAMRIDE_SECTIONS_##report(name)
#include "studies/contract/kinds.def"
#undef BEAMRIDE_KIND

const std::map<std::string, SectionBuilder>& section_builders() {
  static const std::map<std::string, SectionBuilder> builders = [] {
    std::map<std::string, SectionBuilder> m;
#undef BEAMRIDE_SECTIONS_sections
#define BEAMRIDE_SECTIONS_sections(name) m.emplace(#name, name##_sections);
#define BEAMRIDE_KIND(name, report, command) BEAMRIDE_SECTIONS_##report(name)
#include "studies/contract/kinds.def"
#undef BEAMRIDE_KIND
    return m;
  }();
  return builders;
}

}  // namespace beamride::reports
