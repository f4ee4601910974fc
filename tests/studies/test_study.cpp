// Study files: schema validation with JSON paths, expansion and stable run keys.
#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <tuple>

#include "studies/contract/evaluation_services.hpp"
#include "studies/files/input_error.hpp"
#include "studies/files/schemas.hpp"
#include "studies/files/study.hpp"
#include "studies/files/validator.hpp"
#include "studies/files/vehicle_file.hpp"
#include "studies/kinds/aero/aero_case.hpp"
#include "studies/kinds/datamap/map_study.hpp"
#include "studies/kinds/single_pulse/pulse_case.hpp"

using namespace beamride::studies;
using nlohmann::json;

namespace {

std::string read_text(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

Study parse(const std::string& text) {
  return parse_study(parse_json_text(text, "t.json"), "t.json", "h");
}

// The issues of an invalid study, or an empty list.
std::vector<InputIssue> issues_of(const std::string& text) {
  try {
    parse(text);
  } catch (const InputError& e) {
    return e.issues();
  }
  return {};
}

bool has_path(const std::vector<InputIssue>& issues, const std::string& path) {
  for (const auto& i : issues)
    if (i.path == path) return true;
  return false;
}

const char* kGood = R"({"name": "scaling", "kind": "scaling_theory", "vehicle": "type200",
  "matrix": {"mass_kg": [0.0325, 1.0, 10.0]}, "seeds": [1]})";

}  // namespace

TEST(Study, TheIssuesExampleExpandsToOneRunPerMass) {
  const Study s = parse(kGood);
  ASSERT_EQ(s.runs.size(), 3u);
  EXPECT_EQ(s.runs[1].params.at("mass_kg").get<double>(), 1.0);
  EXPECT_EQ(s.runs[1].params.at("vehicle"), "type200");
  EXPECT_EQ(s.runs[1].matrix, json({{"mass_kg", 1.0}}));
}

TEST(Study, RunKeysAreStableAndDistinct) {
  const Study a = parse(kGood);
  // Same content, other layout and key order: same keys.
  const Study b = parse(R"({"seeds": [1], "matrix": {"mass_kg": [0.0325, 1.0, 10.0]},
                            "vehicle": "type200", "kind": "scaling_theory", "name": "scaling"})");
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(a.runs[i].run_key, b.runs[i].run_key);
  EXPECT_NE(a.runs[0].run_key, a.runs[1].run_key);
  EXPECT_EQ(a.runs[0].run_key.size(), 32u);
}

TEST(Study, MatrixTimesVariantsTimesSeeds) {
  const Study s = parse(R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200",
    "matrix": {"mass_kg": [1, 2, 3], "energy_exponent": [1.0, 0.9]},
    "variants": [{"name": "geometric"}, {"name": "area-law", "area_exponent": 1.0}],
    "seeds": [1, 2]})");
  EXPECT_EQ(s.runs.size(), 2u * 3u * 2u * 2u);
  EXPECT_EQ(s.runs.back().variant, "area-law");
  EXPECT_EQ(s.runs.back().params.at("area_exponent").get<double>(), 1.0);
  EXPECT_FALSE(s.runs.front().params.contains("area_exponent"));
  // Last matrix key (sorted: energy_exponent, mass_kg) fastest, seeds innermost.
  EXPECT_EQ(s.runs[0].seed, 1u);
  EXPECT_EQ(s.runs[1].seed, 2u);
  EXPECT_EQ(s.runs[2].params.at("mass_kg").get<double>(), 2.0);
}

