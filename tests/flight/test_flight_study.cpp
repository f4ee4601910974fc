// The flight study kind and the data-map file end to end: the map codec round trip and its input
// errors, `beamride datamap build|show`, and a short `beamride run` of a flight study whose
// trajectory and metrics land in the results database.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <string>

#include "core/impulse/table_builder.hpp"
#include "db/query.hpp"
#include "studies/files/altitude_table.hpp"
#include "studies/files/impulse_map_file.hpp"
#include "studies/files/input_error.hpp"
#include "studies/kinds/flight/flight_case.hpp"
#include "tests/support/cli_helpers.hpp"

namespace fs = std::filesystem;
namespace bi = beamride::impulse;

namespace {

fs::path temp_dir() {
  const fs::path d = fs::temp_directory_path() / ("beamride-flight-" + std::to_string(::getpid()));
  fs::create_directories(d);
  return d;
}

int run(const std::string& args) {
  const std::string cmd = std::string(BEAMRIDE_BINARY) + " " + args + " > /dev/null 2>&1";
  const int status = std::system(cmd.c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

void write(const fs::path& p, const std::string& text) {
  std::ofstream(p) << text;
}

}  // namespace

TEST(MapFile, RoundTripIsExact) {
  const beamride::vehicle::Vehicle v;
  const bi::LinearImpulseModel c;
  bi::DataMap m = bi::build_table_map(c, v, bi::linear_model_axes(c));
  m.outside = bi::Outside::clamp;
  const fs::path f = temp_dir() / "roundtrip.map.json";
  beamride::studies::save_impulse_map(m, f.string());
  const bi::DataMap r = beamride::studies::load_impulse_map(f.string());
  EXPECT_EQ(r.axes.y_m, m.axes.y_m);
  EXPECT_EQ(r.axes.tilt_rad, m.axes.tilt_rad);
  ASSERT_EQ(r.values.size(), m.values.size());
  for (std::size_t i = 0; i < m.values.size(); ++i) {
    EXPECT_EQ(r.values[i].dU_mps, m.values[i].dU_mps);  // shortest round-trip doubles: bit-exact
    EXPECT_EQ(r.values[i].dOmega_radps, m.values[i].dOmega_radps);
  }
  EXPECT_EQ(r.outside, bi::Outside::clamp);
  EXPECT_EQ(r.builder, "table");
  EXPECT_EQ(r.provenance, m.provenance);
}

TEST(MapFile, BadFilesNameThePath) {
  const fs::path d = temp_dir();
  const std::string head =
      R"({"format": "beamride-impulse-map/1", "vehicle": "t", "builder": "table", "mass_kg": 1, "energy_J": 1,
          "reference_radius_m": 1, )";
  write(d / "unsorted.json", head + R"("axes": {"y_m": [0, 0], "z_m": [0], "tilt_rad": [0]},
      "values": {"dU_mps": [[1,0,0],[1,0,0]], "dOmega_radps": [[0,0,0],[0,0,0]]}})");
  write(d / "count.json", head + R"("axes": {"y_m": [0, 1], "z_m": [0], "tilt_rad": [0]},
      "values": {"dU_mps": [[1,0,0]], "dOmega_radps": [[0,0,0]]}})");
  write(d / "format.json", R"({"format": "beamride-impulse-map/2"})");
  write(d / "negative_tilt.json", head + R"("axes": {"y_m": [0], "z_m": [0], "tilt_rad": [-0.1]},
      "values": {"dU_mps": [[1,0,0]], "dOmega_radps": [[0,0,0]]}})");
  for (const char* name : {"unsorted.json", "count.json", "format.json", "negative_tilt.json"}) {
    try {
      beamride::studies::load_impulse_map((d / name).string());
      ADD_FAILURE() << name << " was accepted";
    } catch (const beamride::studies::InputError& e) {
      ASSERT_FALSE(e.issues().empty()) << name;
    }
  }
  EXPECT_THROW(beamride::studies::load_impulse_map((d / "missing.json").string()),
               beamride::studies::InputError);
}

