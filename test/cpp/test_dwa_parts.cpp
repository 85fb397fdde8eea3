// The parts of the DWA's cycle on their own (include/orchard_plugins/dwa/): threat hysteresis,
// the latched stop, rotate in place, the trajectory generator, the scored sampler and the window
// expansion. The planner as a whole is tested in test_improved_dwa.cpp.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "dwa_test_scene.h"
#include "orchard_plugins/distance_field.h"
#include "orchard_plugins/dwa/latched_stop.h"
#include "orchard_plugins/dwa/rotate_in_place.h"
#include "orchard_plugins/dwa/scored_sampler.h"
#include "orchard_plugins/dwa/threat.h"
#include "orchard_plugins/dwa/trajectory_generator.h"
#include "orchard_plugins/dwa/window_expansion.h"
#include "orchard_plugins/kinematics.h"

using namespace orchard_plugins;

namespace {
TrajPose tp(double x, double y, double yaw) { return toTrajPose(Pose2D(x, y, yaw)); }

Footprint rectangle(const DWAParams& p) {
  Footprint f;
  f.length = p.footprint_length;
  f.width = p.footprint_width;
  f.padding = p.footprint_padding;
  f.circle_spacing = p.footprint_circle_spacing;
  f.build();
  return f;
}

using Scene = test_support::CriticScene;
}  // namespace

// ------------------------------------------------------------------------------------------
TEST(ThreatHysteresis, RaisesAtOnceAndLowersOneStepPerHoldTime) {
  DWAParams p;  // warn on 0.25 / off 0.15, stop on 0.6 / off 0.4, hold 0.5 s, period 0.1 s
  ThreatHysteresis h;
  EXPECT_EQ(h.update(0.2, p), ThreatLevel::kNone);   // below warn_on
  EXPECT_EQ(h.update(0.7, p), ThreatLevel::kStop);   // straight to stop
  EXPECT_TRUE(h.raised());
  EXPECT_EQ(h.update(0.45, p), ThreatLevel::kStop);  // above stop_off: held
  // T = 0: lowered only after the hold time (5 periods), and one level at a time.
  int cycles = 0;
  while (h.update(0.0, p) == ThreatLevel::kStop) ++cycles;
  EXPECT_EQ(cycles, 3);  // 0.2 s already held above, 0.5 s in all
  EXPECT_EQ(h.level(), ThreatLevel::kWarn);
  cycles = 0;
  while (h.update(0.0, p) == ThreatLevel::kWarn) ++cycles;
  EXPECT_EQ(cycles, 4);
  EXPECT_EQ(h.level(), ThreatLevel::kNone);
  h.update(0.3, p);
  EXPECT_EQ(h.level(), ThreatLevel::kWarn);
  h.reset();
  EXPECT_EQ(h.level(), ThreatLevel::kNone);
  EXPECT_FALSE(h.raised());
}

TEST(ThreatHysteresis, WarnHoldsBetweenOffAndOn) {
  DWAParams p;
  ThreatHysteresis h;
  EXPECT_EQ(h.update(0.3, p), ThreatLevel::kWarn);
  for (int k = 0; k < 20; ++k) ASSERT_EQ(h.update(0.2, p), ThreatLevel::kWarn) << k;  // 0.15 < T < 0.25
}

