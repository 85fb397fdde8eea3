// The independent safety layer: stop and slow-down zones on the raw scan, the largest safe
// fraction, turning and backing away, and the scans it refuses.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "orchard_plugins/safety_layer.h"

using namespace orchard_plugins;

namespace {
constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// Velocity follows the command at once and stops at once: the travel of a fraction s of v over
// the 1 s horizon is exactly s * v * 1 s, so the expected fractions are closed forms.
SafetyLayerParams instant() {
  SafetyLayerParams p;
  p.latency = 0.0;
  p.accel_v = 1e3;
  p.accel_w = 1e3;
  p.brake_decel = 1e3;
  p.sim_dt = 0.005;
  return p;
}

SafetyLayer layerWith(const SafetyLayerParams& p, std::vector<double> xs, std::vector<double> ys) {
  SafetyLayer l(p, Footprint());  // the default 0.60 x 0.50 m rectangle
  l.setPoints(xs, ys, 0.0);
  return l;
}
}  // namespace

TEST(SafetyLayerParams, DefaultsAndValidate) {
  SafetyLayerParams p;
  EXPECT_EQ(p.validate(), "");
  EXPECT_DOUBLE_EQ(p.stop_margin, 0.05);
  EXPECT_DOUBLE_EQ(p.slow_margin, 0.10);
  EXPECT_DOUBLE_EQ(p.horizon, 1.0);
  EXPECT_DOUBLE_EQ(p.scan_timeout, 0.5);
  p.stop_margin = -0.1;
  EXPECT_EQ(p.validate(), "stop_margin must be >= 0");
  p = SafetyLayerParams();
  p.slow_margin = 0.01;
  EXPECT_EQ(p.validate(), "slow_margin must be >= stop_margin");
  p = SafetyLayerParams();
  p.horizon = kNaN;
  EXPECT_EQ(p.validate(), "horizon must be finite");
  p = SafetyLayerParams();
  p.sim_dt = 2.0;
  EXPECT_EQ(p.validate(), "sim_dt must be in (0, horizon]");
  p.sim_dt = 0.0;
  EXPECT_THROW(SafetyLayer(p, Footprint()), std::invalid_argument);
}