TEST(Study, BadInputNamesThePath) {
  struct Case {
    const char* text;
    const char* path;
  };
  const Case cases[] = {
      {R"({"name": "x", "kind": "nope", "vehicle": "type200", "mass_kg": 1})", "/kind"},
      {R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1, "colour": 2})",
       "/colour"},
      {R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": "heavy"})", "/mass_kg"},
      {R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200", "matrix": {"mass_kg": [1, -2]}})",
       "/matrix/mass_kg/1"},
      {R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200", "matrix": {"mass_kg": [0]}})",
       "/matrix/mass_kg/0"},
      {R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": NaN})", "/mass_kg"},
      {R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1e999})", "/mass_kg"},
      {R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200"})", "/mass_kg"},
      {R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1, "seeds": [1.5]})",
       "/seeds/0"},
      {R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1,
           "variants": [{"name": "a", "area_exponent": "big"}]})",
       "/variants/0/area_exponent"},
      {R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1,
           "variants": [{"name": "a"}, {"name": "a"}]})",
       "/variants/1/name"},
      // Files a study names, and checks made per run, are reported at the field of the study file.
      {R"({"name": "x", "kind": "scaling_theory", "vehicle": "no-such-vehicle", "mass_kg": 1})", "/vehicle"},
      {R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1,
           "variants": [{"name": "a"}, {"name": "b", "vehicle": "no-such-vehicle"}]})",
       "/variants/1/vehicle"},
      {R"({"name": "x", "kind": "flight", "vehicle": "type200", "map": "no-such.map.json",
           "controller": {"kind": "fixed"}})",
       "/map"},
      {R"({"name": "x", "kind": "optimizer_benchmark", "function": "sphere", "dimension": 3,
           "variants": [{"name": "a", "optimizer": {"kind": "ga"}, "start": [1, 2]}]})",
       "/variants/0/start"},
      {R"({"kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1})", "/name"},
      {R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200", "mass_kg": 1,)", ""},
  };
  for (const auto& c : cases) {
    const auto issues = issues_of(c.text);
    ASSERT_FALSE(issues.empty()) << c.text;
    EXPECT_TRUE(has_path(issues, c.path)) << c.text << "\n first issue: " << issues[0].to_string();
    for (const auto& i : issues) EXPECT_FALSE(i.expected.empty()) << c.text;
  }
}

TEST(Study, SeveralErrorsAtOnce) {
  const auto issues =
      issues_of(R"({"name": "x", "kind": "scaling_theory", "vehicle": 3, "mass_kg": -1, "extra": true})");
  EXPECT_TRUE(has_path(issues, "/vehicle"));
  EXPECT_TRUE(has_path(issues, "/mass_kg"));
  EXPECT_TRUE(has_path(issues, "/extra"));
}

TEST(Study, NonFiniteLiteralsAreReportedAtTheirPath) {
  const auto issues = issues_of(R"({"name": "x", "kind": "scaling_theory", "vehicle": "type200",
    "matrix": {"mass_kg": [1, Infinity, -NaN]}})");
  EXPECT_TRUE(has_path(issues, "/matrix/mass_kg/1"));
  EXPECT_TRUE(has_path(issues, "/matrix/mass_kg/2"));
  // A string that merely contains "NaN" is a string.
  const auto s = parse_json_text(R"({"a": "NaN inside", "b": "x NaN"})", "t");
  EXPECT_EQ(s.at("a"), "NaN inside");
}

TEST(Validator, SchemaKeywords) {
  const json schema = json::parse(R"({
    "$defs": {"pos": {"type": "number", "exclusiveMinimum": 0}},
    "type": "object", "additionalProperties": false, "required": ["a"],
    "properties": {
      "a": {"$ref": "#/$defs/pos"},
      "b": {"enum": ["x", "y"]},
      "c": {"type": "array", "items": {"type": "integer"}, "minItems": 1, "maxItems": 2},
      "d": {"oneOf": [{"type": "string"}, {"type": "number", "minimum": 3}]},
      "e": {"type": "string", "format": "name"},
      "g": {"type": "string", "maxLength": 3}
    }})");
  EXPECT_TRUE(
      validate(schema, json::parse(R"({"a": 1, "b": "x", "c": [1], "d": 4, "e": "a.b_c-1", "g": "ééé"})"))
          .empty());
  const auto bad = validate(
      schema, json::parse(R"({"a": 0, "b": "z", "c": [1, 2.5, 3], "d": 1, "e": "-A", "f": 1, "g": "abcd"})"));
  for (const char* p : {"/a", "/b", "/c", "/c/1", "/d", "/e", "/f", "/g"}) EXPECT_TRUE(has_path(bad, p)) << p;
  EXPECT_TRUE(has_path(validate(schema, json::object()), "/a"));
}