TEST(LateralThreat, FreeFunctionsMatchTheStopGeometry) {
  DWAParams p;
  const Footprint fp = rectangle(p);
  // A crosser 1.0 m ahead, 1.2 m to the left, walking right at 0.2 m/s: T = 0.2 / (1.2 - 0.45).
  const Obstacle crosser(1.0, 1.2, 0.0, -0.2, 0.2);
  EXPECT_NEAR(lateralThreat(Pose2D(0, 0, 0), 0.3, crosser, fp, p), 0.2 / 0.75, 1e-12);
  // The same track held standing by the tracker (a bin whose centre wanders): no threat.
  Obstacle held = crosser;
  held.standing = true;
  EXPECT_EQ(lateralThreat(Pose2D(0, 0, 0), 0.3, held, fp, p), 0.0);
  double T = 0.0;
  int idx = -1;
  strongestThreat(Pose2D(0, 0, 0), 0.3, {Obstacle(3.0, 3.0, 0, 0, 0.2), crosser}, fp, p, T, idx);
  EXPECT_EQ(idx, 1);
  EXPECT_NEAR(T, 0.2 / 0.75, 1e-12);
  EXPECT_TRUE(isMovingTrack(crosser, p.moving_speed_min));
  EXPECT_FALSE(isMovingTrack(Obstacle(1.0, 1.2, 0.0, -0.05, 0.2), p.moving_speed_min));
  // Standing still, a crosser walking through the robot's position hits it: stopping here is
  // not safe; one 3 m to the side walking away never comes near.
  const Obstacle through(0.0, 1.2, 0.0, -0.3, 0.2);
  EXPECT_FALSE(stopIsSafe(Pose2D(0, 0, 0), 0.0, through, fp, p));
  EXPECT_TRUE(stopIsSafe(Pose2D(0, 0, 0), 0.0, Obstacle(1.0, 3.0, 0.0, 0.2, 0.2), fp, p));
  EXPECT_FALSE(stopClearOfMovingTracks(Pose2D(0, 0, 0), 0.0, {through}, fp, p, false));
  // A standing object does not count as a moving track.
  EXPECT_TRUE(stopClearOfMovingTracks(Pose2D(0, 0, 0), 0.0, {Obstacle(0.0, 0.5, 0, 0, 0.2)}, fp, p, false));
}

TEST(Threat, AStopIsJudgedWithTheTracksOwnVelocityUncertainty) {
  // A person stepping out of a tree gap ahead, walking across the robot's line, tracked with a
  // 0.1 m/s velocity sigma (twice prediction_margin_rate). Where a stop clears the mean path
  // only by less than that spread, it is not safe; with a certain track it is as before, and
  // an uncertain track never makes a stop safer.
  DWAParams p;
  const Footprint fp = rectangle(p);
  int tighter = 0;
  for (double x = 0.3; x <= 1.2; x += 0.01) {
    Obstacle sure(x, -1.5, 0.0, 0.25, 0.2);
    Obstacle unsure = sure;
    unsure.covariance(2, 2) = unsure.covariance(3, 3) = 0.1 * 0.1;
    const bool safe_sure = stopIsSafe(Pose2D(0, 0, 0), 0.0, sure, fp, p);
    const bool safe_unsure = stopIsSafe(Pose2D(0, 0, 0), 0.0, unsure, fp, p);
    EXPECT_FALSE(safe_unsure && !safe_sure) << x;
    if (safe_sure && !safe_unsure) ++tighter;
  }
  EXPECT_GE(tighter, 5);  // the uncertain track needs 0.05 m or more of extra room
  // The nominal check (no margins) ignores it.
  Obstacle unsure(0.6, -1.5, 0.0, 0.25, 0.2);
  unsure.covariance(2, 2) = unsure.covariance(3, 3) = 0.1 * 0.1;
  Obstacle sure = unsure;
  sure.covariance.setZero();
  EXPECT_EQ(stopIsSafe(Pose2D(0, 0, 0), 0.0, unsure, fp, p, true), stopIsSafe(Pose2D(0, 0, 0), 0.0, sure, fp, p, true));
}