TEST(DatamapCommand, BuildAndShow) {
  const fs::path d = temp_dir();
  const std::string out = (d / "cli.map.json").string();
  ASSERT_EQ(
      run("datamap build --builder table --vehicle type200 -o " + out +
          " --option angular_per_offset_radps_per_m=-100 --y-m -0.02:0.02:5 --z-m 0:0:1 --tilt-deg 0:4:3"),
      0);
  const bi::DataMap m = beamride::studies::load_impulse_map(out);
  EXPECT_EQ(m.ny(), 5u);
  EXPECT_EQ(m.nz(), 1u);
  EXPECT_NEAR(m.at(4, 0, 0).dOmega_radps[2], -100 * 0.02, 1e-12);
  EXPECT_EQ(run("datamap show " + out + " --tilt-deg 2 --format csv"), 0);
  EXPECT_EQ(run("datamap build --builder nonesuch -o " + out), 2);
  EXPECT_EQ(run("datamap build --builder table --option nonesuch=1 -o " + out), 2);
  EXPECT_EQ(run("datamap show " + (d / "missing.json").string()), 2);
}

TEST(FlightStudy, RunRecordsTrajectoryAndMetrics) {
  const fs::path d = temp_dir();
  const fs::path study = d / "short-flight.json";
  const fs::path db = d / "flight.db";
  fs::remove(db);
  write(study, R"({
    "name": "short-flight", "kind": "flight", "vehicle": "type200",
    "map": "studies/vehicles/type200-linear.map.json",
    "matrix": {"mass_kg": [0.0325, 1.0]},
    "initial_offset_m": [0.0, 0.005, 0.0], "scale_offsets": true,
    "stop": {"duration_s": 1.5},
    "record_evaluations_every": 10,
    "controller": {"kind": "fixed"},
    "variants": [
      {"name": "ga", "controller": {"kind": "optimized", "optimizer": {"kind": "ga", "generations": 5}}},
      {"name": "fixed", "controller": {"kind": "fixed"}}],
    "seeds": [3]})");
  ASSERT_EQ(run("run " + study.string() + " --db " + db.string() + " --jobs 2 --progress none"), 0);
  const beamride::db::ReadOnlyDatabase rdb(db.string());
  const auto runs = rdb.query(
      "SELECT r.variant, r.id, (SELECT value FROM metrics WHERE run_id = r.id AND name = 'pulses'), "
      "(SELECT text FROM metrics WHERE run_id = r.id AND name = 'termination'), "
      "(SELECT COUNT(*) FROM trajectory WHERE run_id = r.id), "
      "(SELECT COUNT(*) FROM evaluations WHERE run_id = r.id) FROM runs r WHERE r.status = 'complete' "
      "ORDER BY r.run_index");
  ASSERT_EQ(runs.rows.size(), 4u);
  for (const auto& row : runs.rows) {
    const std::string variant = std::get<std::string>(row[0]), termination = std::get<std::string>(row[3]);
    const double pulses = std::get<double>(row[2]);
    const auto traj = std::get<std::int64_t>(row[4]), evals = std::get<std::int64_t>(row[5]);
    if (variant == "ga") {
      EXPECT_EQ(termination, "duration");
      EXPECT_EQ(traj, 39);  // pulses at t = 0 … 38/26 s
      // Evaluations of pulses 0, 10, 20, 30: 20 + 5 generations × 40 each.
      EXPECT_EQ(evals, 4 * 220);
    } else {
      EXPECT_EQ(termination, "beam_lost");
      EXPECT_EQ(traj, static_cast<std::int64_t>(pulses) + 1);  // the pulse that lost the beam is recorded
      EXPECT_EQ(evals, 0);
    }
  }
  // Re-running skips the complete runs; the report renders.
  EXPECT_EQ(run("run " + study.string() + " --db " + db.string() + " --progress none"), 0);
  EXPECT_EQ(run("report short-flight --db " + db.string() + " -o " + (d / "r.md").string()), 0);
  EXPECT_TRUE(fs::file_size(d / "r.md") > 1000);
}

TEST(FlightStudy, QuickstartFlightOnTheRayTracedMap) {
  // studies/examples/quickstart-flight.json as shipped (ray-traced map, 32.5 g, 3-cm offset, 10 s):
  // the paper's Pi ignores the thrust and the GA aims where the axial impulse is weak; with the
  // thrust term it climbs as high as tracking (within 1 %) and keeps the axis far straighter
  // than the fixed beam, whose offset tips the vehicle (docs/flight.md).
  const fs::path d = temp_dir();
  const fs::path db = d / "quickstart-flight.db";
  fs::remove(db);
  ASSERT_EQ(run("run " + std::string(BEAMRIDE_SOURCE_DIR) + "/studies/examples/quickstart-flight.json --db " +
                db.string() + " --jobs 2 --progress none"),
            0);
  const beamride::db::ReadOnlyDatabase rdb(db.string());
  const auto rows =
      rdb.query("SELECT variant, max_altitude_m, max_angular_offset_deg FROM metrics_wide ORDER BY variant")
          .rows;
  ASSERT_EQ(rows.size(), 4u);
  std::map<std::string, std::array<double, 2>> m;
  for (const auto& r : rows)
    m[std::get<std::string>(r[0])] = {std::get<double>(r[1]), std::get<double>(r[2])};
  EXPECT_GT(m["ga-thrust"][0], 0.99 * m["tracking"][0]);
  EXPECT_LT(m["ga"][0], 0.5 * m["ga-thrust"][0]);
  EXPECT_GT(m["fixed"][1], 0.5);  // degrees
  EXPECT_LT(m["ga-thrust"][1], 0.1 * m["fixed"][1]);
}

