// Rotation in and out of the data-map's tilt-aligned frame (docs/datamap.md).
// The incidence of a beam on the vehicle, given in body axes, is rotated about body x by the roll
// angle φ that brings the beam's lateral direction onto +y; the map is looked up there and its
// increments are rotated back by -φ. Rotation about x is an exact symmetry of the spinning
// axisymmetric vehicle, so nothing is lost.
#pragma once

#include "core/impulse/datamap.hpp"

namespace beamride::impulse {

struct Incidence {
  double y_m = 0, z_m = 0;  // beam-centre offset from the vehicle axis, tilt-aligned frame
  double tilt_rad = 0;      // angle between the beam direction and body x, in [0, π]
  double roll_rad = 0;      // φ: body y rotated by φ about x is the tilt-aligned y (0 at zero tilt)
};

// beam_dir_body: unit direction of propagation of the beam in body axes (along +x when aligned);
// offset_y_m, offset_z_m: where the beam axis crosses the body y–z plane through the centre of mass.
Incidence incidence_from_body(const Vec3& beam_dir_body, double offset_y_m, double offset_z_m);

// An increment from the tilt-aligned frame back to body axes (rotation by φ about x).
Increment to_body(const Increment& tilt_aligned, double roll_rad);
// And body axes into the tilt-aligned frame (rotation by -φ); to_body's inverse.
Increment to_tilt_aligned(const Increment& body, double roll_rad);

}  // namespace beamride::impulse
