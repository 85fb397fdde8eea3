// The robot's outline in base_link and its collision test: a polygon (convex or not, as
// costmap_2d accepts it), a circle, or the default rectangle.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "orchard_plugins/distance_field.h"

namespace orchard_plugins {

/// Robot footprint centred on base_link (x forward, y left), covered by a grid of equal circles
/// for the distance-field check: the grid spans the outline's bounding box at a pitch of at most
/// `circle_spacing`, and every grid cell that overlaps the outline (positive area) gets the
/// circle through its corners, so every point of the outline is inside some circle and "every
/// circle clear" implies "footprint clear". A circle overhangs the outline by at most its radius
/// minus half its grid pitch where a cell is cut by the outline (for the rectangle, whose cells
/// are all whole, exactly that). A circular footprint is one circle (exact).
///
/// Shape, first that applies: `radius` > 0: a circle; `polygon` (>= 3 vertices): that polygon,
/// and when it has >= 8 vertices whose distances from base_link (inside it) are within 5 % of
/// the largest (costmap_2d's `robot_radius` footprint is a 16-gon on the circle, moved out by
/// footprint_padding) the circle through the farthest; else the
/// `length` x `width` rectangle.
///
/// A rollout must keep `padding` of clearance at every pose; the start pose is in collision only
/// below 0, so one cycle's execution error does not stall the robot.
struct Footprint {
  double length = 0.60;           ///< [m] rectangle along x (when no polygon / radius)
  double width = 0.50;            ///< [m] rectangle along y
  double padding = 0.02;          ///< [m] clearance a rollout must keep (the start pose needs 0)
  double circle_spacing = 0.25;   ///< [m] upper bound of the covering grid pitch
  std::vector<std::pair<double, double>> polygon;  ///< [m] vertices in base_link (any order sense)
  double radius = 0.0;            ///< [m] > 0: a circle of this radius instead

  // Filled by build().
  std::vector<std::pair<double, double>> vertices;  ///< outline polygon (empty for a circle)
  bool circular = false;          ///< the shape is the circle of `circle_radius` at base_link
  bool centred_box = false;       ///< the shape is the length x width rectangle
  std::vector<double> cx, cy;     ///< circle centres in the robot frame [m]
  double circle_radius = 0.0;     ///< [m]
  double circumradius = 0.0;      ///< [m] farthest footprint point from base_link
  double inscribed = 0.0;         ///< [m] nearest outline edge to base_link (costmap_2d's inscribed radius)
  double reach = 0.0;             ///< [m] max over circles of |centre| + radius
  double half_x = 0.0, half_y = 0.0;  ///< [m] largest |x| and |y| of the outline

  double halfLength() const { return half_x; }
  double halfWidth() const { return half_y; }
  /// Empty when the shape is usable, else the problem (non-finite or negative values, a polygon
  /// of fewer than 3 vertices or of zero area, a circle spacing <= 0).
  std::string validate() const;
  /// Computes the outline, radii and covering circles; call after changing the shape. An
  /// invalid shape (see validate()) builds the rectangle.
  void build();
  /// [m] distance from a point in the robot frame to the footprint (0 inside or on it).
  double localDistance(double lx, double ly) const;
  /// [m] distance from a world point to the footprint at pose (x, y, heading cos c, sin s).
  double distanceTo(double x, double y, double c, double s, double px, double py) const;
  template <typename PoseT>
  double distanceTo(const PoseT& p, double px, double py) const {
    return distanceTo(p.x, p.y, p.c, p.s, px, py);
  }
  /// [m] clearance of the footprint at world pose (x, y, yaw) against the obstacles of a
  /// distance field: min over the covering circles of (distance at the circle's centre - its
  /// radius); negative = collision. Outside the field counts as distance 0.
  double clearance(const DistanceField& df, double x, double y, double yaw) const;
  /// True when clearance() < margin.
  bool collides(const DistanceField& df, double x, double y, double yaw, double margin = 0.0) const {
    return clearance(df, x, y, yaw) < margin;
  }
};

/// costmap_2d::calculateMinAndMaxDistances for a polygon: the smallest distance from the origin
/// to an edge (inscribed radius) and the largest to a vertex (circumscribed radius) [m].
std::pair<double, double> polygonRadii(const std::vector<std::pair<double, double>>& polygon);

}  // namespace orchard_plugins
