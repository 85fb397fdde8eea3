// The independent safety layer: see safety_layer.h.
#include "orchard_plugins/safety_layer.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace orchard_plugins {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kTwoPi = 6.283185307179586;
// Distances equal within this are "not closer" (a parallel pass, a point moving with nothing).
constexpr double kTie = 1e-9;
// A rollout never takes more poses than this (a huge current speed brakes for long).
constexpr std::size_t kMaxPoses = 200000;

bool finite(double v) { return std::isfinite(v); }

// v moved toward target by at most up (speeding up) or down (slowing down / reversing).
double approach(double v, double target, double up, double down) {
  if (v == target) return v;
  const bool slowing = (v > 0.0 && target < v) || (v < 0.0 && target > v);
  const double step = slowing ? down : up;
  if (std::fabs(target - v) <= step) return target;
  return v + (target > v ? step : -step);
}

double segmentDistance(double px, double py, double ax, double ay, double bx, double by) {
  const double ex = bx - ax, ey = by - ay;
  const double l2 = ex * ex + ey * ey;
  double t = l2 > 0.0 ? ((px - ax) * ex + (py - ay) * ey) / l2 : 0.0;
  t = std::min(1.0, std::max(0.0, t));
  return std::hypot(px - (ax + t * ex), py - (ay + t * ey));
}

}  // namespace

const char* safetyStateName(SafetyState s) {
  switch (s) {
    case SafetyState::Clear: return "clear";
    case SafetyState::Slow: return "slow";
    default: return "stop";
  }
}

std::string SafetyLayerParams::validate() const {
  const std::pair<const char*, double> values[] = {
      {"stop_margin", stop_margin}, {"slow_margin", slow_margin}, {"slow_min_scale", slow_min_scale},
      {"horizon", horizon}, {"latency", latency}, {"accel_v", accel_v}, {"accel_w", accel_w},
      {"brake_decel", brake_decel}, {"sim_dt", sim_dt}, {"scan_timeout", scan_timeout},
      {"max_invalid_fraction", max_invalid_fraction}};
  for (const auto& nv : values)
    if (!finite(nv.second)) return std::string(nv.first) + " must be finite";
  if (stop_margin < 0.0) return "stop_margin must be >= 0";
  if (slow_margin < stop_margin) return "slow_margin must be >= stop_margin";
  if (slow_min_scale < 0.0 || slow_min_scale > 1.0) return "slow_min_scale must be in [0, 1]";
  if (horizon <= 0.0) return "horizon must be > 0";
  if (latency < 0.0) return "latency must be >= 0";
  if (accel_v <= 0.0 || accel_w <= 0.0 || brake_decel <= 0.0) return "accel_v, accel_w and brake_decel must be > 0";
  if (sim_dt <= 0.0 || sim_dt > horizon) return "sim_dt must be in (0, horizon]";
  if (scan_timeout <= 0.0) return "scan_timeout must be > 0";
  if (max_invalid_fraction < 0.0 || max_invalid_fraction > 1.0) return "max_invalid_fraction must be in [0, 1]";
  if (bisection_steps < 1 || bisection_steps > 30) return "bisection_steps must be in [1, 30]";
  return {};
}

SafetyLayer::SafetyLayer(const SafetyLayerParams& params, const Footprint& footprint)
    : params_(params), footprint_(footprint) {
  std::string err = params_.validate();
  if (!err.empty()) throw std::invalid_argument("safety layer: " + err);
  err = footprint_.validate();
  if (!err.empty()) throw std::invalid_argument("safety layer footprint: " + err);
  footprint_.build();
}

double SafetyLayer::signedDistance(double lx, double ly) const {
  const Footprint& f = footprint_;
  if (f.circular) return std::hypot(lx, ly) - f.circle_radius;
  if (f.centred_box) {
    const double ex = std::fabs(lx) - f.half_x, ey = std::fabs(ly) - f.half_y;
    if (ex <= 0.0 && ey <= 0.0) return std::max(ex, ey);
    return std::hypot(std::max(ex, 0.0), std::max(ey, 0.0));
  }
  const double out = f.localDistance(lx, ly);
  if (out > 0.0) return out;
  double d = kInf;
  const auto& v = f.vertices;
  for (std::size_t i = 0, n = v.size(); i < n; ++i) {
    const auto& a = v[i];
    const auto& b = v[(i + 1) % n];
    d = std::min(d, segmentDistance(lx, ly, a.first, a.second, b.first, b.second));
  }
  return -d;
}

void SafetyLayer::clearScan() {
  px_.clear();
  py_.clear();
  d0_.clear();
  has_scan_ = false;
  scan_error_ = "no scan";
}

void SafetyLayer::invalidate(const std::string& why) {
  clearScan();
  scan_error_ = why.empty() ? "no scan" : why;
}

