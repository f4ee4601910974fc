// One libFuzzer entry point for every harness of harnesses.def; BEAMRIDE_FUZZ_HARNESS (set by
// tests/fuzz/CMakeLists.txt per executable) picks the one this binary runs.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/dynamics/aerodynamics.hpp"
#include "studies/builders/impulse_builders.hpp"
#include "studies/cfd/cfd_case.hpp"
#include "studies/cfd/cfd_runner.hpp"
#include "studies/files/impulse_map_file.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/input_file.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/study.hpp"
#include "studies/files/validator.hpp"
#include "studies/files/vehicle_file.hpp"
#include "studies/files/vehicle_geometry.hpp"
#include "studies/kinds/aero/aero_case.hpp"
#include "studies/kinds/flight/flight_case.hpp"
#include "studies/kinds/optics/optics_case.hpp"
#include "studies/kinds/single_pulse/pulse_case.hpp"

namespace beamride::studies {
namespace {

// What the kinds read from a vehicle file besides its schema: the geometry (optics, ray-impulse),
// the aerodynamic tables (flight) and the linear impulse model (table builder).
void check_vehicle_sections(const VehicleFile& file) {
  load_geometry(file);
  dynamics::Aerodynamics aero;
  read_aerodynamic_tables(file, aero);
  linear_impulse_model(file);
}

// `beamride pulse CASE.json` (load_pulse_case) on a parsed document: the schema, then what it cannot
// check (vehicle, memory estimate, beam placement). The pulse itself is not computed.
void check_pulse_case(const nlohmann::json& doc) {
  validate_or_throw(embedded_schema("single_pulse.schema.json"), doc, "fuzz.json");
  pulse_case_from_params(doc, "fuzz.json");
}

// `beamride aero CASE.json` (load_aero_case) on a parsed document: the schema, then the vehicle,
// the Mach list, the block's memory and step estimates. No flow is computed.
void check_aero_case(const nlohmann::json& doc) {
  validate_or_throw(embedded_schema("aero.schema.json"), doc, "fuzz.json");
  aero_case_from_params(doc, "fuzz.json");
}

// A study file of the given kind (an object's "kind" is set to it, so that mutations explore that
// kind's schema, its count of runs, its expansion and its checks).
nlohmann::json of_kind(nlohmann::json doc, const char* kind) {
  if (doc.is_object()) doc["kind"] = kind;
  return doc;
}

// Studies of up to 1,000 runs (the CLI's default is 100,000): every run is validated, and a mutated
// matrix of 10^5 runs would make one input take seconds; the limit itself is what refuses the rest.
const StudyLimits kFuzzStudyLimits{1000};
// A datamap node is checked with a ray trace (about 12 ms): at most 40 nodes an input.
const StudyLimits kFuzzMapStudyLimits{40};

#define HARNESS(name, ...)                                     \
  [[maybe_unused]] void fuzz_##name(const std::string& text) { \
    (void)(__VA_ARGS__);                                       \
  }
#include "tests/fuzz/harnesses.def"
#undef HARNESS

#define BEAMRIDE_FUZZ_CALL_(name) fuzz_##name
#define BEAMRIDE_FUZZ_CALL(name) BEAMRIDE_FUZZ_CALL_(name)

}  // namespace
}  // namespace beamride::studies

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    beamride::studies::BEAMRIDE_FUZZ_CALL(BEAMRIDE_FUZZ_HARNESS)(text);
  } catch (const beamride::studies::InputError&) {  // the clean refusal: exit status 2 in the CLI
  }
  return 0;
}