// uniqueItems: a value given twice is named at its second place (1 and 1.0 are the same number);
// of a oneOf's alternatives, the one that takes the value's shape and fails inside it is reported.
TEST(Validator, UniqueItemsAndTheClosestAlternative) {
  const json schema = json::parse(R"({"type": "object", "properties": {
      "u": {"type": "array", "uniqueItems": true},
      "m": {"oneOf": [{"type": "number"}, {"type": "array", "uniqueItems": true, "items": {"type": "number"}}]}
    }})");
  EXPECT_TRUE(validate(schema, json::parse(R"({"u": [0, 5, "0", [0]], "m": [0, 5]})")).empty());
  const auto bad = validate(schema, json::parse(R"({"u": [0, 5, 0.0], "m": [0.3, 0.3]})"));
  ASSERT_EQ(bad.size(), 2u);
  EXPECT_EQ(bad[0].path, "/m/1");
  EXPECT_EQ(bad[0].expected, "an array of distinct items");
  EXPECT_EQ(bad[1].path, "/u/2");
  // A literal JSON does not allow is reported alone, where it is, without the schema's alternatives.
  const auto nan = validate(schema, parse_json_text(R"({"m": [0.3, NaN]})", "t"));
  ASSERT_EQ(nan.size(), 1u);
  EXPECT_EQ(nan[0].path, "/m/1");
  EXPECT_EQ(nan[0].found, "NaN");
  EXPECT_NE(nan[0].expected.find("NaN is not a number JSON allows"), std::string::npos);
}

TEST(EmbeddedSchema, ReferencesToOtherSchemaFilesAreInlined) {
  // The flight and benchmark schemas refer to optimizer.schema.json; the embedded copy is self-contained.
  const json& s = embedded_schema("optimizer_benchmark.schema.json");
  const std::string text = s.dump();
  EXPECT_EQ(text.find("\"optimizer.schema.json\""), std::string::npos);
  ASSERT_TRUE(s.contains("$defs"));
  EXPECT_TRUE(s["$defs"].contains("optimizer"));
  // A bad optimizer inside a study is reported at its path through the inlined schema.
  const auto issues =
      issues_of(R"({"name": "b", "kind": "optimizer_benchmark", "function": "sphere", "dimension": 2,
    "optimizer": {"kind": "nlopt", "algorithm": 7}})");
  ASSERT_FALSE(issues.empty());
  EXPECT_TRUE(has_path(issues, "/optimizer/algorithm")) << issues[0].to_string();
}

// The evaluation cache's key covers what was computed, its inputs and the code version: another
// build of beamride (or another model) never reads this one's results. Object member order does not
// matter (nlohmann::json keeps objects sorted: the dump is canonical).
TEST(EvaluationCache, KeyCoversKindInputsAndCodeVersion) {
  using beamride::studies::cache_key;
  const nlohmann::json a = nlohmann::json::parse(R"({"case": {"resolution": 6, "vehicle": "type200"}})");
  const nlohmann::json b = nlohmann::json::parse(R"({"case": {"vehicle": "type200", "resolution": 6}})");
  const nlohmann::json c = nlohmann::json::parse(R"({"case": {"vehicle": "type200", "resolution": 7}})");
  EXPECT_EQ(cache_key("coupled_pulse/1", a, "0.1+abc"), cache_key("coupled_pulse/1", b, "0.1+abc"));
  EXPECT_EQ(cache_key("coupled_pulse/1", a, "0.1+abc").size(), 64u);
  EXPECT_NE(cache_key("coupled_pulse/1", a, "0.1+abc"), cache_key("coupled_pulse/1", a, "0.1+abd"));
  EXPECT_NE(cache_key("coupled_pulse/1", a, "0.1+abc"), cache_key("coupled_pulse/1", c, "0.1+abc"));
  EXPECT_NE(cache_key("coupled_pulse/1", a, "0.1+abc"), cache_key("coupled_pulse/2", a, "0.1+abc"));
}

