#include "orchard_plugins/lane_choice.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace orchard_plugins {

namespace {
// [s] a meeting closer than this keeps the side held for it: flip-flopping mid-pass is worse
// than a tight pass.
constexpr double kSideSwitchTime = 4.0;
// [m] neither side fitting, the other side is taken once it is short by this much less than the
// held one (the person's lateral estimate moved 0.1 m across).
constexpr double kSideHysteresis = 0.2;
// Samples of [s0, s1] every kSampleStep metres, counted rather than accumulated: beyond an arc
// length of 2^50 m an added 0.1 m rounds away and `s += 0.1` never ends (a garbage path hung the
// planner). lastSample is the index of the last one (-1: none); the stretches here are a few
// metres, and the count is capped at 1000 all the same.
constexpr double kSampleStep = 0.1;
int lastSample(double s0, double s1) {
  const double n = std::floor((s1 + 1e-9 - s0) / kSampleStep);
  return n >= 0.0 ? static_cast<int>(std::min(n, 1000.0)) : -1;
}
// Closer than `clearance` to a lethal cell of the local costmap; a point beyond the costmap is
// not (nothing is known there, and the shift is checked again as the costmap rolls over it).
bool tooClose(const DistanceField& field, double x, double y, double clearance) {
  const double u = (x - field.originX()) / field.resolution(), v = (y - field.originY()) / field.resolution();
  if (!(u >= 0.0 && v >= 0.0 && u < field.width() && v < field.height())) return false;
  return field.distanceAt(x, y) < clearance;
}
}  // namespace

void LaneChoice::reset() {
  d_ = Decision();
  side_ = 0;
  held_id_ = -2;
}

void LaneChoice::noteTracks(const std::vector<Obstacle>& tracks) {
  seen_buf_.clear();
  for (const Obstacle& o : tracks) {
    if (o.id < 0 || !o.finite()) continue;
    auto it = std::find_if(first_seen_.begin(), first_seen_.end(), [&](const FirstSeen& f) { return f.id == o.id; });
    seen_buf_.push_back(it != first_seen_.end() ? *it : FirstSeen{o.id, o.x, o.y});
  }
  first_seen_.swap(seen_buf_);
}

double LaneChoice::travelToward(const Obstacle& o, double tx, double ty) const {
  if (o.id < 0) return std::numeric_limits<double>::infinity();
  for (const FirstSeen& f : first_seen_)
    if (f.id == o.id) return -((o.x - f.x) * tx + (o.y - f.y) * ty);
  return 0.0;
}

double LaneChoice::room(const GlobalPath& path, double s0, double s1, double side, const DistanceField& field,
                        const LaneChoiceParams& p, double clearance) const {
  // Largest shift (0.05 m steps) toward `side` at which every sample of [s0, s1] keeps the
  // static clearance; shifts must be reachable through smaller ones (no jumping over a trunk).
  double best = 0.0;
  const double step = 0.05;
  for (double off = step; off <= p.max_offset + 1e-9; off += step) {
    for (int k = 0, n = lastSample(s0, s1); k <= n; ++k) {
      const PathPoint q = path.at(s0 + kSampleStep * k);
      const double nx = -std::sin(q.tangent_yaw), ny = std::cos(q.tangent_yaw);
      if (tooClose(field, q.x + side * off * nx, q.y + side * off * ny, clearance)) return best;
    }
    best = off;
  }
  return best;
}