TEST(SafetyLayer, NoScanStops) {
  SafetyLayer l;
  const SafetyResult r = l.filter(0.5, 0.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(r.state, SafetyState::Stop);
  EXPECT_EQ(r.reason, "no scan");
  EXPECT_EQ(r.v, 0.0);
  EXPECT_EQ(r.w, 0.0);
}

TEST(SafetyLayer, OpenFieldLetsTheCommandThrough) {
  SafetyLayer l;
  std::vector<double> ranges(360, kInf);
  EXPECT_EQ(l.setScan(ranges, -M_PI, 2 * M_PI / 360, 0.15, 12.0, {Pose2D()}, 1.0), "");
  const SafetyResult r = l.filter(0.5, 0.3, 0.5, 0.3, 1.1);
  EXPECT_EQ(r.state, SafetyState::Clear);
  EXPECT_EQ(r.reason, "");
  EXPECT_EQ(r.v, 0.5);
  EXPECT_EQ(r.w, 0.3);
  EXPECT_EQ(r.fraction, 1.0);
  EXPECT_FALSE(r.has_nearest);
}

TEST(SafetyLayer, ScanGeometryFromTheMount) {
  SafetyLayer l;
  std::vector<double> ranges(4, kInf);
  ranges[2] = 1.0;  // angle_min + 2 * pi/2 = 0 in the laser frame; the laser looks along +y
  EXPECT_EQ(l.setScan(ranges, -M_PI, M_PI / 2, 0.15, 12.0, {Pose2D(0.1, 0.0, M_PI / 2)}, 0.0), "");
  const SafetyResult r = l.filter(0.0, 0.0, 0.0, 0.0, 0.0);
  ASSERT_TRUE(r.has_nearest);
  EXPECT_NEAR(r.nearest_x, 0.1, 1e-12);
  EXPECT_NEAR(r.nearest_y, 1.0, 1e-12);
  EXPECT_NEAR(r.nearest_distance, 0.75, 1e-12);  // 1.0 - the half width 0.25
  EXPECT_EQ(l.pointCount(), 1u);
  // One mount per beam: beam 2 from a laser 0.5 m further forward.
  std::vector<Pose2D> mounts(4, Pose2D(0.1, 0.0, M_PI / 2));
  mounts[2] = Pose2D(0.6, 0.0, M_PI / 2);
  EXPECT_EQ(l.setScan(ranges, -M_PI, M_PI / 2, 0.15, 12.0, mounts, 0.0), "");
  EXPECT_NEAR(l.filter(0.0, 0.0, 0.0, 0.0, 0.0).nearest_distance, std::hypot(0.3, 0.75), 1e-12);
}

TEST(SafetyLayer, ReturnsOutsideTheLimitsAreNoReturnsMinusInfIsAtRangeMin) {
  SafetyLayer l;
  std::vector<double> ranges{0.1, 13.0, kInf, -kInf};  // beams at 0, pi/2, pi, 3pi/2
  EXPECT_EQ(l.setScan(ranges, 0.0, M_PI / 2, 0.15, 12.0, {Pose2D()}, 0.0), "");
  EXPECT_EQ(l.pointCount(), 1u);
  const SafetyResult r = l.filter(0.0, 0.0, 0.0, 0.0, 0.0);
  EXPECT_NEAR(r.nearest_y, -0.15, 1e-12);
  EXPECT_NEAR(r.nearest_distance, -0.10, 1e-12);  // inside the footprint: negative
}

TEST(SafetyLayer, MalformedScansStopWithTheReason) {
  SafetyLayer l;
  const std::vector<double> good(360, 5.0);
  const double inc = 2 * M_PI / 360;
  EXPECT_EQ(l.setScan({}, 0.0, inc, 0.15, 12.0, {Pose2D()}, 0.0), "scan invalid: no beams");
  EXPECT_EQ(l.filter(0.1, 0.0, 0.0, 0.0, 0.0).reason, "scan invalid: no beams");
  EXPECT_EQ(l.setScan(good, 0.0, 0.0, 0.15, 12.0, {Pose2D()}, 0.0),
            "scan invalid: angle_min and angle_increment must be finite, angle_increment != 0");
  EXPECT_EQ(l.setScan(good, 0.0, 0.1, 0.15, 12.0, {Pose2D()}, 0.0), "scan invalid: the beams span more than one turn");
  EXPECT_EQ(l.setScan(good, 0.0, inc, 12.0, 12.0, {Pose2D()}, 0.0),
            "scan invalid: range_min and range_max must be finite with 0 <= range_min < range_max");
  EXPECT_EQ(l.setScan(good, 0.0, inc, 0.15, 12.0, {Pose2D(), Pose2D()}, 0.0),
            "scan invalid: one laser mount, or one per beam");
  EXPECT_EQ(l.setScan(good, 0.0, inc, 0.15, 12.0, {Pose2D(kNaN, 0, 0)}, 0.0), "scan invalid: laser mount not finite");
  EXPECT_EQ(l.setScan(good, 0.0, inc, 0.15, 12.0, {Pose2D()}, kNaN), "scan invalid: stamp not finite");
  std::vector<double> nan(360, kNaN);
  EXPECT_EQ(l.setScan(nan, 0.0, inc, 0.15, 12.0, {Pose2D()}, 0.0), "scan invalid: 360 of 360 beams NaN");
  SafetyResult r = l.filter(0.3, 0.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(r.state, SafetyState::Stop);
  EXPECT_EQ(r.v, 0.0);
  EXPECT_EQ(r.reason, "scan invalid: 360 of 360 beams NaN");
  // 90 of 360 NaN is the default limit (0.25): still usable, the NaN beams ignored.
  for (int i = 90; i < 360; ++i) nan[i] = 5.0;
  EXPECT_EQ(l.setScan(nan, 0.0, inc, 0.15, 12.0, {Pose2D()}, 0.0), "");
  EXPECT_EQ(l.pointCount(), 270u);
  nan[90] = kNaN;
  EXPECT_EQ(l.setScan(nan, 0.0, inc, 0.15, 12.0, {Pose2D()}, 0.0), "scan invalid: 91 of 360 beams NaN");
  // A good scan after a bad one is used again; a bad one forgets the good one.
  EXPECT_EQ(l.setScan(good, 0.0, inc, 0.15, 12.0, {Pose2D()}, 0.0), "");
  EXPECT_EQ(l.filter(0.3, 0.0, 0.0, 0.0, 0.0).state, SafetyState::Clear);
  l.setScan({}, 0.0, inc, 0.15, 12.0, {Pose2D()}, 0.0);
  EXPECT_EQ(l.filter(0.3, 0.0, 0.0, 0.0, 0.0).state, SafetyState::Stop);
}

TEST(SafetyLayer, StaleScanStops) {
  SafetyLayer l = layerWith(SafetyLayerParams(), {5.0}, {0.0});
  EXPECT_EQ(l.filter(0.3, 0.0, 0.0, 0.0, 0.4).state, SafetyState::Clear);
  const SafetyResult r = l.filter(0.3, 0.0, 0.0, 0.0, 0.6);
  EXPECT_EQ(r.state, SafetyState::Stop);
  EXPECT_EQ(r.v, 0.0);
  EXPECT_EQ(r.reason, "scan stale: 0.600 s old (scan_timeout 0.500 s)");
  EXPECT_EQ(l.filter(0.3, 0.0, 0.0, 0.0, -0.6).state, SafetyState::Stop);  // a stamp from the future
  l.clearScan();
  EXPECT_EQ(l.filter(0.3, 0.0, 0.0, 0.0, 0.1).reason, "no scan");
}

TEST(SafetyLayer, NonFiniteCommandOrVelocityStops) {
  SafetyLayer l = layerWith(SafetyLayerParams(), {5.0}, {0.0});
  EXPECT_EQ(l.filter(kNaN, 0.0, 0.0, 0.0, 0.0).reason, "command not finite");
  EXPECT_EQ(l.filter(0.1, kInf, 0.0, 0.0, 0.0).reason, "command not finite");
  EXPECT_EQ(l.filter(0.1, 0.0, kNaN, 0.0, 0.0).reason, "current velocity not finite");
  EXPECT_EQ(l.filter(0.1, 0.0, 0.0, 0.0, kNaN).reason, "time not finite");
}

TEST(SafetyLayer, CutsToTheLargestSafeFraction) {
  SafetyLayerParams p = instant();
  p.slow_margin = p.stop_margin;  // no slow-down zone: the stop zone alone
  // A point 0.30 m ahead of the front (x = 0.3): 0.25 m of travel keeps 0.05 m; 0.5 m/s for
  // 1 s would travel 0.5 m, so the largest safe fraction is 0.5.
  SafetyLayer l = layerWith(p, {0.6}, {0.0});
  SafetyResult r = l.filter(0.5, 0.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(r.state, SafetyState::Slow);
  EXPECT_EQ(r.reason, "stop zone");
  EXPECT_NEAR(r.fraction, 0.5, 1.0 / 1024);
  EXPECT_LE(r.fraction, 0.5 + 1e-9);
  EXPECT_DOUBLE_EQ(r.v, r.fraction * 0.5);
  EXPECT_GE(r.min_clearance, 0.05 - 1e-9);
  EXPECT_NEAR(r.min_clearance, 0.05, 0.5 / 1024 + 1e-9);
  EXPECT_NEAR(r.nearest_distance, 0.3, 1e-12);
  // The same point behind: forward is clear, backward is cut the same.
  SafetyLayer b = layerWith(p, {-0.6}, {0.0});
  EXPECT_EQ(b.filter(0.5, 0.0, 0.0, 0.0, 0.0).state, SafetyState::Clear);
  EXPECT_NEAR(b.filter(-0.5, 0.0, 0.0, 0.0, 0.0).fraction, 0.5, 1.0 / 1024);
  // At the stop line already: nothing forward.
  SafetyLayer z = layerWith(p, {0.35}, {0.0});
  r = z.filter(0.5, 0.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(r.state, SafetyState::Stop);
  EXPECT_EQ(r.reason, "stop zone");
  EXPECT_EQ(r.v, 0.0);
  EXPECT_EQ(r.fraction, 0.0);
}

TEST(SafetyLayer, SlowZoneScalesLinearly) {
  // A point 0.175 m beside where the footprint's side will pass (the middle of a slow zone
  // [0.05, 0.30]): scale 0.3 + 0.7 * 0.5 = 0.65, and that command keeps the stop zone.
  SafetyLayerParams p = instant();
  p.slow_margin = 0.30;
  SafetyLayer l = layerWith(p, {0.5}, {0.425});
  const SafetyResult r = l.filter(0.5, 0.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(r.state, SafetyState::Slow);
  EXPECT_EQ(r.reason, "slow zone");
  EXPECT_NEAR(r.fraction, 0.65, 1e-9);
  EXPECT_NEAR(r.v, 0.325, 1e-9);
  EXPECT_NEAR(r.min_clearance, 0.175, 1e-9);
  // Beyond the slow margin: untouched.
  SafetyLayer far = layerWith(p, {0.5}, {0.56});
  EXPECT_EQ(far.filter(0.5, 0.0, 0.0, 0.0, 0.0).state, SafetyState::Clear);
}

TEST(SafetyLayer, BacksAwayFromAPointInsideTheStopZone) {
  // 0.02 m in front of the bumper: forward is refused, backing away and standing are not.
  SafetyLayer l = layerWith(SafetyLayerParams(), {0.32}, {0.0});
  SafetyResult r = l.filter(0.3, 0.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(r.state, SafetyState::Stop);
  EXPECT_EQ(r.v, 0.0);
  r = l.filter(-0.2, 0.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(r.state, SafetyState::Clear);
  EXPECT_EQ(r.v, -0.2);
  EXPECT_EQ(l.filter(0.0, 0.0, 0.0, 0.0, 0.0).state, SafetyState::Clear);
  // Beside the robot, 0.03 m from its side: straight back or forward keeps that distance.
  SafetyLayer s = layerWith(SafetyLayerParams(), {0.0}, {0.28});
  EXPECT_EQ(s.filter(-0.2, 0.0, 0.0, 0.0, 0.0).v, -0.2);
  EXPECT_EQ(s.filter(0.2, 0.0, 0.0, 0.0, 0.0).v, 0.2);
  // Turning toward it is refused (the side swings into it).
  EXPECT_EQ(s.filter(0.0, 0.5, 0.0, 0.0, 0.0).state, SafetyState::Stop);
  EXPECT_EQ(s.filter(0.0, -0.5, 0.0, 0.0, 0.0).state, SafetyState::Stop);
}

TEST(SafetyLayer, TurnsAwayFromAPointInsideTheStopZone) {
  // 0.03 m ahead of the bumper, left of the centre: turning left moves the bumper away first.
  SafetyLayer l = layerWith(SafetyLayerParams(), {0.33}, {0.1});
  const SafetyResult left = l.filter(0.0, 0.5, 0.0, 0.0, 0.0);
  EXPECT_NE(left.state, SafetyState::Stop);
  EXPECT_GT(left.w, 0.0);
  EXPECT_EQ(l.filter(0.0, -0.5, 0.0, 0.0, 0.0).state, SafetyState::Stop);
}

TEST(SafetyLayer, TurnsInPlaceNextToAPoint) {
  // 0.20 m beside the robot: beyond the corners' reach (0.39 m) plus the stop margin, so a turn
  // in place either way is let through (slowed: the corner passes 0.06 m from it).
  SafetyLayer l = layerWith(SafetyLayerParams(), {0.0}, {0.45});
  for (double w : {0.5, -0.5}) {
    const SafetyResult r = l.filter(0.0, w, 0.0, 0.0, 0.0);
    EXPECT_NE(r.state, SafetyState::Stop) << w;
    EXPECT_EQ(r.v, 0.0);
    EXPECT_GT(r.w * w, 0.0) << w;
    EXPECT_GE(r.min_clearance, 0.05);
  }
}

TEST(SafetyLayer, CannotStopInTimeStopsWithTheReason) {
  // At 0.5 m/s, 0.10 m from the bumper: 0.05 m during the latency, 0.125 m braking at 1 m/s^2.
  SafetyLayer l = layerWith(SafetyLayerParams(), {0.4}, {0.0});
  const SafetyResult r = l.filter(0.5, 0.0, 0.5, 0.0, 0.0);
  EXPECT_EQ(r.state, SafetyState::Stop);
  EXPECT_EQ(r.v, 0.0);
  EXPECT_EQ(r.reason, "stop zone: cannot stop before the stop margin");
}

TEST(SafetyLayer, TheScansAgeIsDrivenAtTheCurrentSpeed) {
  // 0.25 m of room; 0.3 s old scan at 0.5 m/s already used 0.15 m of it. (The first 5 ms
  // sample slows from 0.5 m/s to the cut speed on the mean: up to 1 mm more travel.)
  SafetyLayerParams p = instant();
  p.slow_margin = p.stop_margin;
  SafetyLayer l = layerWith(p, {0.6}, {0.0});
  EXPECT_NEAR(l.filter(0.5, 0.0, 0.5, 0.0, 0.0).fraction, 0.5, 0.003);
  EXPECT_NEAR(l.filter(0.5, 0.0, 0.5, 0.0, 0.3).fraction, 0.2, 0.003);
}

TEST(SafetyLayer, AnAlleyIsDrivenUnchanged) {
  // Trunks of 0.15 m on both rows 1 m from the alley's centre (the robot's side 0.675 m away).
  std::vector<double> xs, ys;
  for (int i = -5; i <= 5; ++i)
    for (double side : {-1.0, 1.0}) {
      xs.push_back(2.0 * i);
      ys.push_back(side * 0.925);
    }
  SafetyLayer l = layerWith(SafetyLayerParams(), xs, ys);
  for (double w : {0.0, 0.1, -0.1}) {
    const SafetyResult r = l.filter(0.5, w, 0.5, 0.0, 0.2);
    EXPECT_EQ(r.state, SafetyState::Clear) << w;
    EXPECT_EQ(r.v, 0.5);
    EXPECT_EQ(r.w, w);
  }
}

TEST(SafetyLayer, CircularFootprint) {
  Footprint f;
  f.radius = 0.3;
  f.build();
  SafetyLayer l(SafetyLayerParams(), f);
  l.setPoints({0.4}, {0.0}, 0.0);
  const SafetyResult r = l.filter(0.0, 1.0, 0.0, 0.0, 0.0);
  EXPECT_NEAR(r.nearest_distance, 0.1, 1e-12);
  EXPECT_EQ(r.state, SafetyState::Clear);  // a circle turning in place comes no closer
  EXPECT_EQ(r.w, 1.0);
}

TEST(SafetyLayer, NeverLetsThroughACommandThatBreaksTheStopZone) {
  // Random points and commands: the sent command, asked again, is let through unchanged (it
  // keeps the stop zone by the layer's own test) and its rollout keeps min(stop margin, the
  // nearest point's distance).
  SafetyLayerParams p;
  p.slow_margin = p.stop_margin;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.5, 1.5), cv(-0.5, 0.5), cw(-1.0, 1.0);
  int cut = 0;
  for (int trial = 0; trial < 200; ++trial) {
    std::vector<double> xs, ys;
    for (int i = 0; i < 6; ++i) {
      xs.push_back(u(rng));
      ys.push_back(u(rng));
    }
    SafetyLayer l = layerWith(p, xs, ys);
    const double v0 = cv(rng) * 0.2, w0 = cw(rng) * 0.2;
    const SafetyResult r = l.filter(cv(rng), cw(rng), v0, w0, 0.0);
    if (r.fraction < 1.0) ++cut;
    if (r.state == SafetyState::Stop && r.reason.find("cannot stop") != std::string::npos) continue;
    const SafetyResult again = l.filter(r.v, r.w, v0, w0, 0.0);
    EXPECT_EQ(again.state, SafetyState::Clear) << trial;
    EXPECT_GE(r.min_clearance, std::min(p.stop_margin, r.nearest_distance) - 1e-6) << trial;
  }
  EXPECT_GT(cut, 20);  // the check is not vacuous
}

TEST(SafetyLayer, InvalidateStopsWithTheCallersReason) {
  SafetyLayer l = layerWith(SafetyLayerParams(), {5.0}, {0.0});
  l.invalidate("no laser pose in the base frame");
  const SafetyResult r = l.filter(0.3, 0.0, 0.0, 0.0, 0.0);
  EXPECT_EQ(r.state, SafetyState::Stop);
  EXPECT_EQ(r.reason, "no laser pose in the base frame");
  EXPECT_EQ(l.pointCount(), 0u);
}