TEST(Study, RunKeysAreThoseOfEarlierVersions) {
  // Keys written by beamride at schema version 1 (tests/db/fixtures/schema-v1.db): resume depends on them.
  const Study s = parse(kGood);
  EXPECT_EQ(s.runs[0].run_key, "6753242267516dceb1cfeed551eb34c6");
  EXPECT_EQ(make_run_key(
                "optimizer_benchmark", "nm",
                json::parse(R"({"dimension":2,"function":"sphere","optimizer":{"algorithm":"LN_NELDERMEAD",)"
                            R"("kind":"nlopt","max_evals":25}})"),
                1),
            "5e494941791d3574c517aaae8c0ef210");
}

TEST(Study, TheVehicleFileIsReadOncePerStudy) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("beamride-cache-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path vehicle = dir / "v.json";
  fs::copy_file(BEAMRIDE_SOURCE_DIR "/studies/vehicles/type200.json", vehicle,
                fs::copy_options::overwrite_existing);
  json masses = json::array();
  for (int i = 0; i < 1000; ++i) masses.push_back(0.01 + 0.001 * i);
  const json doc = {{"name", "many"},
                    {"kind", "scaling_theory"},
                    {"vehicle", vehicle.string()},
                    {"matrix", {{"mass_kg", masses}}},
                    {"seeds", {1}}};
  const std::size_t before = vehicle_file_loads();
  EXPECT_EQ(parse_study(doc, "t.json", "h").runs.size(), 1000u);
  EXPECT_EQ(vehicle_file_loads(), before + 1);
  // Unchanged: not read again by the next study; edited: read again.
  parse_study(doc, "t.json", "h");
  EXPECT_EQ(vehicle_file_loads(), before + 1);
  json edited = json::parse(read_text(vehicle.string()));
  edited["mass_kg"] = 0.05;
  {
    std::ofstream out(vehicle);
    out << edited.dump(2);
  }
  fs::last_write_time(vehicle, fs::last_write_time(vehicle) + std::chrono::seconds(1));
  EXPECT_DOUBLE_EQ(load_vehicle(vehicle.string()).vehicle.mass_kg, 0.05);
  EXPECT_EQ(vehicle_file_loads(), before + 2);
  fs::remove_all(dir);
}

// A datamap study's nodes follow from their mirror images only when nothing in the pulse spins: with
// spin_coupling or with viscous walls spinning with the vehicle (the mirror image of a spin is the
// opposite spin) every z node is computed (before, a viscous map took the z < 0 nodes as mirrors).
TEST(DatamapStudy, NoMirroredNodesWhenTheWallsSpin) {
  const nlohmann::json base = {
      {"vehicle", "type200"},
      {"axes", {{"y_m", {-0.01, 0.0, 0.01}}, {"z_m", {-0.01, 0.0, 0.01}}, {"tilt_deg", {0, 2}}}}};
  const auto computed = [&](const nlohmann::json& extra) {
    nlohmann::json p = base;
    p.update(extra);
    return beamride::studies::map_study_from_params(p, "test").plan.computed.size();
  };
  const std::size_t inviscid = computed(nlohmann::json::object());
  EXPECT_LT(inviscid, 18u);  // 9 nodes at each tilt, mirrors and rotations shared
  EXPECT_GT(computed({{"viscous", true}}), inviscid);
  EXPECT_EQ(computed({{"viscous", true}}), computed({{"spin_coupling", true}}));
}

