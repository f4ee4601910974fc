// Scaling theory against the paper: Eqs. 23-24, u_lim (Eq. 34), Φ_d/Φ_d0 (Eq. 37), and the
// generalised exponents.
#include <gtest/gtest.h>

#include <cmath>

#include "core/vehicle/scaling.hpp"
#include "studies/files/vehicle_file.hpp"

using namespace beamride;

namespace {

// Relative agreement to three significant figures: |a - b| <= 0.5e-2 |b| would be two; the
// paper prints three, so we require the value rounded to 3 figures to match.
double round3(double x) {
  const double e = std::floor(std::log10(std::abs(x))) - 2;
  return std::round(x / std::pow(10, e)) * std::pow(10, e);
}

const vehicle::Vehicle& reference() {
  static const auto file = studies::load_vehicle(BEAMRIDE_SOURCE_DIR "/studies/vehicles/type200.json");
  return file.vehicle;
}

// The paper's air: its Eq. 34 takes rho ~ 1.0 kg/m^3. The laws are checked against its numbers with it;
// the applications pass the US Standard Atmosphere 1976 at the launch altitude.
constexpr double kPaperDensity = 1.0;

}  // namespace

TEST(Scaling, Eq23TenKilogram) {
  const auto s = vehicle::scale(reference(), 10.0, kPaperDensity);
  EXPECT_DOUBLE_EQ(round3(s.energy_J), 1.29e5);
  EXPECT_DOUBLE_EQ(round3(s.inertia_kgm2[0]), 9.66e-2);
  EXPECT_DOUBLE_EQ(round3(s.inertia_kgm2[1]), 1.25e-1);
  EXPECT_DOUBLE_EQ(round3(s.inertia_kgm2[2]), 1.25e-1);
}

TEST(Scaling, Eq24OneKilogram) {
  const auto s = vehicle::scale(reference(), 1.0, kPaperDensity);
  EXPECT_DOUBLE_EQ(round3(s.energy_J), 1.29e4);
  EXPECT_DOUBLE_EQ(round3(s.inertia_kgm2[0]), 4.48e-3);
  EXPECT_DOUBLE_EQ(round3(s.inertia_kgm2[1]), 5.81e-3);
  EXPECT_DOUBLE_EQ(round3(s.inertia_kgm2[2]), 5.81e-3);
}

TEST(Scaling, LimitVelocityIsIndependentOfSize) {
  // Eq. 34 with S0 = π 0.0612², k_b = 1.1e-4, Δt_b0 = 1 ms, ρ = 1.0, C_D = 0.731: 103.65 m/s.
  for (double m : {0.0325, 1.0, 10.0, 100.0}) {
    const auto s = vehicle::scale(reference(), m, kPaperDensity);
    EXPECT_NEAR(s.limit_velocity_mps, 103.6, 0.05) << m;
  }
  const double exact = std::sqrt(1.1e-4 * 420 / (1e-3 * 0.5 * 1.0 * M_PI * 0.0612 * 0.0612 * 0.731));
  EXPECT_NEAR(vehicle::scale(reference(), 0.0325, kPaperDensity).limit_velocity_mps, exact, 1e-9 * exact);
}

TEST(Scaling, DragTermRatioEq37) {
  EXPECT_NEAR(vehicle::scale(reference(), 1.0, kPaperDensity).drag_term_ratio, 0.319, 0.0005);
  EXPECT_NEAR(vehicle::scale(reference(), 10.0, kPaperDensity).drag_term_ratio, 0.148, 0.0005);
  EXPECT_DOUBLE_EQ(vehicle::scale(reference(), 1.0, kPaperDensity).drag_term_ratio, std::cbrt(0.0325 / 1.0));
}

TEST(Scaling, SinglePulseEquivalenceHoldsForThePapersLaws) {
  // Eqs. 20-21: E ∝ m and I ∝ m^{4/3} keep Φ_t and Φ_a unchanged.
  const auto s = vehicle::scale(reference(), 10.0, kPaperDensity);
  EXPECT_NEAR(s.thrust_term_ratio, 1.0, 1e-12);
  EXPECT_NEAR(s.moment_term_ratio, 1.0, 1e-12);
}

