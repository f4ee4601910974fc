// The flow block of a coupled pulse: its box and cells, the vehicle's solids in it, and the laser
// energy on its cells (core/coupling/pulse.hpp). Internal to core/coupling.
#pragma once

#include <functional>
#include <vector>

#include "core/cfd/energy_deposition.hpp"
#include "core/cfd/immersed.hpp"
#include "core/coupling/pulse.hpp"
#include "core/coupling/source_kernel.hpp"
#include "core/optics/ray_tracer.hpp"

namespace beamride::coupling::detail {

bool on_axis(const optics::BeamPlacement& p);

// The block of a case: box, cell counts and the resolved mode (no allocation).
PulseEstimate plan(const PulseSetup& setup);
// A block of cells of size h over x_lo <= x <= x_lo + n h (n = ceil((x_hi - x_lo)/h)) and |y|, |z| up
// to ceil(half_width/h) h: the (x, r) half-plane of one radian (axisymmetric), the half z >= 0 behind a
// symmetry plane, or the whole box; with its cell count and memory estimate (the pulse's and the aero
// case's blocks).
PulseEstimate block_layout(PulseMode mode, bool symmetric, double x_lo, double x_hi, double half_width,
                           double h);
// Throws std::invalid_argument ("resolution: ...") when the block's estimate is over max_bytes.
void check_memory(const PulseEstimate& p, double max_bytes);
cfd::Grid make_grid(const PulseEstimate& plan);
// Far field (the ambient air) on the open sides, the symmetry plane or the axis on the others.
cfd::Boundaries make_boundaries(const PulseEstimate& plan, const cfd::Primitive& ambient);
cfd::SolidShape vehicle_shape(const vehicle::LightcraftGeometry& g, bool axisymmetric);
// The solver's wall parts of a point of the block just off a wall (cfd::Solver::set_wall_parts): the
// vehicle::SurfacePart nearest it; on the shroud, whose faces are normal to the axis (aft, fore) or
// across it (inner, outer), the axial load to the nearer end face and the rest to the nearer
// cylinder, so a cell at a corner of its rectangle splits its wall between the two faces
// (docs/coupling.md, "Impulse by part"). bins > 1: each part's wall split into that many bins along
// it, part q bin b being wall part q * bins + b (wall_profile.hpp).
std::function<cfd::WallPart(const cfd::Vec3&)> wall_part_of(const vehicle::LightcraftGeometry& g,
                                                            bool axisymmetric, int bins = 1);

// The kinetic share of the deposit points away from the focal ring.
cfd::DepositionSource focal_ring_source(const vehicle::LightcraftGeometry& g);

// The source kernel's width of a case (docs/coupling.md#the-source-model): source_width_m when it is
// given, else the focal cavity's gap (shroud inner radius - focal ring radius), or the cell size
// where the cells are larger than the gap.
double source_width(const PulseSetup& setup, double spacing_m);

// The deposition points of the traced beam (3-D: body frame; axisymmetric: (x, r) per radian):
// rays, every focal cell's energy at its centroid (3-D: split along its arc into sub-points at most
// a quarter of the kernel's σ apart); max_point, the densest cell of each azimuth bin with the bin's
// energy (axisymmetric: their energy-weighted mean as one ring).
std::vector<KernelPoint> source_points(const PulseEstimate& plan, const optics::TraceResult& trace,
                                       SourceModel source, double width_m);

// The traced energy on the block's cells (J per cell; per radian on an axisymmetric block): the points
// spread by the kernel of width_m over the gas of the block (core/coupling/source_kernel.hpp); with the
// symmetry plane the half block's share, half of it.
KernelDeposit energy_on_cells(const cfd::Solver& solver, const PulseEstimate& plan,
                              const optics::TraceResult& trace, SourceModel source, double width_m);

// The block's share of the whole vehicle: 2π (axisymmetric, per radian), 2 (mirrored half), 1.
double block_share(const PulseEstimate& p);
// Factor from the block's wall load to the whole vehicle's: 2 for the mirrored half (x, y force and
// z moment; the others cancel), 2π for an axisymmetric block (axial force only).
cfd::ForceMoment whole_vehicle_load(const cfd::ForceMoment& block_load, const PulseEstimate& plan);

}  // namespace beamride::coupling::detail
