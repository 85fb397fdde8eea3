// Path simplification and cubic Bezier corner smoothing (paper eq. 7) with a secondary
// clearance check against the distance field.
#pragma once

#include <Eigen/Core>

#include <string>
#include <vector>

#include "orchard_plugins/distance_field.h"
#include "orchard_plugins/grid.h"
#include "orchard_plugins/pose.h"

namespace orchard_plugins {

/// Parameters of PathSmoother.
struct SmootherParams {
  double resample_step = 0.0;     ///< [m] spacing of the output poses; 0 = one grid resolution
  double r_safe = 0.4;            ///< [m] clearance the smoothed path must keep where the raw one did
  double inscribed_radius = 0.25; ///< [m] hard floor: no pose ever closer to an obstacle cell
  double corner_fraction = 0.5;   ///< [-] share (0, 0.5] of each adjacent segment a corner may use
  double max_corner_cut = 1.0;    ///< [m] farthest a curve may start before its corner vertex
  int shrink_steps = 4;           ///< [-] halvings of a violating corner before it stays raw
  bool simplify = true;           ///< merge the cell path into line-of-sight segments first
  /// Empty when usable, else the reason.
  std::string validate() const;
};

/// Counts and timing of one smooth() call.
struct SmoothStats {
  int input_points = 0;       ///< points of the raw polyline
  int vertices = 0;           ///< vertices after simplification (end points included)
  int corners_full = 0;       ///< corners smoothed with the full cut
  int corners_reduced = 0;    ///< corners smoothed with a shrunk cut (clearance check)
  int corners_raw = 0;        ///< corners left as raw polyline corners (clearance check)
  double ms = 0.0;            ///< [ms] wall time
};

/// Cells a smoothed path must not cross whatever their distance: costs at or above `block`
/// (unknown, 255, excepted) in `grid`, which has the distance field's geometry. The default
/// (no grid) blocks nothing. ImprovedAStar passes the costmap with block = min(lethal_cost,
/// INSCRIBED 253), so no smoothed pose lands where costmap_2d says the robot's inscribed circle
/// touches an obstacle.
struct CostLimit {
  const GridView* grid = nullptr;
  std::uint8_t block = cost::kUnknown;
  bool blocks(int x, int y) const {
    if (!grid || !grid->inBounds(x, y)) return false;
    const std::uint8_t c = grid->at(x, y);
    return c >= block && c != cost::kUnknown;
  }
};

/// Turns a raw polyline (e.g. the cell centres of an A* path) into evenly spaced poses:
/// 1. simplify: greedy line of sight over the raw points (galloping + bisection), a shortcut
///    being allowed only when every cell it crosses (exact grid traversal) keeps min(r_safe, the
///    smallest clearance of the raw points it replaces), never less than inscribed_radius, and
///    no crossed cell blocked by the CostLimit;
///    collinear vertices are merged afterwards;
/// 2. corners: at each interior vertex V between unit directions u_in and u_out, a cut s =
///    min(corner_fraction * segment lengths, max_corner_cut) gives A = V - s u_in, B = V + s u_out
///    and the cubic Bezier (eq. 7) B(t) = (1-t)^3 A + 3t(1-t)^2 C1 + 3t^2(1-t) C2 + t^3 B with
///    control points on the adjacent segments, C1 = A + (2/3) s u_in, C2 = B - (2/3) s u_out;
///    when a cell the curve passes comes closer to an obstacle than the requirement of the two
///    segments it replaces (min(r_safe, the smallest clearance of the raw points each replaced),
///    never below inscribed_radius) or crosses a cell the CostLimit blocks, s is halved (shrink_steps times), then the raw corner stays;
/// 3. uniform resampling by arc length at resample_step, yaw from the tangent, `goal_yaw` on the
///    last pose.
class PathSmoother {
 public:
  using Vec2 = Eigen::Vector2d;
  explicit PathSmoother(const SmootherParams& params = SmootherParams()) : params_(params) {}
  const SmootherParams& params() const { return params_; }
  void setParams(const SmootherParams& p) { params_ = p; }

  /// Step 1 only: the simplified vertices (first and last point kept).
  std::vector<Vec2> simplify(const std::vector<Vec2>& raw, const DistanceField& df,
                             const CostLimit& limit = CostLimit()) const;
  /// Steps 1-3. Fewer than two points give the points with yaw = goal_yaw.
  std::vector<Pose2D> smooth(const std::vector<Vec2>& raw, double goal_yaw, const DistanceField& df,
                             SmoothStats* stats = nullptr, const CostLimit& limit = CostLimit()) const;
  /// Resample a polyline uniformly by arc length (first and last point kept), yaw from the
  /// tangent, goal_yaw on the last pose. Step <= 0 keeps the polyline's points.
  static std::vector<Pose2D> resample(const std::vector<Vec2>& pts, double step, double goal_yaw);
  /// True when every cell segment a-b passes through (exact grid traversal) has distance >= req
  /// (a cell outside the field has distance 0) and none is blocked by `limit`.
  static bool segmentClear(const Vec2& a, const Vec2& b, double req, const DistanceField& df,
                           const CostLimit& limit = CostLimit());

 private:
  double required(double raw_min) const;
  std::vector<Vec2> simplifyImpl(const std::vector<Vec2>& raw, const DistanceField& df,
                                 const CostLimit& limit, std::vector<double>& seg_req) const;
  SmootherParams params_;
};

}  // namespace orchard_plugins