// ------------------------------------------------------------------------------------------
TEST(LatchedStop, StopHoldsUntilTheThreatLevelIsNone) {
  DWAParams p;
  const Footprint fp = rectangle(p);
  LatchedStop latch;
  // An obstacle far to the side that never comes near: stopping is always safe.
  const std::vector<Obstacle> obs{Obstacle(1.0, 3.0, 0.0, 0.2, 0.2)};
  LatchedStop::Decision d = latch.decide(ThreatLevel::kNone, Pose2D(0, 0, 0), 0.3, obs, -1, fp, p);
  EXPECT_FALSE(d.stop);
  EXPECT_FALSE(latch.latched());
  d = latch.decide(ThreatLevel::kStop, Pose2D(0, 0, 0), 0.3, obs, 0, fp, p);
  EXPECT_TRUE(d.stop);
  EXPECT_TRUE(latch.latched());
  // Lowered to warn: still stopped (the latch), and stopping counts as safe.
  d = latch.decide(ThreatLevel::kWarn, Pose2D(0, 0, 0), 0.0, obs, 0, fp, p);
  EXPECT_TRUE(d.stop);
  EXPECT_FALSE(d.stop_unsafe);
  // Level none: released.
  d = latch.decide(ThreatLevel::kNone, Pose2D(0, 0, 0), 0.0, obs, -1, fp, p);
  EXPECT_FALSE(d.stop);
  EXPECT_FALSE(latch.latched());
  latch.latchIf(true);
  EXPECT_TRUE(latch.latched());
  latch.reset();
  EXPECT_FALSE(latch.latched());
}

TEST(LatchedStop, StopHoldsPastTheThreatWhileMovingOnMeetsAMovingTrack) {
  DWAParams p;
  const Footprint fp = rectangle(p);
  const double v_next = p.warn_speed_ratio * p.target_vel_x;
  const Pose2D here(0, 0, 0), next(v_next * p.controller_period, 0.0, 0.0);
  // A crosser 1 m to the left, walking toward the robot's line, placed where the stopped robot
  // is clear of it but would not be after creeping on for one more period.
  double x_hold = -1.0;
  for (double x = 0.2; x <= 1.5 && x_hold < 0.0; x += 0.005) {
    const Obstacle c(x, 1.0, 0.0, -0.2, 0.2);
    if (stopIsSafe(here, 0.0, c, fp, p) && !stopIsSafe(next, v_next, c, fp, p)) x_hold = x;
  }
  ASSERT_GT(x_hold, 0.0);
  Obstacle crosser(x_hold, 1.0, 0.0, -0.2, 0.2);
  LatchedStop latch;
  ASSERT_TRUE(latch.decide(ThreatLevel::kStop, here, 0.0, {crosser}, 0, fp, p).stop);
  // The threat level is back to none (eq. 10 no longer sees a collision course), but moving on
  // would meet the crosser: the stop holds.
  LatchedStop::Decision d = latch.decide(ThreatLevel::kNone, here, 0.0, {crosser}, -1, fp, p);
  EXPECT_TRUE(d.stop);
  EXPECT_TRUE(latch.latched());
  // A track the tracker holds standing does not hold it (a bin's wandering centre).
  LatchedStop bin_latch;
  ASSERT_TRUE(bin_latch.decide(ThreatLevel::kStop, here, 0.0, {crosser}, 0, fp, p).stop);
  Obstacle bin = crosser;
  bin.standing = true;
  EXPECT_FALSE(bin_latch.decide(ThreatLevel::kNone, here, 0.0, {bin}, -1, fp, p).stop);
  // The crosser past the robot's line and walking away: released.
  const Obstacle past(x_hold, -1.2, 0.0, -0.2, 0.2);
  d = latch.decide(ThreatLevel::kNone, here, 0.0, {past}, -1, fp, p);
  EXPECT_FALSE(d.stop);
  EXPECT_FALSE(latch.latched());
  // Not latched: a level of none never stops the robot, whatever the tracks.
  EXPECT_FALSE(latch.decide(ThreatLevel::kNone, here, 0.0, {crosser}, -1, fp, p).stop);
}