TEST(FlightStudy, BadInputExitsWithStatusTwo) {
  const fs::path d = temp_dir();
  write(d / "bad.json",
        R"({"name": "bad", "kind": "flight", "vehicle": "type200", "map": "nonexistent.map.json",
                            "controller": {"kind": "fixed"}})");
  EXPECT_EQ(run("validate " + (d / "bad.json").string()), 2);
  write(d / "bad2.json", R"({"name": "bad2", "kind": "flight", "vehicle": "type200",
      "map": "studies/vehicles/type200-linear.map.json",
      "controller": {"kind": "optimized", "optimizer": {"kind": "nlopt", "algorithm": "LN_NOPE"}}})");
  EXPECT_EQ(run("validate " + (d / "bad2.json").string()), 2);
}

namespace {

// area_exponent and mismatch metrics of every complete run, in run order.
std::vector<std::array<double, 4>> optima(const fs::path& db) {
  const beamride::db::ReadOnlyDatabase rdb(db.string());
  const auto q = rdb.query(
      "SELECT (SELECT value FROM metrics WHERE run_id = r.id AND name = 'mass_kg'), "
      "(SELECT value FROM metrics WHERE run_id = r.id AND name = 'area_exponent'), "
      "(SELECT value FROM metrics WHERE run_id = r.id AND name = 'mismatch'), "
      "(SELECT value FROM metrics WHERE run_id = r.id AND name = 'mismatch_geometric') "
      "FROM runs r WHERE r.status = 'complete' ORDER BY r.run_index");
  std::vector<std::array<double, 4>> out;
  for (const auto& row : q.rows)
    out.push_back({std::get<double>(row[0]), std::get<double>(row[1]), std::get<double>(row[2]),
                   std::get<double>(row[3])});
  return out;
}

}  // namespace

TEST(ReferenceAreaScaling, ObjectiveIsZeroForTheReferenceItself) {
  // k = 1: every exponent gives the reference vehicle, so the histories are identical bit for bit.
  const fs::path d = temp_dir();
  write(d / "self.json", R"({"name": "self", "kind": "reference_area_scaling", "vehicle": "type200",
      "map": "studies/vehicles/type200-linear.map.json", "mass_kg": 0.0325, "mode": "sweep",
      "design": {"area": {"lower": 0.5, "upper": 1.5, "points": 5}}, "controller": {"kind": "fixed"},
      "initial_offset_m": [0, 0.005, 0], "pulses": 20})");
  fs::remove(d / "self.db");
  ASSERT_EQ(
      run("run " + (d / "self.json").string() + " --db " + (d / "self.db").string() + " --progress none"), 0);
  const beamride::db::ReadOnlyDatabase rdb((d / "self.db").string());
  const auto q = rdb.query("SELECT COUNT(*), MAX(ABS(f)) FROM evaluations");
  EXPECT_EQ(std::get<std::int64_t>(q.rows[0][0]), 5);
  EXPECT_EQ(std::get<double>(q.rows[0][1]), 0.0);
}

