// A forest with an embedded body on MPI_COMM_WORLD, for test_amr_mpi_body.cpp: one of the cut-cell
// cases (argv[1]) run on as many ranks as mpirun starts (one without it), rank 0 writing what the test
// compares with the one-process run: argv[2].bin, the exact bits of every step's wall load and leaf
// count, the totals before and after and every cell's centre, volume, level, fluid fraction and
// conserved state at the end; argv[2].txt, the body's counts, the partition (leaves per rank, initial
// and final) and the wall time. The refusal cases write each rank's error (its type and message) to
// argv[2].rank<r>.err and then step the forest once without the body.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/cfd/amr/amr_solver.hpp"
#include "tests/amr/cut_bodies.hpp"

namespace {

using namespace beamride;
using namespace beamride::cfd;

double bump(const Vec3& x, double x0, double y0, double z0 = 0.0, bool planar = true) {
  const double dz = planar ? 0.0 : x[2] - z0;
  return std::exp(-((x[0] - x0) * (x[0] - x0) + (x[1] - y0) * (x[1] - y0) + dz * dz) / 0.0025);
}

struct Case {
  AmrOptions amr;
  Boundaries bc = Boundaries::all(BoundaryKind::slip_wall);
  std::function<Primitive(const Vec3&)> state;
  SolidShape body;
  RigidMotion motion;
  int steps = 0;
};

// The cases of tests/amr/test_amr_cut.cpp that matter on several ranks (see test_amr_mpi_body.cpp).
Case make_case(const std::string& name) {
  Case c;
  AmrOptions& a = c.amr;
  if (name == "cylinder") {  // AmrCutCell.ConservedThroughRegridsAroundABody moved to where four trees
    // meet (the body's windows then span the ranks): patches of 8
    a.trees = {4, 2, 1};
    a.box = {{{-2, 2}, {-0.5, 1.5}, {0, 1}}};
    a.min_level = 1;
    a.max_level = 3;
    a.regrid_every = 2;
    a.threshold = 0.01;
    c.state = [](const Vec3& x) {
      return Primitive{1.0, {0, 0, 0}, 1.0 + 0.5 * bump(x, 0.12, 0.53) + 0.5 * bump(x, 1.05, 0.5)};
    };
    c.motion.center = {0.004, 0.503, 0};
    c.body = body_ball({0.004, 0.503, 0}, 0.105, true);
    c.steps = 40;
  } else if (name == "axisphere") {  // a sphere on the axis in a stream with a bump, patches of 4
    a.axisymmetric = true;
    a.trees = {2, 1, 1};
    a.box = {{{-0.5, 0.5}, {0, 0.5}, {-0.5, 0.5}}};
    a.patch = 4;
    a.min_level = 1;
    a.max_level = 3;
    a.regrid_every = 2;
    a.threshold = 0.01;
    c.bc = Boundaries::all(BoundaryKind::outflow);
    c.bc.side[1][0].kind = BoundaryKind::axis;
    c.state = [](const Vec3& x) {
      return Primitive{1.0, {0.5, 0, 0}, 1.0 + 0.5 * bump(x, -0.1, 0.0) + 0.5 * bump(x, 0.3, 0.3)};
    };
    c.body = body_ball({0.031, 0, 0}, 0.137, false);
    c.steps = 30;
  } else if (name == "sphere3d") {  // a small 3-D sphere in a stream, a bump downstream, patches of 4
    a.dim = 3;
    a.trees = {3, 1, 1};
    a.box = {{{0, 3}, {0, 1}, {0, 1}}};
    a.patch = 4;
    a.min_level = 1;
    a.max_level = 2;
    a.regrid_every = 2;
    a.threshold = 0.01;
    c.bc = Boundaries::all(BoundaryKind::outflow);
    c.state = [](const Vec3& x) {
      return Primitive{1.0, {0.6, 0.1, -0.05}, 1.0 + 0.3 * bump(x, 2.5, 0.5, 0.5, false)};
    };
    c.body = body_ball({0.47, 0.52, 0.49}, 0.2, false);
    c.steps = 12;
  } else if (name == "steep") {  // AmrCutCell.RefusesWhatBreaksTheRule: a distance 100 times too large
    a.min_level = 1;
    a.max_level = 3;
    a.regrid_every = 0;
    c.bc = Boundaries::all(BoundaryKind::outflow);
    c.state = [](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; };
    const SolidShape b = body_ball({0.5, 0.5, 0}, 0.1, true);
    c.body = {[b](const Vec3& x) { return 100.0 * b.distance(x); }, b.normal};
  } else if (name == "plate") {  // ... and a plate 0.3 cells thick (the block's refusal)
    a.min_level = a.max_level = 1;
    c.bc = Boundaries::all(BoundaryKind::outflow);
    c.state = [](const Vec3&) { return Primitive{1.0, {0, 0, 0}, 1.0}; };
    const Vec3 n = (1.0 / std::sqrt(1.0 + 0.09)) * Vec3{1.0, 0.3, 0.0};
    c.body = {[=](const Vec3& x) {
                return std::fabs(dot(x - Vec3{0.513, 0.5, 0.0}, n)) - 0.5 * 0.3 / 16;
              },
              {}};
  } else {
    throw std::invalid_argument("amr_body_worker: unknown case '" + name + "'");
  }
  return c;
}

std::string per_rank(const std::vector<long>& v) {
  std::string s;
  for (const long l : v) s += (s.empty() ? "" : " ") + std::to_string(l);
  return s;
}

void put(std::vector<double>& out, const Vec3& v) {
  out.insert(out.end(), v.begin(), v.end());
}
void put(std::vector<double>& out, const Totals& t) {
  out.push_back(t.mass);
  put(out, t.momentum);
  out.push_back(t.energy);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: amr_body_worker CASE OUT\n");
    return 2;
  }
  const std::string name = argv[1], out = argv[2];
  const Case c = make_case(name);
  SolverOptions o = cut_options();
  o.threads = 1;
  AmrSolver s(c.amr, o, c.bc, amr_world_size() > 1 ? AmrComm::world : AmrComm::self);
  s.initialize(c.state);
  if (name == "steep" || name == "plate") {
    std::string what = "accepted";
    try {
      s.set_body(c.body, c.motion);
    } catch (const std::invalid_argument& e) {
      what = std::string("invalid_argument: ") + e.what();
    } catch (const std::exception& e) {
      what = std::string("other: ") + e.what();
    }
    std::ofstream(out + ".rank" + std::to_string(s.rank()) + ".err") << what << "\n";
    s.step(s.stable_dt());  // the forest runs on without the body, on every rank
    return 0;
  }
  s.set_body(c.body, c.motion);
  const AmrStats first = s.stats();
  std::vector<double> bits;
  put(bits, s.totals());
  const auto t0 = std::chrono::steady_clock::now();
  for (int n = 0; n < c.steps; ++n) {
    s.step(s.stable_dt());
    const ForceMoment l = s.wall_load();
    put(bits, l.force);
    put(bits, l.moment);
    bits.push_back(double(s.stats().leaves));
  }
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  put(bits, s.totals());
  s.for_each_cell([&](const AmrCell& cell) {
    put(bits, cell.center);
    bits.insert(bits.end(), {cell.volume, double(cell.level), cell.kappa});
    for (int v = 0; v < kNumVars; ++v) bits.push_back(cell[v]);
  });
  const AmrStats last = s.stats();
  if (s.rank() == 0) {
    std::ofstream(out + ".bin", std::ios::binary)
        .write(reinterpret_cast<const char*>(bits.data()), std::streamsize(bits.size() * sizeof(double)));
    std::ofstream(out + ".txt") << "ranks " << s.ranks() << "\ncut_cells " << last.cut_cells
                                << "\nsmall_cells " << last.small_cells << "\nsolid_cells "
                                << last.solid_cells << "\ncut_patches " << last.cut_patches
                                << "\nleaves_initial " << first.leaves << "\nleaves_final " << last.leaves
                                << "\nper_rank_initial " << per_rank(first.leaves_per_rank)
                                << "\nper_rank_final " << per_rank(last.leaves_per_rank) << "\nwall_s "
                                << wall << "\n";
  }
  return 0;
}
