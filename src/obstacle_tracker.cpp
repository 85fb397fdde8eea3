#include "orchard_plugins/obstacle_tracker.h"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <tuple>

namespace orchard_plugins {

namespace {
constexpr double kPi = 3.141592653589793;
}

const char* trackerStatusName(TrackerStatus s) {
  switch (s) {
    case TrackerStatus::kOk: return "ok";
    case TrackerStatus::kInvalidScan: return "invalid_scan";
    case TrackerStatus::kInvalidPose: return "invalid_pose";
    case TrackerStatus::kStaleStamp: return "stale_stamp";
    case TrackerStatus::kInvalidParams: return "invalid_params";
  }
  return "unknown";
}

std::string ObstacleTrackerParams::validate() const {
  std::ostringstream err;
  const double f[] = {range_min, range_max, static_margin, range_noise_ratio, range_noise_min,
                      breakpoint_lambda, breakpoint_max_distance, max_cluster_radius, min_radius, gate_chi2,
                      gate_max_distance, process_accel_noise, measurement_noise,
                      initial_velocity_sigma, max_dt, bearing_noise_beams, moving_min_age, moving_speed_on, moving_displacement,
                      standing_anchor_time, standing_speed_off, standing_time, rebirth_time, rebirth_distance};
  for (double x : f)
    if (!std::isfinite(x)) return "every parameter must be finite; ";
  if (range_min < 0.0 || range_max <= range_min) err << "0 <= range_min < range_max required; ";
  if (static_margin < 0.0) err << "static_margin must be >= 0; ";
  if (range_noise_ratio < 0.0 || range_noise_min < 0.0) err << "range noise must be >= 0; ";
  if (breakpoint_lambda <= 0.0 || breakpoint_lambda >= 0.5 * kPi) err << "breakpoint_lambda must be in (0, pi/2); ";
  if (breakpoint_max_distance <= 0.0) err << "breakpoint_max_distance must be > 0; ";
  if (min_cluster_points < 1) err << "min_cluster_points must be >= 1; ";
  if (max_cluster_radius <= 0.0 || min_radius < 0.0 || min_radius > max_cluster_radius)
    err << "0 <= min_radius <= max_cluster_radius, max_cluster_radius > 0 required; ";
  if (gate_chi2 <= 0.0 || gate_max_distance <= 0.0) err << "gates must be > 0; ";
  if (process_accel_noise <= 0.0 || measurement_noise <= 0.0 || initial_velocity_sigma <= 0.0)
    err << "noise sigmas must be > 0; ";
  if (birth_hits < 1 || death_misses < 1) err << "birth_hits and death_misses must be >= 1; ";
  if (max_dt <= 0.0) err << "max_dt must be > 0; ";
  if (bearing_noise_beams < 0.0) err << "bearing_noise_beams must be >= 0; ";
  if (moving_min_age < 0.0) err << "moving_min_age must be >= 0; ";
  if (moving_speed_on <= 0.0 || moving_displacement <= 0.0 || standing_anchor_time <= 0.0 ||
      standing_time < 0.0 || standing_speed_off < 0.0)
    err << "moving_speed_on, moving_displacement, standing_anchor_time must be > 0 and standing_time, "
           "standing_speed_off >= 0; ";
  if (standing_speed_off > moving_speed_on) err << "standing_speed_off must be <= moving_speed_on; ";
  if (moving_confirm_scans < 1) err << "moving_confirm_scans must be >= 1; ";
  if (rebirth_time < 0.0 || rebirth_distance <= 0.0) err << "rebirth_time >= 0 and rebirth_distance > 0 required; ";
  return err.str();
}

bool ObstacleTrackerParams::preset(const std::string& name, ObstacleTrackerParams& out) {
  out = ObstacleTrackerParams();
  if (name.empty() || name == "improved") return true;
  if (name == "traditional") {
    out.use_restart = false;
    return true;
  }
  return false;
}

ObstacleTracker::ObstacleTracker(const ObstacleTrackerParams& params) : params_(params) {}

std::string ObstacleTracker::setParams(const ObstacleTrackerParams& params) {
  const std::string err = params.validate();
  if (err.empty()) params_ = params;
  return err;
}

void ObstacleTracker::reset() {
  tracks_.clear();
  lost_.clear();
  have_stamp_ = false;
}

void ObstacleTracker::predict(double dt) {
  const double q = params_.process_accel_noise * params_.process_accel_noise;
  Eigen::Matrix4d F = Eigen::Matrix4d::Identity();
  F(0, 2) = dt;
  F(1, 3) = dt;
  Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
  const double a = 0.25 * dt * dt * dt * dt * q, b = 0.5 * dt * dt * dt * q, c = dt * dt * q;
  Q(0, 0) = Q(1, 1) = a;
  Q(0, 2) = Q(2, 0) = Q(1, 3) = Q(3, 1) = b;
  Q(2, 2) = Q(3, 3) = c;
  for (Track& t : tracks_) {
    t.x = F * t.x;
    t.P = F * t.P * F.transpose() + Q;
  }
}

void ObstacleTracker::extractClusters(const float* ranges, int n, double angle_min,
                                      double angle_increment, const Pose2D* poses, bool per_beam,
                                      TrackerResult& out) {
  points_.clear();
  point_beam_.clear();
  clusters_.clear();
  std::vector<double>& rng = range_scratch_;
  rng.clear();
  const bool have_map = static_field_.width() > 0;
  const double mx0 = static_field_.originX(), my0 = static_field_.originY();
  const double mx1 = mx0 + static_field_.width() * static_field_.resolution();
  const double my1 = my0 + static_field_.height() * static_field_.resolution();
  for (int i = 0; i < n; ++i) {
    const double r = ranges[i];
    if (!std::isfinite(r) || r < params_.range_min || r > params_.range_max) continue;
    const Pose2D& sp = poses[per_beam ? i : 0];
    if (per_beam && !sp.finite()) continue;
    ++out.n_points;
    const double a = sp.yaw + angle_min + i * angle_increment;
    const double px = sp.x + r * std::cos(a), py = sp.y + r * std::sin(a);
    if (have_map && px >= mx0 && py >= my0 && px < mx1 && py < my1 &&
        static_field_.distanceAt(px, py) < params_.static_margin)
      continue;  // on (or next to) a mapped obstacle
    points_.emplace_back(px, py);
    point_beam_.push_back(i);
    rng.push_back(r);
  }
  out.n_dynamic_points = static_cast<int>(points_.size());
  if (points_.empty()) return;

  // Adaptive breakpoint (Borges & Aldon): D = r sin(dphi) / sin(lambda - dphi) + 3 sigma_r.
  auto breaks = [&](std::size_t i, std::size_t j, int dbeam) {
    const double dphi = std::fabs(dbeam * angle_increment);
    if (dphi >= params_.breakpoint_lambda) return true;
    const double r = std::min(rng[i], rng[j]);
    const double sigma = std::max(params_.range_noise_min, params_.range_noise_ratio * r);
    const double D = std::min(params_.breakpoint_max_distance,
                              r * std::sin(dphi) / std::sin(params_.breakpoint_lambda - dphi) + 3.0 * sigma);
    return (points_[j] - points_[i]).norm() > D;
  };
  std::vector<std::pair<std::size_t, std::size_t>>& segs = seg_scratch_;  // [first, last] point index
  segs.clear();
  std::size_t start = 0;
  for (std::size_t i = 1; i < points_.size(); ++i) {
    if (breaks(i - 1, i, point_beam_[i] - point_beam_[i - 1])) {
      segs.emplace_back(start, i - 1);
      start = i;
    }
  }
  segs.emplace_back(start, points_.size() - 1);
  // A full turn: the last and the first segment may be one object across the seam.
  bool wrap = false;
  if (segs.size() > 1 && std::fabs(n * angle_increment) >= 2.0 * kPi - 1.5 * std::fabs(angle_increment)) {
    const int dbeam = (n - point_beam_.back()) + point_beam_.front();
    wrap = !breaks(points_.size() - 1, 0, dbeam);
  }
  auto addCluster = [&](const std::vector<std::size_t>& idx) {
    if (static_cast<int>(idx.size()) < params_.min_cluster_points) return;
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (std::size_t k : idx) mean += points_[k];
    mean /= static_cast<double>(idx.size());
    double extent = 0.0;
    for (std::size_t a = 0; a < idx.size(); ++a)
      for (std::size_t b = a + 1; b < idx.size(); ++b)
        extent = std::max(extent, (points_[idx[a]] - points_[idx[b]]).norm());
    // The outermost returns lie up to one beam spacing inside the silhouette: add it.
    double mean_range = 0.0;
    for (std::size_t k : idx) mean_range += rng[k];
    mean_range /= static_cast<double>(idx.size());
    const double radius =
        std::max(params_.min_radius, 0.5 * (extent + mean_range * std::fabs(angle_increment)));
    if (radius > params_.max_cluster_radius) return;  // a wall or hedge, not an object
    // The beam direction at the middle return (where the laser was when it saw the object).
    const Pose2D& sp = poses[per_beam ? point_beam_[idx[idx.size() / 2]] : 0];
    Eigen::Vector2d away(mean.x() - sp.x, mean.y() - sp.y);
    const double nrm = away.norm();
    away = nrm > 1e-9 ? Eigen::Vector2d(away / nrm) : Eigen::Vector2d(1.0, 0.0);
    const double sr = params_.measurement_noise;
    const double st = std::max(sr, params_.bearing_noise_beams * mean_range * std::fabs(angle_increment));
    const Eigen::Vector2d across(-away.y(), away.x());
    const Eigen::Matrix2d Rc = sr * sr * away * away.transpose() + st * st * across * across.transpose();
    clusters_.push_back(Cluster{mean, away, radius, Rc});
  };
  std::vector<std::size_t> idx;
  const std::size_t first = wrap ? 1 : 0, last = wrap ? segs.size() - 1 : segs.size();
  for (std::size_t s = first; s < last; ++s) {
    idx.clear();
    for (std::size_t k = segs[s].first; k <= segs[s].second; ++k) idx.push_back(k);
    addCluster(idx);
  }
  if (wrap) {
    idx.clear();
    for (std::size_t k = segs.back().first; k <= segs.back().second; ++k) idx.push_back(k);
    for (std::size_t k = segs.front().first; k <= segs.front().second; ++k) idx.push_back(k);
    addCluster(idx);
  }
  out.n_clusters = static_cast<int>(clusters_.size());
}

Obstacle ObstacleTracker::toObstacle(const Track& t, double stamp) const {
  Obstacle o;
  o.id = t.id;
  o.x = t.x(0);
  o.y = t.x(1);
  o.vx = t.x(2);
  o.vy = t.x(3);
  o.standing = params_.use_standing_test && t.standing;
  o.walked = t.walked;
  o.radius = t.radius;
  o.age = stamp - t.first_stamp;
  o.hits = t.hits;
  o.covariance = t.P;
  return o;
}

void ObstacleTracker::classify(Track& t, double stamp, double dt) const {
  const double speed = t.x.tail<2>().norm();
  const Eigen::Vector2d pos = t.x.head<2>();
  if (!t.walked && (pos - t.birth).norm() >= params_.moving_displacement) t.walked = true;
  if (t.standing) {
    const bool old_enough = stamp - t.speed_trust_stamp >= params_.moving_min_age - 1e-9;
    t.fast_updates = old_enough && speed >= params_.moving_speed_on ? t.fast_updates + 1 : 0;
    if (t.fast_updates >= params_.moving_confirm_scans ||
        (pos - t.anchor).norm() >= params_.moving_displacement) {
      t.standing = false;
      t.slow_since = -1.0;
      return;
    }
    // Where it stands: the mean of its positions, then an exponential mean (time constant
    // standing_anchor_time), so the slow drift of a seen-from-elsewhere centre is followed and a
    // step away from it is not.
    const double a = std::max(1.0 / (t.anchor_hits + 1), std::min(1.0, dt / params_.standing_anchor_time));
    t.anchor += a * (pos - t.anchor);
    ++t.anchor_hits;
    return;
  }
  if (speed >= params_.standing_speed_off) {
    t.slow_since = -1.0;
    return;
  }
  if (t.slow_since < 0.0) t.slow_since = stamp;
  if (stamp - t.slow_since >= params_.standing_time) {
    t.standing = true;
    t.anchor = pos;
    t.anchor_hits = 1;
    t.fast_updates = 0;
  }
}

TrackerResult ObstacleTracker::update(const float* ranges, int n, double angle_min,
                                      double angle_increment, const Pose2D& sensor_pose,
                                      double stamp, const GridView& static_map) {
  return updateFrom(ranges, n, angle_min, angle_increment, &sensor_pose, false, stamp, static_map);
}

TrackerResult ObstacleTracker::update(const float* ranges, int n, double angle_min,
                                      double angle_increment, const Pose2D* beam_poses,
                                      double stamp, const GridView& static_map) {
  return updateFrom(ranges, n, angle_min, angle_increment, beam_poses, true, stamp, static_map);
}

TrackerResult ObstacleTracker::updateFrom(const float* ranges, int n, double angle_min,
                                          double angle_increment, const Pose2D* poses, bool per_beam,
                                          double stamp, const GridView& static_map) {
  const auto t0 = std::chrono::steady_clock::now();
  TrackerResult out;
  auto finish = [&](TrackerStatus st, const std::string& why) {
    out.status = st;
    out.reason = why;
    for (const Track& t : tracks_) {
      if (t.confirmed) out.tracks.push_back(toObstacle(t, have_stamp_ ? last_stamp_ : stamp));
      else ++out.n_tentative;
    }
    out.compute_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    return out;
  };
  const std::string perr = params_.validate();
  if (!perr.empty()) return finish(TrackerStatus::kInvalidParams, "invalid parameters: " + perr);
  if (ranges == nullptr || n <= 0) return finish(TrackerStatus::kInvalidScan, "empty scan");
  if (!std::isfinite(angle_min) || !std::isfinite(angle_increment) || angle_increment == 0.0)
    return finish(TrackerStatus::kInvalidScan, "angle_min / angle_increment not finite or zero increment");
  if (poses == nullptr) return finish(TrackerStatus::kInvalidPose, "no sensor pose");
  if (!per_beam && !poses[0].finite()) return finish(TrackerStatus::kInvalidPose, "sensor pose is not finite");
  if (per_beam && std::none_of(poses, poses + n, [](const Pose2D& q) { return q.finite(); }))
    return finish(TrackerStatus::kInvalidPose, "no beam's sensor pose is finite");
  if (!std::isfinite(stamp)) return finish(TrackerStatus::kStaleStamp, "stamp is not finite");
  if (have_stamp_ && stamp <= last_stamp_)
    return finish(TrackerStatus::kStaleStamp, "stamp not after the previous scan");

  if (static_map.valid()) static_field_.update(static_map);
  else static_field_.update(GridView());  // no map: no filtering

  double dt_scan = 0.0;  // since the previous scan (0 for the first)
  if (have_stamp_) {
    dt_scan = stamp - last_stamp_;
    if (dt_scan > params_.max_dt) {  // too old to predict
      tracks_.clear();
      lost_.clear();
    }
    else predict(dt_scan);
  }
  last_stamp_ = stamp;
  have_stamp_ = true;

  extractClusters(ranges, n, angle_min, angle_increment, poses, per_beam, out);

  // Gated global-nearest-neighbour association (greedy on the Mahalanobis distance).
  std::vector<std::tuple<double, std::size_t, std::size_t>>& pairs = pair_scratch_;
  pairs.clear();
  for (std::size_t ti = 0; ti < tracks_.size(); ++ti) {
    const Track& t = tracks_[ti];
    for (std::size_t ci = 0; ci < clusters_.size(); ++ci) {
      const Eigen::Vector2d y = clusters_[ci].centre(t.radius) - t.x.head<2>();
      if (y.norm() > params_.gate_max_distance) continue;
      const Eigen::Matrix2d S = t.P.topLeftCorner<2, 2>() + clusters_[ci].R;
      const double d2 = y.dot(S.inverse() * y);
      if (d2 <= params_.gate_chi2) pairs.emplace_back(d2, ti, ci);
    }
  }
  std::sort(pairs.begin(), pairs.end());
  std::vector<char> t_used(tracks_.size(), 0), c_used(clusters_.size(), 0);
  for (const auto& pr : pairs) {
    const std::size_t ti = std::get<1>(pr), ci = std::get<2>(pr);
    if (t_used[ti] || c_used[ci]) continue;
    t_used[ti] = c_used[ci] = 1;
    Track& t = tracks_[ti];
    const Eigen::Matrix2d& R = clusters_[ci].R;
    const Eigen::Matrix2d S = t.P.topLeftCorner<2, 2>() + R;
    const Eigen::Matrix<double, 4, 2> K = t.P.leftCols<2>() * S.inverse();
    // Radius: running mean over the hits, so that the centre correction settles quickly.
    t.radius += (clusters_[ci].radius - t.radius) / static_cast<double>(t.hits + 1);
    const Eigen::Vector2d y = clusters_[ci].centre(t.radius) - t.x.head<2>();
    t.x += K * y;
    Eigen::Matrix<double, 2, 4> H = Eigen::Matrix<double, 2, 4>::Zero();
    H(0, 0) = H(1, 1) = 1.0;
    const Eigen::Matrix4d IKH = Eigen::Matrix4d::Identity() - K * H;
    t.P = IKH * t.P * IKH.transpose() + K * R * K.transpose();  // Joseph form
    ++t.hits;
    t.misses = 0;
    if (t.hits >= params_.birth_hits) t.confirmed = true;
    classify(t, stamp, dt_scan);
  }
  // A start: a person who stood long enough for the filter to be sure of where they are (small
  // position and velocity covariance) and then walks off leaves the Mahalanobis gate within a
  // few scans. Born again as a new track, they would lose their identity at every start (a
  // stop-and-go walker came toward the robot as five tracks in 15 s, none of them seen to come
  // far enough for the lane choice to move aside). A confirmed track that found no cluster this
  // scan takes the nearest unmatched one within rebirth_distance of its prediction: the filter
  // restarts from it as at a birth (the old velocity kept as a prior with the birth's sigma),
  // the id, age and standing state stay, and the speed test waits moving_min_age again (the
  // restarted velocity is a young track's, mostly noise for a bin whose centre jumped).
  const double sv0 = params_.initial_velocity_sigma;
  for (std::size_t ci = 0; params_.use_restart && ci < clusters_.size(); ++ci) {
    if (c_used[ci]) continue;
    std::size_t best_t = tracks_.size();
    double best_d = params_.rebirth_distance;
    for (std::size_t ti = 0; ti < tracks_.size(); ++ti) {
      const Track& t = tracks_[ti];
      if (t_used[ti] || !t.confirmed) continue;
      const double d = (clusters_[ci].centre(t.radius) - t.x.head<2>()).norm();
      if (d <= best_d) {
        best_d = d;
        best_t = ti;
      }
    }
    if (best_t == tracks_.size()) continue;
    t_used[best_t] = c_used[ci] = 1;
    Track& t = tracks_[best_t];
    t.radius += (clusters_[ci].radius - t.radius) / static_cast<double>(t.hits + 1);
    t.x.head<2>() = clusters_[ci].centre(t.radius);
    t.P = Eigen::Vector4d(0.0, 0.0, sv0 * sv0, sv0 * sv0).asDiagonal();
    t.P.topLeftCorner<2, 2>() = clusters_[ci].R;
    t.speed_trust_stamp = stamp;
    t.fast_updates = 0;
    ++t.hits;
    t.misses = 0;
    ++out.n_restarts;
    classify(t, stamp, dt_scan);
  }
  // Misses and deaths.
  std::size_t keep = 0;
  for (std::size_t ti = 0; ti < tracks_.size(); ++ti) {
    Track& t = tracks_[ti];
    if (!t_used[ti]) ++t.misses;
    const int limit = t.confirmed ? params_.death_misses : std::min(2, params_.death_misses);
    if (t.misses < limit) tracks_[keep++] = t;
    else if (t.confirmed && !t.standing && params_.use_standing_test && params_.rebirth_time > 0.0)
      lost_.push_back(Lost{t.x.head<2>(), t.x.tail<2>(), stamp, t.first_stamp, t.id, t.walked});
  }
  tracks_.resize(keep);
  lost_.erase(std::remove_if(lost_.begin(), lost_.end(),
                             [&](const Lost& l) { return stamp - l.stamp > params_.rebirth_time; }),
              lost_.end());
  // Births.
  const double sv = params_.initial_velocity_sigma;
  for (std::size_t ci = 0; ci < clusters_.size(); ++ci) {
    if (c_used[ci]) continue;
    Track t;
    const Eigen::Vector2d c = clusters_[ci].centre(clusters_[ci].radius);
    t.x << c.x(), c.y(), 0.0, 0.0;
    t.P = Eigen::Vector4d(0.0, 0.0, sv * sv, sv * sv).asDiagonal();
    t.P.topLeftCorner<2, 2>() = clusters_[ci].R;
    t.radius = clusters_[ci].radius;
    t.first_stamp = t.speed_trust_stamp = stamp;
    t.hits = 1;
    t.anchor = t.birth = c;  // born standing, where it is first seen
    t.anchor_hits = 1;
    t.confirmed = params_.birth_hits <= 1;
    // Re-birth: the nearest remembered moving track whose constant-velocity prediction is within
    // rebirth_distance gives the new track its id, its velocity, its age and its moving state.
    std::size_t li = lost_.size();
    double best = params_.rebirth_distance;
    for (std::size_t k = 0; k < lost_.size(); ++k) {
      const double d = (c - (lost_[k].p + lost_[k].v * (stamp - lost_[k].stamp))).norm();
      if (d <= best) {
        best = d;
        li = k;
      }
    }
    if (li < lost_.size()) {
      t.x.tail<2>() = lost_[li].v;
      t.first_stamp = t.speed_trust_stamp = lost_[li].first_stamp;
      t.id = lost_[li].id;  // the same object: the lane choice keeps what it saw of it
      t.walked = lost_[li].walked;
      t.standing = false;
      t.fast_updates = params_.moving_confirm_scans;
      lost_.erase(lost_.begin() + static_cast<std::ptrdiff_t>(li));
    } else {
      t.id = next_id_++;
    }
    tracks_.push_back(t);
  }
  return finish(TrackerStatus::kOk, "");
}

}  // namespace orchard_plugins
