// What the forest's cut-cell tests share (test_amr_cut.cpp, and amr_body_worker.cpp for
// test_amr_mpi_body.cpp): the solver options of a forest with cut-cell walls and an exact ball.
#pragma once

#include "core/cfd/solver.hpp"

namespace beamride::cfd {

inline SolverOptions cut_options() {
  SolverOptions o;
  o.cfl = 0.4;
  o.walls = WallModel::cut_cell;
  return o;
}

// A circle in the (x, y) plane (2-D: a cylinder along z) or a sphere: the exact signed distance.
inline SolidShape body_ball(const Vec3& c, double r, bool planar) {
  auto d = [=](const Vec3& p) {
    Vec3 q = p - c;
    if (planar) q[2] = 0.0;
    return q;
  };
  return {[=](const Vec3& p) { return norm(d(p)) - r; },
          [=](const Vec3& p) { return (1.0 / norm(d(p))) * d(p); }};
}

}  // namespace beamride::cfd
