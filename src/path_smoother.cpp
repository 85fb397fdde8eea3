// Simplification, eq. 7 cubic Bezier corners and resampling, see path_smoother.h.
#include "orchard_plugins/path_smoother.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace orchard_plugins {

namespace {
using Clock = std::chrono::steady_clock;
using Vec2 = PathSmoother::Vec2;

// Visits every cell the segment a-b passes through (Amanatides & Woo grid traversal; at an
// exact corner crossing both side cells too), calling visit(ix, iy) until it returns false.
// Non-finite end points visit (-1, -1), outside the field. Returns false when a visit returned false.
template <typename Visit>
bool traverse(const Vec2& a, const Vec2& b, const DistanceField& df, Visit visit) {
  const double res = df.resolution();
  const double ax = (a.x() - df.originX()) / res, ay = (a.y() - df.originY()) / res;
  const double bx = (b.x() - df.originX()) / res, by = (b.y() - df.originY()) / res;
  if (!std::isfinite(ax) || !std::isfinite(ay) || !std::isfinite(bx) || !std::isfinite(by))
    return visit(-1, -1);
  int ix = static_cast<int>(std::floor(ax)), iy = static_cast<int>(std::floor(ay));
  const int ex = static_cast<int>(std::floor(bx)), ey = static_cast<int>(std::floor(by));
  const double dx = bx - ax, dy = by - ay;
  const int sx = dx > 0 ? 1 : (dx < 0 ? -1 : 0);
  const int sy = dy > 0 ? 1 : (dy < 0 ? -1 : 0);
  constexpr double kBig = std::numeric_limits<double>::infinity();
  const double tdx = sx != 0 ? std::abs(1.0 / dx) : kBig;
  const double tdy = sy != 0 ? std::abs(1.0 / dy) : kBig;
  double tmx = sx > 0 ? (ix + 1 - ax) * tdx : (sx < 0 ? (ax - ix) * tdx : kBig);
  double tmy = sy > 0 ? (iy + 1 - ay) * tdy : (sy < 0 ? (ay - iy) * tdy : kBig);
  if (!visit(ix, iy)) return false;
  const int max_steps = std::abs(ex - ix) + std::abs(ey - iy) + 2;
  for (int n = 0; n < max_steps && (ix != ex || iy != ey); ++n) {
    if (std::abs(tmx - tmy) < 1e-9) {
      // Through (or within rounding of) a cell corner: the side cells count too, so that a point
      // of the segment rounded into either of them is covered.
      if (!visit(ix + sx, iy) || !visit(ix, iy + sy)) return false;
      ix += sx;
      iy += sy;
      tmx += tdx;
      tmy += tdy;
    } else if (tmx < tmy) {
      if (tmx > 1.0) break;
      ix += sx;
      tmx += tdx;
    } else {
      if (tmy > 1.0) break;
      iy += sy;
      tmy += tdy;
    }
    if (!visit(ix, iy)) return false;
  }
  return true;
}
// Eq. 7: cubic Bezier with control points p1, p2.
Vec2 bezier(const Vec2& p0, const Vec2& p1, const Vec2& p2, const Vec2& p3, double t) {
  const double u = 1.0 - t;
  return u * u * u * p0 + 3.0 * t * u * u * p1 + 3.0 * t * t * u * p2 + t * t * t * p3;
}
}  // namespace