TEST(ReferenceAreaScaling, OptimizersFindBetaOneAndTheStudyIsReproducible) {
  // With drag the only mass-dependent term in the free flight (tracking beam, no aerodynamic moment
  // tables), S/m must stay constant: β = 1 (Eq. 36). The beam's Rayleigh range grows as r², which
  // shifts the optimum by ~1e-5 (the decay factor differs by ~1e-5 over the first 100 m): ±0.02 is
  // the issue's tolerance. Geometric scaling (β = 2/3) must be worse by orders of magnitude.
  const fs::path d = temp_dir();
  write(d / "law.json", R"({"name": "law", "kind": "reference_area_scaling", "vehicle": "type200",
      "map": "studies/vehicles/type200-linear.map.json", "matrix": {"mass_kg": [1.0, 10.0]},
      "design": {"area": {"lower": 0.4, "upper": 1.4}}, "controller": {"kind": "tracking"},
      "initial_offset_m": [0, 0.005, 0], "pulses": 100,
      "variants": [{"name": "ga", "optimizer": {"kind": "ga", "generations": 10}},
                   {"name": "cobyla", "optimizer": {"kind": "nlopt", "algorithm": "LN_COBYLA", "max_evals": 60}}],
      "seeds": [4]})");
  for (const char* db : {"law1.db", "law2.db"}) {
    fs::remove(d / db);
    ASSERT_EQ(
        run("run " + (d / "law.json").string() + " --db " + (d / db).string() + " --jobs 2 --progress none"),
        0);
  }
  const auto a = optima(d / "law1.db"), b = optima(d / "law2.db");
  ASSERT_EQ(a.size(), 4u);
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_NEAR(a[i][1], 1.0, 0.02) << "run " << i << " mass " << a[i][0];
    EXPECT_GT(a[i][3], 1e3 * std::max(a[i][2], 1e-9));  // mismatch at β = 2/3 ≫ at the optimum
    EXPECT_EQ(a[i][1], b[i][1]);                        // same file and seeds: the same optima, bit for bit
    EXPECT_EQ(a[i][2], b[i][2]);
  }
}

// ---- spin decay, the computed altitude factor, the wavelength (docs/flight.md) ----

namespace {

namespace bt = beamride::testing;

const fs::path source_dir = BEAMRIDE_SOURCE_DIR;

std::string flight_study(const std::string& name, const std::string& extra) {
  return R"({"name": ")" + name + R"(", "kind": "flight", "vehicle": "type200",
    "map": "studies/vehicles/type200-linear.map.json", "stop": {"duration_s": 1.0},
    "controller": {"kind": "tracking"})" +
         (extra.empty() ? "" : ", " + extra) + "}";
}

// validate exits 2 and its message names `field`.
void expect_refused(const bt::TempDir& d, const std::string& extra, const std::string& field) {
  const fs::path f = d.path / "study.json";
  bt::write_file(f, flight_study("bad", extra));
  const bt::CommandResult r = bt::run_beamride({"validate", f.string()}, source_dir);
  EXPECT_EQ(r.status, 2) << extra << "\n" << r.err;
  EXPECT_NE(r.err.find(field), std::string::npos) << extra << "\n" << r.err;
}

}  // namespace

TEST(FlightStudy, BadSpinDecayWavelengthAndAltitudeTableExitWithStatusTwo) {
  const bt::TempDir d;
  expect_refused(d, R"("spin_decay": "viscous")", "/spin_decay");
  expect_refused(d, R"("spin_decay": true)", "/spin_decay");
  expect_refused(d, R"("wavelength_m": 0)", "/wavelength_m");
  expect_refused(d, R"("wavelength_m": -1e-6)", "/wavelength_m");
  expect_refused(d, R"("wavelength_m": "CO2")", "/wavelength_m");
  expect_refused(d, R"("decay": {"altitude": "computed"})", "/decay/altitude_table");
  expect_refused(d, R"("decay": {"altitude": "measured", "altitude_table": "x.json"})", "/decay");
  expect_refused(d, R"("decay": {"altitude_table": "studies/vehicles/type200-altitude.json"})",
                 "/decay/altitude_table");
  const std::string missing = (d.path / "missing.json").string();
  expect_refused(d, R"("decay": {"altitude": "computed", "altitude_table": ")" + missing + R"("})",
                 "/decay/altitude_table");
  // Bad tables: each names its field in the table file.
  const std::vector<std::pair<std::string, std::string>> tables = {
      {R"({"format": "beamride-altitude-table/2", "altitude_m": [0, 1], "impulse_factor": [1, 1]})",
       "/format"},
      {R"({"format": "beamride-altitude-table/1", "altitude_m": [0, 5000, 5000], "impulse_factor": [1, 1, 1]})",
       "/altitude_m/2"},
      {R"({"format": "beamride-altitude-table/1", "altitude_m": [10, 5000], "impulse_factor": [1, 1]})",
       "/altitude_m/0"},
      {R"({"format": "beamride-altitude-table/1", "altitude_m": [0, 5000], "impulse_factor": [1, 0]})",
       "/impulse_factor/1"},
      {R"({"format": "beamride-altitude-table/1", "altitude_m": [0, 5000], "impulse_factor": [1]})",
       "/impulse_factor"},
      {R"({"format": "beamride-altitude-table/1", "altitude_m": [0, "5 km"], "impulse_factor": [1, 1]})",
       "/altitude_m/1"},
      {R"({"format": "beamride-altitude-table/1", "altitude_m": [0, 5000]})", "/impulse_factor"},
      {R"({"format": "beamride-altitude-table/1", "altitude_m": [0, 5000], "impulse_factor": [1, NaN]})",
       "impulse_factor"},
      {R"({"format": "beamride-altitude-table/1", "altitude_m": [0, 5000], )", "table.json"}};
  for (const auto& [text, field] : tables) {
    bt::write_file(d.path / "table.json", text);
    expect_refused(d,
                   R"("decay": {"altitude": "computed", "altitude_table": ")" +
                       (d.path / "table.json").string() + R"("})",
                   field);
  }
  // The command that writes the table: a missing study, a study of another kind, a bad resolution.
  bt::write_file(d.path / "f.json", flight_study("f", ""));
  ASSERT_EQ(bt::run_beamride({"run", (d.path / "f.json").string(), "--db", (d.path / "f.db").string(),
                              "--progress", "none"},
                             source_dir)
                .status,
            0);
  for (const auto& [args, field] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--from-study", "nope"}, "--from-study"},
           {{"--from-study", "f"}, "--from-study"},
           {{"--from-study", "f", "--resolution", "-3"}, "--resolution"}}) {
    std::vector<std::string> a = {"datamap", "altitude-table",
                                  "--db",    (d.path / "f.db").string(),
                                  "-o",      (d.path / "out.json").string()};
    a.insert(a.end(), args.begin(), args.end());
    const bt::CommandResult r = bt::run_beamride(a, source_dir);
    EXPECT_EQ(r.status, 2) << r.err;
    EXPECT_NE(r.err.find(field), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d.path / "out.json"));
  }
}

