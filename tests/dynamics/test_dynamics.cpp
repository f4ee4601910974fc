// 6-DOF rigid body, atmosphere, gravity and aerodynamics (core/dynamics).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/dynamics/aerodynamics.hpp"
#include "core/dynamics/atmosphere.hpp"
#include "core/dynamics/gravity.hpp"
#include "core/dynamics/integrator.hpp"
#include "core/dynamics/rigid_body.hpp"

namespace bd = beamride::dynamics;

namespace {

bd::Model torque_free(const Eigen::Vector3d& inertia) {
  bd::Model m;
  m.inertia_kgm2 = inertia;
  m.gravity = false;
  m.gravity_gradient = false;
  m.atmosphere = false;
  return m;
}

constexpr double spin_radps = 10000.0 * 2.0 * std::numbers::pi / 60.0;

}  // namespace

TEST(RigidBody, TorqueFreeAsymmetricConservesEnergyAndAngularMomentum) {
  // Intermediate-axis body tumbling: the hardest torque-free case for an integrator.
  const bd::Model m = torque_free({1.0e-4, 2.0e-4, 3.0e-4});
  bd::State s;
  s.rates_b_radps = {3.0, 20.0, 2.0};
  const double e0 = bd::rotational_energy_J(m, s);
  const Eigen::Vector3d h0 = bd::angular_momentum_E(m, s);
  bd::IntegrationOptions o;
  o.max_step_s = 1.0e-3;
  const bd::IntegrationResult r = bd::integrate(m, s, 0.0, 5.0, o);
  // RK4 local error ~ (|ω| dt)^5 / 120 ≈ 3e-9 per step at |ω| dt = 0.02; 5,000 steps accumulate
  // at most ~1e-5 and in practice far less (errors partly cancel). A bug in Eqs. 5–7 or in the
  // quaternion kinematics gives O(1) drift within one tumbling period (~0.3 s).
  EXPECT_NEAR(bd::rotational_energy_J(m, r.state) / e0, 1.0, 1e-6);
  EXPECT_LT((bd::angular_momentum_E(m, r.state) - h0).norm() / h0.norm(), 1e-6);
}

TEST(RigidBody, SpinningLightcraftConservesInvariantsOverOnePulseInterval) {
  // The paper's vehicle at 10,000 rpm with a transverse rate, integrated with the flight default step.
  const bd::Model m = torque_free({4.65e-5, 6.03e-5, 6.03e-5});
  bd::State s;
  s.rates_b_radps = {spin_radps, 2.0, -1.0};
  const double e0 = bd::rotational_energy_J(m, s);
  const Eigen::Vector3d h0 = bd::angular_momentum_E(m, s);
  const bd::IntegrationResult r = bd::integrate(m, s, 0.0, 1.0 / 26.0);
  // P dt = 0.21 at the default 2e-4 s: RK4's relative error per step ~ 0.21^5/120 ≈ 3e-6 in the
  // rotation; over 193 steps the invariants must hold to 1e-4 (the angular momentum direction is
  // what sets the tilt; 1e-4 of it is 0.006° against the ~0.1° offsets the flight resolves).
  EXPECT_NEAR(bd::rotational_energy_J(m, r.state) / e0, 1.0, 1e-4);
  EXPECT_LT((bd::angular_momentum_E(m, r.state) - h0).norm() / h0.norm(), 1e-4);
}

TEST(RigidBody, BodyFramePrecessionOfAxisymmetricBodyMatchesEuler) {
  // Ixx P' = 0 and the transverse rates rotate in body axes at λ = (It − Ia)/It P:
  // Q(t) = Q0 cos λt + R0 sin λt, R(t) = R0 cos λt − Q0 sin λt.
  const double ia = 4.65e-5, it = 6.03e-5;
  const bd::Model m = torque_free({ia, it, it});
  bd::State s;
  const double q0 = 3.0, r0 = -1.0;
  s.rates_b_radps = {spin_radps, q0, r0};
  const double t = 0.02;
  bd::IntegrationOptions o;
  o.max_step_s = 2.0e-5;
  const bd::State e = bd::integrate(m, s, 0.0, t, o).state;
  const double lambda = (it - ia) / it * spin_radps;
  // RK4 at λ dt = 5e-3: phase error ~1e-12 per step; 1e-8 rad/s is far below any modelling error.
  EXPECT_NEAR(e.rates_b_radps.x(), spin_radps, 1e-8);
  EXPECT_NEAR(e.rates_b_radps.y(), q0 * std::cos(lambda * t) + r0 * std::sin(lambda * t), 1e-8);
  EXPECT_NEAR(e.rates_b_radps.z(), r0 * std::cos(lambda * t) - q0 * std::sin(lambda * t), 1e-8);
}

