// Robot footprint: outline, radii, covering circles and collision test, see footprint.h.
#include "orchard_plugins/footprint.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace orchard_plugins {

namespace {
using Pt = std::pair<double, double>;
// Vertex distances from base_link within this share of the largest: a round robot.
constexpr double kRoundTolerance = 0.05;

double signedArea(const std::vector<Pt>& p) {
  double a = 0.0;
  for (std::size_t i = 0, n = p.size(); i < n; ++i) {
    const Pt& u = p[i];
    const Pt& v = p[(i + 1) % n];
    a += u.first * v.second - v.first * u.second;
  }
  return 0.5 * a;
}

double segmentDistance(double px, double py, const Pt& a, const Pt& b) {
  const double ex = b.first - a.first, ey = b.second - a.second;
  const double l2 = ex * ex + ey * ey;
  double t = l2 > 0.0 ? ((px - a.first) * ex + (py - a.second) * ey) / l2 : 0.0;
  t = std::min(1.0, std::max(0.0, t));
  return std::hypot(px - (a.first + t * ex), py - (a.second + t * ey));
}

// Even-odd rule (a non-convex polygon's notch is outside).
bool inside(const std::vector<Pt>& p, double x, double y) {
  bool in = false;
  for (std::size_t i = 0, j = p.size() - 1; i < p.size(); j = i++) {
    const double xi = p[i].first, yi = p[i].second, xj = p[j].first, yj = p[j].second;
    if ((yi > y) != (yj > y) && x < (xj - xi) * (y - yi) / (yj - yi) + xi) in = !in;
  }
  return in;
}

// Sutherland-Hodgman clip of any polygon by the axis-aligned box [x0, x1] x [y0, y1]; the
// result's area is the area of the overlap (bridging edges of a non-convex input cancel).
std::vector<Pt> clipToBox(const std::vector<Pt>& poly, double x0, double y0, double x1, double y1) {
  std::vector<Pt> out = poly, in;
  for (int side = 0; side < 4 && !out.empty(); ++side) {
    in.swap(out);
    out.clear();
    auto keep = [&](const Pt& p) {
      switch (side) {
        case 0: return p.first >= x0;
        case 1: return p.first <= x1;
        case 2: return p.second >= y0;
        default: return p.second <= y1;
      }
    };
    auto cut = [&](const Pt& a, const Pt& b) {
      const double edge = side == 0 ? x0 : side == 1 ? x1 : side == 2 ? y0 : y1;
      const bool vertical = side < 2;
      const double da = (vertical ? a.first : a.second) - edge, db = (vertical ? b.first : b.second) - edge;
      const double t = da / (da - db);
      return Pt(a.first + t * (b.first - a.first), a.second + t * (b.second - a.second));
    };
    for (std::size_t i = 0; i < in.size(); ++i) {
      const Pt& cur = in[i];
      const Pt& prev = in[(i + in.size() - 1) % in.size()];
      const bool kc = keep(cur), kp = keep(prev);
      if (kc) {
        if (!kp) out.push_back(cut(prev, cur));
        out.push_back(cur);
      } else if (kp) {
        out.push_back(cut(prev, cur));
      }
    }
  }
  return out;
}

bool finitePoint(const Pt& p) { return std::isfinite(p.first) && std::isfinite(p.second); }
}  // namespace

std::pair<double, double> polygonRadii(const std::vector<Pt>& polygon) {
  if (polygon.empty()) return {0.0, 0.0};
  double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
  for (std::size_t i = 0, n = polygon.size(); i < n; ++i) {
    hi = std::max(hi, std::hypot(polygon[i].first, polygon[i].second));
    lo = std::min(lo, segmentDistance(0.0, 0.0, polygon[i], polygon[(i + 1) % n]));
  }
  return {lo, hi};
}

