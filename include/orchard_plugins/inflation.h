// Cost inflation like costmap_2d's inflation layer, driven by the exact distance field.
#pragma once

#include <cstdint>
#include <string>

#include "orchard_plugins/distance_field.h"
#include "orchard_plugins/grid.h"

namespace orchard_plugins {

/// Parameters of inflateCosts() (names as costmap_2d's inflation layer).
struct InflationParams {
  double inscribed_radius = 0.39;     ///< [m] cells this close to an obstacle get INSCRIBED (253)
  double inflation_radius = 0.55;     ///< [m] cost decays to 0 beyond this distance
  double cost_scaling_factor = 10.0;  ///< [1/m] exponential decay rate of the cost
  /// Empty when the parameters are usable, else the reason.
  std::string validate() const;
};

/// Writes the inflated costs of `in` into `out` (width * height bytes, may alias in.data):
/// LETHAL (254) and NO_INFORMATION (255) are kept; d <= inscribed_radius -> 253; else for
/// d <= inflation_radius cost = 252 * exp(-cost_scaling_factor * (d - inscribed_radius))
/// (costmap_2d's computeCost) unless the input cost is higher; else the input cost.
/// `df` must be the distance field of `in` (same size); d comes from it.
/// Returns false (out untouched) when the sizes disagree or the params are invalid.
bool inflateCosts(const GridView& in, const DistanceField& df, const InflationParams& p,
                  std::uint8_t* out);

}  // namespace orchard_plugins