void SafetyLayer::setPoints(const std::vector<double>& xs, const std::vector<double>& ys, double stamp) {
  clearScan();
  if (xs.size() != ys.size() || !finite(stamp)) {
    scan_error_ = "scan invalid: points need as many x as y and a finite stamp";
    return;
  }
  for (std::size_t i = 0; i < xs.size(); ++i) {
    if (!finite(xs[i]) || !finite(ys[i])) continue;
    px_.push_back(xs[i]);
    py_.push_back(ys[i]);
    d0_.push_back(signedDistance(xs[i], ys[i]));
  }
  stamp_ = stamp;
  has_scan_ = true;
  scan_error_.clear();
}

std::string SafetyLayer::setScan(const std::vector<double>& ranges, double angle_min, double angle_increment,
                                 double range_min, double range_max, const std::vector<Pose2D>& mounts,
                                 double stamp) {
  clearScan();
  const std::size_t n = ranges.size();
  std::string err;
  if (n == 0) {
    err = "scan invalid: no beams";
  } else if (!finite(angle_min) || !finite(angle_increment) || angle_increment == 0.0) {
    err = "scan invalid: angle_min and angle_increment must be finite, angle_increment != 0";
  } else if (std::fabs(angle_increment) * static_cast<double>(n - 1) > kTwoPi * (1.0 + 1e-6)) {
    err = "scan invalid: the beams span more than one turn";
  } else if (!finite(range_min) || !finite(range_max) || range_min < 0.0 || range_min >= range_max) {
    err = "scan invalid: range_min and range_max must be finite with 0 <= range_min < range_max";
  } else if (mounts.size() != 1 && mounts.size() != n) {
    err = "scan invalid: one laser mount, or one per beam";
  } else if (!finite(stamp)) {
    err = "scan invalid: stamp not finite";
  } else {
    for (const auto& m : mounts)
      if (!m.finite()) {
        err = "scan invalid: laser mount not finite";
        break;
      }
  }
  if (err.empty()) {
    std::size_t nan = 0;
    for (double r : ranges) nan += std::isnan(r) ? 1 : 0;
    if (static_cast<double>(nan) > params_.max_invalid_fraction * static_cast<double>(n)) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "scan invalid: %zu of %zu beams NaN", nan, n);
      err = buf;
    }
  }
  if (!err.empty()) {
    scan_error_ = err;
    return err;
  }
  for (std::size_t i = 0; i < n; ++i) {
    double r = ranges[i];
    if (std::isnan(r)) continue;
    if (r == -kInf) r = range_min;  // REP 117: closer than the sensor can measure
    if (!finite(r) || r < range_min || r > range_max) continue;
    const Pose2D& m = mounts.size() == 1 ? mounts[0] : mounts[i];
    const double a = m.yaw + angle_min + static_cast<double>(i) * angle_increment;
    const double x = m.x + r * std::cos(a), y = m.y + r * std::sin(a);
    px_.push_back(x);
    py_.push_back(y);
    d0_.push_back(signedDistance(x, y));
  }
  stamp_ = stamp;
  has_scan_ = true;
  scan_error_.clear();
  return {};
}

SafetyLayer::Rollout SafetyLayer::rollout(double v, double w, double v0, double w0, double age) const {
  const SafetyLayerParams& p = params_;
  Rollout r;
  double x = 0.0, y = 0.0, th = 0.0, cv = v0, cw = w0, t = 0.0;
  auto push = [&]() {
    r.x.push_back(x);
    r.y.push_back(y);
    r.c.push_back(std::cos(th));
    r.s.push_back(std::sin(th));
  };
  // One step of dt with the twist going from (cv, cw) to (nv, nw): exact arc of the mean twist.
  auto step = [&](double dt, double nv, double nw) {
    const double mv = 0.5 * (cv + nv), mw = 0.5 * (cw + nw);
    if (std::fabs(mw) < 1e-9) {
      x += mv * std::cos(th) * dt;
      y += mv * std::sin(th) * dt;
    } else {
      const double th1 = th + mw * dt;
      x += mv / mw * (std::sin(th1) - std::sin(th));
      y -= mv / mw * (std::cos(th1) - std::cos(th));
    }
    th += mw * dt;
    r.length += std::fabs(mv) * dt;
    cv = nv;
    cw = nw;
    t += dt;
    push();
  };
  push();
  const bool stop = v == 0.0 && w == 0.0;
  const double t_keep = age + p.latency;                       // the current twist goes on
  const double t_cmd = age + std::max(p.horizon, p.latency);   // then toward the command
  while (t < t_keep - 1e-12 && r.x.size() < kMaxPoses) step(std::min(p.sim_dt, t_keep - t), cv, cw);
  while (t < t_cmd - 1e-12 && r.x.size() < kMaxPoses) {
    const double dt = std::min(p.sim_dt, t_cmd - t);
    const double nv = approach(cv, v, p.accel_v * dt, (stop ? p.brake_decel : p.accel_v) * dt);
    const double nw = approach(cw, w, p.accel_w * dt, p.accel_w * dt);
    step(dt, nv, nw);
  }
  while ((cv != 0.0 || cw != 0.0) && r.x.size() < kMaxPoses) {  // then a stop
    const double dt = p.sim_dt;
    step(dt, approach(cv, 0.0, 0.0, p.brake_decel * dt), approach(cw, 0.0, 0.0, p.accel_w * dt));
  }
  return r;
}