TEST(RigidBody, SymmetryAxisConesAboutAngularMomentumAtAnalyticRate) {
  // Torque-free axisymmetric body: the symmetry axis precesses about the fixed angular momentum H
  // at the rate |H|/It (the inertial nutation rate of a free gyroscope).
  const double ia = 4.65e-5, it = 6.03e-5;
  const bd::Model m = torque_free({ia, it, it});
  bd::State s;
  s.rates_b_radps = {spin_radps, 40.0, 0.0};
  const Eigen::Vector3d h = bd::angular_momentum_E(m, s);
  const Eigen::Vector3d hn = h.normalized();
  // Orthonormal basis of the plane normal to H.
  const Eigen::Vector3d e1 = (Eigen::Vector3d::UnitX() - hn * hn.x()).normalized();
  const Eigen::Vector3d e2 = hn.cross(e1);
  const double rate = h.norm() / it;
  const double t_end = 0.8 * 2.0 * std::numbers::pi / rate;  // most of one cone revolution
  bd::IntegrationOptions o;
  o.max_step_s = 1.0e-5;
  // Accumulate the swept angle of the axis' projection in small steps to avoid wrapping.
  double swept = 0.0, previous = 0.0;
  bd::State cur = s;
  const int n = 40;
  for (int i = 1; i <= n; ++i) {
    cur = bd::integrate(m, cur, (i - 1) * t_end / n, i * t_end / n, o).state;
    const Eigen::Vector3d a = cur.axis_E();
    const double angle = std::atan2(a.dot(e2), a.dot(e1));
    double d = angle - previous;
    if (d > std::numbers::pi) d -= 2 * std::numbers::pi;
    if (d < -std::numbers::pi) d += 2 * std::numbers::pi;
    swept += d;
    previous = angle;
  }
  // Relative 1e-6: RK4 phase error at rate·dt ≈ 0.01 is ~1e-11 per step.
  EXPECT_NEAR(swept / (rate * t_end), 1.0, 1e-6);
}

TEST(Atmosphere, LayerBasesMatchTabulatedUSSA1976) {
  // docs/models.md#beam-optics-and-thrust-decay: base values at the geopotential layer boundaries, printed to
  // 5–6 digits; agreement to 2e-5 relative is what the printed digits allow.
  struct Row {
    double h_geopotential, t, p, rho;
  };
  const Row rows[] = {{0, 288.15, 101325, 1.2250},         {11000, 216.65, 22632.1, 0.36392},
                      {20000, 216.65, 5474.89, 0.088035},  {32000, 228.65, 868.019, 0.013225},
                      {47000, 270.65, 110.906, 1.4275e-3}, {51000, 270.65, 66.9389, 8.6161e-4},
                      {71000, 214.65, 3.95642, 6.4211e-5}, {84852, 186.946, 0.373384, 6.958e-6}};
  const double r0 = 6356766.0;
  for (const Row& row : rows) {
    const double z = r0 * row.h_geopotential / (r0 - row.h_geopotential);
    const bd::AtmosphereState a = bd::ussa1976(z);
    EXPECT_NEAR(a.temperature_K / row.t, 1.0, 2e-5) << "H = " << row.h_geopotential;
    EXPECT_NEAR(a.pressure_Pa / row.p, 1.0, 2e-5) << "H = " << row.h_geopotential;
    EXPECT_NEAR(a.density_kgm3 / row.rho, 1.0, 1e-4)
        << "H = " << row.h_geopotential;  // ρ printed to 5 digits
  }
}

