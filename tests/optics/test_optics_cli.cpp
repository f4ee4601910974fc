// End to end: `beamride optics CASE.json`, an `optics` study with its report, `beamride datamap build
// --builder ray-impulse`, and the shipped map studies/vehicles/type200-ray.map.json.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>

#include "core/impulse/datamap.hpp"
#include "studies/files/impulse_map_file.hpp"
#include "tests/support/cli_helpers.hpp"

using beamride::testing::read_file;
using beamride::testing::run_beamride;
using beamride::testing::sql_int;
using beamride::testing::TempDir;
using beamride::testing::write_file;
using nlohmann::json;

namespace {
constexpr double kAxialIncrement = 1.1e-4 * 420.0 / 0.0325;  // k_b E / m, Eq. 30
}

TEST(OpticsCli, OpticsCommandTracesACase) {
  TempDir dir;
  write_file(dir.path / "case.json",
             R"({"vehicle": "type200", "offset_y_m": 0.03, "rings": 24, "azimuths": 32})");
  const auto r = run_beamride({"optics", "case.json", "--format", "json"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json j = json::parse(r.out);
  const double lost = j["missed_J"].get<double>() + j["shadowed_J"].get<double>() +
                      j["escaped_J"].get<double>() + j["unabsorbed_J"].get<double>();
  EXPECT_NEAR(j["deposited_J"].get<double>() + lost, 420.0, 1e-9);
  EXPECT_GT(j["increment"]["dU_mps"][1].get<double>(), 0.0);  // restoring: towards the beam at +y
  EXPECT_LT(j["increment"]["dU_mps"][0].get<double>(), kAxialIncrement);
  EXPECT_EQ(j["ring"].size(), 32u);  // one focal-grid bin per ray azimuth, all lit
  // The table form runs too.
  EXPECT_EQ(run_beamride({"optics", "case.json"}, dir.path).status, 0);
}

TEST(OpticsCli, BadCaseIsAnInputError) {
  TempDir dir;
  write_file(dir.path / "odd.json", R"({"vehicle": "type200", "azimuths": 31})");
  auto r = run_beamride({"optics", "odd.json"}, dir.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/azimuths"), std::string::npos) << r.err;
  write_file(dir.path / "tilt.json", R"({"vehicle": "type200", "tilt_deg": -1})");
  r = run_beamride({"optics", "tilt.json"}, dir.path);
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("/tilt_deg"), std::string::npos) << r.err;
}

TEST(OpticsCli, StudyRecordsAndReports) {
  TempDir dir;
  write_file(dir.path / "study.json", R"({"name": "optics-small", "kind": "optics", "vehicle": "type200",
    "rings": 16, "azimuths": 32, "matrix": {"offset_y_m": [-0.03, 0.0, 0.03]}, "seeds": [1]})");
  auto r = run_beamride({"run", "study.json", "--db", "results.db", "--progress", "none"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto db = dir.path / "results.db";
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM runs WHERE status = 'complete'"), 3);
  EXPECT_EQ(sql_int(db, "SELECT count(*) FROM series WHERE name = 'ring_energy_J'"), 3 * 32);
  // Both offset runs are restoring: dU_y has the sign of the offset.
  EXPECT_EQ(sql_int(db,
                    "SELECT count(*) FROM metrics m JOIN metrics o ON o.run_id = m.run_id AND "
                    "o.name = 'beam_offset_y_m' WHERE m.name = 'dU_y_mps' AND m.value * o.value > 0"),
            2);
  r = run_beamride({"report", "optics-small", "--db", "results.db", "-o", "report.html"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = read_file(dir.path / "report.html");
  EXPECT_NE(html.find("Absorbed energy along the focal ring"), std::string::npos);
  EXPECT_NE(html.find("Data-map slice: dU_y against the lateral offset"), std::string::npos);
}

TEST(OpticsCli, DatamapBuildRayImpulseIsReproducible) {
  TempDir dir;
  const std::vector<std::string> args = {"datamap",  "build",    "--builder",   "ray-impulse", "--option",
                                         "rings=16", "--option", "azimuths=32", "--y-m",       "-0.03:0.03:3",
                                         "--z-m",    "0:0:1",    "--tilt-deg",  "0:4:2"};
  auto a = args, b = args;
  a.insert(a.end(), {"-o", "a.json"});
  b.insert(b.end(), {"-o", "b.json"});
  ASSERT_EQ(run_beamride(a, dir.path).status, 0);
  ASSERT_EQ(run_beamride(b, dir.path).status, 0);
  const json ja = json::parse(read_file(dir.path / "a.json")),
             jb = json::parse(read_file(dir.path / "b.json"));
  EXPECT_EQ(ja["format"], "beamride-impulse-map/1");
  EXPECT_EQ(ja["builder"], "ray-impulse");
  EXPECT_EQ(ja["values"], jb["values"]);  // created_at differs, the values do not
}

TEST(OpticsCli, ShippedMapIsTheRayImpulseMapOfType200) {
  const auto m =
      beamride::studies::load_impulse_map(BEAMRIDE_SOURCE_DIR "/studies/vehicles/type200-ray.map.json");
  EXPECT_EQ(m.builder, "ray-impulse");
  EXPECT_EQ(m.vehicle, "type200");
  ASSERT_EQ(m.values.size(), m.ny() * m.nz() * m.nt());
  const auto centre = beamride::impulse::interpolate(m, 0, 0, 0);
  ASSERT_TRUE(centre);
  EXPECT_NEAR(centre->dU_mps[0], kAxialIncrement, 1e-9 * kAxialIncrement);
  for (double y : {0.03, 0.05}) {
    const auto p = beamride::impulse::interpolate(m, y, 0, 0),
               n = beamride::impulse::interpolate(m, -y, 0, 0);
    ASSERT_TRUE(p && n);
    EXPECT_GT(p->dU_mps[1], 0.0);
    EXPECT_NEAR(p->dU_mps[1], -n->dU_mps[1], 1e-12);
  }
}