void SafetyLayer::check(const Rollout& r, bool& safe, double& least, double& approach_d) const {
  safe = true;
  least = kInf;
  approach_d = kInf;
  const Footprint& f = footprint_;
  const double body = f.circular ? f.circle_radius : f.circumradius;
  // No point farther than this from base_link can come within slow_margin of the footprint.
  const double reach = body + std::max(params_.slow_margin, 0.0) + r.length + 1e-6;
  const double stop = params_.stop_margin;
  for (std::size_t j = 0; j < px_.size(); ++j) {
    const double X = px_[j], Y = py_[j];
    if (std::hypot(X, Y) > reach) continue;
    const double thr = std::min(stop, d0_[j]) - kTie;
    for (std::size_t k = 1; k < r.x.size(); ++k) {
      const double dx = X - r.x[k], dy = Y - r.y[k];
      const double d = signedDistance(r.c[k] * dx + r.s[k] * dy, -r.s[k] * dx + r.c[k] * dy);
      least = std::min(least, d);
      if (d < thr) safe = false;
      if (d < d0_[j] - kTie) approach_d = std::min(approach_d, d);
    }
  }
}

SafetyResult SafetyLayer::filter(double v, double w, double v0, double w0, double now) const {
  const SafetyLayerParams& p = params_;
  SafetyResult res;
  res.min_clearance = kInf;
  auto stopWith = [&](const std::string& why) {
    res.v = res.w = res.fraction = 0.0;
    res.state = SafetyState::Stop;
    res.reason = why;
    return res;
  };
  if (!finite(v) || !finite(w)) return stopWith("command not finite");
  if (!finite(v0) || !finite(w0)) return stopWith("current velocity not finite");
  if (!has_scan_) return stopWith(scan_error_.empty() ? "no scan" : scan_error_);
  if (!finite(now)) return stopWith("time not finite");
  double age = now - stamp_;
  if (age > p.scan_timeout || age < -p.scan_timeout) {
    char buf[96];
    std::snprintf(buf, sizeof buf, "scan stale: %.3f s old (scan_timeout %.3f s)", age, p.scan_timeout);
    return stopWith(buf);
  }
  age = std::max(age, 0.0);
  for (std::size_t j = 0; j < d0_.size(); ++j)
    if (!res.has_nearest || d0_[j] < res.nearest_distance) {
      res.has_nearest = true;
      res.nearest_x = px_[j];
      res.nearest_y = py_[j];
      res.nearest_distance = d0_[j];
    }

  bool safe = false;
  double least = kInf, approach_d = kInf;
  check(rollout(v, w, v0, w0, age), safe, least, approach_d);
  double scale = 1.0;
  const double span = p.slow_margin - p.stop_margin;  // 0: no slow-down zone
  if (span > 0.0 && approach_d < p.slow_margin && (v != 0.0 || w != 0.0)) {
    const double u = std::min(1.0, std::max(0.0, (approach_d - p.stop_margin) / span));
    scale = p.slow_min_scale + (1.0 - p.slow_min_scale) * u;
  }
  if (safe && scale >= 1.0) {
    res.v = v;
    res.w = w;
    res.fraction = 1.0;
    res.state = SafetyState::Clear;
    res.min_clearance = least;
    return res;
  }
  double hi = safe ? 1.0 : scale;  // the fraction to try first
  if (scale < 1.0) {
    double l2 = kInf, a2 = kInf;
    bool s2 = false;
    check(rollout(scale * v, scale * w, v0, w0, age), s2, l2, a2);
    if (s2 && scale > 0.0) {
      res.v = scale * v;
      res.w = scale * w;
      res.fraction = scale;
      res.state = SafetyState::Slow;
      res.reason = "slow zone";
      res.min_clearance = l2;
      return res;
    }
    hi = scale;
  }
  // The largest safe fraction in [0, hi): bisection keeping lo safe and hi unsafe.
  bool s0 = false;
  double l0 = kInf, a0 = kInf;
  check(rollout(0.0, 0.0, v0, w0, age), s0, l0, a0);
  if (!s0) {
    stopWith("stop zone: cannot stop before the stop margin");
    res.min_clearance = l0;
    return res;
  }
  double lo = 0.0, l_lo = l0;
  for (int i = 0; i < p.bisection_steps; ++i) {
    const double mid = 0.5 * (lo + hi);
    bool sm = false;
    double lm = kInf, am = kInf;
    check(rollout(mid * v, mid * w, v0, w0, age), sm, lm, am);
    if (sm) {
      lo = mid;
      l_lo = lm;
    } else {
      hi = mid;
    }
  }
  if (lo <= 0.0) {
    stopWith(v == 0.0 && w == 0.0 ? "" : "stop zone");
    if (v == 0.0 && w == 0.0) res.state = SafetyState::Clear;  // a stop asked and safe
    res.min_clearance = l_lo;
    return res;
  }
  res.v = lo * v;
  res.w = lo * w;
  res.fraction = lo;
  res.state = SafetyState::Slow;
  res.reason = "stop zone";
  res.min_clearance = l_lo;
  return res;
}

}  // namespace orchard_plugins