// The run limit is checked against the kinds' counts before anything is expanded: a count must be
// exactly what expand() makes, for every symmetry, with and without the mirrors, and for aero's
// Mach x angle points (a number is a list of one).
TEST(KindCount, IsTheSizeOfTheExpansion) {
  const StudyKind* datamap = find_kind("datamap");
  ASSERT_NE(datamap, nullptr);
  for (const char* symmetry : {"none", "exact", "rotation"})
    for (const bool spin : {false, true}) {
      RunSpec r;
      r.study = "s";
      r.kind = "datamap";
      r.seed = 1;
      r.params = {
          {"vehicle", "type200"},
          {"symmetry", symmetry},
          {"spin_coupling", spin},
          {"axes",
           {{"y_m", {-0.02, -0.01, 0.0, 0.01, 0.02}}, {"z_m", {-0.01, 0.0, 0.01}}, {"tilt_deg", {0, 2}}}}};
      const std::size_t n = datamap->expand(r).size();
      EXPECT_EQ(datamap->count(r), n) << symmetry << (spin ? " spin" : "");
      if (std::string(symmetry) == "none")
        EXPECT_EQ(n, 30u);  // 15 nodes at each tilt
      else
        EXPECT_LT(n, 30u) << symmetry;  // a symmetry spares some
    }
  const StudyKind* aero = find_kind("aero");
  ASSERT_NE(aero, nullptr);
  RunSpec r;
  r.study = "s";
  r.kind = "aero";
  r.seed = 1;
  r.params = {{"vehicle", "type200"}, {"mach", {0.3, 0.5, 0.7}}, {"alpha_deg", {0, 4}}};
  EXPECT_EQ(aero->count(r), 6u);
  EXPECT_EQ(aero->expand(r).size(), 6u);
  r.params["alpha_deg"] = 0;
  EXPECT_EQ(aero->count(r), aero->expand(r).size());
  EXPECT_EQ(find_kind("scaling_theory")->count(r), 1u);  // a kind that keeps its runs
}

