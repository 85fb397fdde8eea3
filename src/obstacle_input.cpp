#include "orchard_plugins/obstacle_input.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace orchard_plugins {

std::string ObstacleInputReport::note() const {
  if (clean()) return "";
  std::ostringstream s;
  if (made_static > 0)
    s << made_static << " malformed obstacle" << (made_static > 1 ? "s" : "")
      << " (non-finite velocity or bad radius) taken as static with radius >= "
      << kMaxPlausibleObstacleRadius << " m";
  if (dropped > 0)
    s << (made_static > 0 ? "; " : "") << dropped << " obstacle" << (dropped > 1 ? "s" : "")
      << " without a finite position dropped";
  return s.str();
}

const std::vector<Obstacle>& conditionObstacles(const std::vector<Obstacle>& in,
                                                std::vector<Obstacle>& scratch,
                                                ObstacleInputReport& report) {
  report = ObstacleInputReport();
  if (std::all_of(in.begin(), in.end(), [](const Obstacle& o) { return o.finite(); })) return in;
  scratch.clear();
  scratch.reserve(in.size());
  for (const Obstacle& o : in) {
    if (o.finite()) {
      scratch.push_back(o);
    } else if (!std::isfinite(o.x) || !std::isfinite(o.y)) {
      ++report.dropped;
    } else {
      Obstacle c = o;
      c.vx = c.vy = 0.0;
      const bool radius_ok = std::isfinite(o.radius) && o.radius >= 0.0;
      c.radius = std::max(radius_ok ? o.radius : 0.0, kMaxPlausibleObstacleRadius);
      scratch.push_back(c);
      ++report.made_static;
    }
  }
  return scratch;
}

}  // namespace orchard_plugins
