// Solution verification: the grid-convergence index of Celik, Ghia, Roache, Freitas, Coleman & Raad,
// "Procedure for estimation and reporting of uncertainty due to discretization in CFD applications"
// (J. Fluids Eng. 130, 078001, 2008; ASME V&V 20-2009), on three or more grids; the least-squares
// procedure of Eça & Hoekstra, "A procedure for the estimation of the numerical uncertainty of CFD
// calculations based on grid refinement studies" (J. Comput. Phys. 262, 104-130, 2014), on four or more;
// and the tables of a convergence study that the `convergence` command and the report share
// (docs/convergence.md).
// Pure: no SQLite, no I/O; the callers read the runs' metrics through their checked readers.
#pragma once

#include <nlohmann/json.hpp>

#include <array>
#include <optional>
#include <string>
#include <vector>

#include "db/query.hpp"

namespace beamride::db {

// How φ behaves from the coarse grid to the fine one, by the convergence ratio R = ε21/ε32.
enum class ConvergenceClass {
  monotone,     // 0 < R < 1: an observed order, a Richardson extrapolation and the GCI
  oscillatory,  // R < 0: no order; the uncertainty is half the range of the three values
  divergent,    // R >= 1: no order
  converged,    // ε21 = ε32 = 0 (to round-off): nothing left to estimate
  degenerate,   // exactly one of ε21, ε32 is zero: R is 0 or unbounded, no order
  no_order,     // 0 < R < 1 but no positive order p fits the two refinement ratios
};
std::string to_string(ConvergenceClass c);

// One triplet: h1 < h2 < h3 (grid 1 the finest), φ_i on grid i.
struct GciResult {
  std::array<double, 3> h{}, phi{};
  double r21 = 0, r32 = 0, eps21 = 0, eps32 = 0;
  double R = 0;  // ε21/ε32 (NaN when ε32 is zero)
  ConvergenceClass cls = ConvergenceClass::converged;
  // Monotone only:
  std::optional<double> p;                 // observed order
  std::optional<double> phi_ext;           // φext21 = (r21^p φ1 − φ2)/(r21^p − 1)
  std::optional<double> e_ext21;           // |(φext21 − φ1)/φext21|
  std::optional<double> gci21, gci32;      // 1.25 e_a/(r^p − 1), fine and middle grid (fractions)
  std::optional<double> asymptotic_ratio;  // GCI32/(r21^p GCI21): 1 in the asymptotic range
  int iterations = 0;  // of the fixed-point iteration for p; 0 when p came from the bisection
  // Every class with φ1 ≠ 0:
  std::optional<double> e_a21;  // |(φ1 − φ2)/φ1|
  // Oscillatory: half of max φ − min φ over the three grids (Celik 2008's note on oscillation).
  std::optional<double> oscillation_half_range;
};

// The procedure on one triplet. Throws std::invalid_argument unless 0 < h1 < h2 < h3 and every value
// is finite. ε is taken as zero when |ε| <= 64 machine epsilons of max |φ|.
GciResult grid_convergence_index(const std::array<double, 3>& h, const std::array<double, 3>& phi);

// A study's grids: each sample one run (a grid spacing h, a lattice shift, the quantity's value).
struct GridSample {
  double h = 0, cells_per_radius = 0, value = 0;
};
// Per grid (finest first): φ is the mean over the grid's samples (its lattice shifts), spread half
// their range; triplets are every three consecutive grids, the finest first.
struct GridLevel {
  double h = 0, cells_per_radius = 0, phi = 0, spread = 0;
  int samples = 0;
};
// The samples grouped by h (equal to 1e-12 relative), finest first. Throws std::invalid_argument
// unless every h is finite and positive and every value finite.
std::vector<GridLevel> grid_levels(const std::vector<GridSample>& samples);

// The least-squares procedure of Eça & Hoekstra (2014). The discretisation error of φ_i, the value
// on the grid of spacing h_i, is estimated by one of four expansions fitted to all the grids in the
// least-squares sense:
enum class ErrorExpansion {
  free_order,        // δ_RE = φ_i − φ0 = α h_i^p (φ0, α and the observed order p fitted)
  first_order,       // δ_1 = α h_i
  second_order,      // δ_2 = α h_i²
  first_and_second,  // δ_12 = α h_i + α2 h_i²
};
std::string to_string(ErrorExpansion e);  // "alpha h^p", "alpha h", "alpha h^2", "alpha h + alpha2 h^2"

// One fit: unweighted, or weighted by w_i = (1/h_i)/Σ_j (1/h_j), which favours the fine grids. Its
// standard deviation is σ = U_s = sqrt(Σ n w_i (φ_i − φ_fit(h_i))² / (n − m)) over the n data
// points and the m fitted constants (w_i = 1/n unweighted, where it is the usual
// sqrt(Σ (φ_i − φ_fit)² / (n − m))).
struct ExpansionFit {
  ErrorExpansion expansion = ErrorExpansion::free_order;
  bool weighted = false;
  double phi0 = 0, alpha = 0, alpha2 = 0;
  double p = 0;  // the observed order of δ_RE; 1 or 2 for δ_1, δ_2; 0 for δ_12 (two orders)
  double sigma = 0;
  double error(double h) const;  // δ(h) = φ_fit(h) − φ0
};

// Per grid (finest first): its mean φ over the lattice shifts, the fit's value there, the error
// estimate ε_φ = |δ(h)|, and the uncertainty U(φ) of the mean.
struct LeastSquaresGrid {
  double h = 0, cells_per_radius = 0, phi = 0, fit = 0, error = 0, u = 0;
  std::optional<double> u_fraction;  // U/|φ| (none for φ = 0)
  int samples = 0;
};

struct LeastSquaresResult {
  std::size_t grids = 0, samples = 0;
  std::optional<std::string> no_estimate;  // why the procedure gives none (then nothing below is set)
  std::vector<ExpansionFit> fits;          // every fit made: each expansion unweighted, then weighted
  ExpansionFit order_fit;                  // the δ_RE fit with the smaller σ: the observed order p
  ExpansionFit chosen;                     // the fit the error estimate comes from
  std::string choice;                      // why that one ("0.5 <= p < 2.05: alpha h^p", ...)
  double data_range = 0;                   // Δ_φ = (max φ − min φ)/(n_g − 1) over the grids' means
  double safety_factor = 0;                // F_s: 1.25 or 3
  bool scattered = false;                  // σ >= Δ_φ: U = 3 σ/Δ_φ (ε + σ + |φ − φ_fit|)
  std::vector<LeastSquaresGrid> levels;    // finest first
  const LeastSquaresGrid* find(double cells_per_radius) const;
};

// The procedure on a study's samples (docs/convergence.md#the-least-squares-procedure): every run is
// a data point at its h (the lattice shifts of a grid are points of the same h); the data range and
// the uncertainty are of the grids' means. Both fits of each expansion are made; of two the smaller σ
// is taken, and the observed order p of δ_RE chooses:
// - 0.5 <= p < 2.05: δ_RE;
// - p >= 2.05: the smaller σ of δ_2 and δ_12 (an order above the scheme's second is not believed);
// - p < 0.5: the smallest σ of δ_1, δ_2 and δ_12;
// F_s = 1.25 when 0.5 <= p < 2.05 and σ < Δ_φ, else 3, and per grid U = F_s ε + σ + |φ − φ_fit| when
// σ < Δ_φ, U = 3 σ/Δ_φ (ε + σ + |φ − φ_fit|) otherwise. No estimate (with the reason) for fewer than
// four grids, for grids that all give one value (Δ_φ = 0) or a fit that cannot be made. Throws
// std::invalid_argument like grid_levels for an h <= 0 or a value that is not finite.
LeastSquaresResult least_squares_uncertainty(const std::vector<GridSample>& samples);

// Which estimate a study lends the reports (its "uncertainty" field: "celik", the default, or
// "least_squares").
enum class UncertaintyMethod { celik, least_squares };

struct ConvergenceAnalysis {
  std::string variant, quantity;
  std::vector<GridSample> samples;  // every run's value (its lattice shifts), as given
  std::vector<GridLevel> levels;
  std::vector<GciResult> triplets;
  LeastSquaresResult least_squares;
  UncertaintyMethod method = UncertaintyMethod::celik;  // what grid_uncertainty gives
};
// Groups the samples by h; fewer than three grids give no triplet, fewer than four no least-squares
// estimate.
ConvergenceAnalysis analyse_convergence(std::string variant, std::string quantity,
                                        const std::vector<GridSample>& samples);

// Whether triplet k's two grid steps stand out of the lattice shifts' scatter (our addition to
// Celik's procedure, docs/convergence.md#the-command-and-the-report): true when each step between
// consecutive grids, |φ_i − φ_j|, exceeds the sum of the two grids' half-ranges (their shifts' ranges
// do not overlap); false when either does not, and then the class, p and GCI describe where the
// lattice happened to fall rather than the grid; nullopt when a grid of the triplet has one run (no
// scatter measured).
std::optional<bool> steps_resolved(const ConvergenceAnalysis& a, std::size_t triplet);

// The quantities a variant of a convergence study judges (its definition, the study file as
// stored): the variant's own "quantities", else the study's.
std::vector<std::string> convergence_quantities(const nlohmann::json& definition, const std::string& variant);
// The metric names a study's analysis reads, for metric_columns: h_m, cells_per_radius, then every
// quantity any variant judges, once each, in the order the definition names them.
std::vector<std::string> convergence_metric_names(const nlohmann::json& definition);

// A convergence study analysed from its complete runs: one analysis per (variant, quantity) with at
// least one value, variants in the order of their first run, quantities in the order of the list,
// each with the study's "uncertainty" method.
struct ConvergenceStudy {
  std::vector<ConvergenceAnalysis> analyses;
  std::size_t complete_runs = 0;  // complete runs with a grid spacing (h_m > 0)
  // The fewest grids any analysis has (0 when there is none): below 3 there is no triplet.
  std::size_t grids() const;
  // The analysis of (variant, quantity), or nullptr.
  const ConvergenceAnalysis* find(const std::string& variant, const std::string& quantity) const;
};
// `columns` is metric_columns(db, study, convergence_metric_names(definition)) (run_id, variant,
// seed, h_m, cells_per_radius, then the quantities) or the same columns from the report's checked
// reader: the one grouping `beamride convergence` and the report share. A NULL value is no sample.
ConvergenceStudy analyse_convergence_study(const nlohmann::json& definition, const QueryResult& columns);
// The study's "uncertainty" field (celik when absent).
UncertaintyMethod convergence_uncertainty_method(const nlohmann::json& definition);

// The discretisation uncertainty a study gives a value computed on one of its grids
// (docs/convergence.md#grid-uncertainty-in-the-reports). With Celik's procedure (the default): from
// the finest triplet in which that grid is grid 1 (the fine grid: GCI21 |phi1|) or grid 2 (the middle
// grid: GCI32 |phi2|, Celik's GCI_32); an oscillatory triplet gives half the range of its three values
// to both, a converged one 0, the other classes none (`u` empty); nullopt when no triplet has the grid
// as its grid 1 or 2 (the two coarsest grids of a study, or a grid the study does not have). With the
// least-squares procedure (a study's "uncertainty": "least_squares"): U(φ_i) of the grid, or none
// when the procedure gives no estimate; nullopt for a grid the study does not have.
struct GridUncertainty {
  std::size_t triplet = 0;        // index into the analysis's triplets (0: the finest)
  int grid = 1;                   // 1: the triplet's fine grid, 2: its middle grid
  std::array<double, 3> cells{};  // the triplet's cells per radius, finest first
  ConvergenceClass cls = ConvergenceClass::converged;
  std::optional<bool> steps_resolved;  // the triplet's steps_resolved (Celik only)
  std::optional<double> u;             // in the quantity's unit
  std::optional<double> gci;           // the fraction it came from (GCI21 or GCI32; monotone only)
  double phi = 0;                      // the study's value on that grid (the mean over its shifts)
  // Least squares only: the fit's grids (cells per radius, finest first), the fit, F_s, or the
  // reason there is no estimate.
  bool least_squares = false;
  std::vector<double> fit_cells;
  std::string fit;  // "alpha h^p, weighted"
  double safety_factor = 0;
  std::string no_estimate;
};
std::optional<GridUncertainty> grid_uncertainty(const ConvergenceAnalysis& a, double cells_per_radius);

// The table of `beamride convergence` and of the report: one row per quantity and triplet (the
// finest triplet first): variant, quantity, triplet, h1..h3, cells1..cells3, phi1..phi3, spread1
// (the lattice shifts' half-range on the finest grid), class, steps_resolved (1, 0 or NULL:
// steps_resolved above), p, phi_ext, e_a21, e_ext21, gci21,
// gci32, asymptotic_ratio, uncertainty (GCI21 |φ1| for a monotone triplet, the half-range for an
// oscillatory one), iterations. NULL where a class has no value.
QueryResult convergence_table(const std::vector<ConvergenceAnalysis>& analyses);

// The least-squares table of `beamride convergence` and of the report: one row per variant and
// quantity: variant, quantity, grids, samples, cells (the grids, coarse to fine: "16-24-32"), fit (the
// expansion), weights ("1/h" or "equal"), p_observed (of δ_RE), p (of the chosen fit; NULL for δ_12),
// phi0, alpha, alpha2, sigma, delta_phi, safety_factor, phi_fine (the finest grid's mean), u_fine and
// u_fine_frac (its U, absolute and as a fraction), u_by_grid ("128: 0.0112 (0.87%); 96: ..."), choice
// (why this fit), no_estimate (the reason, else NULL; then the other values are NULL).
QueryResult least_squares_table(const std::vector<ConvergenceAnalysis>& analyses);

}  // namespace beamride::db
