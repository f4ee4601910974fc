// The values the reference paper prints, in one place, each with the equation or figure it comes
// from, for the reports' "paper beside beamride" tables. The paper: the 6-DOF laser-boosted vehicle
// study whose equation numbers the docs cite (docs/architecture.md#reports).
#pragma once

#include <cmath>
#include <string>
#include <vector>

#include "reports/report.hpp"

namespace beamride::reports::paper {

struct Value {
  const char* quantity;
  double value;
  const char* unit;
  const char* where;  // the paper's equation, figure or section
};

// The 32.5-g reference vehicle's single pulse (Section III.B).
inline constexpr Value kImpulseCoefficient{"k_b", 1.1e-4, "N s/J", "Fig. 2a, Eq. 30"};
inline constexpr Value kInteractionTime{"Dt_b0", 1000e-6, "s", "Fig. 2b, Eq. 32 (about 1000 us)"};
inline constexpr Value kReferenceEnergy{"E_0", 420, "J", "Section III.B"};
inline constexpr Value kDragCoefficient{"C_D", 0.731, "", "Eq. 34 (source not given)"};
inline constexpr Value kLimitVelocity{"u_lim", 104, "m/s", "Eq. 34"};
inline constexpr Value kDensity{"rho", 1.0, "kg/m3", "Section III.B (about 1.0)"};
// Printed "S_0 = 0.0612 pi m^2": pi r0^2 with r0 = 0.0612 m is what gives the paper's 104 m/s.
inline constexpr Value kReferenceArea{"S_0", 3.141592653589793 * 0.0612 * 0.0612, "m2", "Section III.B"};

// Eq. 34: the limit velocity from k_b, Dt_b0, E0 with the paper's rho, S_0 and C_D.
inline double limit_velocity(double kb, double dtb0_s, double e0_J) {
  return std::sqrt(kb * e0_J /
                   (dtb0_s * 0.5 * kDensity.value * kReferenceArea.value * kDragCoefficient.value));
}

// The reference-area exponent beta (S = k^beta S0) that keeps the drag term of Eq. 36 equal,
// Phi_d/Phi_d0 = k^(beta-1) = 1; geometric scaling (the paper's Fig. 3 flights) is beta = 2/3.
inline constexpr Value kAreaExponent{"beta", 1.0, "", "Eq. 36"};

// The scaled vehicles of Eqs. 23-24 and their drag-term ratio (m0/m)^(1/3) of Eq. 37.
struct ScaledVehicle {
  double mass_kg, energy_J, ixx, iyy, drag_ratio;
  const char* where;
};
inline constexpr ScaledVehicle kScaledVehicles[] = {{1.0, 1.3e4, 4.48e-3, 5.81e-3, 0.319, "Eqs. 24, 37"},
                                                    {10.0, 1.3e5, 9.66e-2, 1.25e-1, 0.148, "Eqs. 23, 37"}};

// (ours - paper) / paper, the "relative difference" column of every comparison.
inline double relative_difference(double ours, double paper_value) {
  return (ours - paper_value) / paper_value;
}

// One row of a "beside the paper" table.
struct Comparison {
  std::string quantity;
  double paper, beamride;
  std::string unit, where;
  // The grid uncertainty of beamride's value (docs/convergence.md#grid-uncertainty-in-the-reports): U in the
  // unit (NaN: none) and where it comes from, or why there is none ("" when no study was looked up).
  double u = std::nan("");
  std::string u_source = {};
};

// The table: quantity, the paper's value, beamride's, the relative difference, the unit and where
// the paper gives it; when a row has a grid uncertainty looked up (u_source), three columns more:
// beamride's value +- U, the relative difference +- U/paper, and where U comes from.
inline Table beside_the_paper(const std::vector<Comparison>& rows, std::string caption) {
  Table t;
  t.title = "Beside the paper";
  t.columns = {"quantity", "paper", "beamride", "relative difference", "unit", "paper's source"};
  bool with_u = false;
  for (const auto& c : rows) with_u = with_u || !c.u_source.empty();
  if (with_u)
    t.columns.insert(t.columns.end(), {"beamride +- U", "relative difference +- U", "grid uncertainty"});
  for (const auto& c : rows) {
    const bool ours = std::isfinite(c.beamride);
    t.rows.push_back({c.quantity, c.paper, ours ? db::Value(c.beamride) : db::Value(nullptr),
                      ours ? db::Value(relative_difference(c.beamride, c.paper)) : db::Value(nullptr), c.unit,
                      c.where});
    if (!with_u) continue;
    const bool u = ours && std::isfinite(c.u);
    t.rows.back().push_back(u ? db::Value(plus_minus(c.beamride, c.u)) : db::Value(nullptr));
    t.rows.back().push_back(u ? db::Value(plus_minus(100 * relative_difference(c.beamride, c.paper),
                                                     100 * c.u / std::abs(c.paper)) +
                                          " %")
                              : db::Value(nullptr));
    t.rows.back().push_back(c.u_source);
  }
  t.caption = std::move(caption);
  return t;
}

}  // namespace beamride::reports::paper
