#include "core/cfd/vtk.hpp"

#include <bit>
#include <cstdint>
#include <cstring>
#include <vector>

namespace beamride::cfd {

namespace {
void put_be(std::vector<char>& buf, float v) {
  std::uint32_t u;
  std::memcpy(&u, &v, 4);
  if constexpr (std::endian::native == std::endian::little) u = __builtin_bswap32(u);
  const char* c = reinterpret_cast<const char*>(&u);
  buf.insert(buf.end(), c, c + 4);
}
}  // namespace

void write_vtk(Solver& solver, std::ostream& out, const std::string& title) {
  const Field& w = solver.primitives();
  const Grid& g = solver.grid();
  const Extent& e = g.extent();
  out << "# vtk DataFile Version 3.0\n" << title << "\nBINARY\n";
  const std::size_t n = e.interior_cells();
  auto each_cell = [&](auto&& f) {
    for (int k = 0; k < e.nk; ++k)
      for (int j = 0; j < e.nj; ++j)
        for (int i = 0; i < e.ni; ++i) f(e.index(i, j, k), i, j, k);
  };
  if (g.is_uniform()) {
    out << "DATASET STRUCTURED_POINTS\nDIMENSIONS " << e.ni + 1 << ' ' << e.nj + 1 << ' ' << e.nk + 1
        << "\nORIGIN " << g.origin()[0] << ' ' << g.origin()[1] << ' ' << g.origin()[2] << "\nSPACING "
        << g.spacing(0) << ' ' << g.spacing(1) << ' ' << g.spacing(2) << "\nCELL_DATA " << n << '\n';
  } else {
    out << "DATASET STRUCTURED_GRID\nDIMENSIONS " << e.ni << ' ' << e.nj << ' ' << e.nk << "\nPOINTS " << n
        << " float\n";
    std::vector<char> buf;
    each_cell([&](std::size_t, int i, int j, int k) {
      const Vec3 x = g.center(i, j, k);
      for (double v : x) put_be(buf, float(v));
    });
    out.write(buf.data(), std::streamsize(buf.size()));
    out << "\nPOINT_DATA " << n << '\n';
  }
  auto scalar = [&](const char* name, auto&& value) {
    out << "SCALARS " << name << " float 1\nLOOKUP_TABLE default\n";
    std::vector<char> buf;
    each_cell([&](std::size_t c, int, int, int) { put_be(buf, float(value(c))); });
    out.write(buf.data(), std::streamsize(buf.size()));
    out << '\n';
  };
  scalar("density", [&](std::size_t c) { return w.var(IDN)[c]; });
  scalar("pressure", [&](std::size_t c) { return w.var(IPR)[c]; });
  if (solver.body()) scalar("fluid", [&](std::size_t c) { return solver.body()->fluid_mask()[c]; });
  out << "VECTORS velocity float\n";
  std::vector<char> buf;
  each_cell([&](std::size_t c, int, int, int) {
    for (int m = 0; m < 3; ++m) put_be(buf, float(w.var(IVX + m)[c]));
  });
  out.write(buf.data(), std::streamsize(buf.size()));
  out << '\n';
}

}  // namespace beamride::cfd