TEST(LatchedStop, NoStopWhereStoppingIsInTheObstaclesWay) {
  DWAParams p;
  const Footprint fp = rectangle(p);
  LatchedStop latch;
  // The crosser walks through the robot's position: a stop here would be hit, so the sampler
  // must drive out of the way (stop_unsafe), at any level.
  const std::vector<Obstacle> obs{Obstacle(0.0, 1.0, 0.0, -0.3, 0.2)};
  const LatchedStop::Decision d = latch.decide(ThreatLevel::kStop, Pose2D(0, 0, 0), 0.0, obs, 0, fp, p);
  EXPECT_FALSE(d.stop);
  EXPECT_TRUE(d.stop_unsafe);
  EXPECT_FALSE(latch.latched());
}

TEST(LatchedStop, WarnedRobotStopsAtTheLastSafePoint) {
  DWAParams p;
  const Footprint fp = rectangle(p);
  // A crosser walking toward the robot's line from 1 m to the left, crossing it at x. While
  // warned, the robot at 0.3 m/s stops exactly when stopping now is clear of the crosser but
  // would not be after one more period (at least at the warn speed).
  const double v = 0.3;
  const double v_next = std::max(v, p.warn_speed_ratio * p.target_vel_x);
  const Pose2D next(v_next * p.controller_period, 0.0, 0.0);
  int stops = 0, margin_stops = 0, unsafe = 0, drive_on = 0;
  for (double x = 0.2; x <= 1.5; x += 0.005) {
    const Obstacle crosser(x, 1.0, 0.0, -0.3, 0.1);
    const bool safe_now = stopIsSafe(Pose2D(0, 0, 0), v, crosser, fp, p);
    const bool nominal_now = stopIsSafe(Pose2D(0, 0, 0), v, crosser, fp, p, true);
    const bool safe_next = stopIsSafe(next, v_next, crosser, fp, p);
    LatchedStop latch;
    const LatchedStop::Decision d = latch.decide(ThreatLevel::kWarn, Pose2D(0, 0, 0), v, {crosser}, 0, fp, p);
    ASSERT_EQ(d.stop, (safe_now && !safe_next) || (!safe_now && nominal_now)) << x;
    ASSERT_EQ(d.stop_unsafe, !nominal_now) << x;
    ASSERT_EQ(latch.latched(), d.stop) << x;
    stops += d.stop && safe_now;
    margin_stops += d.stop && !safe_now;
    unsafe += d.stop_unsafe;
    drive_on += !d.stop && !d.stop_unsafe;
  }
  // All four happen along the sweep: too close to stop, inside the margins only (stop at once),
  // the last safe point, far enough to drive on.
  EXPECT_GT(stops, 0);
  EXPECT_GT(margin_stops, 0);
  EXPECT_GT(unsafe, 0);
  EXPECT_GT(drive_on, 0);
}