TEST(Atmosphere, GeometricAltitudesMatchPublishedTable) {
  // USSA-1976 Table I (geometric altitude) values, printed to 5 significant digits: 1e-4 relative.
  struct Row {
    double z, t, p, rho;
  };
  const Row rows[] = {{1000, 281.651, 89876, 1.1117},
                      {5000, 255.676, 54048, 0.73643},
                      {10000, 223.252, 26500, 0.41351},
                      {30000, 226.509, 1197.0, 0.018410}};
  for (const Row& row : rows) {
    const bd::AtmosphereState a = bd::ussa1976(row.z);
    EXPECT_NEAR(a.temperature_K / row.t, 1.0, 1e-5) << "z = " << row.z;
    EXPECT_NEAR(a.pressure_Pa / row.p, 1.0, 1e-4) << "z = " << row.z;
    EXPECT_NEAR(a.density_kgm3 / row.rho, 1.0, 1e-4) << "z = " << row.z;
  }
  // docs/models.md#beam-optics-and-thrust-decay: sqrt(ρ/ρ0) = 0.953 at 1 km, 0.581 at 10 km (3 digits).
  EXPECT_NEAR(std::sqrt(bd::ussa1976_density_kgm3(1000) / 1.225), 0.953, 5e-4);
  EXPECT_NEAR(std::sqrt(bd::ussa1976_density_kgm3(10000) / 1.225), 0.581, 5e-4);
  EXPECT_THROW(bd::ussa1976(86001.0), std::out_of_range);
  EXPECT_THROW(bd::ussa1976(-5001.0), std::out_of_range);
}

TEST(Gravity, InverseSquareAndGradientTorque) {
  const bd::Earth e;
  EXPECT_DOUBLE_EQ(bd::gravity_mps2(e, 0.0), e.g0_mps2);
  EXPECT_NEAR(bd::gravity_mps2(e, e.radius_m), e.g0_mps2 / 4.0, 1e-12);
  // Axisymmetric body with its axis at θ from the local vertical: |τ| = 3μ/r³ (It − Ia) sinθ cosθ.
  const Eigen::Vector3d inertia(4.65e-5, 6.03e-5, 6.03e-5);
  const double theta = 0.3, r = e.radius_m + 1000.0;
  const Eigen::Vector3d r_b(r * std::cos(theta), r * std::sin(theta), 0.0);
  const Eigen::Vector3d tau = bd::gravity_gradient_torque(e, r_b, inertia);
  const double expected =
      3 * e.mu_m3ps2 / (r * r * r) * (6.03e-5 - 4.65e-5) * std::sin(theta) * std::cos(theta);
  EXPECT_NEAR(tau.norm() / expected, 1.0, 1e-12);
  EXPECT_NEAR(tau.x(), 0.0, 1e-25);
  EXPECT_NEAR(tau.y(), 0.0, 1e-25);
}

TEST(Aerodynamics, DragOpposesVelocityAndTablesActOnTheLateralPlane) {
  bd::Aerodynamics a;
  const Eigen::Vector3d v(30.0, 4.0, -3.0);
  const double rho = 1.1;
  bd::AeroLoads l = bd::aero_loads(a, rho, v, Eigen::Vector3d::Zero());
  const double drag = 0.5 * rho * v.squaredNorm() * a.reference_area_m2 * a.drag_coefficient;
  EXPECT_NEAR(l.force_N.norm(), drag, 1e-12);
  EXPECT_NEAR(l.force_N.normalized().dot(v.normalized()), -1.0, 1e-14);
  EXPECT_EQ(l.moment_Nm.norm(), 0.0);

  // A statically stable C_m < 0 must turn the nose towards the velocity: the moment rotates +x
  // towards the lateral velocity direction n, so (M × x)·n < 0 … i.e. (e_x × n)·M > 0.
  a.pitching_moment = {{0.0, 0.5}, {0.0, -0.5}};
  a.normal_force = {{0.0, 0.5}, {0.0, 1.0}};
  l = bd::aero_loads(a, rho, v, Eigen::Vector3d::Zero());
  const Eigen::Vector3d n = Eigen::Vector3d(0, 4, -3).normalized();
  EXPECT_GT(Eigen::Vector3d::UnitX().cross(n).dot(l.moment_Nm), 0.0);
  const double alpha = std::atan2(5.0, 30.0);
  const double qs = 0.5 * rho * v.squaredNorm() * a.reference_area_m2;
  const double c_n = alpha / 0.5;                                           // the linear C_N table
  EXPECT_NEAR(l.force_N.dot(n), -drag * 5.0 / v.norm() - qs * c_n, 1e-12);  // normal force pushes against n
  EXPECT_NEAR(l.moment_Nm.x(), 0.0, 1e-15);
}

