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

// Studies of up to 1,000 runs (the CLI's default is 100,000): every run is validated, and a mutated
// matrix of 10^5 runs would make one input take seconds; the limit itself is what refuses the rest.
const StudyLimits kFuzzStudyLimits{1000};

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