TEST(Threat, TheNominalStopTestDoesNotTrustAnUncertainVelocityAlongTheHeading) {
  // A person 1.2 m to the left and 0.75 m ahead of the robot's centre, just stepped out of a tree gap and walking across its line at 0.25 m/s, with 0.06 m/s
  // toward the robot along its heading: as large as a young track's noise there (sigma 0.1 m/s).
  // Taken at its word, over the horizon the crossing drifts into the stopped robot; shrunk by
  // its sigma, the stop is clear.
  DWAParams p;
  const Footprint fp = rectangle(p);
  const Pose2D here(0, 0, 0);
  Obstacle young(0.75, 1.2, -0.06, -0.25, 0.2);
  young.covariance(2, 2) = young.covariance(3, 3) = 0.1 * 0.1;
  Obstacle exact = young;
  exact.covariance.setZero();
  EXPECT_FALSE(stopIsSafe(here, 0.0, exact, fp, p, true));
  EXPECT_TRUE(stopIsSafe(here, 0.0, young, fp, p, true));
  double vx = 0.0, vy = 0.0;
  nominalStopVelocity(here, young, vx, vy);
  EXPECT_DOUBLE_EQ(vx, 0.0);
  EXPECT_DOUBLE_EQ(vy, -0.25);  // across the heading: as estimated
  // A component larger than its sigma is shrunk by it, not dropped, and in any heading.
  Obstacle diagonal = young;
  diagonal.vx = -0.3;
  nominalStopVelocity(here, diagonal, vx, vy);
  EXPECT_NEAR(vx, -0.2, 1e-12);
  EXPECT_FALSE(stopIsSafe(here, 0.0, diagonal, fp, p, true));
  const Pose2D turned(0, 0, 1.5707963267948966);
  Obstacle rotated(-young.y, young.x, -young.vy, young.vx, young.radius);
  rotated.covariance = young.covariance;
  nominalStopVelocity(turned, rotated, vx, vy);
  EXPECT_NEAR(vx, 0.25, 1e-12);
  EXPECT_NEAR(vy, 0.0, 1e-12);
  // A track beside the robot, at or behind its centre (a crossing it is already passing), keeps
  // its estimate: its motion along the heading decides whether it walks into the robot's side.
  Obstacle beside = young;
  beside.x = -0.1;
  nominalStopVelocity(here, beside, vx, vy);
  EXPECT_DOUBLE_EQ(vx, -0.06);
  EXPECT_DOUBLE_EQ(vy, -0.25);
  // Without the terminal check (the traditional preset) nothing changes.
  DWAParams trad;
  trad.use_terminal_check = false;
  EXPECT_EQ(stopIsSafe(here, 0.0, young, fp, trad, true), stopIsSafe(here, 0.0, exact, fp, trad, true));
  // The margins' test keeps the track's own velocity.
  EXPECT_FALSE(stopIsSafe(here, 0.0, young, fp, p));
}

// ------------------------------------------------------------------------------------------
TEST(RotateInPlace, StartsAboveTheHeadingThresholdAndEndsBelowTheExit) {
  DWAParams p;  // start 1.0 rad, exit 0.3 rad
  RotateInPlace r;
  EXPECT_FALSE(r.update(0.9, p));
  EXPECT_TRUE(r.update(-1.2, p));
  EXPECT_TRUE(r.update(0.5, p));  // between: keeps turning
  EXPECT_TRUE(r.active());
  EXPECT_FALSE(r.update(0.2, p));
  EXPECT_FALSE(r.update(0.9, p));
  EXPECT_TRUE(r.update(1.1, p));
  r.cancel();
  EXPECT_FALSE(r.active());
}

TEST(RotateInPlace, TurnCommandsBrakeableAngularSpeedAndChecksTheSweep) {
  DWAParams p;
  Scene s;
  s.prepare();
  const Footprint fp = rectangle(p);
  CriticContext ctx;
  ctx.field = &s.field;
  ctx.footprint = &fp;
  ctx.obstacles = &s.obstacles;
  ClearanceCritic clearance;
  clearance.prepare(ctx);
  const DynamicWindow win = dynamicWindow(0.0, 0.0, p.limits(), p.controller_period);
  DWAResult out;
  ASSERT_TRUE(RotateInPlace::turn(1.5, tp(0, 0, 0), win, 2.0, clearance, fp.padding, p, out));
  EXPECT_EQ(out.v, 0.0);
  EXPECT_NEAR(out.w, win.w_max, 1e-12);  // sqrt(2 * 1.5 * 1.5) > 1.0: capped, then by the window
  EXPECT_GT(out.w, 0.0);
  // The sweep: the current pose, then every 0.1 rad up to the error (at most max_vel_theta x horizon).
  ASSERT_EQ(out.trajectory.size(), 16u);
  EXPECT_NEAR(out.trajectory.back().yaw, 1.5, 1e-12);
  ASSERT_TRUE(RotateInPlace::turn(-0.5, tp(0, 0, 0), win, 2.0, clearance, fp.padding, p, out));
  EXPECT_LT(out.w, 0.0);
  // A trunk ahead-left of the robot (0.37 m away at 62 deg, clear of the footprint's covering
  // circles at rest): turning left by 0.5 rad sweeps the front-left circle into it, turning
  // right by as much swings every circle away.
  s.lethalAt(0.185, 0.32);
  s.prepare();
  clearance.prepare(ctx);
  ASSERT_GE(clearance.staticClearance(tp(0, 0, 0)), fp.padding);
  EXPECT_TRUE(RotateInPlace::turn(-0.5, tp(0, 0, 0), win, 2.0, clearance, fp.padding, p, out));
  EXPECT_EQ(out.trajectory.size(), 6u);
  EXPECT_FALSE(RotateInPlace::turn(0.5, tp(0, 0, 0), win, 2.0, clearance, fp.padding, p, out));
  EXPECT_LT(out.trajectory.size(), 6u);  // the sweep up to the pose that collides
}