TEST(Integrator, StopsExactlyAtTheEndTimeAndDetectsTheGround) {
  bd::Model m;
  bd::State s;
  s.position_m = {1.0, 0.0, 0.0};
  bd::IntegrationOptions o;
  o.max_step_s = 3e-3;
  const bd::IntegrationResult r = bd::integrate(m, s, 0.1, 0.1 + 1.0 / 26.0, o);
  EXPECT_DOUBLE_EQ(r.t_s, 0.1 + 1.0 / 26.0);
  EXPECT_FALSE(r.hit_ground);
  // Free fall in vacuum from 1 m hits the ground at t = sqrt(2/g); the crossing is placed linearly
  // inside a 3-ms step, off by at most ~g dt²/(8 v) ≈ 3e-6 s in time and 1e-5 m in position.
  m.atmosphere = false;
  const bd::IntegrationResult g = bd::integrate(m, s, 0.0, 2.0, o);
  EXPECT_TRUE(g.hit_ground);
  EXPECT_NEAR(g.t_s, std::sqrt(2.0 / 9.80665), 1e-5);
  EXPECT_NEAR(g.state.position_m.x(), 0.0, 1e-9);
  o.max_step_s = 0.0;
  EXPECT_THROW(bd::integrate(m, s, 0.0, 1.0, o), std::invalid_argument);
}

TEST(SplitIntegrator, TorqueFreeRotationIsExactForAnAxisymmetricBody) {
  // The split method's free rotation is the closed-form solution: invariants to rounding and the
  // body-frame precession of Euler's equations at any step.
  const double ia = 4.65e-5, it = 6.03e-5;
  bd::Model m = torque_free({ia, it, it});
  bd::State s;
  const double q0 = 3.0, r0 = -1.0;
  s.rates_b_radps = {spin_radps, q0, r0};
  const double e0 = bd::rotational_energy_J(m, s);
  const Eigen::Vector3d h0 = bd::angular_momentum_E(m, s);
  bd::IntegrationOptions o;
  o.method = bd::Method::split;
  o.max_step_s = 0.01;  // λ h ≈ 2.4 rad per step: only an exact flow survives this
  const double t = 0.5;
  const bd::State e = bd::integrate(m, s, 0.0, t, o).state;
  const double lambda = (it - ia) / it * spin_radps;
  // Rounding only: 50 steps of trigonometric updates, ~1e-13 relative.
  EXPECT_NEAR(bd::rotational_energy_J(m, e) / e0, 1.0, 1e-12);
  EXPECT_LT((bd::angular_momentum_E(m, e) - h0).norm() / h0.norm(), 1e-12);
  EXPECT_NEAR(e.rates_b_radps.y(), q0 * std::cos(lambda * t) + r0 * std::sin(lambda * t), 1e-9);
  EXPECT_NEAR(e.rates_b_radps.z(), r0 * std::cos(lambda * t) - q0 * std::sin(lambda * t), 1e-9);
  // Against RK4 at a fine step: the symmetry axis in reference axes agrees to RK4's accuracy.
  bd::IntegrationOptions fine;
  fine.max_step_s = 1e-5;
  const bd::State r = bd::integrate(m, s, 0.0, t, fine).state;
  EXPECT_LT((r.axis_E() - e.axis_E()).norm(), 1e-8);
  // Non-axisymmetric bodies are refused.
  m.inertia_kgm2 = {1e-4, 2e-4, 3e-4};
  EXPECT_THROW(bd::integrate(m, s, 0.0, 0.1, o), std::invalid_argument);
}

