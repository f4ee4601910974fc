// `beamride pulse CASE.json --fields N`: the VTK pictures of the flow parse as XML (expat), each array
// holds one value per cell, the collection lists the pictures at increasing times (each the first
// step at or after its share of max_tstar t*), the density integrates to the gas mass the solver
// holds, and taking pictures does not change the pulse. A bad --fields exits 2 writing nothing.
#include <expat.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <map>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "tests/support/cli_helpers.hpp"

using beamride::testing::read_file;
using beamride::testing::run_beamride;
using beamride::testing::TempDir;
using beamride::testing::write_file;
using nlohmann::json;

namespace {

// The smallest pulse: 4 cells per radius on the (x, r) plane, 5 t*.
const char* kTiny =
    R"({"vehicle": "type200", "resolution": 4, "mode": "axisymmetric", "max_tstar": 5, "end_quiet_tstar": 1, "threads": 1})";

struct Element {
  std::string name, text;
  std::map<std::string, std::string> attributes;
  std::vector<std::unique_ptr<Element>> children;
  std::vector<const Element*> all(const std::string& tag) const {  // descendants named tag
    std::vector<const Element*> found;
    for (const auto& c : children) {
      if (c->name == tag) found.push_back(c.get());
      for (const Element* d : c->all(tag)) found.push_back(d);
    }
    return found;
  }
};

// Parses a whole document with expat; fails the test (and returns nullptr) when it is not well formed.
std::unique_ptr<Element> parse_xml(const std::string& text, const std::string& what) {
  struct State {
    std::unique_ptr<Element> root;
    std::vector<Element*> open;
  } st;
  XML_Parser p = XML_ParserCreate(nullptr);
  XML_SetUserData(p, &st);
  XML_SetElementHandler(
      p,
      [](void* data, const XML_Char* name, const XML_Char** atts) {
        auto& s = *static_cast<State*>(data);
        auto e = std::make_unique<Element>();
        e->name = name;
        for (int i = 0; atts[i]; i += 2) e->attributes[atts[i]] = atts[i + 1];
        Element* raw = e.get();
        if (s.open.empty())
          s.root = std::move(e);
        else
          s.open.back()->children.push_back(std::move(e));
        s.open.push_back(raw);
      },
      [](void* data, const XML_Char*) { static_cast<State*>(data)->open.pop_back(); });
  XML_SetCharacterDataHandler(p, [](void* data, const XML_Char* s, int len) {
    auto& st = *static_cast<State*>(data);
    if (!st.open.empty()) st.open.back()->text.append(s, std::size_t(len));
  });
  const bool ok = XML_Parse(p, text.data(), int(text.size()), 1) == XML_STATUS_OK;
  EXPECT_TRUE(ok) << what << ": " << XML_ErrorString(XML_GetErrorCode(p)) << " at line "
                  << XML_GetCurrentLineNumber(p);
  XML_ParserFree(p);
  return ok ? std::move(st.root) : nullptr;
}

std::vector<unsigned char> base64_decode(const std::string& s) {
  std::vector<unsigned char> out;
  std::uint32_t v = 0;
  int bits = 0;
  for (char ch : s) {
    int d;
    if (ch >= 'A' && ch <= 'Z')
      d = ch - 'A';
    else if (ch >= 'a' && ch <= 'z')
      d = ch - 'a' + 26;
    else if (ch >= '0' && ch <= '9')
      d = ch - '0' + 52;
    else if (ch == '+')
      d = 62;
    else if (ch == '/')
      d = 63;
    else
      continue;  // padding, white space
    v = (v << 6) | std::uint32_t(d);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((v >> bits) & 0xff));
    }
  }
  return out;
}

// A binary DataArray's float32 values (little endian after a UInt64 byte count); the count must
// match what follows.
std::vector<float> floats(const Element& array) {
  const std::vector<unsigned char> b = base64_decode(array.text);
  EXPECT_GE(b.size(), 8u);
  if (b.size() < 8) return {};
  std::uint64_t bytes = 0;
  for (int k = 0; k < 8; ++k) bytes |= std::uint64_t(b[k]) << (8 * k);
  EXPECT_EQ(bytes, b.size() - 8) << array.attributes.at("Name");
  std::vector<float> v((b.size() - 8) / 4);
  for (std::size_t i = 0; i < v.size(); ++i) {
    std::uint32_t u = 0;
    for (int k = 0; k < 4; ++k) u |= std::uint32_t(b[8 + 4 * i + k]) << (8 * k);
    std::memcpy(&v[i], &u, 4);
  }
  return v;
}

std::vector<double> numbers(const std::string& s) {
  std::istringstream in(s);
  std::vector<double> v;
  for (double x; in >> x;) v.push_back(x);
  return v;
}

