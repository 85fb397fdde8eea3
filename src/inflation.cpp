// costmap_2d-style inflation from the exact distance field, see inflation.h.
#include "orchard_plugins/inflation.h"

#include <cmath>
#include <sstream>

namespace orchard_plugins {

std::string InflationParams::validate() const {
  std::ostringstream err;
  if (!std::isfinite(inscribed_radius) || inscribed_radius < 0.0)
    err << "inscribed_radius must be finite and >= 0 (got " << inscribed_radius << "); ";
  if (!std::isfinite(inflation_radius) || inflation_radius < 0.0)
    err << "inflation_radius must be finite and >= 0 (got " << inflation_radius << "); ";
  if (!std::isfinite(cost_scaling_factor) || cost_scaling_factor < 0.0)
    err << "cost_scaling_factor must be finite and >= 0 (got " << cost_scaling_factor << "); ";
  std::string s = err.str();
  if (s.size() >= 2) s.resize(s.size() - 2);
  return s;
}

bool inflateCosts(const GridView& in, const DistanceField& df, const InflationParams& p,
                  std::uint8_t* out) {
  if (!in.valid() || out == nullptr || df.width() != in.width || df.height() != in.height ||
      !p.validate().empty())
    return false;
  const std::size_t n = in.size();
  const float* d = df.data().data();
  const float inscribed = static_cast<float>(p.inscribed_radius);
  const float radius = static_cast<float>(p.inflation_radius);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t c = in.data[i];
    if (c == cost::kLethal || c == cost::kUnknown) {
      out[i] = c;
      continue;
    }
    const float di = d[i];
    std::uint8_t v = c;
    if (di <= inscribed) {
      v = cost::kInscribed;
    } else if (di <= radius) {
      const double k = 252.0 * std::exp(-p.cost_scaling_factor * (di - p.inscribed_radius));
      const auto inf = static_cast<std::uint8_t>(k);  // truncation, as costmap_2d
      if (inf > v) v = inf;
    }
    out[i] = v;
  }
  return true;
}

}  // namespace orchard_plugins
