// The grid-convergence index (db/grid_convergence.hpp; Celik et al., J. Fluids Eng. 130, 078001,
// 2008) on sequences whose answer is known exactly: φ(h) = φ0 + C h^p on three grids with unequal,
// non-integer refinement ratios recovers p and φ0; oscillating, diverging, converged and degenerate
// sequences get their class and no order. The least-squares procedure of Eça & Hoekstra (J. Comput.
// Phys. 262, 104-130, 2014) on four to six grids: exact power laws, lattice-shift scatter whose σ is
// known in closed form, and each branch of its choice of fit and safety factor.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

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

// steps_resolved: φ(h) = 1 + 100 h² on h = 0.01, 0.015, 0.0225 (steps 0.0125 and 0.028125), every
// grid at two lattice shifts φ ± d. With d = 0.001 both steps exceed the two half-ranges (0.002); with
// d = 0.007 the fine step (0.0125) lies within them (0.014): the means, the class (monotone) and p = 2
// are the same, and only the scatter says the fine step is not resolved. One run a grid: no scatter
// measured, NULL. The table, the uncertainty a report quotes and its text carry it.
TEST(GridConvergence, StepsWithinTheLatticeScatterAreSaidSo) {
  const double h[3] = {0.01, 0.015, 0.0225};
  const auto study = [&](double d, int shifts) {
    std::vector<GridSample> samples;
    for (double hi : h)
      for (int k = 0; k < shifts; ++k)
        samples.push_back({hi, 1.0 / hi, 1.0 + 100.0 * hi * hi + (k ? d : -d)});
    return analyse_convergence("", "q", samples);
  };
  const ConvergenceAnalysis clear = study(0.001, 2), noisy = study(0.007, 2), single = study(0.0, 1);
  for (const ConvergenceAnalysis* a : {&clear, &noisy}) {
    ASSERT_EQ(a->triplets.size(), 1u);
    EXPECT_EQ(a->triplets[0].cls, ConvergenceClass::monotone);
    EXPECT_NEAR(*a->triplets[0].p, 2.0, 1e-8);
  }
  EXPECT_EQ(steps_resolved(clear, 0), std::optional<bool>(true));
  EXPECT_EQ(steps_resolved(noisy, 0), std::optional<bool>(false));
  EXPECT_EQ(steps_resolved(single, 0), std::nullopt);
  EXPECT_THROW(steps_resolved(clear, 1), std::invalid_argument);
  const auto column = [](const ConvergenceAnalysis& a) {
    const QueryResult t = convergence_table({a});
    return t.rows.at(0)[t.column("steps_resolved")];
  };
  EXPECT_EQ(std::get<std::int64_t>(column(clear)), 1);
  EXPECT_EQ(std::get<std::int64_t>(column(noisy)), 0);
  EXPECT_TRUE(std::holds_alternative<std::nullptr_t>(column(single)));
  EXPECT_EQ(grid_uncertainty(noisy, 100.0)->steps_resolved, std::optional<bool>(false));
  EXPECT_EQ(grid_uncertainty(clear, 100.0)->steps_resolved, std::optional<bool>(true));
  EXPECT_TRUE(grid_uncertainty(noisy, 100.0)->u.has_value());  // the GCI is still given, and flagged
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

// ---- The least-squares procedure (db::least_squares_uncertainty) ----

std::vector<GridSample> law(const std::vector<double>& h, const std::function<double(double)>& phi) {
  std::vector<GridSample> out;
  for (double x : h) out.push_back({x, 0.05 / x, phi(x)});
  return out;
}

// φ = φ0 + α h^p exactly, one run per grid, unequal ratios: the δ_RE fit has a zero residual, so it
// is taken (σ = 0 < Δ_φ, 0.5 <= p < 2.05), F_s = 1.25 and U = 1.25 |α h^p| = 1.25 |φ − φ0| on every
// grid: the GCI's value for data this clean. p is the root of dS/dp, bisected to a few ulps; the
// residuals' round-off (1e-16 of φ) moves it by about 1e-12, so 1e-9 relative on p, φ0, α and U
// leaves three orders of margin and still fails for a wrong weight or exponent (those move p by
// percents). σ is round-off: below 1e-12 of the range of φ.
TEST(LeastSquares, ExactPowerLawsRecoverLimitOrderAndTheGci) {
  struct Case {
    std::vector<double> h;
    double phi0, alpha, p;
  };
  const Case cases[] = {
      {{0.01, 0.014, 0.021, 0.03}, 1.2, 8.0, 1.0},                  // 4 grids, first order
      {{0.002, 0.0029, 0.0041, 0.0055, 0.008}, -1.25, 4.0e4, 2.0},  // 5 grids, second order
      {{0.05 / 128, 0.05 / 96, 0.05 / 64, 0.05 / 48, 0.05 / 32, 0.05 / 16}, 1.29, -300.0, 1.5},  // 6
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(::testing::Message() << "p = " << c.p);
    const auto phi = [&](double h) { return c.phi0 + c.alpha * std::pow(h, c.p); };
    const LeastSquaresResult r = least_squares_uncertainty(law(c.h, phi));
    ASSERT_FALSE(r.no_estimate) << *r.no_estimate;
    EXPECT_EQ(r.grids, c.h.size());
    EXPECT_EQ(r.fits.size(), 8u);  // four expansions, unweighted and weighted
    EXPECT_EQ(r.chosen.expansion, ErrorExpansion::free_order);
    EXPECT_NEAR(r.order_fit.p, c.p, 1e-9 * c.p);
    EXPECT_NEAR(r.chosen.phi0, c.phi0, 1e-9 * std::abs(c.phi0));
    EXPECT_NEAR(r.chosen.alpha, c.alpha, 1e-8 * std::abs(c.alpha));
    const double range = std::abs(phi(c.h.back()) - phi(c.h.front()));
    EXPECT_LT(r.chosen.sigma, 1e-12 * range);
    EXPECT_NEAR(r.data_range, range / double(c.h.size() - 1), 1e-15 * range);
    EXPECT_FALSE(r.scattered);
    EXPECT_EQ(r.safety_factor, 1.25);
    ASSERT_EQ(r.levels.size(), c.h.size());
    for (std::size_t k = 0; k < c.h.size(); ++k) {
      const double e = std::abs(phi(c.h[k]) - c.phi0);
      EXPECT_NEAR(r.levels[k].u, 1.25 * e, 1e-9 * e) << "grid " << k;
      EXPECT_NEAR(*r.levels[k].u_fraction, r.levels[k].u / std::abs(phi(c.h[k])), 1e-15);
    }
    // the same as Celik's GCI21 |φ1| on the three finest grids (1.25 |φ1 − φ0| for an exact law)
    const GciResult g =
        grid_convergence_index({c.h[0], c.h[1], c.h[2]}, {phi(c.h[0]), phi(c.h[1]), phi(c.h[2])});
    ASSERT_EQ(g.cls, ConvergenceClass::monotone) << to_string(g.cls);
    ASSERT_TRUE(g.gci21);
    EXPECT_NEAR(r.levels[0].u, *g.gci21 * std::abs(phi(c.h[0])), 1e-8 * r.levels[0].u);
  }
}

// Five grids (24 to 96 cells of a 0.05-m radius), two runs on each at φ0 + α h^p ± d.
std::vector<double> shift_pair_grids() {
  return {0.05 / 96, 0.05 / 64, 0.05 / 48, 0.05 / 32, 0.05 / 24};
}
std::vector<GridSample> shift_pairs(const std::vector<double>& h, double phi0, double alpha, double p,
                                    double d) {
  std::vector<GridSample> samples;
  for (double x : h)
    for (double sign : {1.0, -1.0})
      samples.push_back({x, 0.05 / x, phi0 + alpha * std::pow(x, p) + sign * d});
  return samples;
}

// How the lattice shifts enter (docs/convergence.md#the-least-squares-procedure): every run is a
// point at its h. Two runs per grid at trend ± d: the pair's deviations cancel at every h, so they
// are orthogonal to every function of h; the sums of squares are 2 Σ_i w_i (φ̄_i − φ_fit(h_i))² + Σ w d²,
// the fits are those of the means (the exact law: φ0, p back to round-off) and every residual is ±d.
// Hence σ = sqrt(Σ n w_k d² / (n − 3)) = d sqrt(n/(n − 3)) for either weighting (Σ w = 1), n = 10
// runs on 5 grids: σ = d sqrt(10/7) exactly, and U = 1.25 |α h^p| + σ + 0 (the means lie on the fit).
TEST(LeastSquares, LatticeShiftScatterIsTheFitsStandardDeviation) {
  const double phi0 = 1.29, alpha = -400.0, p = 1.5, d = 0.002;
  const std::vector<double> h = shift_pair_grids();
  const LeastSquaresResult r = least_squares_uncertainty(shift_pairs(h, phi0, alpha, p, d));
  ASSERT_FALSE(r.no_estimate);
  EXPECT_EQ(r.samples, 10u);
  const double sigma = d * std::sqrt(10.0 / 7.0);
  for (const ExpansionFit& f : r.fits)
    if (f.expansion == ErrorExpansion::free_order) {
      EXPECT_NEAR(f.sigma, sigma, 1e-9 * sigma);
    }
  EXPECT_NEAR(r.order_fit.p, p, 1e-9);
  EXPECT_NEAR(r.chosen.phi0, phi0, 1e-10);
  ASSERT_LT(sigma, r.data_range);  // the branch: σ < Δ_φ
  EXPECT_FALSE(r.scattered);
  EXPECT_EQ(r.safety_factor, 1.25);
  for (const LeastSquaresGrid& g : r.levels) {
    EXPECT_EQ(g.samples, 2);
    const double e = std::abs(alpha * std::pow(g.h, p));
    EXPECT_NEAR(g.u, 1.25 * e + sigma, 1e-9 * g.u);
  }
}

// The same pairs with a scatter larger than the data range: σ = d sqrt(10/7) >= Δ_φ, and U = 3 σ/Δ_φ
// (ε + σ + |φ̄ − φ_fit|) with ε = |α h^p| and the last term 0, F_s 3.
TEST(LeastSquares, ScatterAboveTheDataRangeScalesByThreeSigmaOverDelta) {
  const double phi0 = 1.29, alpha = -4.0, p = 1.5, d = 0.01;
  const std::vector<double> h = shift_pair_grids();
  const LeastSquaresResult r = least_squares_uncertainty(shift_pairs(h, phi0, alpha, p, d));
  ASSERT_FALSE(r.no_estimate);
  const double sigma = d * std::sqrt(10.0 / 7.0);
  const double delta = std::abs(alpha) * (std::pow(h.back(), p) - std::pow(h.front(), p)) / 4;
  EXPECT_NEAR(r.data_range, delta, 1e-12 * delta);
  ASSERT_GE(sigma, delta);
  EXPECT_NEAR(r.chosen.sigma, sigma, 1e-9 * sigma);
  EXPECT_TRUE(r.scattered);
  EXPECT_EQ(r.safety_factor, 3.0);
  for (const LeastSquaresGrid& g : r.levels) {
    const double e = std::abs(alpha * std::pow(g.h, p));
    EXPECT_NEAR(g.u, 3 * sigma / delta * (e + sigma), 1e-9 * g.u);
  }
}

// Data on φ0 + a h + b h² exactly: the two-term fit has σ = 0 and the one-term fixed orders do not,
// so whenever the observed order is out of 0.5 <= p < 2.05 the procedure takes δ_12, with F_s = 3:
// U = 3 |a h + b h²| exactly. A negative first-order term under a second-order one steepens the
// curve (observed p >= 2.05); a negative second-order term under a first-order one flattens it
// (p < 0.5). Both preconditions are asserted, the values of U checked to 1e-9 relative (the linear
// fits are exact to round-off).
TEST(LeastSquares, OrderOutsideTheRangeTakesTheFixedOrderFitOfSmallestSigma) {
  const std::vector<double> h = {1.0, 1.5, 2.0, 3.0, 4.0};
  struct Case {
    double a, b;
    bool high;
  };
  for (const Case& c : {Case{-1.5, 1.0, true}, Case{1.0, -0.1, false}}) {
    SCOPED_TRACE(c.high ? "p >= 2.05" : "p < 0.5");
    const LeastSquaresResult r =
        least_squares_uncertainty(law(h, [&](double x) { return 2.0 + c.a * x + c.b * x * x; }));
    ASSERT_FALSE(r.no_estimate);
    if (c.high) {
      ASSERT_GE(r.order_fit.p, 2.05);
    } else {
      ASSERT_LT(r.order_fit.p, 0.5);
    }
    EXPECT_EQ(r.chosen.expansion, ErrorExpansion::first_and_second);
    EXPECT_NEAR(r.chosen.phi0, 2.0, 1e-9);
    EXPECT_NEAR(r.chosen.alpha, c.a, 1e-9);
    EXPECT_NEAR(r.chosen.alpha2, c.b, 1e-9);
    EXPECT_EQ(r.safety_factor, 3.0);
    EXPECT_FALSE(r.scattered);
    // absolute: δ_12 of the first case is 0 at h = 1.5 (a + b h = 0), where U is σ's round-off
    for (const LeastSquaresGrid& g : r.levels)
      EXPECT_NEAR(g.u, 3 * std::abs(c.a * g.h + c.b * g.h * g.h), 1e-9);
  }
}

// As grid_convergence_index and grid_levels: an h <= 0 or a value that is not finite throws; fewer
// than four grids (three grids of three shifts is still three) and a constant sequence give no
// estimate, with the reason, in the table too.
TEST(LeastSquares, BadInputAndTooFewGrids) {
  EXPECT_THROW(least_squares_uncertainty({{0.1, 1, 1.0}, {0.0, 1, 1.1}, {0.2, 1, 1.2}, {0.3, 1, 1.3}}),
               std::invalid_argument);
  EXPECT_THROW(least_squares_uncertainty({{0.1, 1, 1.0}, {-0.2, 1, 1.1}, {0.3, 1, 1.2}, {0.4, 1, 1.3}}),
               std::invalid_argument);
  EXPECT_THROW(least_squares_uncertainty({{0.1, 1, NAN}, {0.2, 1, 1.1}, {0.3, 1, 1.2}, {0.4, 1, 1.3}}),
               std::invalid_argument);
  EXPECT_THROW(least_squares_uncertainty({{NAN, 1, 1.0}, {0.2, 1, 1.1}, {0.3, 1, 1.2}, {0.4, 1, 1.3}}),
               std::invalid_argument);
  std::vector<GridSample> three;
  for (double x : {0.1, 0.2, 0.3})
    for (double s : {0.0, 0.01, 0.02}) three.push_back({x, 1 / x, 1 + x + s});
  const ConvergenceAnalysis a = analyse_convergence("", "q", three);
  ASSERT_TRUE(a.least_squares.no_estimate);
  EXPECT_EQ(*a.least_squares.no_estimate, "fewer than four grids (3)");
  EXPECT_EQ(a.triplets.size(), 1u);  // Celik's procedure still has its triplet
  const QueryResult t = least_squares_table({a});
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(std::get<std::string>(t.rows[0][t.column("no_estimate")]), "fewer than four grids (3)");
  EXPECT_TRUE(std::holds_alternative<std::nullptr_t>(t.rows[0][t.column("u_fine")]));
  EXPECT_EQ(std::get<std::string>(t.rows[0][t.column("cells")]), "3.33333-5-10");
  const LeastSquaresResult flat =
      least_squares_uncertainty(law({0.1, 0.2, 0.3, 0.4}, [](double) { return 1.5; }));
  ASSERT_TRUE(flat.no_estimate);
  EXPECT_NE(flat.no_estimate->find("same value"), std::string::npos);
}

// A study's "uncertainty": "least_squares" makes grid_uncertainty give U(φ_i) of the grid (the
// p = 2 law of GridUncertainty.FineAndMiddleGridOfTheFinestTripletThatHasThem: 1.25 |φ − φ0| on every
// grid, the coarsest too), nothing for a grid the study lacks, and the reason when there is no
// estimate; the table's row carries the same numbers.
TEST(LeastSquares, StudyMethodChoosesTheReportsGridUncertainty) {
  const double phi0 = 9.0e-5, c = 0.4;
  QueryResult cols;
  cols.columns = {"run_id", "variant", "seed", "h_m", "cells_per_radius", "kb_NsJ"};
  std::int64_t id = 0;
  for (double cells : {24.0, 32.0, 48.0, 64.0})
    cols.rows.push_back(
        {++id, std::string(""), std::int64_t(1), 0.05 / cells, cells, phi0 + c * std::pow(0.05 / cells, 2)});
  nlohmann::json def = {{"quantities", {"kb_NsJ"}}};
  EXPECT_EQ(convergence_uncertainty_method(def), UncertaintyMethod::celik);
  EXPECT_EQ(analyse_convergence_study(def, cols).analyses[0].method, UncertaintyMethod::celik);
  def["uncertainty"] = "least_squares";
  const ConvergenceStudy s = analyse_convergence_study(def, cols);
  const ConvergenceAnalysis& a = s.analyses.at(0);
  EXPECT_EQ(a.method, UncertaintyMethod::least_squares);
  for (double cells : {24.0, 64.0}) {
    const auto u = grid_uncertainty(a, cells);
    ASSERT_TRUE(u && u->u && u->least_squares);
    const double e = 1.25 * c * std::pow(0.05 / cells, 2);
    EXPECT_NEAR(*u->u, e, 1e-8 * e);
    EXPECT_EQ(u->fit.rfind("alpha h^p", 0), 0u);  // either weighting: both fits are exact
    EXPECT_EQ(u->safety_factor, 1.25);
    EXPECT_EQ(u->fit_cells, (std::vector<double>{64, 48, 32, 24}));
  }
  EXPECT_FALSE(grid_uncertainty(a, 40));
  const QueryResult t = least_squares_table(s.analyses);
  ASSERT_EQ(t.rows.size(), 1u);
  EXPECT_EQ(std::get<std::string>(t.rows[0][t.column("cells")]), "24-32-48-64");
  EXPECT_NEAR(std::get<double>(t.rows[0][t.column("u_fine")]), *grid_uncertainty(a, 64)->u, 1e-20);
  EXPECT_NEAR(std::get<double>(t.rows[0][t.column("p_observed")]), 2.0, 1e-9);
  cols.rows.pop_back();  // three grids: no estimate, said
  const auto none = grid_uncertainty(analyse_convergence_study(def, cols).analyses.at(0), 48);
  ASSERT_TRUE(none);
  EXPECT_FALSE(none->u);
  EXPECT_EQ(none->no_estimate, "fewer than four grids (3)");
}

}  // namespace
}  // namespace beamride::db