const LaneChoice::Decision& LaneChoice::update(const GlobalPath& path, double s_robot,
                                               const std::vector<Obstacle>& tracks, const DistanceField& field,
                                               const LaneChoiceParams& p) {
  Decision best;
  best.t_meet = 1e300;
  double best_lat = 0.0;
  noteTracks(tracks);
  if (!path.empty() && std::isfinite(s_robot)) {
    for (std::size_t i = 0; i < tracks.size(); ++i) {
      const Obstacle& o = tracks[i];
      if (!o.finite()) continue;
      const double speed = std::hypot(o.vx, o.vy);
      // A bin's wandering centre is no oncoming walker; a person who has come toward the robot
      // and stands is one that pauses (below).
      const bool slow = o.standing || speed < p.speed_min;
      if (slow && !(p.min_travel > 0.0 && o.id >= 0)) continue;
      const PathProjection pr = path.project(o.x, o.y, s_robot, 0.5, p.horizon * (p.nominal_speed + 1.0) + 2.0);
      if (!pr.valid || pr.s <= s_robot) continue;
      const double tx = std::cos(pr.tangent_yaw), ty = std::sin(pr.tangent_yaw);
      double along = o.vx * tx + o.vy * ty;  // < 0: toward the robot
      if (slow) {
        along = 0.0;
      } else {
        if (along > -p.speed_min) continue;
        // Mostly along the path (a walker, not a crosser: those the DWA's threat logic handles).
        if (std::fabs(along) < 0.7 * speed) continue;
      }
      // And seen to come: the velocity of a young or far track is not evidence enough. Two
      // bins 10 m ahead, seen as one cluster and then two, gave a track with 0.3-0.9 m/s
      // toward the robot whose centre only wandered by a few tenths of a metre; taken as a
      // walker, it shifted the reference against a tree row for as long as it was held. A
      // walker who stops and goes is seen to come over the pauses too (the tracker keeps its id
      // through a start); while they stand, the meeting is the robot's alone to make and the
      // side is chosen on the standing estimate, the steadiest there is.
      if (p.min_travel > 0.0 && travelToward(o, tx, ty) < p.min_travel) continue;
      const double reach = p.half_width + o.radius + p.margin;
      if (std::fabs(pr.lateral_error) > reach + p.max_offset) continue;  // far enough aside already
      const double t_meet = (pr.s - s_robot) / (p.nominal_speed - along);
      if (t_meet > p.horizon || t_meet >= best.t_meet) continue;
      best.active = true;
      best.t_meet = t_meet;
      best.track = static_cast<int>(i);
      best.s_end = pr.s + p.pass_length;
      best_lat = pr.lateral_error;
    }
  }
  if (!best.active) {
    Decision sd;
    int sside = 0;
    const Standing st = p.standing_gap > 0.0 ? standingDecision(path, s_robot, tracks, field, p, sd, sside)
                                             : Standing::kNone;
    if (st == Standing::kDecided) {
      const Obstacle& so = tracks[static_cast<std::size_t>(sd.track)];
      const int id = so.id >= 0 ? so.id : -1;
      // The same track on the same side: the ramp keeps its start and the shift does not shrink
      // (while it has the room).
      if (d_.active && d_.standing && held_id_ == id && side_ == sside) {
        sd.s_start = d_.s_start;
        if (std::fabs(sd.offset) < std::fabs(d_.offset)) sd.offset = sside * std::min(std::fabs(d_.offset), sd.room);
      }
      d_ = sd;
      side_ = sside;
      held_id_ = id;
      return d_;
    }
    // A held shift that has lost its room is dropped, not held: a standing one when the first
    // standing track ahead has none (another object on the side it moves to has come into
    // view), any one whose shifted reference now passes closer to lethal cells than it was
    // chosen to (its track lost or no longer oncoming, the robot not getting past its end).
    // Held, it moved the reference into that object, the DWA followed it there and every
    // re-plan from the wedged pose was measured against the shifted reference (0.4-0.5 m of
    // lateral error on a fresh plan: a re-plan storm until the episode's time ran out).
    if (d_.active && ((st == Standing::kNoRoom && d_.standing) || !heldHasRoom(path, s_robot, field, p))) reset();
    // The track passed (or is lost): the shift ramps out behind the held end.
    else if (d_.active && s_robot > d_.s_end + p.ramp_length) reset();
    else if (d_.active) d_.track = -1;
    return d_;
  }
  const Obstacle& o = tracks[static_cast<std::size_t>(best.track)];
  const double reach = p.half_width + o.radius + p.margin;
  // The robot must pass the track's predicted lateral position with `reach` between centres.
  const double need_right = std::min(0.0, best_lat - reach);  // shift (<= 0) to pass on the right
  const double need_left = std::max(0.0, best_lat + reach);   // shift (>= 0) to pass on the left
  const double s0 = s_robot + 0.3, s1 = s_robot + 1.6;        // within the local costmap
  const double room_r = room(path, s0, s1, -1.0, field, p, p.static_clearance),
               room_l = room(path, s0, s1, 1.0, field, p, p.static_clearance);
  const bool fits_r = -need_right <= room_r + 1e-9, fits_l = need_left <= room_l + 1e-9;
  int side;
  const int id = o.id >= 0 ? o.id : -1;
  // The side held for this track is kept while it fits, or while the other side does not fit
  // either, or when the meeting is too close to change lanes (flip-flopping mid-pass is worse
  // than a tight pass).
  const bool held = held_id_ == id && side_ != 0;
  const bool fits_held = side_ < 0 ? fits_r : fits_l, fits_other = side_ < 0 ? fits_l : fits_r;
  // Neither side fitting (a person near the centre of a narrow alley), the held side is the one
  // that was short by less when it was chosen, on a lateral estimate from far away (about 0.1 m
  // of bearing noise at 6 m). While the meeting is still kSideSwitchTime off, the other side
  // is taken once it is short by kSideHysteresis less (the estimate moved 0.1 m across): the
  // choice follows the estimate as it firms up, without flip-flopping on its noise.
  const double short_r = std::max(0.0, -need_right - room_r), short_l = std::max(0.0, need_left - room_l);
  const double short_held = side_ < 0 ? short_r : short_l, short_other = side_ < 0 ? short_l : short_r;
  const bool other_better = !fits_held && (fits_other || short_other + kSideHysteresis < short_held);
  if (held && (!other_better || best.t_meet < kSideSwitchTime)) side = side_;
  else if (fits_r && fits_l) side = (-need_right <= need_left) ? -1 : 1;  // the smaller move
  else if (fits_r) side = -1;
  else if (fits_l) side = 1;
  else side = (room_r - (-need_right) >= room_l - need_left) ? -1 : 1;    // the side short by less
  const double off = side < 0 ? -std::min(-need_right, room_r) : std::min(need_left, room_l);
  const bool same = d_.active && held_id_ == id && side_ == side;
  best.offset = off;
  best.s_start = same ? d_.s_start : s_robot;
  if (same && std::fabs(off) < std::fabs(d_.offset)) best.offset = d_.offset;  // never shrink mid-pass
  d_ = best;
  side_ = side;
  held_id_ = id;
  return d_;
}