TEST(FlightStudy, SpinDecayWavelengthAndComputedAltitudeReachTheFlight) {
  const bt::TempDir d;
  bt::write_file(d.path / "table.json", R"({"format": "beamride-altitude-table/1", "altitude_m": [0, 10000],
      "impulse_factor": [1, 0.5]})");
  const std::string table = (d.path / "table.json").string();
  // make_flight_case: the study's fields land in the core's setup.
  const auto cwd = fs::current_path();
  fs::current_path(source_dir);
  const auto with = [](const std::string& extra) {
    return beamride::studies::make_flight_case(nlohmann::json::parse(flight_study("x", extra)));
  };
  const auto plain = with("");
  EXPECT_EQ(plain.setup.decay.wavelength_m, 1.0e-6);  // the vehicle file's
  EXPECT_EQ(plain.setup.decay.altitude, bi::AltitudeFactor::paper);
  EXPECT_EQ(plain.setup.model.spin_friction.model, beamride::dynamics::SpinFrictionModel::off);
  EXPECT_EQ(with(R"("wavelength_m": 10.6e-6)").setup.decay.wavelength_m, 10.6e-6);
  const auto lam = with(R"("spin_decay": "laminar", "mass_kg": 1.0)");
  EXPECT_EQ(lam.setup.model.spin_friction.model, beamride::dynamics::SpinFrictionModel::laminar);
  EXPECT_NEAR(lam.setup.model.spin_friction.radius_m, 0.0612 * std::cbrt(1.0 / 0.0325), 1e-12);  // r of 1 kg
  const auto computed =
      with(R"("decay": {"model": "paper", "altitude": "computed", "altitude_table": ")" + table + R"("})");
  EXPECT_EQ(computed.setup.decay.altitude, bi::AltitudeFactor::computed);
  EXPECT_EQ(computed.setup.decay.table(5000.0), 0.75);  // linear between the nodes
  fs::current_path(cwd);

  // A run records the spin history and what was lost; off records none lost.
  bt::write_file(d.path / "s.json", R"({"name": "s", "kind": "flight", "vehicle": "type200",
    "map": "studies/vehicles/type200-linear.map.json", "stop": {"duration_s": 1.0},
    "controller": {"kind": "tracking"}, "wavelength_m": 10.6e-6,
    "variants": [{"name": "off"}, {"name": "laminar", "spin_decay": "laminar"}]})");
  const fs::path db = d.path / "s.db";
  ASSERT_EQ(bt::run_beamride({"run", (d.path / "s.json").string(), "--db", db.string(), "--progress", "none"},
                             source_dir)
                .status,
            0);
  EXPECT_EQ(
      bt::sql_text(db,
                   "SELECT text FROM metrics m JOIN runs r ON r.id = m.run_id WHERE r.variant = 'laminar' "
                   "AND m.name = 'spin_decay'"),
      "laminar");
  const auto lost =
      bt::sql_rows(db,
                   "SELECT r.variant || ' ' || m.value FROM metrics m JOIN runs r ON r.id = m.run_id "
                   "WHERE m.name = 'spin_lost_fraction' ORDER BY r.variant");
  ASSERT_EQ(lost.size(), 2u);
  EXPECT_EQ(lost[1], "off 0.0");
  // 37 rad/s² of 1047 rad/s for 1 s: about 3.5 % (1.72e-3 N m over Ixx = 4.65e-5 kg m²).
  const double fraction = std::stod(lost[0].substr(lost[0].find(' ') + 1));
  EXPECT_NEAR(fraction, 0.035, 0.005);
  EXPECT_EQ(bt::sql_int(db,
                        "SELECT COUNT(*) FROM series s JOIN runs r ON r.id = s.run_id WHERE s.name = "
                        "'spin_radps' AND r.variant = 'laminar'"),
            26);  // pulses at t = 0 … 25/26 s (the duration ends the flight at 1 s)
  EXPECT_EQ(
      bt::sql_int(db, "SELECT COUNT(*) FROM series s JOIN runs r ON r.id = s.run_id WHERE r.variant = 'off'"),
      0);
}

