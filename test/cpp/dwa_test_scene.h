// Shared fixture of the DWA gtests: an empty 4 x 4 m local costmap around the origin and a
// straight 10 m path along +x.
#pragma once

#include <cstdint>
#include <vector>

#include "orchard_plugins/grid.h"
#include "orchard_plugins/obstacle_tracker.h"

namespace orchard_plugins {
namespace test_support {

struct Scene {
  std::vector<std::uint8_t> cells = std::vector<std::uint8_t>(80 * 80, 0);
  GridView grid;
  std::vector<double> path;
  std::vector<Obstacle> none;
  Scene() {
    grid = GridView(cells.data(), 80, 80, 0.05, -2.0, -2.0);
    for (int i = 0; i <= 200; ++i) {
      path.push_back(0.05 * i);
      path.push_back(0.0);
      path.push_back(0.0);
    }
  }
  std::size_t n() const { return path.size() / 3; }
};

}  // namespace test_support
}  // namespace orchard_plugins