// ------------------------------------------------------------------------------------------
TEST(TrajectoryGenerator, SamplesAreEvenAndTheStraightLineIsRepresentable) {
  std::vector<double> vs, ws;
  TrajectoryGenerator::samples(0.0, 0.3, 4, -1.0, 0.9, 4, vs, ws);
  ASSERT_EQ(vs.size(), 4u);
  EXPECT_EQ(vs[0], 0.0);
  EXPECT_NEAR(vs[1], 0.1, 1e-12);
  EXPECT_NEAR(vs[3], 0.3, 1e-12);
  ASSERT_EQ(ws.size(), 4u);
  // -1.0, -0.3667, 0.2667, 0.9: the one nearest 0 snapped onto it.
  EXPECT_EQ(ws[0], -1.0);
  EXPECT_EQ(ws[2], 0.0);
  EXPECT_NEAR(ws[3], 0.9, 1e-12);
  // One sample: v1, and w = 0 clamped into the range.
  TrajectoryGenerator::samples(0.0, 0.2, 1, 0.3, 0.8, 1, vs, ws);
  EXPECT_EQ(vs, std::vector<double>{0.2});
  EXPECT_EQ(ws, std::vector<double>{0.3});
  // A range without 0: nothing snapped.
  TrajectoryGenerator::samples(0.0, 0.2, 2, 0.2, 0.8, 3, vs, ws);
  EXPECT_NEAR(ws[1], 0.5, 1e-12);
}

TEST(TrajectoryGenerator, RolloutIsEq2) {
  TrajectoryGenerator g;
  g.configure(0.1, 20);
  EXPECT_EQ(g.steps(), 20);
  std::vector<TrajPose> poses(20);
  const Pose2D start(1.0, -0.5, 0.3);
  g.rollout(start, 0.4, 0.5, poses.data(), 0.4, 0.0);
  Pose2D q = start;
  for (int k = 0; k < 20; ++k) {
    q = propagate(q, 0.4, 0.5, 0.1);
    EXPECT_NEAR(poses[k].x, q.x, 1e-9) << k;
    EXPECT_NEAR(poses[k].y, q.y, 1e-9) << k;
    EXPECT_NEAR(poses[k].yaw, q.yaw, 1e-9) << k;
    EXPECT_NEAR(poses[k].c, std::cos(q.yaw), 1e-9) << k;
    EXPECT_NEAR(poses[k].s, std::sin(q.yaw), 1e-9) << k;
  }
  // Ramp: from 0.1 m/s at 0.5 m/s^2 up to 0.3 m/s, straight: the speed of step k is
  // min(0.3, 0.1 + 0.05 k).
  g.rollout(Pose2D(0, 0, 0), 0.1, 0.0, poses.data(), 0.3, 0.5);
  double x = 0.0, v = 0.1;
  for (int k = 0; k < 20; ++k) {
    x += v * 0.1;
    v = std::min(0.3, v + 0.05);
    EXPECT_NEAR(poses[k].x, x, 1e-12) << k;
    EXPECT_EQ(poses[k].y, 0.0);
  }
}