TEST(Scaling, GeneralisedExponents) {
  vehicle::ScalingExponents e;
  e.area = 1.0;  // S ∝ m keeps Φ_d/Φ_d0 = 1: the reference-area law the paper leaves open
  for (double m : {1.0, 10.0})
    EXPECT_NEAR(vehicle::scale(reference(), m, e, kPaperDensity).drag_term_ratio, 1.0, 1e-12);
  e = {0.5, 1.0, 2.0, 1.5};
  const double k = 10.0 / 0.0325;
  const auto s = vehicle::scale(reference(), 10.0, e, kPaperDensity);
  EXPECT_NEAR(s.radius_m, 0.0612 * std::pow(k, 0.5), 1e-12);
  EXPECT_NEAR(s.energy_J, 420 * std::pow(k, 1.5), 1e-6);
  EXPECT_NEAR(s.inertia_kgm2[0], 4.65e-5 * k * k, 1e-12);
  EXPECT_NEAR(s.thrust_term_ratio, std::pow(k, 0.5), 1e-9);
  EXPECT_NEAR(s.moment_term_ratio, std::pow(k, 1.5 + 0.5 - 2.0), 1e-9);
  // Eq. 31: Δt_b = Δt_b0 (r/r0)^{5/2} (E0/E)^{1/2}; t* follows Eq. 25 with μE.
  EXPECT_NEAR(s.interaction_time_s, 1e-3 * std::pow(k, 1.25) / std::pow(k, 0.75), 1e-12);
  EXPECT_NEAR(s.tstar_s, std::pow(s.radius_m, 2.5) * std::sqrt(1.0 / (0.6 * s.energy_J)), 1e-15);
}

TEST(Scaling, Eq32IsTheSpecialCaseOfEq31) {
  const auto s = vehicle::scale(reference(), 10.0, kPaperDensity);
  EXPECT_NEAR(s.interaction_time_s, 1e-3 * std::cbrt(s.energy_J / 420.0), 1e-12);
}

// t* and u_lim follow the density as Eq. 25 (rho^(1/2)) and Eq. 34 (rho^(-1/2)) say: at the US
// Standard Atmosphere's sea level (1.2250 kg/m^3) t* is 64.6 us, not the 58.4 us of rho = 1.0.
TEST(Scaling, DensityEntersTstarAndLimitVelocity) {
  const auto paper = vehicle::scale(reference(), 0.0325, kPaperDensity);
  const auto sea = vehicle::scale(reference(), 0.0325, 1.225);
  EXPECT_NEAR(sea.tstar_s / paper.tstar_s, std::sqrt(1.225), 1e-12);
  EXPECT_NEAR(sea.limit_velocity_mps / paper.limit_velocity_mps, 1 / std::sqrt(1.225), 1e-12);
  EXPECT_NEAR(paper.tstar_s, 58.4e-6, 0.05e-6);
  EXPECT_NEAR(sea.tstar_s, 64.6e-6, 0.05e-6);
  EXPECT_THROW(vehicle::scale(reference(), 1.0, 0.0), std::invalid_argument);
  EXPECT_THROW(vehicle::scale(reference(), 1.0, std::nan("")), std::invalid_argument);
}

TEST(Scaling, RejectsNonPositiveAndNonFiniteMass) {
  EXPECT_THROW(vehicle::scale(reference(), 0.0, kPaperDensity), std::invalid_argument);
  EXPECT_THROW(vehicle::scale(reference(), -1.0, kPaperDensity), std::invalid_argument);
  EXPECT_THROW(vehicle::scale(reference(), std::nan(""), kPaperDensity), std::invalid_argument);
  EXPECT_THROW(vehicle::scale(reference(), INFINITY, kPaperDensity), std::invalid_argument);
}

TEST(Scaling, ScaledVehicleIsConsistent) {
  const auto v = vehicle::scaled_vehicle(reference(), 1.0, reference().scaling);
  const auto s = vehicle::scale(reference(), 1.0, kPaperDensity);
  EXPECT_DOUBLE_EQ(v.mass_kg, 1.0);
  EXPECT_DOUBLE_EQ(v.reference_area_m2, s.area_m2);
  EXPECT_DOUBLE_EQ(v.pulse.energy_J, s.energy_J);
  EXPECT_NEAR(v.beam.radius_m, 0.072 * s.radius_m / 0.0612, 1e-15);
}
