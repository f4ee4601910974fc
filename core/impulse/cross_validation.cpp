#include "core/impulse/cross_validation.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/impulse/monotone_cubic.hpp"

namespace beamride::impulse {

namespace {

void add(PredictionError& e, double err, std::size_t node) {
  const double a = std::abs(err);
  if (e.count == 0 || a > e.max) e.max = a, e.worst_node = node;
  e.rms += err * err;  // sum of squares until finished
  ++e.count;
}

void finish(PredictionError& e) {
  e.rms = e.count ? std::sqrt(e.rms / static_cast<double>(e.count)) : 0.0;
}

}  // namespace

CrossValidation leave_one_out(const DataMap& map, Interpolation how) {
  CrossValidation cv;
  for (int c = 0; c < 6; ++c) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const Increment& v : map.values)
      lo = std::min(lo, component(v, c)), hi = std::max(hi, component(v, c));
    cv.range[c] = map.values.empty() ? 0.0 : hi - lo;
  }
  const std::vector<double>* axes[3] = {&map.axes.y_m, &map.axes.z_m, &map.axes.tilt_rad};
  for (std::size_t iy = 0; iy < map.ny(); ++iy)
    for (std::size_t iz = 0; iz < map.nz(); ++iz)
      for (std::size_t it = 0; it < map.nt(); ++it) {
        const std::size_t node = map.index(iy, iz, it);
        const std::size_t at[3] = {iy, iz, it};
        for (int a = 0; a < 3; ++a) {
          const std::vector<double>& axis = *axes[a];
          const std::size_t n = axis.size(), i = at[a];
          if (n < 3 || i == 0 || i + 1 == n) continue;
          // the line through the node along axis a, without the node
          std::vector<double> x;
          std::vector<std::array<double, 6>> f;
          for (std::size_t k = 0; k < n; ++k) {
            if (k == i) continue;
            std::size_t idx[3] = {iy, iz, it};
            idx[a] = k;
            const Increment& v = map.at(idx[0], idx[1], idx[2]);
            x.push_back(axis[k]);
            f.push_back({v.dU_mps[0], v.dU_mps[1], v.dU_mps[2], v.dOmega_radps[0], v.dOmega_radps[1],
                         v.dOmega_radps[2]});
          }
          const double xi = axis[i];
          const double w = (xi - axis[i - 1]) / (axis[i + 1] - axis[i - 1]);
          for (int c = 0; c < 6; ++c) {
            double predicted = 0.0;
            if (how == Interpolation::trilinear) {
              predicted = (1.0 - w) * f[i - 1][c] + w * f[i][c];  // f[i] is node i + 1 (node i left out)
            } else {
              std::vector<double> fc(f.size());
              for (std::size_t k = 0; k < f.size(); ++k) fc[k] = f[k][c];
              predicted = monotone_cubic(x, fc, xi);
            }
            const double err = predicted - component(map.values[node], c);
            add(cv.by_axis[a][c], err, node);
            add(cv.all[c], err, node);
          }
        }
      }
  for (auto& e : cv.all) finish(e);
  for (auto& axis : cv.by_axis)
    for (auto& e : axis) finish(e);
  return cv;
}

}  // namespace beamride::impulse
