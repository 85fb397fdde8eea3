#include "orchard_plugins/critics/clearance_critic.h"

#include <algorithm>
#include <cmath>

namespace orchard_plugins {

void ClearanceCritic::prepare(const CriticContext& ctx) {
  field_ = ctx.field;
  fp_ = ctx.footprint;
  d_ = (field_ && field_->width() > 0) ? field_->data().data() : nullptr;
  width_ = field_ ? field_->width() : 0;
  height_ = field_ ? field_->height() : 0;
  inv_res_ = (field_ && field_->resolution() > 0.0) ? 1.0 / field_->resolution() : 0.0;
  ox_ = field_ ? field_->originX() : 0.0;
  oy_ = field_ ? field_->originY() : 0.0;
  cos_cone_ = std::cos(conflict_angle);
  // Wedged beside a trunk (a swerve or a step aside for a person ended inside the padding; the
  // robot cannot reverse): every rollout starts inside the padding and would be rejected, and
  // the robot would stand there for good. It may take a rollout whose clearance only grows from
  // where it starts (1 mm of slack for the interpolation; the ratchet is in score()); deeper
  // than unwedge_depth it is in collision. The same holds inside the trunk floor (a robot the
  // localisation, a person or a swerve put closer than min_trunk_clearance leaves the way it can),
  // without unwedge_depth as long as the padding is still kept.
  const double padding = staticRequired();
  static_floor_ = padding;
  wedge_cells_.clear();
  const double fp_padding = fp_ ? fp_->padding : 0.0;
  if ((unwedge_depth > 0.0 || padding > fp_padding) && d_ && fp_) {
    const TrajPose start = toTrajPose(ctx.robot);
    const double c0 = floorClearance(start, staticClearance(start));
    if (c0 < padding && c0 >= (unwedge_depth > 0.0 ? -unwedge_depth : fp_padding)) {
      static_floor_ = c0 - 1e-3;
      // The covering circles cannot resolve the last centimetres (a turn swings the far end of
      // the side against a round trunk while the circles' clearance holds): the lethal cells
      // the robot is wedged against are also watched with the exact footprint (below).
      const double res = 1.0 / inv_res_, near = padding + 2.0 * res;
      const int r = static_cast<int>(std::ceil((fp_->circumradius + near) * inv_res_));
      const int cx = static_cast<int>((start.x - ox_) * inv_res_), cy = static_cast<int>((start.y - oy_) * inv_res_);
      wedge_d0_ = 1e9;
      for (int iy = std::max(0, cy - r); iy <= std::min(height_ - 1, cy + r); ++iy)
        for (int ix = std::max(0, cx - r); ix <= std::min(width_ - 1, cx + r); ++ix) {
          if (d_[static_cast<std::size_t>(iy) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(ix)] > 0.0f)
            continue;
          const double wx = ox_ + (ix + 0.5) * res, wy = oy_ + (iy + 0.5) * res;
          const double d = fp_->distanceTo(start, wx, wy);
          if (d >= near) continue;
          wedge_cells_.emplace_back(wx, wy);
          wedge_d0_ = std::min(wedge_d0_, d);
        }
    }
  }
  max_range_ = use_conflict_cone
                   ? std::max(lateral_clearance, forward_clearance + closing_gain * 2.0 * ctx.max_vel_x)
                   : clearance_cap;
  // Keep the obstacles whose constant-velocity path comes within reach of the robot.
  dyn_.clear();
  moving_.clear();
  person_.clear();
  dyn_floor_.clear();
  floor_rejections_ = 0;
  const TrajPose start = toTrajPose(ctx.robot);
  if (ctx.obstacles) {
    for (const Obstacle& o : *ctx.obstacles) {
      if (!o.finite()) continue;
      const double vv = o.vx * o.vx + o.vy * o.vy;
      const bool moving = vv >= moving_speed_min * moving_speed_min;
      // A moving track checked after the rollout may meet the robot later and farther away:
      // the robot drives on at most at max_vel_x until the terminal horizon.
      const double horizon = (terminal_check && moving) ? std::max(ctx.horizon, terminal_horizon) : ctx.horizon;
      const double reach = ctx.max_vel_x * horizon + fp_->reach + std::max(max_range_, floorRange()) +
                           (moving ? moving_margin + moving_margin_rate * horizon : 0.0);
      // Closest approach of the segment o.p + t o.v, t in [0, horizon], to the robot.
      const double rx = o.x - ctx.robot.x, ry = o.y - ctx.robot.y;
      double t = vv > 1e-12 ? -(rx * o.vx + ry * o.vy) / vv : 0.0;
      t = std::min(std::max(t, 0.0), horizon);
      const double d = std::hypot(rx + t * o.vx, ry + t * o.vy);
      if (d <= reach + o.radius) {
        dyn_.push_back(o);
        moving_.push_back(moving ? 1 : 0);
        person_.push_back(moving || o.walked ? 1 : 0);
        // A standing object keeps the trunk floor; a robot that starts inside it keeps what it has.
        double f = fp_->padding;
        if (!moving && trunk_floor > fp_->padding) {
          const double c0 = fp_->distanceTo(start, o.x, o.y) - o.radius;
          f = std::max(fp_->padding, std::min(trunk_floor, c0 - 1e-3));
        }
        dyn_floor_.push_back(f);
      }
    }
  }
}

double ClearanceCritic::staticRequired() const {
  // The floor is measured to the obstacle's surface; the distance field to the centres of its
  // lethal cells, which a costmap marks where the obstacle overlaps the cell: a surface may be up
  // to half a cell nearer than the centre of the cell that holds it.
  const double half_cell = inv_res_ > 0.0 ? 0.5 / inv_res_ : 0.0;
  return std::max(fp_ ? fp_->padding : 0.0, trunk_floor > 0.0 ? trunk_floor + half_cell : 0.0);
}

double ClearanceCritic::floorClearance(const TrajPose& p, double c) const {
  // Only inside the floor band: below the padding the circles decide as ever (contact), above
  // the floor they are clear anyway.
  const double required = staticRequired();
  if (!d_ || !fp_ || c >= required || c < fp_->padding) return c;
  // The covering circles overhang the outline (up to a few centimetres on a rectangle's sides):
  // against the floor they would turn a gap with room for it into a wall. The exact footprint
  // distance to the lethal cell centres near the pose decides (the distance field's own measure).
  const double res = 1.0 / inv_res_;
  const double reach = fp_->circumradius + required + res;
  const int x0 = static_cast<int>(std::floor((p.x - reach - ox_) * inv_res_));
  const int x1 = static_cast<int>(std::floor((p.x + reach - ox_) * inv_res_));
  const int y0 = static_cast<int>(std::floor((p.y - reach - oy_) * inv_res_));
  const int y1 = static_cast<int>(std::floor((p.y + reach - oy_) * inv_res_));
  if (x0 < 0 || y0 < 0 || x1 >= width_ || y1 >= height_) return c;  // unknown space near: the circles' value
  double best = required + res;
  for (int iy = y0; iy <= y1; ++iy) {
    const float* row = d_ + static_cast<std::size_t>(iy) * static_cast<std::size_t>(width_);
    for (int ix = x0; ix <= x1; ++ix) {
      if (row[ix] > 0.0f) continue;
      best = std::min(best, fp_->distanceTo(p, ox_ + (ix + 0.5) * res, oy_ + (iy + 0.5) * res));
    }
  }
  return std::max(c, best);
}

double ClearanceCritic::floorRange() const {
  return std::max(trunk_floor, person_floor + moving_margin);
}

double ClearanceCritic::wedgeDistance(const TrajPose& p) const {
  double best = 1e9;
  for (const auto& c : wedge_cells_) best = std::min(best, fp_->distanceTo(p, c.first, c.second));
  return best;
}

double ClearanceCritic::interpolate(double wx, double wy) const {
  // Bilinear between the four nearest cell centres, so that the clearance is continuous in the
  // pose (a rollout checked at 0.01 m clearance is still clear one cycle later). Outside the
  // local costmap the distance is 0: unknown space is not admissible.
  const double fx = (wx - ox_) * inv_res_ - 0.5, fy = (wy - oy_) * inv_res_ - 0.5;
  if (!(fx >= -0.5 && fy >= -0.5 && fx < width_ - 0.5 && fy < height_ - 0.5)) return 0.0;
  int ix = static_cast<int>(std::floor(fx)), iy = static_cast<int>(std::floor(fy));
  double tx = fx - ix, ty = fy - iy;
  if (ix < 0) { ix = 0; tx = 0.0; }
  if (iy < 0) { iy = 0; ty = 0.0; }
  if (ix >= width_ - 1) { ix = width_ - 2 < 0 ? 0 : width_ - 2; tx = width_ > 1 ? 1.0 : 0.0; }
  if (iy >= height_ - 1) { iy = height_ - 2 < 0 ? 0 : height_ - 2; ty = height_ > 1 ? 1.0 : 0.0; }
  const std::size_t w = static_cast<std::size_t>(width_);
  const float* r0 = d_ + static_cast<std::size_t>(iy) * w + ix;
  const float* r1 = height_ > 1 ? r0 + w : r0;
  const double d00 = r0[0], d10 = width_ > 1 ? r0[1] : r0[0];
  const double d01 = r1[0], d11 = width_ > 1 ? r1[1] : r1[0];
  if (!std::isfinite(d00 + d10 + d01 + d11)) return std::min(std::min(d00, d10), std::min(d01, d11));
  return (1.0 - ty) * ((1.0 - tx) * d00 + tx * d10) + ty * ((1.0 - tx) * d01 + tx * d11);
}

double ClearanceCritic::staticClearance(const TrajPose& p, int* circle) const {
  if (!d_) return 1e9;
  const Footprint& fp = *fp_;
  const double res = 1.0 / inv_res_;
  double best = 1e9;
  const int nc = static_cast<int>(fp.cx.size());
  for (int j = 0; j < nc; ++j) {
    const double wx = p.x + p.c * fp.cx[j] - p.s * fp.cy[j];
    const double wy = p.y + p.s * fp.cx[j] + p.c * fp.cy[j];
    // Nearest cell first (one read); near contact or the trunk floor the bilinear value decides, so that the
    // admissibility threshold is continuous in the pose.
    const double fx = (wx - ox_) * inv_res_, fy = (wy - oy_) * inv_res_;
    double d = 0.0;  // outside the local costmap = unknown = not admissible
    if (fx >= 0.0 && fy >= 0.0 && fx < width_ && fy < height_)
      d = d_[static_cast<std::size_t>(fy) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(fx)];
    double c = d - fp.circle_radius;
    if (c < staticRequired() + res) c = interpolate(wx, wy) - fp.circle_radius;
    if (c < best) {
      best = c;
      if (circle) *circle = j;
    }
  }
  return best;
}

double ClearanceCritic::rangeFor(double ux, double uy, const TrajPose& p, double closing) const {
  // (ux, uy): unit direction from the robot to the obstacle (world frame).
  if (!use_conflict_cone) return clearance_cap;
  const double cosb = p.c * ux + p.s * uy;  // cos of the bearing relative to the heading (eq. 9)
  if (cosb >= cos_cone_) return forward_clearance + closing_gain * std::max(0.0, closing);
  return lateral_clearance;
}

double ClearanceCritic::staticCost(const TrajPose& p, int j, double c, double v) const {
  // Direction to the nearest lethal cell: minus the distance field's gradient at circle j.
  double ux = 0.0, uy = 0.0;
  if (use_conflict_cone) {
    const Footprint& fp = *fp_;
    const double wx = p.x + p.c * fp.cx[j] - p.s * fp.cy[j];
    const double wy = p.y + p.s * fp.cx[j] + p.c * fp.cy[j];
    const int ix = static_cast<int>((wx - ox_) * inv_res_), iy = static_cast<int>((wy - oy_) * inv_res_);
    const double gx = field_->distance(ix + 1, iy) - field_->distance(ix - 1, iy);
    const double gy = field_->distance(ix, iy + 1) - field_->distance(ix, iy - 1);
    const double gn = std::hypot(gx, gy);
    if (gn > 1e-9) {
      ux = -gx / gn;
      uy = -gy / gn;
    }
  }
  const double closing = v * (p.c * ux + p.s * uy);
  const double range = rangeFor(ux, uy, p, closing);
  return (range > 0.0 && c < range) ? 1.0 - c / range : 0.0;
}

double ClearanceCritic::score(const Trajectory& traj, const CriticContext& /*ctx*/) {
  double worst = 0.0;
  double min_clear = 1e9;
  const Footprint& fp = *fp_;
  // Beyond this centre distance no circle can be near (one cell of discretisation margin); the
  // static closing speed is at most this trajectory's speed.
  const double static_range =
      use_conflict_cone ? std::max(lateral_clearance, forward_clearance + closing_gain * std::fabs(traj.v))
                        : clearance_cap;
  const double quick = fp.reach + std::max(static_range, staticRequired()) + (inv_res_ > 0.0 ? 1.0 / inv_res_ : 0.0);
  // Wedged, the floor ratchets up with the clearance the rollout has reached (up to the
  // padding): it may only lead away from the lethal cells it starts inside the padding of. Held
  // level (sliding along a trunk, or turning so that the far end swings toward it), the covering
  // circles' clearance to the cell centres would not show the rectangle's corner closing on a
  // round trunk's surface, which lies up to half a cell beyond them.
  double floor_k = static_floor_;
  // The same ratchet on the exact distance to the cells it is wedged against, until clear of
  // them by the padding and a cell.
  double exact_k = wedge_d0_ - 1e-4;
  const double required = staticRequired();
  const double exact_clear = required + (inv_res_ > 0.0 ? 1.0 / inv_res_ : 0.0);
  for (int k = 0; k < traj.n; ++k) {
    const TrajPose& p = traj.poses[k];
    if (!wedge_cells_.empty() && exact_k < exact_clear) {
      const double d = wedgeDistance(p);
      if (d < exact_k) {
        last_min_clearance_ = d;
        return -1.0;
      }
      exact_k = std::max(exact_k, d - 1e-4);
    }
    // Static obstacles: one look-up at the centre first; the circles only when near.
    const double fx = (p.x - ox_) * inv_res_, fy = (p.y - oy_) * inv_res_;
    double dc = 0.0;
    if (d_ && fx >= 0.0 && fy >= 0.0 && fx < width_ && fy < height_)
      dc = d_[static_cast<std::size_t>(fy) * static_cast<std::size_t>(width_) + static_cast<std::size_t>(fx)];
    else if (!d_)
      dc = 1e9;
    if (dc < quick) {
      int j = 0;
      const double c = floorClearance(p, staticClearance(p, &j));
      if (c < floor_k) {
        if (c >= std::min(floor_k, fp.padding)) ++floor_rejections_;
        last_min_clearance_ = c;
        return -1.0;
      }
      if (floor_k < required) floor_k = std::min(required, std::max(floor_k, c - 1e-4));
      min_clear = std::min(min_clear, c);
      // Wedged, the poses inside the floor cost as much as contact with it: what follows
      // them ranks the ways out.
      if (!reject_only) worst = std::max(worst, staticCost(p, j, std::max(c, required), traj.v));
    }
    // Tracked obstacles at the same future time t_k (constant-velocity prediction).
    const double t = (k + 1) * traj.dt;
    for (std::size_t i = 0; i < dyn_.size(); ++i) {
      const Obstacle& o = dyn_[i];
      const double ox = o.x + o.vx * t, oy = o.y + o.vy * t;
      const double rx = ox - p.x, ry = oy - p.y;
      const double radius = o.radius + (moving_[i] ? moving_margin + moving_margin_rate * t : 0.0);
      const double lim = fp.circumradius + radius + std::max(max_range_, floorRange());
      if (rx * rx + ry * ry > lim * lim) continue;
      const double c = fp.distanceTo(p, ox, oy) - radius;
      if (c <= fp.padding || (!moving_[i] && c < dyn_floor_[i])) {
        if (c > fp.padding) ++floor_rejections_;
        last_min_clearance_ = c;
        return -1.0;
      }
      if (person_[i] && person_floor > 0.0) {
        // The person floor holds while this pose drives toward the track: its speed here (a
        // pass-ahead rollout ramps from v to v_end) along the line of sight to the track.
        const double vk = traj.v_end > traj.v ? traj.v + (traj.v_end - traj.v) * (k + 1) / traj.n : traj.v;
        const double n = std::hypot(rx, ry);
        const double toward = n > 1e-9 ? vk * (p.c * rx + p.s * ry) / n : std::fabs(vk);
        if (toward > kApproachSpeed &&
            fp.distanceTo(p, ox, oy) - o.radius - (moving_[i] ? moving_margin : 0.0) < person_floor) {
          ++floor_rejections_;
          last_min_clearance_ = c;
          return -1.0;
        }
      }
      min_clear = std::min(min_clear, c);
      if (!reject_only) {
        const double n = std::hypot(rx, ry);
        const double ux = n > 1e-9 ? rx / n : p.c, uy = n > 1e-9 ? ry / n : p.s;
        // Closing speed: relative velocity of the robot toward the obstacle along the line of sight.
        const double closing = (traj.v * p.c - o.vx) * ux + (traj.v * p.s - o.vy) * uy;
        const double range = rangeFor(ux, uy, p, closing);
        if (range > 0.0 && c < range) worst = std::max(worst, 1.0 - c / range);
      }
    }
  }
  // A rollout that stops short of the common arc length: continued at its end speed and turn
  // rate, for the static cost only (beyond the horizon nothing is rejected: contact costs 1).
  const double travelled = 0.5 * (std::fabs(traj.v) + std::fabs(traj.v_end)) * traj.n * traj.dt;
  if (!reject_only && use_conflict_cone && common_arc > travelled && d_ && traj.n > 0 && traj.v_end > 1e-3) {
    const double ds = 1.0 / inv_res_;
    const double kappa = traj.w / traj.v_end;
    TrajPose p = traj.end();
    for (double s = ds; s <= common_arc - travelled + 1e-9 && worst < 1.0; s += ds) {
      p.yaw += kappa * ds;
      p.c = std::cos(p.yaw);
      p.s = std::sin(p.yaw);
      p.x += ds * p.c;
      p.y += ds * p.s;
      int j = 0;
      const double c = staticClearance(p, &j);
      worst = c < floor_k ? 1.0 : std::max(worst, staticCost(p, j, std::max(c, required), traj.v_end));
    }
  }
  if (terminal_check && traj.n > 0 && !terminalSafe(traj)) {
    last_min_clearance_ = min_clear;
    return -1.0;
  }
  last_min_clearance_ = min_clear;
  return worst;
}

bool ClearanceCritic::terminalSafe(const Trajectory& traj) const {
  const Footprint& fp = *fp_;
  const double dt = traj.dt;
  // Stop continuation: the command is executed for one control period (commit_time), then the
  // robot brakes straight at brake_decel and stands (at its stop pose from then on: the pose it
  // holds for most of the check). Drive-on continuation: the whole rollout, then straight along
  // its end heading at its end speed.
  const int k1 = std::min(traj.n - 1, std::max(0, static_cast<int>(std::lround(commit_time / dt)) - 1));
  const TrajPose& p1 = traj.poses[k1];
  const double t1 = (k1 + 1) * dt;
  const double v1 = std::max(0.0, traj.v);
  const double d_brake = v1 * v1 / (2.0 * brake_decel);
  TrajPose s = p1;
  s.x += d_brake * p1.c;
  s.y += d_brake * p1.s;
  const TrajPose& e = traj.end();
  const double t_end = traj.n * dt;
  const double ve = std::max(0.0, traj.v_end);
  // Rollout-then-stop continuation: the whole rollout, then braking straight and standing (a
  // robot that turns its front out of a crosser's lane on the spot, or slows down in time).
  const double d_brake_end = ve * ve / (2.0 * brake_decel);
  TrajPose se = e;
  se.x += d_brake_end * e.c;
  se.y += d_brake_end * e.s;
  // One continuation must be clear of every moving track (the rollout itself is checked at the
  // same future times above).
  bool stop_ok = true;
  bool end_stop_ok = true;
  bool go_ok = ve > 1e-3 || t_end >= terminal_horizon;
  for (std::size_t i = 0; i < dyn_.size() && (stop_ok || end_stop_ok || go_ok); ++i) {
    if (!moving_[i]) continue;
    const Obstacle& o = dyn_[i];
    for (double t = t1; t <= terminal_horizon + 1e-9 && (stop_ok || end_stop_ok || go_ok); t += dt) {
      const double ox = o.x + o.vx * t, oy = o.y + o.vy * t;
      // Footprint distance that is safe: the track's radius, its margin, the rollout padding.
      const double clear = o.radius + moving_margin + moving_margin_rate * t + fp.padding;
      const double lim = fp.circumradius + clear;
      if (stop_ok) {
        const double rx = ox - s.x, ry = oy - s.y;
        if (rx * rx + ry * ry <= lim * lim && fp.distanceTo(s, ox, oy) <= clear) stop_ok = false;
      }
      if (end_stop_ok && t >= t_end) {
        const double rx = ox - se.x, ry = oy - se.y;
        if (rx * rx + ry * ry <= lim * lim && fp.distanceTo(se, ox, oy) <= clear) end_stop_ok = false;
      }
      if (go_ok && t >= t_end) {
        // Driving on: straight along the end heading at the end speed.
        TrajPose g = e;
        const double d = ve * (t - t_end);
        g.x += d * e.c;
        g.y += d * e.s;
        const double rx = ox - g.x, ry = oy - g.y;
        if (rx * rx + ry * ry <= lim * lim && fp.distanceTo(g, ox, oy) <= clear) go_ok = false;
      }
    }
  }
  return stop_ok || end_stop_ok || go_ok;
}

}  // namespace orchard_plugins
