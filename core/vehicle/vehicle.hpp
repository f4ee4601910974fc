// The vehicle as the physics sees it: mass properties, reference size, the laser pulse it rides
// and the beam (docs/models.md#the-reference-vehicle). Values come from a vehicle file
// (studies/vehicles/*.json).
#pragma once

#include <array>
#include <string>

namespace beamride::vehicle {

// Scaling exponents of Section III: r ∝ k^a, S ∝ k^β, I ∝ k^ξ, E ∝ k^ε with k = m/m0
// (Eqs. 14, 15, 22). The paper's geometric scaling is (1/3, 2/3, 4/3, 1).
struct ScalingExponents {
  double length = 1.0 / 3.0;   // a
  double area = 2.0 / 3.0;     // β
  double inertia = 4.0 / 3.0;  // ξ
  double energy = 1.0;         // ε
};

enum class BeamProfile { uniform, gaussian };

struct Beam {
  BeamProfile profile = BeamProfile::uniform;
  double radius_m = 0.072;       // uniform: radius of the disc; gaussian: w0 (1/e² radius)
  double wavelength_m = 1.0e-6;  // for the Gaussian beam spread w(h) (Section II.F)
};

struct Pulse {
  double energy_J = 420.0;
  double frequency_Hz = 26.0;
  double absorption = 0.6;                    // μ, plasma absorption
  double impulse_coupling_Ns_per_J = 1.1e-4;  // k_b (Eq. 30)
  double interaction_time_s = 1.0e-3;         // Δt_b0 (Fig. 2b)
  double internal_fraction = 5.0 / 7.0;       // internal:kinetic = 5:2 (Section II.D)
};

struct Vehicle {
  std::string name = "type200";
  double mass_kg = 0.0325;
  std::array<double, 3> inertia_kgm2{4.65e-5, 6.03e-5, 6.03e-5};  // Ixx, Iyy, Izz
  double reference_radius_m = 0.0612;                             // r0, the length scale (offsets, beam, t*)
  double reference_area_m2 = 0.011767;  // S0 on which C_D is given; π r0² unless the file says
  double drag_coefficient = 0.731;      // C_D on S
  double spin_rpm = 10000.0;            // initial axial spin (Section II.C)
  Pulse pulse;
  Beam beam;
  ScalingExponents scaling;
};

}  // namespace beamride::vehicle