TEST(FlightStudy, AltitudeTableCommandWritesTheStudysImpulseRatios) {
  // A single_pulse study over altitude_m at 8 cells per radius (cheap; the shipped table is at 48):
  // the table's factors are the impulses' ratios to the 0-m one, as the database holds them.
  const bt::TempDir d;
  bt::write_file(d.path / "alt.json", R"({"name": "alt", "kind": "single_pulse", "vehicle": "type200",
      "mode": "axisymmetric", "resolution": 8, "matrix": {"altitude_m": [0, 5000]}})");
  const fs::path db = d.path / "alt.db", out = d.path / "table.json";
  ASSERT_EQ(
      bt::run_beamride({"run", (d.path / "alt.json").string(), "--db", db.string(), "--progress", "none"},
                       source_dir)
          .status,
      0);
  const bt::CommandResult r = bt::run_beamride(
      {"datamap", "altitude-table", "--from-study", "alt", "--db", db.string(), "-o", out.string()},
      source_dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const bi::AltitudeTable t = beamride::studies::load_altitude_table(out.string());
  const auto impulses =
      bt::sql_rows(db,
                   "SELECT printf('%.17g', m.value) FROM metrics m JOIN run_params p ON p.run_id = "
                   "m.run_id AND p.name = 'altitude_m' WHERE m.name = 'impulse_x_Ns' ORDER BY p.value");
  ASSERT_EQ(impulses.size(), 2u);
  ASSERT_EQ(t.altitude_m, (std::vector<double>{0.0, 5000.0}));
  EXPECT_EQ(t.factor[0], 1.0);
  // To round-off: SQLite's printf and the JSON each write the last digit their own way.
  EXPECT_NEAR(t.factor[1], std::stod(impulses[1]) / std::stod(impulses[0]), 1e-14);
  // A resolution the study does not have is exit 2 naming --resolution, and nothing is written.
  fs::remove(out);
  const bt::CommandResult bad = bt::run_beamride({"datamap", "altitude-table", "--from-study", "alt", "--db",
                                                  db.string(), "--resolution", "24", "-o", out.string()},
                                                 source_dir);
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("--resolution"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(out));
}

TEST(FlightStudy, VehicleFileWavelengthReachesTheFlightAndIsValidated) {
  // The vehicle file's beam.wavelength_m is the default of the flight's decay; 0 or a negative
  // wavelength in the file is exit 2 naming the field.
  const bt::TempDir d;
  nlohmann::json v = nlohmann::json::parse(bt::read_file(source_dir / "studies/vehicles/type200.json"));
  v["beam"]["wavelength_m"] = 10.6e-6;
  bt::write_file(d.path / "co2.json", v.dump());
  const auto cwd = fs::current_path();
  fs::current_path(source_dir);
  nlohmann::json study = nlohmann::json::parse(flight_study("x", ""));
  study["vehicle"] = (d.path / "co2.json").string();
  const auto c = beamride::studies::make_flight_case(study);
  fs::current_path(cwd);
  EXPECT_EQ(c.setup.decay.wavelength_m, 10.6e-6);
  for (const double bad : {0.0, -1e-6}) {
    v["beam"]["wavelength_m"] = bad;
    bt::write_file(d.path / "bad.json", v.dump());
    study["vehicle"] = (d.path / "bad.json").string();
    bt::write_file(d.path / "s.json", study.dump());
    const bt::CommandResult r = bt::run_beamride({"validate", (d.path / "s.json").string()}, source_dir);
    EXPECT_EQ(r.status, 2) << bad;
    EXPECT_NE(r.err.find("wavelength_m"), std::string::npos) << r.err;
  }
}

