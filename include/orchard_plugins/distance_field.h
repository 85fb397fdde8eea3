// Exact Euclidean distance field of a cost grid: for every cell, the distance in metres from its
// centre to the centre of the nearest obstacle cell. Feeds the improved A* penalty (paper eq. 6),
// the smoother's clearance check (eq. 7) and the DWA clearance term.
//
// Algorithm: Felzenszwalb & Huttenlocher, "Distance Transforms of Sampled Functions" (2012): a
// 1-D distance along every column, then the lower envelope of parabolas along every row; both
// passes are linear in the number of cells and run over contiguous rows (cache friendly).
#pragma once

#include <cstdint>
#include <memory>
#include <vector>

#include "orchard_plugins/call_mutex.h"
#include "orchard_plugins/grid.h"

namespace orchard_plugins {

/// Exact Euclidean distance transform with a content cache.
///
/// A cell is an obstacle when its cost is >= the threshold and it is not NO_INFORMATION (255):
/// unknown space is not an obstacle, as in costmap_2d's inflation layer. Without any obstacle
/// every distance is +infinity.
class DistanceField {
 public:
  /// The per-object lock of a caller sharing this object between threads (see call_mutex.h);
  /// the Python bindings hold it for every call. Separate objects never contend.
  std::mutex& callMutex() const { return call_mutex_.m; }
  DistanceField();

  /// Recomputes only when size, resolution, origin, threshold or contents changed (a 64-bit
  /// content hash); returns true when it recomputed. An invalid grid (see GridView::valid())
  /// clears the field (width() == 0) and returns true.
  bool update(const GridView& grid, std::uint8_t obstacle_threshold = cost::kLethal);

  /// Forces the next update() to recompute.
  void invalidate() { have_key_ = false; }

  /// [m] distance from the centre of cell (x, y) to the nearest obstacle cell centre; +inf
  /// without obstacles; 0 for a cell outside the field.
  float distance(int x, int y) const {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return 0.0f;
    return (*data_)[static_cast<std::size_t>(y) * static_cast<std::size_t>(width_) +
                    static_cast<std::size_t>(x)];
  }
  /// [m] distance of the cell holding world point (wx, wy); 0 outside the grid or not finite.
  float distanceAt(double wx, double wy) const;

  /// Row-major distances [m], width() * height() values.
  const std::vector<float>& data() const { return *data_; }
  /// Shared ownership of the buffer (bindings keep numpy views alive with it). A later update()
  /// of the same size overwrites it in place; a size change allocates a new buffer.
  std::shared_ptr<const std::vector<float>> shared() const { return data_; }

  int width() const { return width_; }          ///< cells along x
  int height() const { return height_; }        ///< cells along y
  double resolution() const { return resolution_; }  ///< [m/cell]
  double originX() const { return origin_x_; }  ///< [m]
  double originY() const { return origin_y_; }  ///< [m]
  std::uint8_t threshold() const { return threshold_; }
  /// True when at least one obstacle cell exists.
  bool hasObstacles() const { return has_obstacles_; }
  /// [ms] duration of the last recomputation (0 when the last update() was a cache hit).
  double lastComputeMs() const { return last_compute_ms_; }
  /// [ms] duration of the last update() call (hash included).
  double lastUpdateMs() const { return last_update_ms_; }
  /// Number of recomputations so far.
  std::uint64_t computeCount() const { return compute_count_; }
  /// Bytes held per cell: the float distance (4). Scratch: O(width) per row, plus, when few
  /// columns hold an obstacle, 2 bytes per (row, obstacle column) (< 1 byte per cell).
  static constexpr int kBytesPerCell = 4;
  /// Bytes held now (distances and scratch).
  std::size_t memoryBytes() const;

  /// 64-bit hash of a byte buffer (used for the cache key; exposed for tests).
  static std::uint64_t hashBytes(const std::uint8_t* data, std::size_t n);

 private:
  void compute(const GridView& grid);

  std::shared_ptr<std::vector<float>> data_;
  std::vector<double> z_;  // row scratch: parabola boundaries
  std::vector<int> v_;     // row scratch: parabola vertices
  std::vector<float> row_; // row scratch: squared column distances
  std::vector<std::int32_t> cnt_;  // column counters of pass 1
  std::vector<int> cols_;          // columns holding an obstacle
  std::vector<std::uint8_t> colmask_;  // per column: holds an obstacle
  std::vector<std::uint16_t> colbuf_;  // sparse case: column distances (rows x obstacle columns)
  int width_ = 0;
  int height_ = 0;
  double resolution_ = 0.0;
  double origin_x_ = 0.0;
  double origin_y_ = 0.0;
  std::uint8_t threshold_ = cost::kLethal;
  std::uint64_t hash_ = 0;
  bool have_key_ = false;
  bool has_obstacles_ = false;
  double last_compute_ms_ = 0.0;
  double last_update_ms_ = 0.0;
  std::uint64_t compute_count_ = 0;
  CallMutex call_mutex_;
};

}  // namespace orchard_plugins
