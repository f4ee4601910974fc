// The flight study kind and the data-map file end to end: the map codec round trip and its input
// errors, `beamride datamap build|show`, and a short `beamride run` of a flight study whose
// trajectory and metrics land in the results database.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "core/impulse/table_builder.hpp"
#include "db/query.hpp"
#include "studies/impulse_map_file.hpp"
#include "studies/input_error.hpp"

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