// A flight that loses the beam records the bound of the map its incidence crossed, with the map it
// flew (file, builder, resolution, commit), and the report names both. The fixed beam loses the
// 32.5-g vehicle launched 5 mm off the axis within 1.1 s on the linear map (docs/flight.md).
TEST(FlightStudy, LostBeamRecordsAndReportsTheMapEdge) {
  const fs::path d = temp_dir();
  write(d / "edge.json", R"({"name": "edge", "kind": "flight", "vehicle": "type200",
      "map": "studies/vehicles/type200-linear.map.json", "initial_offset_m": [0.0, 0.005, 0.0],
      "stop": {"duration_s": 3}, "controller": {"kind": "fixed"}})");
  fs::remove(d / "edge.db");
  ASSERT_EQ(
      run("run " + (d / "edge.json").string() + " --db " + (d / "edge.db").string() + " --progress none"), 0);
  const beamride::db::ReadOnlyDatabase rdb((d / "edge.db").string());
  auto text = [&](const char* name) {
    const auto q = rdb.query("SELECT text FROM metrics WHERE name = ?1", {std::string(name)});
    return q.rows.empty() ? std::string() : beamride::db::to_text(q.rows[0][0]);
  };
  auto number = [&](const char* name) {
    const auto q = rdb.query("SELECT value FROM metrics WHERE name = ?1", {std::string(name)});
    return q.rows.empty() ? std::nan("") : beamride::db::to_double(q.rows[0][0]);
  };
  ASSERT_EQ(text("termination"), "beam_lost");
  EXPECT_EQ(text("map_file"), "studies/vehicles/type200-linear.map.json");
  EXPECT_EQ(text("map_builder"), "table");
  EXPECT_EQ(text("map_resolution"), "tilt_nodes=6, y_nodes=13, z_nodes=13");
  EXPECT_EQ(text("map_commit"), "c5c035558272bc63bd4ea189bcfc277e95cf598d-dirty");
  EXPECT_EQ(text("map_similarity"), "exact");
  // The linear map's box: |y|, |z| <= 0.03 m, tilt <= 5 deg. The edge crossed is one of its bounds,
  // and the incidence lies beyond it.
  const std::string axis = text("map_edge_axis");
  const double bound = number("map_edge_bound"), value = number("map_edge_value");
  ASSERT_TRUE(axis == "y_m" || axis == "z_m" || axis == "tilt_rad") << axis;
  if (axis == "tilt_rad")
    EXPECT_NEAR(bound, 5.0 * M_PI / 180, 1e-12);
  else
    EXPECT_NEAR(std::abs(bound), 0.03, 1e-12);
  EXPECT_GT(std::abs(value), std::abs(bound));
  EXPECT_EQ(text("map_edge").substr(0, axis.size()), axis);
  ASSERT_EQ(run("report edge --db " + (d / "edge.db").string() + " -o " + (d / "edge.md").string()), 0);
  std::ifstream in(d / "edge.md");
  const std::string report((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(report.find("Data-maps flown"), std::string::npos);
  EXPECT_NE(report.find("studies/vehicles/type200-linear.map.json (builder table"), std::string::npos);
  std::string escaped = axis;  // the markdown renderer escapes the underscore
  if (const auto u = escaped.find('_'); u != std::string::npos) escaped.insert(u, "\\");
  EXPECT_NE(report.find(escaped + " &gt; "), std::string::npos) << escaped;
}

// The energy and inertia exponents reach the flight through the map (docs/datamap.md#scaling-to-another-
// vehicle): off their similar values the increments are extrapolated (ΔU by k^(ε-1), ΔΩ by
// k^(ε+a-ξ)), so the mismatch f moves with them. Before the map knew its vehicle every point of
// these sweeps had the same f. The inertia sweep flies the fixed beam, whose offset gives angular
// increments (the tracking beam meets the axis, where the linear map's ΔΩ is zero), for 20 pulses
// (it loses the 32.5-g vehicle after 28).
TEST(ReferenceAreaScaling, EnergyAndInertiaExponentsMoveTheMismatch) {
  const fs::path d = temp_dir();
  write(d / "ei.json", R"({"name": "ei", "kind": "reference_area_scaling", "vehicle": "type200",
      "map": "studies/vehicles/type200-linear.map.json", "mass_kg": 1.0, "mode": "sweep",
      "controller": {"kind": "tracking"}, "initial_offset_m": [0, 0.005, 0], "pulses": 20,
      "design": {"energy": {"lower": 0.9, "upper": 1.0, "points": 3}},
      "variants": [{"name": "energy"},
                   {"name": "inertia", "controller": {"kind": "fixed"},
                    "design": {"inertia": {"lower": 1.0, "upper": 1.3333333333333333, "points": 3}}}]})");
  fs::remove(d / "ei.db");
  ASSERT_EQ(run("run " + (d / "ei.json").string() + " --db " + (d / "ei.db").string() + " --progress none"),
            0);
  const beamride::db::ReadOnlyDatabase rdb((d / "ei.db").string());
  for (const char* variant : {"energy", "inertia"}) {
    const auto q = rdb.query(
        "SELECT e.f FROM evaluations e JOIN runs r ON r.id = e.run_id WHERE r.variant = ?1 ORDER BY e.seq",
        {std::string(variant)});
    ASSERT_EQ(q.rows.size(), 3u) << variant;
    const double f0 = std::get<double>(q.rows[0][0]), f1 = std::get<double>(q.rows[1][0]),
                 f2 = std::get<double>(q.rows[2][0]);
    // Three different flights: the mismatches differ by more than a percent of the largest (a
    // flight is deterministic, so an unchanged increment would give the same f to the last bit).
    const double scale = std::max({f0, f1, f2});
    EXPECT_GT(std::abs(f0 - f1), 0.01 * scale) << variant;
    EXPECT_GT(std::abs(f1 - f2), 0.01 * scale) << variant;
  }
  const auto s = rdb.query(
      "SELECT r.variant, m.name, m.text FROM metrics m JOIN runs r ON r.id = m.run_id WHERE m.name LIKE "
      "'map_similarity%' ORDER BY r.variant, m.name");
  ASSERT_EQ(s.rows.size(), 4u);
  EXPECT_EQ(beamride::db::to_text(s.rows[1][2]), "exact");  // energy, geometric scaling
  EXPECT_EQ(beamride::db::to_text(s.rows[3][2]), "exact");  // inertia, geometric scaling
}