LaneChoice::Standing LaneChoice::standingDecision(const GlobalPath& path, double s_robot,
                                                  const std::vector<Obstacle>& tracks, const DistanceField& field,
                                                  const LaneChoiceParams& p, Decision& out, int& side) const {
  // The first standing track ahead whose disc is beside the footprint's corridor along the path
  // but closer than standing_gap to it. One whose disc reaches into the corridor is in the way,
  // not beside it: the planners go around it or re-route (the shift would fight the detour).
  int best = -1;
  double best_s = 0.0, best_lat = 0.0;
  for (std::size_t i = 0; i < tracks.size(); ++i) {
    const Obstacle& o = tracks[i];
    if (!o.finite()) continue;
    if (!o.standing && std::hypot(o.vx, o.vy) >= p.speed_min) continue;
    const PathProjection pr = path.project(o.x, o.y, s_robot, 0.5, p.standing_distance + 1.0);
    if (!pr.valid || pr.s <= s_robot || pr.s - s_robot > p.standing_distance) continue;
    const double gap = std::fabs(pr.lateral_error) - p.half_width - o.radius;
    if (gap < 0.0 || gap >= p.standing_gap) continue;
    if (best >= 0 && pr.s >= best_s) continue;
    best = static_cast<int>(i);
    best_s = pr.s;
    best_lat = pr.lateral_error;
  }
  if (best < 0) return Standing::kNone;
  const Obstacle& o = tracks[static_cast<std::size_t>(best)];
  side = best_lat > 0.0 ? -1 : 1;  // away from it
  const double need = p.standing_gap - (std::fabs(best_lat) - p.half_width - o.radius);
  const double s0 = s_robot + 0.3, s1 = std::max(s0, std::min(best_s + 0.5, s_robot + 1.6));  // within the local costmap
  // Room for the person is not taken from the trunks: a robot squeezed against a tree row
  // crawls (the clearance critic), so this shift keeps standing_static_gap to every lethal cell.
  double r = room(path, s0, s1, static_cast<double>(side), field, p, p.half_width + p.standing_static_gap);
  // The shift holds from the ramp to past the track, further than the local costmap may reach:
  // every other standing track on the side it moves to, along that stretch, bounds it the same
  // way (a bin on the left of the path and a second one beyond it on the right: the shift away
  // from the second must not carry the robot into the first).
  const double s_hold = best_s + p.pass_length + p.ramp_length;
  for (std::size_t i = 0; i < tracks.size() && r > 0.0; ++i) {
    const Obstacle& q = tracks[i];
    if (static_cast<int>(i) == best || !q.finite()) continue;
    if (!q.standing && std::hypot(q.vx, q.vy) >= p.speed_min) continue;
    const PathProjection pq = path.project(q.x, q.y, s_robot, 0.5, s_hold - s_robot + 1.0);
    if (!pq.valid || pq.s <= s_robot || pq.s > s_hold) continue;
    if (pq.lateral_error * side <= 0.0) continue;  // on the other side: the shift moves away from it
    r = std::min(r, std::fabs(pq.lateral_error) - q.radius - p.half_width - p.standing_static_gap);
  }
  if (r <= 0.0) return Standing::kNoRoom;
  out = Decision();
  out.active = true;
  out.standing = true;
  out.offset = side * std::min(need, r);
  out.room = r;
  out.s_start = s_robot;
  out.s_end = best_s + p.pass_length;
  out.t_meet = (best_s - s_robot) / std::max(p.nominal_speed, 1e-3);
  out.track = best;
  return Standing::kDecided;
}