TEST(SplitIntegrator, AgreesWithRK4OnAPulseIntervalWithGravityAndDrag) {
  // The flight's default (split, 10 ms) against RK4 at 2e-5 s over one pulse interval of a spinning,
  // nutating, climbing vehicle: translation is smooth (drag time scale ~1 s) and the only torque is
  // the ~1e-11 N m gravity gradient, so the two must agree to ~1e-9 m and ~1e-9 rad.
  const bd::Model m;  // type-200 defaults, gravity, gravity gradient, USSA, C_D
  bd::State s;
  s.position_m = {120.0, 0.01, -0.004};
  s.velocity_b_mps = {14.0, 0.03, -0.02};
  s.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(0.02, Eigen::Vector3d(0, 0.6, 0.8)));
  s.rates_b_radps = {spin_radps, 1.5, -0.7};
  bd::IntegrationOptions split;
  split.method = bd::Method::split;
  split.max_step_s = 0.01;
  bd::IntegrationOptions rk4;
  rk4.max_step_s = 2e-5;
  const bd::State a = bd::integrate(m, s, 0.0, 1.0 / 26.0, split).state;
  const bd::State b = bd::integrate(m, s, 0.0, 1.0 / 26.0, rk4).state;
  EXPECT_LT((a.position_m - b.position_m).norm(), 1e-9);
  EXPECT_LT((a.velocity_E_mps() - b.velocity_E_mps()).norm(), 1e-8);
  EXPECT_LT((a.axis_E() - b.axis_E()).norm(), 1e-9);
}

// ---- spin decay (core/dynamics/spin_friction.hpp, docs/flight.md#spin-decay) ----

namespace {

// The body at rest on the launch point (no gravity, so it stays at h = 0: constant ρ and ν), spinning.
bd::Model spinning_at_rest(bd::SpinFrictionModel law) {
  bd::Model m;
  m.gravity = false;
  m.spin_friction = bd::calibrated_spin_friction(law, 0.0612);
  return m;
}

bd::State spinning(double p) {
  bd::State s;
  s.rates_b_radps = {p, 0.0, 0.0};
  return s;
}

// k of P' = −k P^m written out from the law T = ½ c ρ ν^n a^(5−2n) P^(2−n) (independent of the code's
// torque_scale): USSA-76 at 0 m.
double rate_constant(const bd::Model& m) {
  const bd::AtmosphereState air = bd::ussa1976(0.0);
  const double n = bd::moment_exponent(m.spin_friction.model), nu = air.viscosity_Pas / air.density_kgm3;
  return 0.5 * m.spin_friction.coefficient * air.density_kgm3 * std::pow(nu, n) *
         std::pow(m.spin_friction.radius_m, 5.0 - 2.0 * n) / m.inertia_kgm2.x();
}

}  // namespace

TEST(SpinFriction, CalibrationReproducesBeamridesViscousTorqueAndTheReynoldsLaws) {
  for (const auto law : {bd::SpinFrictionModel::laminar, bd::SpinFrictionModel::turbulent}) {
    const bd::SpinFrictionCalibration cal = bd::beamride_calibration(law);
    const bd::SpinFriction f = bd::calibrated_spin_friction(law, cal.radius_m);
    // Round-off only: the coefficient is the torque over the same product.
    EXPECT_NEAR(bd::spin_friction_torque_Nm(f, cal.density_kgm3, cal.viscosity_Pas, cal.spin_radps),
                cal.torque_Nm, 1e-12 * cal.torque_Nm);
    // C_M ~ Re^(−n): T ∝ ω^(2−n) ρ^(1−n) μ^n (laminar 3/2, ½, ½; turbulent 9/5, 4/5, 1/5).
    const double n = law == bd::SpinFrictionModel::laminar ? 0.5 : 0.2;
    const double t0 = bd::spin_friction_torque_Nm(f, 1.225, 1.79e-5, 1000.0);
    EXPECT_NEAR(bd::spin_friction_torque_Nm(f, 1.225, 1.79e-5, 2000.0) / t0, std::pow(2.0, 2.0 - n), 1e-12);
    EXPECT_NEAR(bd::spin_friction_torque_Nm(f, 0.6125, 1.79e-5, 1000.0) / t0, std::pow(0.5, 1.0 - n), 1e-12);
    EXPECT_NEAR(bd::spin_friction_torque_Nm(f, 1.225, 3.58e-5, 1000.0) / t0, std::pow(2.0, n), 1e-12);
  }
  // The sea-level viscosity of the calibration is USSA-76's.
  EXPECT_NEAR(bd::beamride_calibration(bd::SpinFrictionModel::laminar).viscosity_Pas,
              bd::ussa1976(0).viscosity_Pas, 1e-12);
  EXPECT_THROW(bd::spin_friction_model_from_string("viscous"), std::invalid_argument);
}

