// The kind contract: every metric and series a kind records is declared (name or pattern, unit,
// meaning); the recorder fails a run that records an undeclared name, naming the kind and the name.
#include <gtest/gtest.h>

#include <atomic>

#include "db/quantities.hpp"
#include "reports/report.hpp"
#include "studies/contract/kind.hpp"
#include "studies/run/run_recorder.hpp"

using namespace beamride;
using namespace beamride::studies;

namespace {

// Keeps what the recorder hands on, in memory.
struct MemorySink final : ResultSink {
  std::vector<db::SeriesRow> series;
  std::vector<db::MetricRow> metrics;
  std::string status, error;
  void add_evaluations(std::int64_t, db::EvaluationBatch) override {}
  void add_trajectory(std::int64_t, std::vector<db::TrajectoryRow>) override {}
  void add_series(std::int64_t, std::vector<db::SeriesRow> rows) override {
    series.insert(series.end(), rows.begin(), rows.end());
  }
  void add_artifact(std::int64_t, db::ArtifactRow) override {}
  void finish_run(std::int64_t, const std::string& s, const std::string& e, double,
                  std::vector<db::MetricRow> m) override {
    status = s, error = e, metrics = std::move(m);
  }
};

// Records the metric, text metric and series names it is given; declares dU_{x|y|z}_mps, a text
// `label` and a series `F{x|y|z}_N`.
class ProbeKind final : public StudyKind {
 public:
  ProbeKind(std::string metric, std::string text, std::string series)
      : metric_(std::move(metric)), text_(std::move(text)), series_(std::move(series)) {}
  std::string name() const override { return "probe"; }
  const nlohmann::json& schema() const override {
    static const nlohmann::json s = nlohmann::json::object();
    return s;
  }
  const db::Quantities& quantities() const override {
    static const db::Quantities q({declare::number("dU_{x|y|z}_mps", "m/s", "velocity increment"),
                                   declare::text("label", "a label"),
                                   declare::series("F{x|y|z}_N", "N", "force")});
    return q;
  }
  void execute(const RunSpec&, Recorder& rec) const override {
    rec.metric(metric_, 1.0);
    rec.text_metric(text_, "a");
    for (int i = 0; i < 3; ++i) rec.series(series_, i, i * 0.1, i);
  }

 private:
  std::string metric_, text_, series_;
};

RunOutcome run(const StudyKind& kind, MemorySink& sink) {
  std::atomic<bool> stop{false};
  RunRecorder rec(sink, 1, &stop);
  return execute_run(kind, RunSpec{}, rec, stop);
}

}  // namespace

TEST(KindContract, PatternsMatchTheNamesTheyStandFor) {
  EXPECT_TRUE(db::name_matches("dU_{x|y|z}_mps", "dU_y_mps"));
  EXPECT_FALSE(db::name_matches("dU_{x|y|z}_mps", "dU_w_mps"));
  EXPECT_FALSE(db::name_matches("dU_{x|y|z}_mps", "dU_x_mpsx"));
  EXPECT_TRUE(db::name_matches("best.g{n}", "best.g12"));
  EXPECT_FALSE(db::name_matches("best.g{n}", "best.g"));
  EXPECT_FALSE(db::name_matches("best.g{n}", "best.gx"));
  EXPECT_TRUE(db::name_matches("{reference|best}.{name}", "reference.focal_length_m"));
  EXPECT_FALSE(db::name_matches("{reference|best}.{name}", "found.focal_length_m"));
  EXPECT_TRUE(db::name_matches("{CD|CL}_band", "CL_band"));
  EXPECT_TRUE(db::name_matches("mass_kg", "mass_kg"));
  EXPECT_FALSE(db::name_matches("mass_kg", "mass_kgs"));
}

TEST(KindContract, DeclaredNamesAreRecorded) {
  MemorySink sink;
  const RunOutcome out = run(ProbeKind("dU_z_mps", "label", "Fy_N"), sink);
  EXPECT_EQ(out.status, "complete") << out.error;
  ASSERT_EQ(sink.metrics.size(), 2u);
  EXPECT_EQ(sink.metrics[0].name, "dU_z_mps");
  EXPECT_EQ(sink.series.size(), 3u);
}

// A typo in a kind fails its run instead of leaving a NULL column in every report.
TEST(KindContract, AnUndeclaredNameFailsTheRunNamingKindAndName) {
  struct Case {
    const char *metric, *text, *series, *undeclared, *what;
  } cases[] = {{"dU_w_mps", "label", "Fx_N", "'dU_w_mps'", "number metric"},
               {"dU_x_mps", "lable", "Fx_N", "'lable'", "text metric"},
               {"dU_x_mps", "label", "Fx_n", "'Fx_n'", "series"},
               {"label", "label", "Fx_N", "'label'", "number metric"}};  // declared, but as a text
  for (const Case& c : cases) {
    MemorySink sink;
    const RunOutcome out = run(ProbeKind(c.metric, c.text, c.series), sink);
    EXPECT_EQ(out.status, "failed") << c.undeclared;
    EXPECT_EQ(sink.status, "failed");
    EXPECT_NE(out.error.find("study kind probe"), std::string::npos) << out.error;
    EXPECT_NE(out.error.find(c.undeclared), std::string::npos) << out.error;
    EXPECT_NE(out.error.find(c.what), std::string::npos) << out.error;
    EXPECT_TRUE(sink.metrics.empty());  // a failed run keeps no metrics
  }
}

// Every registered kind declares what it records, each entry with a meaning.
TEST(KindContract, EveryKindDeclaresItsQuantities) {
  for (const std::string& name : kind_names()) {
    const db::Quantities& q = find_kind(name)->quantities();
    EXPECT_FALSE(q.list().empty()) << name;
    for (const db::Quantity& d : q.list()) EXPECT_FALSE(d.description.empty()) << name << " " << d.name;
  }
  // Where names are per axis, the pattern covers every axis.
  const db::Quantities& pulse = find_kind("single_pulse")->quantities();
  for (const char* n : {"dU_x_mps", "dU_y_mps", "dU_z_mps", "grid_z", "map_dOmega_y_radps", "q_radps"})
    EXPECT_TRUE(pulse.find(db::Quantity::Type::number, n) || pulse.find(db::Quantity::Type::series, n)) << n;
}

// One table (studies/contract/kinds.def) gives the kinds and their report sections: every section
// builder is a kind's, and every kind but datamap (whose nodes are single pulses) has sections.
TEST(KindContract, TheKindTableGivesKindsAndTheirReportSections) {
  const auto& sections = reports::section_builders();
  for (const auto& [kind, _] : sections) EXPECT_NE(find_kind(kind), nullptr) << kind;
  for (const std::string& kind : kind_names())
    EXPECT_EQ(sections.count(kind), kind == "datamap" ? 0u : 1u) << kind;
  EXPECT_EQ(kind_names().size(), 10u);
}