bool LaneChoice::heldHasRoom(const GlobalPath& path, double s_robot, const DistanceField& field,
                             const LaneChoiceParams& p) const {
  if (!d_.active || d_.offset == 0.0) return true;
  // The stretch within the local costmap ahead, one 0.05 m room step of slack (the room is found
  // in those steps), and the hard clearance: the footprint's side 0.05 m from every lethal cell.
  // Not a standing shift's standing_static_gap: that sizes the shift where it is chosen, and
  // measured again along the alley it dropped shifts for a person waiting in a tree gap at the
  // next trunks, just as the person stepped out (S3: the reference swung back to the person's
  // side).
  const double s0 = s_robot + 0.3, s1 = s_robot + 1.6;
  const double clearance = p.static_clearance;
  for (int k = 0, n = lastSample(s0, s1); k <= n; ++k) {
    const double s = s0 + kSampleStep * k;
    const double off = offsetAt(s, p);
    if (std::fabs(off) <= 0.05) continue;
    const PathPoint q = path.at(s);
    const double nx = -std::sin(q.tangent_yaw), ny = std::cos(q.tangent_yaw);
    const double shrink = off > 0.0 ? off - 0.05 : off + 0.05;
    if (tooClose(field, q.x + shrink * nx, q.y + shrink * ny, clearance)) return false;
  }
  return true;
}

double LaneChoice::offsetAt(double s, const LaneChoiceParams& p) const {
  if (!d_.active || d_.offset == 0.0) return 0.0;
  const double ramp = std::max(p.ramp_length, 1e-3);
  auto smooth = [](double u) {
    u = std::min(1.0, std::max(0.0, u));
    return u * u * (3.0 - 2.0 * u);
  };
  double f = smooth((s - d_.s_start) / ramp);
  if (s > d_.s_end) f = std::min(f, 1.0 - smooth((s - d_.s_end) / ramp));
  return d_.offset * f;
}

bool LaneChoice::shifted(const GlobalPath& path, const LaneChoiceParams& p, GlobalPath& out) {
  if (!d_.active || d_.offset == 0.0 || path.size() < 2) return false;
  const auto& xs = path.xs();
  const auto& ys = path.ys();
  const auto& s = path.arcLengths();
  buf_.resize(3 * xs.size());
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double yaw = path.segmentYaw(i == 0 ? 0 : i - 1);
    const double off = offsetAt(s[i], p);
    buf_[3 * i] = xs[i] - off * std::sin(yaw);
    buf_[3 * i + 1] = ys[i] + off * std::cos(yaw);
    buf_[3 * i + 2] = i + 1 == xs.size() ? path.goalYaw() : yaw;
  }
  out.set(buf_.data(), xs.size());
  return true;
}

}  // namespace orchard_plugins
