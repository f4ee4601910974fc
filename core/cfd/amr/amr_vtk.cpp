#include "core/cfd/amr/amr_vtk.hpp"

#include <array>
#include <cstdint>
#include <vector>

#include "core/cfd/vtk.hpp"

namespace beamride::cfd {

void write_vtk(const AmrSolver& solver, double gamma, std::ostream& out, const std::string& title) {
  const int dim = solver.amr_options().dim;
  const int corners = dim == 3 ? 8 : 4;
  std::vector<char> points, density, pressure, velocity, level, fluid;
  long cells = 0;
  solver.for_each_cell([&](const AmrCell& c) {
    std::array<double, 3> half{0, 0, 0};
    for (int d = 0; d < dim; ++d) half[d] = 0.5 * solver.spacing(d, c.level);
    // VTK_VOXEL / VTK_PIXEL corner order: x fastest, then y, then z
    for (int k = 0; k < corners; ++k)
      for (int d = 0; d < 3; ++d) put_be(points, float(c.center[d] + ((k >> d) & 1 ? half[d] : -half[d])));
    const double rho = c[IDN];
    double kinetic = 0.0;
    for (int m = 0; m < 3; ++m) {
      const double v = c[IM1 + m] / rho;
      kinetic += 0.5 * rho * v * v;
      put_be(velocity, float(v));
    }
    put_be(density, float(rho));
    put_be(pressure, float((gamma - 1.0) * (c[IEN] - kinetic)));
    put_be(level, std::int32_t(c.level));
    put_be(fluid, float(c.kappa));
    ++cells;
  });
  out << "# vtk DataFile Version 3.0\n"
      << title << "\nBINARY\nDATASET UNSTRUCTURED_GRID\nPOINTS " << cells * corners << " float\n";
  out.write(points.data(), std::streamsize(points.size()));
  std::vector<char> connectivity, types;
  for (long c = 0; c < cells; ++c) {
    put_be(connectivity, std::int32_t(corners));
    for (int k = 0; k < corners; ++k) put_be(connectivity, std::int32_t(c * corners + k));
    put_be(types, std::int32_t(dim == 3 ? 11 : 8));  // VTK_VOXEL, VTK_PIXEL
  }
  out << "\nCELLS " << cells << ' ' << cells * (corners + 1) << '\n';
  out.write(connectivity.data(), std::streamsize(connectivity.size()));
  out << "\nCELL_TYPES " << cells << '\n';
  out.write(types.data(), std::streamsize(types.size()));
  out << "\nCELL_DATA " << cells << '\n';
  auto section = [&](const char* header, const std::vector<char>& bytes) {
    out << header;
    out.write(bytes.data(), std::streamsize(bytes.size()));
    out << '\n';
  };
  section("SCALARS density float 1\nLOOKUP_TABLE default\n", density);
  section("SCALARS pressure float 1\nLOOKUP_TABLE default\n", pressure);
  section("SCALARS level int 1\nLOOKUP_TABLE default\n", level);
  section("SCALARS fluid_fraction float 1\nLOOKUP_TABLE default\n", fluid);
  section("VECTORS velocity float\n", velocity);
}

}  // namespace beamride::cfd