std::string Footprint::validate() const {
  std::ostringstream e;
  if (!std::isfinite(radius) || radius < 0.0) e << "footprint radius must be finite and >= 0 (got " << radius << "); ";
  if (!std::isfinite(padding) || padding < 0.0) e << "footprint padding must be finite and >= 0; ";
  if (!(circle_spacing > 0.0) || !std::isfinite(circle_spacing)) e << "footprint circle spacing must be > 0; ";
  if (radius <= 0.0 && !polygon.empty()) {
    if (polygon.size() < 3) {
      e << "footprint polygon needs >= 3 vertices (got " << polygon.size() << "); ";
    } else if (!std::all_of(polygon.begin(), polygon.end(), finitePoint)) {
      e << "footprint polygon has a NaN or infinite vertex; ";
    } else if (std::fabs(signedArea(polygon)) < 1e-9) {
      e << "footprint polygon has zero area; ";
    }
  }
  if (radius <= 0.0 && polygon.empty() && !(length > 0.0 && width > 0.0 && std::isfinite(length + width)))
    e << "footprint sides must be > 0; ";
  std::string s = e.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

void Footprint::build() {
  const bool ok = validate().empty();
  const double pitch = circle_spacing > 0.0 && std::isfinite(circle_spacing) ? circle_spacing : 0.25;
  double r = ok ? radius : 0.0;
  vertices.clear();
  if (ok && r <= 0.0 && !polygon.empty()) {
    vertices = polygon;
    // costmap_2d's robot_radius footprint: 16 points on the circle (moved out a little by
    // footprint_padding, per coordinate): the circle through the farthest.
    if (vertices.size() >= 8) {
      double lo = std::numeric_limits<double>::infinity(), hi = 0.0;
      for (const Pt& p : vertices) {
        lo = std::min(lo, std::hypot(p.first, p.second));
        hi = std::max(hi, std::hypot(p.first, p.second));
      }
      if (hi > 0.0 && hi - lo <= kRoundTolerance * hi && inside(vertices, 0.0, 0.0)) r = hi;
    }
  }
  cx.clear();
  cy.clear();
  if (r > 0.0) {
    vertices.clear();
    circular = true;
    centred_box = false;
    circle_radius = circumradius = inscribed = reach = half_x = half_y = r;
    cx.push_back(0.0);
    cy.push_back(0.0);
    return;
  }
  circular = false;
  centred_box = vertices.empty();
  if (vertices.empty()) {
    const double hl = 0.5 * (ok ? length : 0.60), hw = 0.5 * (ok ? width : 0.50);
    vertices = {{hl, hw}, {-hl, hw}, {-hl, -hw}, {hl, -hw}};
  }
  double x0 = vertices[0].first, x1 = x0, y0 = vertices[0].second, y1 = y0;
  for (const Pt& p : vertices) {
    x0 = std::min(x0, p.first);
    x1 = std::max(x1, p.first);
    y0 = std::min(y0, p.second);
    y1 = std::max(y1, p.second);
  }
  half_x = std::max(std::fabs(x0), std::fabs(x1));
  half_y = std::max(std::fabs(y0), std::fabs(y1));
  const double L = x1 - x0, W = y1 - y0;
  const int nx = std::max(1, static_cast<int>(std::ceil(L / pitch - 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::ceil(W / pitch - 1e-9)));
  const double ax = L / nx, ay = W / ny;
  circle_radius = 0.5 * std::hypot(ax, ay);
  reach = 0.0;
  const double min_area = 1e-9 * ax * ay;
  for (int i = 0; i < nx; ++i) {
    for (int j = 0; j < ny; ++j) {
      const double bx = x0 + i * ax, by = y0 + j * ay;
      if (std::fabs(signedArea(clipToBox(vertices, bx, by, bx + ax, by + ay))) <= min_area) continue;
      cx.push_back(bx + 0.5 * ax);
      cy.push_back(by + 0.5 * ay);
      reach = std::max(reach, std::hypot(cx.back(), cy.back()) + circle_radius);
    }
  }
  const auto radii = polygonRadii(vertices);
  inscribed = inside(vertices, 0.0, 0.0) ? radii.first : 0.0;
  circumradius = radii.second;
}

double Footprint::localDistance(double lx, double ly) const {
  if (circular) return std::max(0.0, std::hypot(lx, ly) - circle_radius);
  if (vertices.size() < 3) return std::hypot(lx, ly);
  if (inside(vertices, lx, ly)) return 0.0;
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0, n = vertices.size(); i < n; ++i)
    d = std::min(d, segmentDistance(lx, ly, vertices[i], vertices[(i + 1) % n]));
  return d;
}

double Footprint::distanceTo(double x, double y, double c, double s, double px, double py) const {
  const double dx = px - x, dy = py - y;
  const double lx = c * dx + s * dy, ly = -s * dx + c * dy;
  if (circular) return std::max(0.0, std::hypot(lx, ly) - circle_radius);
  if (centred_box) {
    // The default rectangle: the closed form.
    const double ex = std::max(std::fabs(lx) - half_x, 0.0), ey = std::max(std::fabs(ly) - half_y, 0.0);
    return std::hypot(ex, ey);
  }
  return localDistance(lx, ly);
}

double Footprint::clearance(const DistanceField& df, double x, double y, double yaw) const {
  const double c = std::cos(yaw), s = std::sin(yaw);
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t j = 0; j < cx.size(); ++j) {
    const double wx = x + c * cx[j] - s * cy[j], wy = y + s * cx[j] + c * cy[j];
    best = std::min(best, static_cast<double>(df.distanceAt(wx, wy)) - circle_radius);
  }
  return best;
}

}  // namespace orchard_plugins