std::string SmootherParams::validate() const {
  std::ostringstream e;
  auto finite_ge = [&e](const char* name, double v) {
    if (!std::isfinite(v) || v < 0.0) e << name << " must be finite and >= 0 (got " << v << "); ";
  };
  finite_ge("resample_step", resample_step);
  finite_ge("r_safe", r_safe);
  finite_ge("inscribed_radius", inscribed_radius);
  finite_ge("max_corner_cut", max_corner_cut);
  if (!(corner_fraction > 0.0 && corner_fraction <= 0.5))
    e << "corner_fraction must be in (0, 0.5] (got " << corner_fraction << "); ";
  if (shrink_steps < 0 || shrink_steps > 30) e << "shrink_steps must be in 0..30; ";
  if (resample_step > 0.0 && resample_step < 1e-3)
    e << "resample_step must be 0 (one resolution) or >= 0.001 m (got " << resample_step << "); ";
  std::string s = e.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

double PathSmoother::required(double raw_min) const {
  // min(r_safe, raw clearance), floored at the inscribed radius where the raw path kept it.
  return std::min(std::max(params_.r_safe, params_.inscribed_radius), raw_min);
}

bool PathSmoother::segmentClear(const Vec2& a, const Vec2& b, double req, const DistanceField& df,
                                const CostLimit& limit) {
  const float r = static_cast<float>(req);
  return traverse(a, b, df, [&](int ix, int iy) { return df.distance(ix, iy) >= r && !limit.blocks(ix, iy); });
}

std::vector<Vec2> PathSmoother::simplify(const std::vector<Vec2>& raw, const DistanceField& df,
                                         const CostLimit& limit) const {
  std::vector<double> req;
  return simplifyImpl(raw, df, limit, req);
}

std::vector<Vec2> PathSmoother::simplifyImpl(const std::vector<Vec2>& raw, const DistanceField& df,
                                             const CostLimit& limit, std::vector<double>& seg_req) const {
  const int n = static_cast<int>(raw.size());
  seg_req.clear();
  if (n < 2 || df.width() == 0) {
    if (n >= 2) seg_req.assign(static_cast<std::size_t>(n - 1), params_.inscribed_radius);
    return raw;
  }
  std::vector<float> dv(raw.size());
  for (int i = 0; i < n; ++i) dv[i] = df.distanceAt(raw[i].x(), raw[i].y());
  if (!params_.simplify) {
    for (int i = 0; i + 1 < n; ++i) seg_req.push_back(required(std::min(dv[i], dv[i + 1])));
    return raw;
  }
  auto ok = [&](int i, int j, float raw_min) {
    return segmentClear(raw[i], raw[j], required(raw_min), df, limit);
  };
  std::vector<Vec2> out{raw[0]};
  std::vector<double> req;
  int i = 0;
  while (i < n - 1) {
    // lo: farthest accepted end (the next raw point always is); gallop, then bisect.
    int lo = i + 1;
    float lo_min = std::min(dv[i], dv[i + 1]);
    int hi = -1;
    for (int step = 2;; step *= 2) {
      const int j = std::min(n - 1, i + step);
      if (j <= lo) break;
      float m = lo_min;
      for (int k = lo + 1; k <= j; ++k) m = std::min(m, dv[k]);
      if (ok(i, j, m)) {
        lo = j;
        lo_min = m;
        if (j == n - 1) break;
      } else {
        hi = j;
        break;
      }
    }
    while (hi > 0 && hi - lo > 1) {
      const int mid = lo + (hi - lo) / 2;
      float m = lo_min;
      for (int k = lo + 1; k <= mid; ++k) m = std::min(m, dv[k]);
      if (ok(i, mid, m)) {
        lo = mid;
        lo_min = m;
      } else {
        hi = mid;
      }
    }
    out.push_back(raw[lo]);
    req.push_back(required(lo_min));
    i = lo;
  }
  // Drop vertices collinear with their neighbours (each piece was checked, so is the union), so
  // that corners are real corners and their cuts can use the whole segments.
  std::vector<Vec2> merged{out[0]};
  seg_req.push_back(req[0]);
  for (std::size_t k = 1; k + 1 < out.size(); ++k) {
    const Vec2 d1 = out[k] - merged.back(), d2 = out[k + 1] - out[k];
    const double cross = d1.x() * d2.y() - d1.y() * d2.x();
    if (std::abs(cross) <= 1e-9 * d1.norm() * d2.norm() && d1.dot(d2) > 0.0) {
      seg_req.back() = std::min(seg_req.back(), req[k]);
      continue;
    }
    merged.push_back(out[k]);
    seg_req.push_back(req[k]);
  }
  merged.push_back(out.back());
  return merged;
}

std::vector<Pose2D> PathSmoother::resample(const std::vector<Vec2>& in, double step, double goal_yaw) {
  // Drop repeated points (zero-length segments have no tangent).
  std::vector<Vec2> pts;
  pts.reserve(in.size());
  for (const auto& p : in)
    if (pts.empty() || (p - pts.back()).norm() > 1e-9) pts.push_back(p);
  std::vector<Pose2D> out;
  if (pts.empty()) return out;
  if (pts.size() == 1) {
    out.emplace_back(pts[0].x(), pts[0].y(), goal_yaw);
    if (in.size() > 1) out.emplace_back(pts[0].x(), pts[0].y(), goal_yaw);
    return out;
  }
  std::vector<Vec2> q;
  if (step <= 0.0) {
    q = pts;
  } else {
    std::vector<double> s(pts.size(), 0.0);
    for (std::size_t i = 1; i < pts.size(); ++i) s[i] = s[i - 1] + (pts[i] - pts[i - 1]).norm();
    const double total = s.back();
    const int m = std::max(1, static_cast<int>(std::ceil(total / step - 1e-9)));
    q.reserve(static_cast<std::size_t>(m) + 1);
    std::size_t seg = 1;
    for (int k = 0; k <= m; ++k) {
      if (k == m) {
        q.push_back(pts.back());
        break;
      }
      const double sk = total * k / m;
      while (seg + 1 < pts.size() && s[seg] < sk) ++seg;
      const double len = s[seg] - s[seg - 1];
      const double t = len > 0.0 ? (sk - s[seg - 1]) / len : 0.0;
      q.push_back(pts[seg - 1] + (pts[seg] - pts[seg - 1]) * std::min(1.0, std::max(0.0, t)));
    }
  }
  out.reserve(q.size());
  const std::size_t last = q.size() - 1;
  for (std::size_t k = 0; k < q.size(); ++k) {
    double yaw = goal_yaw;
    if (k < last) {
      // Central difference where possible (a smoother tangent), forward at the start.
      const Vec2 d = (k == 0 || step <= 0.0) ? Vec2(q[k + 1] - q[k]) : Vec2(q[k + 1] - q[k - 1]);
      yaw = std::atan2(d.y(), d.x());
    }
    out.emplace_back(q[k].x(), q[k].y(), normalizeAngle(yaw));
  }
  out.back().yaw = goal_yaw;
  return out;
}

std::vector<Pose2D> PathSmoother::smooth(const std::vector<Vec2>& raw, double goal_yaw,
                                         const DistanceField& df, SmoothStats* stats,
                                         const CostLimit& limit) const {
  const auto t0 = Clock::now();
  SmoothStats st;
  st.input_points = static_cast<int>(raw.size());
  const double res = df.width() > 0 ? df.resolution() : 0.05;
  const double step = params_.resample_step > 0.0 ? params_.resample_step : res;
  if (raw.size() < 2 || df.width() == 0) {
    auto out = resample(raw, raw.size() < 2 ? 0.0 : step, goal_yaw);
    st.vertices = static_cast<int>(raw.size());
    st.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    if (stats) *stats = st;
    return out;
  }
  std::vector<double> seg_req;
  const std::vector<Vec2> v = simplifyImpl(raw, df, limit, seg_req);
  st.vertices = static_cast<int>(v.size());
  std::vector<Vec2> dense{v[0]};
  std::vector<Vec2> curve;
  for (std::size_t i = 1; i + 1 < v.size(); ++i) {
    const Vec2 din = v[i] - v[i - 1];
    const Vec2 dout = v[i + 1] - v[i];
    const double lin = din.norm(), lout = dout.norm();
    if (lin < 1e-9 || lout < 1e-9) continue;
    const Vec2 uin = din / lin, uout = dout / lout;
    if (uin.dot(uout) > 1.0 - 1e-12) {  // collinear: no corner
      dense.push_back(v[i]);
      continue;
    }
    double s = std::min({params_.corner_fraction * lin, params_.corner_fraction * lout, params_.max_corner_cut});
    bool done = false;
    for (int attempt = 0; attempt <= params_.shrink_steps && s > 1e-6; ++attempt, s *= 0.5) {
      const Vec2 a = v[i] - s * uin, b = v[i] + s * uout;
      const Vec2 c1 = a + (2.0 / 3.0) * s * uin, c2 = b - (2.0 / 3.0) * s * uout;
      // The curve replaces parts of segments i-1 and i: it must meet their requirement, which
      // derives from the raw points they replaced (min(r_safe, raw clearance), inscribed floor).
      const double req = std::min(seg_req[i - 1], seg_req[i]);
      const int m = std::max(4, static_cast<int>(std::ceil(2.0 * s / (0.5 * res))));
      curve.clear();
      for (int k = 0; k <= m; ++k) curve.push_back(bezier(a, c1, c2, b, static_cast<double>(k) / m));
      bool clear = true;
      for (int k = 0; k < m && clear; ++k) clear = segmentClear(curve[k], curve[k + 1], req, df, limit);
      if (clear) {
        dense.insert(dense.end(), curve.begin(), curve.end());
        (attempt == 0 ? st.corners_full : st.corners_reduced)++;
        done = true;
        break;
      }
    }
    if (!done) {
      dense.push_back(v[i]);
      st.corners_raw++;
    }
  }
  dense.push_back(v.back());
  auto out = resample(dense, step, goal_yaw);
  st.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  if (stats) *stats = st;
  return out;
}

}  // namespace orchard_plugins