// ------------------------------------------------------------------------------------------
namespace {
struct SamplerScene {
  DWAParams p;
  Scene s;
  Footprint fp;
  ScoredSampler sampler;
  explicit SamplerScene(const DWAParams& params = DWAParams()) : p(params) {
    fp = rectangle(p);
  }
  void prepare() {
    s.prepare();
    sampler.configure(p, 20);
    CriticContext& ctx = sampler.context();
    ctx.robot = Pose2D(0, 0, 0);
    ctx.field = &s.field;
    ctx.footprint = &fp;
    ctx.obstacles = &s.obstacles;
    ctx.path = &s.path;
    ctx.robot_projection = s.path.project(0.0, 0.0);
    ctx.sub_goal = s.path.at(p.lookahead);
    ctx.lookahead = p.lookahead;
    ctx.max_vel_x = p.max_vel_x;
    ctx.goal_tolerance = p.xy_goal_tolerance;
    ctx.horizon = 20 * p.sim_granularity;
    sampler.prepare();
  }
};
}  // namespace

TEST(ScoredSampler, OnAFreeStraightPathTheWinnerDrivesStraightAtTheTargetSpeed) {
  SamplerScene sc;
  sc.prepare();
  DWAResult out;
  const int best = sc.sampler.sampleAndScore(0.0, 0.3, 4, -1.0, 1.0, 5, SampleKind::kNormal, out);
  ASSERT_GE(best, 0);
  EXPECT_EQ(out.n_samples, 20);
  EXPECT_EQ(out.n_rejected, 0);
  EXPECT_EQ(out.n_admissible, 20);
  EXPECT_NEAR(out.v, 0.3, 1e-12);
  EXPECT_EQ(out.w, 0.0);
  EXPECT_EQ(best, 3 * 5 + 2);  // v index 3, w index 2 (row-major)
  // The winner's poses: current pose first, then its rollout; one score per critic.
  ASSERT_EQ(sc.sampler.bestPoses().size(), 21u);
  EXPECT_EQ(sc.sampler.bestPoses().front().x, 0.0);
  EXPECT_NEAR(sc.sampler.bestPoses().back().x, 0.3 * 2.0, 1e-9);
  ASSERT_EQ(sc.sampler.bestTerms().size(), 5u);
  double total = 0.0;
  for (const ScoreTerm& t : sc.sampler.bestTerms()) total += t.weighted;
  EXPECT_NEAR(total, out.total_cost, 1e-12);
  EXPECT_EQ(std::string(sc.sampler.bestTerms()[4].name), "clearance");
  EXPECT_GT(out.min_clearance, 1.0);
}

TEST(ScoredSampler, CollidingSamplesAreRejectedAndCounted) {
  SamplerScene sc;
  // A wall across the path 0.6 m ahead: every forward sample of 2 s reaches it.
  for (double y = -1.0; y <= 1.0; y += 0.05) sc.s.lethalAt(0.6, y);
  sc.prepare();
  DWAResult out;
  EXPECT_LT(sc.sampler.sampleAndScore(0.3, 0.3, 1, -0.1, 0.1, 3, SampleKind::kNormal, out), 0);
  EXPECT_EQ(out.n_samples, 3);
  EXPECT_EQ(out.n_rejected, 3);
  // Standing still is admissible.
  EXPECT_GE(sc.sampler.sampleAndScore(0.0, 0.0, 1, 0.0, 0.0, 1, SampleKind::kNormal, out), 0);
  EXPECT_EQ(out.n_samples, 4);
  // Escape candidates are checked over their braking horizon only (one period + v / acc_lim_x):
  // at 0.1 m/s that is 0.3 s, 0.03 m, clear of the wall.
  EXPECT_GE(sc.sampler.sampleAndScore(0.1, 0.1, 1, -0.1, 0.1, 3, SampleKind::kEscape, out), 0);
  EXPECT_EQ(sc.sampler.bestPoses().size(), 1u + 3u);
}

