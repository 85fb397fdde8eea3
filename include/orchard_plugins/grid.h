// Non-owning view of a costmap_2d-style uint8 cost grid.
//
// Layout follows costmap_2d: row-major, index = y * width + x, cell (0, 0) has its lower-left
// corner at the origin, x to the right, y up (REP 103). Cost codes are costmap_2d's.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>

namespace orchard_plugins {

/// costmap_2d cost codes.
namespace cost {
constexpr std::uint8_t kFree = 0;
constexpr std::uint8_t kInscribed = 253;  ///< INSCRIBED_INFLATED_OBSTACLE
constexpr std::uint8_t kLethal = 254;     ///< LETHAL_OBSTACLE
constexpr std::uint8_t kUnknown = 255;    ///< NO_INFORMATION
}  // namespace cost

/// A cell index pair; x is the column, y the row.
struct Cell {
  int x = 0;
  int y = 0;
  bool operator==(const Cell& o) const { return x == o.x && y == o.y; }
  bool operator!=(const Cell& o) const { return !(*this == o); }
};

/// Read-only view of a cost grid owned by someone else (a costmap_2d, a numpy array).
struct GridView {
  const std::uint8_t* data = nullptr;  ///< width * height costs, row-major
  int width = 0;                       ///< cells along x
  int height = 0;                      ///< cells along y
  double resolution = 0.05;            ///< [m/cell]
  double origin_x = 0.0;               ///< [m] world x of the lower-left corner of cell (0, 0)
  double origin_y = 0.0;               ///< [m] world y of the lower-left corner of cell (0, 0)

  GridView() = default;
  GridView(const std::uint8_t* d, int w, int h, double res, double ox, double oy)
      : data(d), width(w), height(h), resolution(res), origin_x(ox), origin_y(oy) {}

  /// True when the view describes a usable grid (data, positive size, finite positive resolution).
  bool valid() const {
    return data != nullptr && width > 0 && height > 0 && std::isfinite(resolution) &&
           resolution > 0.0 && std::isfinite(origin_x) && std::isfinite(origin_y);
  }
  std::size_t size() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
  bool inBounds(int x, int y) const { return x >= 0 && y >= 0 && x < width && y < height; }
  bool inBounds(const Cell& c) const { return inBounds(c.x, c.y); }
  std::size_t index(int x, int y) const {
    return static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
  }
  std::uint8_t at(int x, int y) const { return data[index(x, y)]; }

  /// World -> cell (floor, like costmap_2d::worldToMap); false when outside the grid or not finite.
  bool worldToCell(double wx, double wy, Cell& out) const {
    if (!std::isfinite(wx) || !std::isfinite(wy)) return false;
    const double fx = std::floor((wx - origin_x) / resolution);
    const double fy = std::floor((wy - origin_y) / resolution);
    if (fx < 0.0 || fy < 0.0 || fx >= width || fy >= height) return false;
    out.x = static_cast<int>(fx);
    out.y = static_cast<int>(fy);
    return true;
  }
  /// Cell centre in world coordinates (costmap_2d::mapToWorld).
  void cellToWorld(int x, int y, double& wx, double& wy) const {
    wx = origin_x + (x + 0.5) * resolution;
    wy = origin_y + (y + 0.5) * resolution;
  }
};

}  // namespace orchard_plugins
