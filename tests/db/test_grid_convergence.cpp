// The grid-convergence index (db/grid_convergence.hpp; Celik et al., J. Fluids Eng. 130, 078001,
// 2008) on sequences whose answer is known exactly: φ(h) = φ0 + C h^p on three grids with unequal,
// non-integer refinement ratios recovers p and φ0; oscillating, diverging, converged and degenerate
// sequences get their class and no order.
#include <gtest/gtest.h>

#include <cmath>

#include "db/grid_convergence.hpp"

namespace beamride::db {
namespace {

std::array<double, 3> exact(const std::array<double, 3>& h, double phi0, double c, double p) {
  return {phi0 + c * std::pow(h[0], p), phi0 + c * std::pow(h[1], p), phi0 + c * std::pow(h[2], p)};
}

struct Exact {
  std::array<double, 3> h;
  double phi0, c, p;
};

// The fixed-point iteration stops at a change of 1e-13 relative and converges linearly with a rate
// below 0.3 for these ratios, so p is exact to about 1e-13; φext amplifies the round-off of
// φ1, φ2 (~1e-16) by r^p/(r^p − 1) < 10 and the error of p by |φ1 − φ2| ln r: 1e-10 relative leaves
// four orders of margin while still failing for any mistake in q(p) (which moves p by percents).
TEST(GridConvergence, ExactPowerLawRecoversOrderAndLimit) {
  const Exact cases[] = {
      {{0.01, 0.0137, 0.0211}, 2.5, 0.8, 1.7},      // r21 = 1.37 < r32 = 1.54
      {{0.002, 0.0031, 0.0039}, -1.25, 40.0, 2.3},  // r21 = 1.55 > r32 = 1.258
      {{1.0, 1.3, 2.1}, 7.0, -0.35, 0.62},          // low order, approached from below
      {{0.5, 0.77, 1.01}, 1e-4, 3e-5, 3.4},         // high order, a small quantity (k_b-like)
  };
  for (const Exact& e : cases) {
    SCOPED_TRACE(::testing::Message() << "p = " << e.p << ", phi0 = " << e.phi0);
    const auto phi = exact(e.h, e.phi0, e.c, e.p);
    const GciResult g = grid_convergence_index(e.h, phi);
    ASSERT_EQ(g.cls, ConvergenceClass::monotone);
    ASSERT_TRUE(g.p && g.phi_ext && g.gci21 && g.gci32 && g.e_ext21 && g.e_a21 && g.asymptotic_ratio);
    EXPECT_NEAR(*g.p, e.p, 1e-10 * e.p);
    EXPECT_NEAR(*g.phi_ext, e.phi0, 1e-10 * std::abs(e.phi0));
    EXPECT_GT(g.R, 0);
    EXPECT_LT(g.R, 1);
    EXPECT_NEAR(g.r21, e.h[1] / e.h[0], 1e-15);
    EXPECT_NEAR(*g.e_a21, std::abs((phi[0] - phi[1]) / phi[0]), 1e-15);
    EXPECT_NEAR(*g.e_ext21, std::abs((e.phi0 - phi[0]) / e.phi0), 1e-9 * *g.e_ext21);
    const double rp = std::pow(e.h[1] / e.h[0], e.p);
    EXPECT_NEAR(*g.gci21, 1.25 * *g.e_a21 / (rp - 1), 1e-9 * *g.gci21);
    // For the exact power law GCI32 = r21^p GCI21 phi1/phi2 (the relative errors are relative to
    // different grids' values), so the asymptotic ratio is phi1/phi2.
    EXPECT_NEAR(*g.asymptotic_ratio, phi[0] / phi[1], 1e-9);
    // The fine-grid error is 1.25 times the GCI's estimate of it: GCI21 |phi1| = 1.25 |phi1 - phi0|.
    EXPECT_NEAR(*g.gci21 * std::abs(phi[0]), 1.25 * std::abs(phi[0] - e.phi0),
                1e-9 * std::abs(phi[0] - e.phi0));
    EXPECT_GT(g.iterations, 0);  // found by the fixed point, not the bisection
    EXPECT_LT(g.iterations, 200);
  }
}

TEST(GridConvergence, EqualRatiosNeedNoIteration) {
  // r21 = r32 = 2, p = 2: q = 0 and p = ln(eps32/eps21)/ln 2 = 2 exactly; phi_ext = phi1 + (phi1-phi2)/3.
  const GciResult g = grid_convergence_index({1, 2, 4}, {1.01, 1.04, 1.16});
  ASSERT_EQ(g.cls, ConvergenceClass::monotone);
  EXPECT_NEAR(*g.p, 2.0, 1e-12);
  EXPECT_NEAR(*g.phi_ext, 1.0, 1e-12);
  EXPECT_NEAR(g.R, 0.25, 1e-12);
}

TEST(GridConvergence, OscillatorySequenceGetsNoOrderAndItsHalfRange) {
  const GciResult g = grid_convergence_index({0.01, 0.015, 0.02}, {1.0, 1.1, 0.95});
  EXPECT_EQ(g.cls, ConvergenceClass::oscillatory);
  EXPECT_LT(g.R, 0);
  EXPECT_FALSE(g.p);
  EXPECT_FALSE(g.phi_ext);
  EXPECT_FALSE(g.gci21);
  ASSERT_TRUE(g.oscillation_half_range);
  EXPECT_NEAR(*g.oscillation_half_range, 0.5 * (1.1 - 0.95), 1e-15);
  EXPECT_NEAR(*g.e_a21, 0.1, 1e-15);
}

TEST(GridConvergence, DivergentSequenceGetsNoOrder) {
  // the differences grow towards the fine grid (R = 2), and the boundary R = 1 (equal differences)
  for (const std::array<double, 3>& phi : {std::array<double, 3>{1.0, 1.2, 1.3}, {1.0, 2.0, 3.0}}) {
    const GciResult g = grid_convergence_index({1, 1.5, 2.25}, phi);
    EXPECT_EQ(g.cls, ConvergenceClass::divergent);
    EXPECT_GE(g.R, 1);
    EXPECT_FALSE(g.p);
    EXPECT_FALSE(g.gci21);
    EXPECT_FALSE(g.oscillation_half_range);
  }
}

TEST(GridConvergence, ConvergedAndDegenerateSequences) {
  const GciResult same = grid_convergence_index({1, 2, 3}, {3.25, 3.25, 3.25});
  EXPECT_EQ(same.cls, ConvergenceClass::converged);
  EXPECT_FALSE(same.p);
  // differences at round-off of the values count as zero
  const GciResult roundoff = grid_convergence_index({1, 2, 3}, {1.0, 1.0 + 2e-16, 1.0 - 2e-16});
  EXPECT_EQ(roundoff.cls, ConvergenceClass::converged);
  const GciResult zeros = grid_convergence_index({1, 2, 3}, {0, 0, 0});
  EXPECT_EQ(zeros.cls, ConvergenceClass::converged);
  EXPECT_FALSE(zeros.e_a21);  // |(phi1 - phi2)/phi1| has no value at phi1 = 0
  const GciResult fine_equal = grid_convergence_index({1, 2, 3}, {1.0, 1.0, 1.2});
  EXPECT_EQ(fine_equal.cls, ConvergenceClass::degenerate);
  EXPECT_FALSE(fine_equal.p);
  const GciResult coarse_equal = grid_convergence_index({1, 2, 3}, {1.0, 1.2, 1.2});
  EXPECT_EQ(coarse_equal.cls, ConvergenceClass::degenerate);
  EXPECT_FALSE(coarse_equal.p);
}

TEST(GridConvergence, MonotoneWithoutAPositiveOrder) {
  // r21 = 1.1, r32 = 2: a power law gives eps32/eps21 >= ln r32 / ln r21 = 7.3 for every p > 0, so
  // R = 0.5 (eps32/eps21 = 2) has no order: the fixed point runs away and the bisection finds no root.
  const GciResult g = grid_convergence_index({1.0, 1.1, 2.2}, {1.0, 1.1, 1.3});
  EXPECT_EQ(g.cls, ConvergenceClass::no_order);
  EXPECT_NEAR(g.R, 0.5, 1e-12);
  EXPECT_FALSE(g.p);
  EXPECT_FALSE(g.gci21);
}

TEST(GridConvergence, RefusesUnorderedOrNonFiniteInput) {
  EXPECT_THROW(grid_convergence_index({1, 1, 2}, {1, 2, 3}), std::invalid_argument);
  EXPECT_THROW(grid_convergence_index({2, 1, 3}, {1, 2, 3}), std::invalid_argument);
  EXPECT_THROW(grid_convergence_index({0, 1, 3}, {1, 2, 3}), std::invalid_argument);
  EXPECT_THROW(grid_convergence_index({1, 2, 3}, {1, NAN, 3}), std::invalid_argument);
  EXPECT_THROW(grid_convergence_index({1, 2, INFINITY}, {1, 2, 3}), std::invalid_argument);
}

TEST(GridConvergence, LatticeShiftsAveragedPerGridAndEveryTriplet) {
  // four grids, two shifts each at phi0 + C h^p +- d: the means are the power law, the spread is d
  const double phi0 = 1.3, c = 2.0, p = 1.4, d = 0.01;
  const std::array<double, 4> h = {0.1, 0.14, 0.2, 0.31};
  std::vector<GridSample> samples;
  for (double x : {h[3], h[0], h[2], h[1]})  // any order
    for (double sign : {-1.0, 1.0}) samples.push_back({x, 1 / x, phi0 + c * std::pow(x, p) + sign * d});
  const ConvergenceAnalysis a = analyse_convergence("v", "q", samples);
  ASSERT_EQ(a.levels.size(), 4u);
  ASSERT_EQ(a.triplets.size(), 2u);
  for (std::size_t k = 0; k < 4; ++k) {
    EXPECT_DOUBLE_EQ(a.levels[k].h, h[k]);
    EXPECT_EQ(a.levels[k].samples, 2);
    EXPECT_NEAR(a.levels[k].spread, d, 1e-15);
  }
  for (const GciResult& g : a.triplets) {
    ASSERT_EQ(g.cls, ConvergenceClass::monotone);
    EXPECT_NEAR(*g.p, p, 1e-10);
    EXPECT_NEAR(*g.phi_ext, phi0, 1e-10);
  }
  EXPECT_DOUBLE_EQ(a.triplets[1].h[0], h[1]);
  const QueryResult t = convergence_table({a});
  ASSERT_EQ(t.rows.size(), 2u);
  EXPECT_EQ(std::get<std::string>(t.rows[0][t.column("class")]), "monotone");
  EXPECT_NEAR(std::get<double>(t.rows[0][t.column("spread1")]), d, 1e-15);
  EXPECT_NEAR(std::get<double>(t.rows[0][t.column("uncertainty")]), 1.25 * std::abs(a.levels[0].phi - phi0),
              1e-9);
  // fewer than three grids: levels, no triplet
  EXPECT_TRUE(analyse_convergence("", "q", {{0.1, 10, 1.0}, {0.2, 5, 1.1}}).triplets.empty());
}

TEST(GridConvergence, TableLeavesOutWhatAClassHasNot) {
  const ConvergenceAnalysis a =
      analyse_convergence("", "q", {{0.01, 100, 1.0}, {0.015, 66, 1.1}, {0.02, 50, 0.95}});
  const QueryResult t = convergence_table({a});
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(std::get<std::string>(t.rows[0][t.column("class")]), "oscillatory");
  EXPECT_TRUE(std::holds_alternative<std::nullptr_t>(t.rows[0][t.column("p")]));
  EXPECT_TRUE(std::holds_alternative<std::nullptr_t>(t.rows[0][t.column("gci21")]));
  EXPECT_NEAR(std::get<double>(t.rows[0][t.column("uncertainty")]), 0.075, 1e-15);
}

// The rule the reports apply to a run's value (db::grid_uncertainty): on φ(h) = φ0 + C h^2 over
// four grids, the finest grid gets GCI21 |φ1| and the next GCI32 |φ2| of the finest triplet, which for
// an exact power law are 1.25 |φ1 − φ0| and 1.25 |φ2 − φ0| (Celik's 1.25 times the exact error); the
// third grid is the middle grid of the next triplet (1.25 |φ3 − φ0| again); the coarsest is grid 3
// only and a grid the study lacks has none. The order comes back to 1e-10 (above), so 1e-9 relative.
TEST(GridUncertainty, FineAndMiddleGridOfTheFinestTripletThatHasThem) {
  const double phi0 = 9.0e-5, c = 0.4;
  std::vector<GridSample> samples;
  for (double cells : {24.0, 32.0, 48.0, 64.0}) {
    const double h = 0.05 / cells;
    samples.push_back({h, cells, phi0 + c * h * h});
  }
  const ConvergenceAnalysis a = analyse_convergence("", "kb_NsJ", samples);
  ASSERT_EQ(a.triplets.size(), 2u);
  EXPECT_EQ(a.samples.size(), 4u);
  const auto err = [&](double cells) { return 1.25 * c * (0.05 / cells) * (0.05 / cells); };
  const auto u64 = grid_uncertainty(a, 64), u48 = grid_uncertainty(a, 48), u32 = grid_uncertainty(a, 32);
  ASSERT_TRUE(u64 && u48 && u32);
  EXPECT_EQ(u64->triplet, 0u);
  EXPECT_EQ(u64->grid, 1);
  EXPECT_EQ(u48->triplet, 0u);
  EXPECT_EQ(u48->grid, 2);
  EXPECT_EQ(u32->triplet, 1u);
  EXPECT_EQ(u32->grid, 2);
  EXPECT_EQ(u48->cells, (std::array<double, 3>{64, 48, 32}));
  EXPECT_EQ(u48->cls, ConvergenceClass::monotone);
  ASSERT_TRUE(u64->u && u48->u && u32->u && u48->gci);
  EXPECT_NEAR(*u64->u, err(64), 1e-9 * err(64));
  EXPECT_NEAR(*u48->u, err(48), 1e-9 * err(48));
  EXPECT_NEAR(*u32->u, err(32), 1e-9 * err(32));
  EXPECT_DOUBLE_EQ(*u48->u, *u48->gci * std::abs(u48->phi));
  EXPECT_FALSE(grid_uncertainty(a, 24));  // the coarsest grid: only ever grid 3
  EXPECT_FALSE(grid_uncertainty(a, 40));  // not one of the study's grids
}

// Oscillatory: half the range of the triplet's three values, to its fine and its middle grid alike;
// divergent: the grid is found but there is no uncertainty.
TEST(GridUncertainty, OscillatoryHalfRangeAndDivergentNone) {
  const ConvergenceAnalysis osc = analyse_convergence(
      "", "dU_x_mps", {{0.05 / 24, 24, 1.02}, {0.05 / 32, 32, 0.99}, {0.05 / 48, 48, 1.01}});
  for (double cells : {48.0, 32.0}) {
    const auto u = grid_uncertainty(osc, cells);
    ASSERT_TRUE(u && u->u);
    EXPECT_EQ(u->cls, ConvergenceClass::oscillatory);
    EXPECT_NEAR(*u->u, 0.015, 1e-15);  // (1.02 − 0.99)/2
    EXPECT_FALSE(u->gci);
  }
  const ConvergenceAnalysis div =
      analyse_convergence("", "dU_x_mps", {{0.05 / 24, 24, 1.0}, {0.05 / 32, 32, 1.1}, {0.05 / 48, 48, 1.3}});
  const auto d = grid_uncertainty(div, 48);
  ASSERT_TRUE(d);
  EXPECT_EQ(d->cls, ConvergenceClass::divergent);
  EXPECT_FALSE(d->u);
}

// The one grouping of `beamride convergence` and the report: a variant judges its own quantities
// (else the study's), a NULL value is no sample, a run without h is left out, the order is the
// variants' first runs and the lists' order.
TEST(GridUncertainty, StudyGroupingPerVariantAndItsQuantities) {
  const nlohmann::json def = {
      {"quantities", {"kb_NsJ", "dU_x_mps"}},
      {"variants", {{{"name", "a"}}, {{"name", "b"}, {"quantities", {"peak_force_N"}}}}}};
  EXPECT_EQ(convergence_quantities(def, "a"), (std::vector<std::string>{"kb_NsJ", "dU_x_mps"}));
  EXPECT_EQ(convergence_quantities(def, "b"), std::vector<std::string>{"peak_force_N"});
  EXPECT_EQ(convergence_metric_names(def),
            (std::vector<std::string>{"h_m", "cells_per_radius", "kb_NsJ", "dU_x_mps", "peak_force_N"}));
  QueryResult cols;
  cols.columns = {"run_id",           "variant", "seed",     "h_m",
                  "cells_per_radius", "kb_NsJ",  "dU_x_mps", "peak_force_N"};
  std::int64_t id = 0;
  for (const char* v : {"b", "a"})
    for (double cells : {16.0, 24.0, 32.0})
      cols.rows.push_back({++id, std::string(v), std::int64_t(1), 0.05 / cells, cells, 1e-4 + cells * 1e-7,
                           cells == 24 ? Value(nullptr) : Value(1.0 + cells / 100), 5000.0 + cells});
  cols.rows.push_back({++id, std::string("a"), std::int64_t(1), nullptr, 48.0, 1.0, 1.0, 1.0});  // no h
  const ConvergenceStudy s = analyse_convergence_study(def, cols);
  EXPECT_EQ(s.complete_runs, 6u);
  ASSERT_EQ(s.analyses.size(), 3u);
  EXPECT_EQ(s.analyses[0].variant, "b");
  EXPECT_EQ(s.analyses[0].quantity, "peak_force_N");
  EXPECT_EQ(s.analyses[1].quantity, "kb_NsJ");
  EXPECT_EQ(s.analyses[2].quantity, "dU_x_mps");
  EXPECT_EQ(s.analyses[2].levels.size(), 2u);  // the NULLs at 24 cells
  EXPECT_EQ(s.grids(), 2u);
  ASSERT_TRUE(s.find("a", "kb_NsJ"));
  EXPECT_EQ(s.find("a", "kb_NsJ")->triplets.size(), 1u);
  EXPECT_FALSE(s.find("b", "kb_NsJ"));
}

}  // namespace
}  // namespace beamride::db