TEST(ScoredSampler, PublishedSamplesAreEveryRolloutWithItsCost) {
  DWAParams p;
  p.publish_samples = true;
  SamplerScene sc(p);
  sc.prepare();
  DWAResult out;
  ASSERT_GE(sc.sampler.sampleAndScore(0.0, 0.3, 3, -0.5, 0.5, 3, SampleKind::kNormal, out), 0);
  EXPECT_EQ(out.n_pruned, 0);  // scored fully for display
  sc.sampler.copySamples(static_cast<std::size_t>(out.n_samples), out);
  EXPECT_EQ(out.samples.size(), 9u * 20u);
  ASSERT_EQ(out.sample_costs.size(), 9u);
  for (double c : out.sample_costs) EXPECT_GE(c, out.total_cost);
}

// ------------------------------------------------------------------------------------------
TEST(WindowExpansion, EscapesAfterNoProgressAndReportsABlockedPathOnTheSecond) {
  DWAParams p;  // no progress 3 s, hold 2 s, period 0.1 s, progress 0.05 m
  WindowExpansion e;
  // Progress every cycle: never an escape.
  for (int k = 0; k < 50; ++k) ASSERT_FALSE(e.update(0.1 * k, false, false, p).active) << k;
  // The periods the timers take, summed as the part sums them (0.1 s steps are not exact).
  int stall_periods = 0, hold_periods = 0;
  for (double t = 0.0; t < p.escape_no_progress_time; t += p.controller_period) ++stall_periods;
  for (double t = p.escape_hold_time; t > 0.0; t -= p.controller_period) ++hold_periods;
  EXPECT_NEAR(stall_periods, 30, 1);
  EXPECT_NEAR(hold_periods, 20, 1);
  // Standing at s = 5: the first cycle sets the reference, then escape_no_progress_time without progress.
  int k = 0;
  while (!e.update(5.0, false, false, p).active && k < 100) ++k;
  EXPECT_EQ(k, stall_periods);
  // The escape lasts the hold time (the cycle above included).
  int active = 1;
  WindowExpansion::Step st;
  while ((st = e.update(5.0, false, false, p)).active && active < 100) ++active;
  EXPECT_EQ(active, hold_periods);
  EXPECT_FALSE(st.blocked);
  // Still no progress: the next escape, 3 s later, is the second one: blocked.
  k = 0;
  while (!(st = e.update(5.0, false, false, p)).active && k < 100) ++k;
  EXPECT_TRUE(st.blocked);
  // Progress clears it.
  st = e.update(5.2, false, false, p);
  EXPECT_FALSE(st.blocked);
}

TEST(WindowExpansion, NoAdmissibleSampleEscapesAtOnceButNotUnderAThreat) {
  DWAParams p;
  WindowExpansion e;
  EXPECT_FALSE(e.update(0.0, true, true, p).active);  // threatened: waiting is no dead-lock
  EXPECT_TRUE(e.update(0.0, false, true, p).active);
  EXPECT_FALSE(e.update(0.0, true, false, p).active);  // a threat ends an escape
  e.reset();
  EXPECT_TRUE(e.update(0.0, false, true, p).active);
}

TEST(WindowExpansion, EscapeVelocityFromRemainingPathAndBrakingDistance) {
  DWAParams p;  // acc 0.5, braking distance 0.05, floor 0.05
  EXPECT_NEAR(WindowExpansion::escapeVelocity(10.0, p), std::sqrt(2 * 0.5 * 0.05), 1e-12);
  EXPECT_NEAR(WindowExpansion::escapeVelocity(0.02, p), std::sqrt(2 * 0.5 * 0.02), 1e-12);
  EXPECT_NEAR(WindowExpansion::escapeVelocity(0.0, p), 0.05, 1e-12);
}