TEST(SpinDecay, SpinFollowsTheAnalyticSolutionWithBothIntegrators) {
  const double p0 = spin_radps, t1 = 13.0;
  for (const auto law : {bd::SpinFrictionModel::laminar, bd::SpinFrictionModel::turbulent}) {
    const bd::Model m = spinning_at_rest(law);
    const double k = rate_constant(m);
    // laminar m = 3/2: P = P0 / (1 + ½ k √P0 t)²; turbulent m = 9/5: P = (P0^(−4/5) + (4/5) k t)^(−5/4).
    auto exact = [&](double t) {
      return law == bd::SpinFrictionModel::laminar ? p0 / std::pow(1.0 + 0.5 * k * std::sqrt(p0) * t, 2.0)
                                                   : std::pow(std::pow(p0, -0.8) + 0.8 * k * t, -1.25);
    };
    // The split method decays the spin by the exact solution at each kick, so over 1,300 steps of 10 ms
    // only round-off remains (1e-12 relative); RK4 at 2e-4 s: its truncation error on a smooth decay with
    // k P^(m−1) dt ≲ 7e-3 is ~1e-12 relative per step, so 1e-9 over 65,000 steps is safe and a wrong
    // exponent or a missing ½ shows at the 1e-1 level.
    bd::IntegrationOptions split{bd::Method::split, 1e-2, true};
    bd::IntegrationOptions rk4{bd::Method::rk4, 2e-4, true};
    for (const auto& [o, tol] : {std::pair{split, 1e-12}, std::pair{rk4, 1e-9}}) {
      bd::State s = spinning(p0);
      for (double t = 0; t < t1 - 1e-9; t += 1.0) {
        s = bd::integrate(m, s, t, t + 1.0, o).state;
        EXPECT_NEAR(s.rates_b_radps.x(), exact(t + 1.0), tol * p0)
            << bd::to_string(law) << " " << bd::to_string(o.method) << " t = " << t + 1.0;
      }
      EXPECT_LT(s.rates_b_radps.x(), 0.95 * p0);  // it does decay
    }
    // A negative spin decays the same way.
    const bd::State neg = bd::integrate(m, spinning(-p0), 0.0, t1, split).state;
    EXPECT_NEAR(neg.rates_b_radps.x(), -exact(t1), 1e-12 * p0);
  }
}

TEST(SpinDecay, OffOrInVacuumTheSpinStaysExactlyConstant) {
  // With the friction off the axial equation of an axisymmetric body is Ixx P' = L_x = 0 exactly
  // (gravity gradient and Euler terms vanish about the symmetry axis): bit for bit, not to a tolerance.
  bd::Model off;  // gravity, gradient, atmosphere, drag: all on
  bd::Model vacuum = spinning_at_rest(bd::SpinFrictionModel::laminar);
  vacuum.atmosphere = false;
  bd::State s = spinning(spin_radps);
  s.position_m = {100.0, 0.01, 0.0};
  s.velocity_b_mps = {20.0, 0.1, 0.0};
  s.rates_b_radps = {spin_radps, 0.3, -0.2};
  s.attitude = Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitZ()));
  for (const bd::Method method : {bd::Method::split, bd::Method::rk4}) {
    const bd::IntegrationOptions o{method, method == bd::Method::split ? 1e-2 : 2e-4, false};
    EXPECT_EQ(bd::integrate(off, s, 0.0, 2.0, o).state.rates_b_radps.x(), spin_radps);
    EXPECT_EQ(bd::integrate(vacuum, s, 0.0, 2.0, o).state.rates_b_radps.x(), spin_radps);
  }
}