// Map files written before maps recorded their vehicle's moments: filled from the vehicle file the
// builder named when its mass, energy and radius are the map's, else refused naming the field.
TEST(MapFile, OlderFilesWithoutMomentsTakeTheBuildersVehicle) {
  const fs::path d = temp_dir();
  const std::string body = R"("builder": "table", "energy_J": 420, "reference_radius_m": 0.0612,
      "axes": {"y_m": [0], "z_m": [0], "tilt_rad": [0]},
      "values": {"dU_mps": [[1,0,0]], "dOmega_radps": [[0,0,0]]}, "provenance": {"vehicle_file": "type200"}})";
  write(d / "old.map.json",
        R"({"format": "beamride-impulse-map/1", "vehicle": "type200", "mass_kg": 0.0325, )" + body);
  write(d / "other.map.json",
        R"({"format": "beamride-impulse-map/1", "vehicle": "type200", "mass_kg": 0.05, )" + body);
  const bi::DataMap m = beamride::studies::load_impulse_map((d / "old.map.json").string());
  EXPECT_EQ(m.inertia_kgm2, (std::array<double, 3>{4.65e-5, 6.03e-5, 6.03e-5}));
  EXPECT_NEAR(m.ambient_density_kgm3, 1.225, 1e-5);  // US Standard Atmosphere 1976 at sea level
  EXPECT_EQ(m.ambient_pressure_Pa, 101325.0);
  try {
    beamride::studies::load_impulse_map((d / "other.map.json").string());
    ADD_FAILURE() << "a map of 50 g took the 32.5-g vehicle's moments";
  } catch (const beamride::studies::InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/inertia_kgm2"), std::string::npos) << e.what();
  }
  EXPECT_EQ(run("datamap show " + (d / "other.map.json").string()), 2);
  // The new fields themselves: three positive moments; density and pressure together, each > 0.
  const std::string head =
      R"({"format": "beamride-impulse-map/1", "vehicle": "type200", "mass_kg": 0.0325, )";
  for (const auto& [name, field] :
       {std::pair{"moments.map.json", R"("inertia_kgm2": [1e-5, -1e-5, 1e-5], )"},
        {"two.map.json", R"("inertia_kgm2": [1e-5, 1e-5], )"},
        {"air.map.json", R"("ambient_density_kgm3": 1.2, )"},
        {"zero.map.json", R"("ambient_density_kgm3": 0, "ambient_pressure_Pa": 1e5, )"}}) {
    write(d / name, head + field + body);
    EXPECT_EQ(run("datamap show " + (d / name).string()), 2) << name;
  }
}