namespace {

// A pulse case's inertia_exponent is the xi of I = I0 (m/m0)^xi (docs/models.md#scaling-theory): the
// paper's 4/3 by default (Eq. 22; the moments of its Eq. 23 at 10 kg), 5/3 the geometric similarity,
// and it is recorded in the pulse's summary.
TEST(PulseCase, TheInertiaExponentScalesTheMomentsOfInertia) {
  const std::string vehicle = BEAMRIDE_SOURCE_DIR "/studies/vehicles/type200.json";
  const VehicleFile file = load_vehicle(vehicle);
  const double k = 10.0 / file.vehicle.mass_kg;
  for (const auto& [xi, given] : {std::pair{4.0 / 3.0, false}, {5.0 / 3.0, true}}) {
    json params = {{"vehicle", vehicle}, {"mass_kg", 10.0}};
    if (given) params["inertia_exponent"] = xi;
    const PulseCase c = pulse_case_from_params(params, "t.json");
    for (int m = 0; m < 3; ++m)
      EXPECT_NEAR(c.setup.vehicle.inertia_kgm2[m], file.vehicle.inertia_kgm2[m] * std::pow(k, xi),
                  1e-12 * c.setup.vehicle.inertia_kgm2[m]);
    EXPECT_DOUBLE_EQ(c.setup.vehicle.scaling.inertia, xi);
  }
}

// A forest pulse's patch when the case names none: 8 below 64 cells per radius, 16 from 64 on
// (coupling::default_patch; docs/coupling.md, the patch size); a named patch is kept at any resolution.
TEST(PulseCase, ForestPatchDefaultsByResolution) {
  for (const auto& [resolution, named, expected] :
       {std::tuple{32, 0, 8}, {63, 0, 8}, {64, 0, 16}, {96, 0, 16}, {96, 8, 8}, {32, 16, 16}}) {
    json params = {{"vehicle", "type200"},
                   {"mode", "axisymmetric"},
                   {"walls", "cut_cell"},
                   {"resolution", resolution},
                   {"refinement", {{"max_level", 2}}}};
    if (named) params["refinement"]["patch"] = named;
    const PulseCase c = pulse_case_from_params(params, "t.json");
    ASSERT_TRUE(c.refinement.has_value());
    EXPECT_EQ(c.refinement->patch, expected) << resolution << " " << named;
  }
}

// The physics key of a pulse case (docs/convergence.md#grid-uncertainty-in-the-reports): the schema's
// defaults count as given, the grid and the run controls (threads, history_every, max_memory_GB,
// max_steps, compare_map) are left out, and any parameter of the physics, margins included, tells two
// cases apart.
TEST(PulseCase, PhysicsKeyLeavesOutTheGridAndTheRunControlsOnly) {
  const json base = {{"vehicle", "type200"}};
  const json key = pulse_physics_key(base);
  EXPECT_EQ(pulse_physics_key({{"vehicle", "type200"},
                               {"cfl", 0.5},
                               {"domain", {{"aft", 1.5}}},
                               {"mode", "auto"},
                               {"resolution", 96},
                               {"threads", 4},
                               {"history_every", 3},
                               {"max_memory_GB", 2},
                               {"max_steps", 1000},
                               {"compare_map", "m.map.json"}}),
            key);
  EXPECT_FALSE(key.contains("resolution"));
  EXPECT_TRUE(key.at("energy_J").is_null());  // the vehicle file's: the report fills the recorded value
  for (const auto& [field, value] :
       std::vector<std::pair<std::string, json>>{{"cfl", 0.4},
                                                 {"energy_J", 420.0},
                                                 {"mode", "axisymmetric"},
                                                 {"offset_y_m", 0.01},
                                                 {"flux", "hllc"},
                                                 {"domain", {{"aft", 1.6}}},
                                                 {"max_tstar", 30},
                                                 {"redistribution", "weighted"}}) {
    json p = base;
    p[field] = value;
    EXPECT_NE(pulse_physics_key(p), key) << field;
  }
}

// The aero key: every parameter but the run controls and table_mach, defaults filled, a list of one
// Mach number or angle as that number; another angle or flux is another case.
TEST(AeroCase, PhysicsKeyLeavesOutTheGridAndTheRunControlsOnly) {
  const json base = {{"vehicle", "type200"}, {"mach", 0.3}, {"alpha_deg", 0}};
  const json key = aero_physics_key(base);
  const std::set<std::string> controls = {"resolution",    "threads",       "max_steps",
                                          "max_memory_GB", "history_every", "table_mach"};
  for (const auto& [name, _] : embedded_schema("aero.schema.json").at("properties").items())
    EXPECT_TRUE(key.contains(name) != (controls.count(name) > 0)) << name;
  EXPECT_EQ(aero_physics_key({{"vehicle", "type200"},
                              {"mach", {0.3}},
                              {"alpha_deg", {0}},
                              {"flux", "ausmdv"},
                              {"domain", {{"upstream", 6.0}}},
                              {"resolution", 24},
                              {"threads", 2},
                              {"table_mach", 0.3}}),
            key);
  for (const auto& [field, value] : std::vector<std::pair<std::string, json>>{
           {"alpha_deg", 2}, {"flux", "hllc"}, {"domain", {{"upstream", 5}}}}) {
    json p = base;
    p[field] = value;
    EXPECT_NE(aero_physics_key(p), key) << field;
  }
}

// Every parameter of a pulse case is in its physics key or is one of the run controls: a parameter
// added to the schema and forgotten by the key would let a convergence study lend its uncertainty to
// a run of other physics.
TEST(PulseCase, PhysicsKeyNamesEveryParameterButTheRunControls) {
  const json key = pulse_physics_key({{"vehicle", "type200"}});
  const std::set<std::string> controls = {"resolution", "refinement",    "threads",   "history_every",
                                          "wall_bins",  "max_memory_GB", "max_steps", "compare_map"};
  for (const auto& [name, _] : embedded_schema("single_pulse.schema.json").at("properties").items())
    EXPECT_TRUE(key.contains(name) != (controls.count(name) > 0)) << name;
}

}  // namespace