// The t_s column of history.csv: the start and every step.
std::vector<double> step_times(const std::string& csv) {
  std::istringstream in(csv);
  std::string line;
  std::getline(in, line);
  std::vector<double> t;
  while (std::getline(in, line)) t.push_back(std::stod(line.substr(0, line.find(','))));
  return t;
}

}  // namespace

TEST(PulseFields, VtkPicturesParseHoldEveryCellAndIntegrateToTheGasMass) {
  TempDir dir;
  write_file(dir.path / "case.json", kTiny);
  const int n = 4;
  auto r = run_beamride({"pulse", "case.json", "--out", "out", "--fields", std::to_string(n)}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json s = json::parse(read_file(dir.path / "out" / "summary.json"));
  ASSERT_EQ(s["end_reason"], "time_limit");  // else the pulse ended early and takes fewer pictures
  const double tstar = s["tstar_s"].get<double>();
  const std::vector<double> steps = step_times(read_file(dir.path / "out" / "history.csv"));

  const auto pvd = parse_xml(read_file(dir.path / "out" / "flow.pvd"), "flow.pvd");
  ASSERT_TRUE(pvd);
  EXPECT_EQ(pvd->attributes["type"], "Collection");
  const auto sets = pvd->all("DataSet");
  ASSERT_EQ(sets.size(), std::size_t(n));
  double previous = -1.0;
  for (int k = 0; k < n; ++k) {
    const double t = std::stod(sets[k]->attributes.at("timestep"));
    EXPECT_GT(t, previous) << "picture " << k;
    previous = t;
    // the first step at or after k / (n - 1) of the time limit (the first: the flow after the deposition)
    const double planned = 5.0 * tstar * k / (n - 1);
    double expected = steps.back();  // steps ~0.1 t* apart
    for (double ts : steps)
      if (ts >= planned * (1 - 1e-12)) {
        expected = ts;
        break;
      }
    EXPECT_NEAR(t, expected, 1e-8 * t) << "picture " << k;  // history.csv has 9 digits

    const std::string file = sets[k]->attributes.at("file");
    const auto vti = parse_xml(read_file(dir.path / "out" / file), file);
    ASSERT_TRUE(vti);
    EXPECT_EQ(vti->attributes["type"], "ImageData");
    const Element* image = vti->all("ImageData").at(0);
    const std::vector<double> ext = numbers(image->attributes.at("WholeExtent"));
    const std::vector<double> origin = numbers(image->attributes.at("Origin"));
    const std::vector<double> h = numbers(image->attributes.at("Spacing"));
    ASSERT_EQ(ext.size(), 6u);
    EXPECT_EQ(ext[5], 0.0);              // axisymmetric: the (x, r) plane
    EXPECT_NEAR(origin[1], 0.0, 1e-15);  // from the axis
    const int ni = int(ext[1]), nj = int(ext[3]);
    const std::size_t cells = std::size_t(ni) * nj;
    ASSERT_GT(cells, 100u);
    std::map<std::string, std::vector<float>> a;
    double gas_mass = NAN, time = NAN;
    for (const Element* d : vti->all("DataArray")) {
      const std::string name = d->attributes.at("Name");
      if (name == "gas_mass_kg")
        gas_mass = std::stod(d->text);
      else if (name == "TimeValue")
        time = std::stod(d->text);
      else
        a[name] = floats(*d);
    }
    EXPECT_DOUBLE_EQ(time, t);
    EXPECT_EQ(a["density"].size(), cells);
    EXPECT_EQ(a["pressure"].size(), cells);
    EXPECT_EQ(a["fluid"].size(), cells);
    EXPECT_EQ(a["velocity"].size(), 3 * cells);
    // ∫ρ dV over the fluid cells, per radian: cell volume r_c Δr Δx (docs/models.md)
    double mass = 0;
    std::size_t solid = 0;
    for (int j = 0; j < nj; ++j)
      for (int i = 0; i < ni; ++i) {
        const std::size_t c = std::size_t(j) * ni + i;
        const double rc = origin[1] + (j + 0.5) * h[1];
        mass += a["fluid"][c] * a["density"][c] * rc * h[0] * h[1];
        solid += a["fluid"][c] == 0.0f;
        EXPECT_TRUE(a["fluid"][c] == 0.0f || a["fluid"][c] == 1.0f);
      }
    EXPECT_GT(solid, 0u);                                             // the vehicle is in the block
    EXPECT_NEAR(mass, gas_mass, 1e-6 * gas_mass) << "picture " << k;  // float32 values
    if (k == 0) {  // after the deposition: the energy is in the gas
      float pmax = 0;
      for (float p : a["pressure"]) pmax = std::max(pmax, p);
      EXPECT_GT(pmax, 2 * 101325.0f);
    }
  }

  // the same pulse without pictures: the same steps, the same increments
  r = run_beamride({"pulse", "case.json", "--out", "plain"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const json plain = json::parse(read_file(dir.path / "plain" / "summary.json"));
  EXPECT_EQ(plain["steps"], s["steps"]);
  EXPECT_EQ(plain["dU_mps"], s["dU_mps"]);
  EXPECT_FALSE(std::filesystem::exists(dir.path / "plain" / "flow.pvd"));
}

TEST(PulseFields, BadCountExitsWithStatus2NamingTheFlagAndWritesNothing) {
  TempDir dir;
  write_file(dir.path / "case.json", kTiny);
  for (const char* bad : {"1001", "-1", "many", "2.5"}) {
    const auto r = run_beamride({"pulse", "case.json", "--out", "out", "--fields", bad}, dir.path);
    EXPECT_EQ(r.status, 2) << bad << "\n" << r.err;
    EXPECT_NE(r.err.find("--fields"), std::string::npos) << bad << "\n" << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir.path / "out")) << bad;
  }
  // 0, the default, takes no pictures
  const auto r = run_beamride({"pulse", "case.json", "--out", "out", "--fields", "0"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir.path / "out" / "summary.json"));
  EXPECT_FALSE(std::filesystem::exists(dir.path / "out" / "flow.pvd"));
  EXPECT_FALSE(std::filesystem::exists(dir.path / "out" / "flow_0000.vti"));
}

// A single_pulse study records the pressure on the symmetry plane at four times on at most 60 x 60
// tiles, and its report draws them: one heatmap per time, the blast at 0, 0.5, 1 and 2 t*.
TEST(PulseFields, SinglePulseReportShowsThePressurePlaneAtFourTimes) {
  TempDir dir;
  std::string study = kTiny;
  study.insert(1, R"("name": "blast", "kind": "single_pulse", "seeds": [1], )");
  write_file(dir.path / "blast.json", study);
  auto r = run_beamride({"run", "blast.json", "--db", "r.db", "--progress", "none"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto db = dir.path / "r.db";
  EXPECT_EQ(beamride::testing::sql_int(
                db, "SELECT count(DISTINCT name) FROM series WHERE name GLOB 'plane_p_Pa_[1-4]'"),
            4);
  const long long tiles =
      beamride::testing::sql_int(db, "SELECT count(*) FROM series WHERE name = 'plane_x_m'");
  EXPECT_GT(tiles, 50);
  EXPECT_LE(tiles, 60 * 60);
  for (int k = 1; k <= 4; ++k)  // every picture over the same fluid tiles, at one time
    EXPECT_EQ(beamride::testing::sql_int(
                  db, "SELECT count(*) FROM series WHERE name = 'plane_p_Pa_" + std::to_string(k) + "'"),
              tiles);
  const auto times = beamride::testing::sql_rows(db,
                                                 "SELECT count(DISTINCT t), min(t) FROM series WHERE name "
                                                 "GLOB 'plane_p_Pa_*' GROUP BY name ORDER BY name");
  ASSERT_EQ(times.size(), 4u);
  double previous = -1;
  for (const std::string& row : times) {
    EXPECT_EQ(row.substr(0, 2), "1|");
    const double t = std::stod(row.substr(2));
    EXPECT_GT(t, previous);
    previous = t;
  }
  r = run_beamride({"report", "blast", "--db", "r.db", "-o", "report.html"}, dir.path);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string html = read_file(dir.path / "report.html");
  EXPECT_NE(html.find("Pressure on the symmetry plane at 4 times"), std::string::npos);
  // the heatmaps' labels: the first step at or after 0, 0.5, 1 and 2 t* (steps ~0.1 t* apart)
  std::set<double> labels;
  // (found by string search: std::regex draws GCC 12's -Wmaybe-uninitialized false positive at -O1)
  const std::string key = R"("time":"t = )";
  for (std::size_t at = html.find(key); at != std::string::npos; at = html.find(key, at + 1)) {
    const std::size_t from = at + key.size(), to = html.find(" t*\"", from);
    if (to != std::string::npos && to > from) labels.insert(std::stod(html.substr(from, to - from)));
  }
  ASSERT_EQ(labels.size(), 4u);
  const double planned[] = {0.0, 0.5, 1.0, 2.0};
  int k = 0;
  for (double t : labels) {
    EXPECT_GE(t, planned[k] - 0.005) << k;
    EXPECT_LT(t, planned[k] + 0.2) << k;
    ++k;
  }
}
