// The interface between AmrSolver and its forest: one implementation per dimension (forest_impl.hpp,
// compiled as p4est in forest2.cpp and as p8est in forest3.cpp).
#pragma once

#include <exception>
#include <functional>
#include <memory>

#include "core/cfd/amr/amr_solver.hpp"

namespace beamride::cfd {

class AmrForest {
 public:
  virtual ~AmrForest() = default;
  virtual void initialize(const std::function<Primitive(const Vec3&)>& state) = 0;
  virtual double deposit_energy(const Vec3& center, double radius, double energy_J) = 0;
  virtual void set_body(const SolidShape& shape, const RigidMotion& motion) = 0;
  virtual void set_wall_motion(const RigidMotion& motion) = 0;
  virtual ForceMoment wall_load() const = 0;
  virtual bool has_body() const = 0;
  virtual const RigidMotion& wall_motion() const = 0;
  virtual void set_wall_parts(int parts, const std::function<WallPart(const Vec3&)>& part_of) = 0;
  virtual const std::vector<ForceMoment>& wall_load_by_part() const = 0;
  virtual std::vector<ForceMoment> current_wall_load_by_part() = 0;
  virtual void update_cells(const std::function<void(const AmrCell&, double*)>& fn) = 0;
  virtual double stable_dt() = 0;
  virtual void step(double dt) = 0;
  virtual void regrid() = 0;
  virtual Totals totals() const = 0;
  virtual AmrStats stats() const = 0;
  virtual void for_each_cell(const std::function<void(const AmrCell&)>& fn) const = 0;
  virtual std::size_t patch_bytes() const = 0;
  virtual double time() const = 0;
  virtual void set_time(double t) = 0;  // the exact landing on t_end
  virtual long steps() const = 0;
  virtual int threads() const = 0;  // the largest team a loop over patches has run on so far
  virtual int rank() const = 0;
  virtual int ranks() const = 0;
  virtual void broadcast(double* values, int count) const = 0;  // rank 0's values to every rank
  virtual void sum(long* values, int count) const = 0;          // the sums over the ranks, on every rank
  virtual void agree(std::exception_ptr local) = 0;
};

// Initialises MPI (if not yet) and libsc/p4est once.
void amr_init_library();

// world: the forest on MPI_COMM_WORLD (partitioned over its ranks), else on MPI_COMM_SELF.
std::unique_ptr<AmrForest> make_forest_2d(const AmrOptions& amr, const SolverOptions& options,
                                          const Boundaries& boundaries, bool world);
std::unique_ptr<AmrForest> make_forest_3d(const AmrOptions& amr, const SolverOptions& options,
                                          const Boundaries& boundaries, bool world);

}  // namespace beamride::cfd
