#include "orchard_plugins/path_check.h"

#include <algorithm>
#include <cmath>
#include <vector>

namespace orchard_plugins {

PathCheckResult checkPathClearance(const DistanceField& field, const double* path, std::size_t n, double x,
                                   double y, double skip, double distance, double min_clearance) {
  PathCheckResult r;
  if (path == nullptr || n == 0 || field.width() <= 0 || field.resolution() <= 0.0 || !std::isfinite(x) ||
      !std::isfinite(y) || !(distance > 0.0))
    return r;
  // Finite poses only.
  std::vector<double> xs, ys;
  xs.reserve(n);
  ys.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const double px = path[3 * i], py = path[3 * i + 1];
    if (std::isfinite(px) && std::isfinite(py)) {
      xs.push_back(px);
      ys.push_back(py);
    }
  }
  if (xs.empty()) return r;
  std::size_t i0 = 0;
  double best = 1e300;
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double d2 = (xs[i] - x) * (xs[i] - x) + (ys[i] - y) * (ys[i] - y);
    if (d2 < best) {
      best = d2;
      i0 = i;
    }
  }
  const double step = 0.25 * field.resolution();
  const double s_from = std::max(0.0, skip), s_to = s_from + distance;
  double s0 = 0.0;  // arc length at the start of segment i
  auto check = [&](double px, double py, double s) {
    const double d = field.distanceAt(px, py);
    ++r.checked;
    // distanceAt() is 0 off the field: off the map is free.
    const double fx = (px - field.originX()) / field.resolution(), fy = (py - field.originY()) / field.resolution();
    if (fx < 0.0 || fy < 0.0 || fx >= field.width() || fy >= field.height()) return false;
    r.min_clearance = std::min(r.min_clearance, static_cast<double>(d));
    if (d < min_clearance) {
      r.blocked = true;
      r.blocked_s = s;
      r.blocked_x = px;
      r.blocked_y = py;
      return true;
    }
    return false;
  };
  if (xs.size() == 1) {
    if (s_from <= 0.0) check(xs[0], ys[0], 0.0);
    return r;
  }
  for (std::size_t i = i0; i + 1 < xs.size() && s0 <= s_to; ++i) {
    const double len = std::hypot(xs[i + 1] - xs[i], ys[i + 1] - ys[i]);
    if (len > 0.0) {
      // Samples at s = s_from + k * step inside [s0, s0 + len].
      double s = std::max(s_from, s0);
      s = s_from + std::ceil((s - s_from) / step - 1e-9) * step;
      for (; s <= std::min(s0 + len, s_to) + 1e-12; s += step) {
        const double t = (s - s0) / len;
        if (check(xs[i] + t * (xs[i + 1] - xs[i]), ys[i] + t * (ys[i + 1] - ys[i]), s)) return r;
      }
    }
    s0 += len;
  }
  return r;
}

}  // namespace orchard_plugins
