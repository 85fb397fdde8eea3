// Lane choice (lane_choice.h): an oncoming walker beside the path shifts the reference to the
// free side before the meeting, holds it until the walker is past, picks the other side when
// the free one has no room, and ignores crossers, standing objects and tracks far aside. Wired
// into the DWA: the robot moves away from the walker's lane seconds before the rollout sees it.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "dwa_test_scene.h"
#include "orchard_plugins/improved_dwa.h"
#include "orchard_plugins/lane_choice.h"

using namespace orchard_plugins;
using test_support::Scene;

namespace {
// An alley along +x: trunk rows (lethal lines) at y = +-1 over a 4 x 4 m window at the origin.
struct Alley {
  std::vector<std::uint8_t> cells = std::vector<std::uint8_t>(80 * 80, 0);
  GridView grid;
  DistanceField field;
  GlobalPath path;
  explicit Alley(double wall_left = 1.0, double wall_right = -1.0) {
    grid = GridView(cells.data(), 80, 80, 0.05, -2.0, -2.0);
    for (int ix = 0; ix < 80; ++ix)
      for (int iy = 0; iy < 80; ++iy) {
        const double y = -2.0 + (iy + 0.5) * 0.05;
        if (y >= wall_left || y <= wall_right) cells[static_cast<std::size_t>(iy * 80 + ix)] = cost::kLethal;
      }
    field.update(grid);
    std::vector<double> p;
    for (int i = 0; i <= 400; ++i) {
      p.push_back(-2.0 + 0.05 * i);
      p.push_back(0.0);
      p.push_back(0.0);
    }
    path.set(p.data(), p.size() / 3);
  }
};
// The tests of the decision itself take a track at its velocity (min_travel 0); the travel
// test has its own (SeenToComeBeforeItIsOncoming).
LaneChoiceParams atVelocity() {
  LaneChoiceParams p;
  p.min_travel = 0.0;
  return p;
}
Obstacle walker(double x, double y, double vx) {
  Obstacle o(x, y, vx, 0.0, 0.25);
  o.id = 7;
  return o;
}
}  // namespace

TEST(LaneChoice, OncomingWalkerOnTheLeftShiftsTheReferenceRight) {
  Alley a;
  LaneChoice lc;
  LaneChoiceParams p = atVelocity();
  // Robot at s = 2 (x = 0); walker 5 m ahead, 0.4 m left, walking toward the robot at 0.4 m/s.
  const auto& d = lc.update(a.path, 2.0, {walker(5.0, 0.4, -0.4)}, a.field, p);
  ASSERT_TRUE(d.active);
  EXPECT_LT(d.offset, 0.0);  // to the right
  // Gap between the centres: half width + radius + margin.
  EXPECT_NEAR(0.4 - d.offset, p.half_width + 0.25 + p.margin, 1e-9);
  EXPECT_NEAR(d.t_meet, 5.0 / 0.7, 1e-6);
  // The shift ramps in from the robot and lasts past the walker.
  EXPECT_NEAR(lc.offsetAt(2.0, p), 0.0, 1e-12);
  EXPECT_NEAR(lc.offsetAt(2.0 + p.ramp_length, p), d.offset, 1e-12);
  EXPECT_NEAR(lc.offsetAt(7.0 + 0.5 * p.pass_length, p), d.offset, 1e-12);
  EXPECT_NEAR(lc.offsetAt(7.0 + p.pass_length + p.ramp_length + 0.1, p), 0.0, 1e-12);
  GlobalPath shifted;
  ASSERT_TRUE(lc.shifted(a.path, p, shifted));
  EXPECT_NEAR(shifted.project(0.0, 0.0).distance, 0.0, 0.02);  // s = 2 is x = 0: the ramp starts at the robot
  EXPECT_NEAR(shifted.at(6.0).y, d.offset, 0.02);
}

TEST(LaneChoice, NoRoomOnTheFreeSidePassesOnTheOther) {
  // A wall 0.5 m right of the path: the shifted reference cannot go right; walker at -0.1.
  Alley a(1.5, -0.5);
  LaneChoice lc;
  LaneChoiceParams p = atVelocity();
  const auto& d = lc.update(a.path, 2.0, {walker(5.0, -0.1, -0.4)}, a.field, p);
  ASSERT_TRUE(d.active);
  EXPECT_GT(d.offset, 0.0);
}

TEST(LaneChoice, HoldsTheSideUntilThePassThenRampsOut) {
  Alley a;
  LaneChoice lc;
  LaneChoiceParams p = atVelocity();
  const double off = lc.update(a.path, 2.0, {walker(5.0, 0.05, -0.4)}, a.field, p).offset;
  // The walker drifts over the centre line: the chosen side is kept.
  for (int k = 0; k < 10; ++k) {
    const auto& d = lc.update(a.path, 2.0 + 0.03 * k, {walker(5.0 - 0.07 * k, 0.05 - 0.01 * k, -0.4)}, a.field, p);
    ASSERT_TRUE(d.active);
    ASSERT_EQ(std::signbit(d.offset), std::signbit(off)) << k;
  }
  // Walker gone (behind the robot): the held shift stays until its end, then resets.
  EXPECT_TRUE(lc.update(a.path, 4.0, {}, a.field, p).active);
  EXPECT_FALSE(lc.update(a.path, 30.0, {}, a.field, p).active);
}

TEST(LaneChoice, SeenToComeBeforeItIsOncoming) {
  // A track's velocity is not enough: it must have come min_travel toward the robot since it
  // was first seen. A far pair of bins seen as one cluster, then two, is a track whose centre
  // jumps back and forth by a few tenths of a metre with 0.3-0.9 m/s "toward the robot".
  Alley a;
  LaneChoiceParams p;
  ASSERT_DOUBLE_EQ(p.min_travel, 0.8);
  LaneChoice wander;
  for (int k = 0; k < 60; ++k) {
    const double x = 5.0 - ((k / 5) % 2 ? 0.35 : 0.0);  // jumps 0.35 m toward the robot and back
    ASSERT_FALSE(wander.update(a.path, 2.0, {walker(x, 0.4, -0.6)}, a.field, p).active) << k;
  }
  // A walker at 0.4 m/s, one update every 0.1 s: oncoming once it has come 0.8 m (20 updates).
  LaneChoice lc;
  int first = -1;
  for (int k = 0; k < 40 && first < 0; ++k)
    if (lc.update(a.path, 2.0, {walker(8.0 - 0.04 * k, 0.4, -0.4)}, a.field, p).active) first = k;
  EXPECT_NEAR(first, 20, 1);  // 0.8 m in 0.04 m steps (rounding)
  EXPECT_LT(lc.decision().offset, 0.0);
  // Out of view, it is forgotten: seen again, it must come 0.8 m again.
  LaneChoice again;
  for (int k = 0; k <= 21; ++k) again.update(a.path, 2.0, {walker(8.0 - 0.04 * k, 0.4, -0.4)}, a.field, p);
  ASSERT_TRUE(again.decision().active);
  again.reset();
  again.update(a.path, 2.0, {}, a.field, p);
  EXPECT_FALSE(again.update(a.path, 2.0, {walker(7.0, 0.4, -0.4)}, a.field, p).active);
  // An obstacle without a track id (given by hand) is taken at its velocity.
  Obstacle hand = walker(5.0, 0.4, -0.4);
  hand.id = -1;
  LaneChoice byhand;
  EXPECT_TRUE(byhand.update(a.path, 2.0, {hand}, a.field, p).active);
}

TEST(LaneChoice, AWalkerWhoPausesAfterComingStaysOncomingAndTheSideFollowsTheEstimate) {
  // A person near the centre of the alley comes 1 m toward the robot and stands. Neither side
  // has room for the full gap (max_offset 0.6 < 0.72): the side is the one short by less, first
  // on an estimate of 0.05 m left (right), then on the standing estimate of 0.15 m right
  // (left: short by 0.3 m less). The pause does not end the decision; a bin that never came
  // stays no oncoming walker.
  Alley a;
  LaneChoiceParams p;
  ASSERT_GT(p.min_travel, 0.0);
  LaneChoice lc;
  for (int k = 0; k <= 25; ++k) lc.update(a.path, 2.0, {walker(4.0 - 0.04 * k, 0.05, -0.4)}, a.field, p);
  ASSERT_TRUE(lc.decision().active);
  EXPECT_LT(lc.decision().offset, 0.0);
  Obstacle stands = walker(3.0, -0.15, 0.0);  // 3 m ahead: met in 10 s
  stands.standing = true;
  for (int k = 0; k < 30; ++k) {
    const auto& d = lc.update(a.path, 2.0, {stands}, a.field, p);
    ASSERT_TRUE(d.active) << k;
    ASSERT_FALSE(d.standing) << k;  // still the oncoming person's decision
  }
  EXPECT_GT(lc.decision().offset, 0.0);
  // Within kSideSwitchTime (4 s at the nominal 0.3 m/s: 1.2 m) the held side is kept.
  LaneChoice near;
  for (int k = 0; k <= 25; ++k) near.update(a.path, 2.0, {walker(2.0 - 0.04 * k, 0.05, -0.4)}, a.field, p);
  ASSERT_LT(near.decision().offset, 0.0);
  Obstacle close = walker(1.0, -0.15, 0.0);
  close.standing = true;
  EXPECT_LT(near.update(a.path, 2.0, {close}, a.field, p).offset, 0.0);
  // A standing track seen where it stands, never coming: no oncoming walker.
  LaneChoice bin;
  for (int k = 0; k < 30; ++k) EXPECT_FALSE(bin.update(a.path, 2.0, {stands}, a.field, p).active) << k;
}

TEST(LaneChoice, AHeldShiftThatLostItsRoomIsDropped) {
  // An oncoming track shifts the reference left; it is then lost (the shift would be held to
  // past where it was) and an object appears on the left of the path ahead, in the shifted
  // lane: the held shift is dropped, not driven into the object.
  Alley a;
  LaneChoiceParams p = atVelocity();
  LaneChoice lc;
  ASSERT_GT(lc.update(a.path, 2.0, {walker(5.0, -0.3, -0.4)}, a.field, p).offset, 0.2);
  EXPECT_TRUE(lc.update(a.path, 2.0, {}, a.field, p).active);  // lost: held
  Alley blocked;
  for (int ix = 60; ix < 68; ++ix)    // x in [1.0, 1.4): 1.0-1.4 m ahead of the robot at x = 0
    for (int iy = 48; iy < 56; ++iy)  // y in [0.4, 0.8)
      blocked.cells[static_cast<std::size_t>(iy * 80 + ix)] = cost::kLethal;
  blocked.field.update(blocked.grid);
  EXPECT_TRUE(lc.update(a.path, 2.0, {}, a.field, p).active);  // still held on the free alley
  EXPECT_FALSE(lc.update(blocked.path, 2.0, {}, blocked.field, p).active);
}

TEST(LaneChoice, AStandingShiftDoesNotCarryTheRobotIntoAnotherStandingTrack) {
  // Bin A 1.5 m ahead, 0.55 m left of the path (beside it); bin B 3 m ahead, 0.55 m right.
  // A shift away from A (right) would run into B's lane: bounded by B, here to nothing.
  Alley a;
  LaneChoiceParams p = atVelocity();
  p.standing_gap = 0.8;
  p.standing_static_gap = 0.0;
  Obstacle bin_a(1.5, 0.55, 0.0, 0.0, 0.2), bin_b(3.0, -0.55, 0.0, 0.0, 0.2);
  bin_a.standing = bin_b.standing = true;
  bin_a.id = 1;
  bin_b.id = 2;
  LaneChoice alone;
  ASSERT_TRUE(alone.update(a.path, 2.0, {bin_a}, a.field, p).active);  // A alone: shifted right
  EXPECT_LT(alone.decision().offset, -0.1);
  LaneChoice both;
  // B allows |shift| <= 0.55 - 0.2 - half_width = 0.08 m.
  const double bound = 0.55 - 0.2 - p.half_width;
  const auto& d = both.update(a.path, 2.0, {bin_a, bin_b}, a.field, p);
  ASSERT_TRUE(d.active);
  EXPECT_NEAR(d.offset, -bound, 1e-9);
  // Held shifted for A, B coming into view: the held shift shrinks to B's bound.
  EXPECT_NEAR(alone.update(a.path, 2.0, {bin_a, bin_b}, a.field, p).offset, -bound, 1e-9);
  // B further into the shifted side: no room at all, the held shift is dropped.
  bin_b.y = -0.4;
  EXPECT_FALSE(alone.update(a.path, 2.0, {bin_a, bin_b}, a.field, p).active);
}

TEST(LaneChoice, CrossersStandingObjectsAndFarTracksAreIgnored) {
  Alley a;
  LaneChoice lc;
  LaneChoiceParams p = atVelocity();
  Obstacle crosser(3.0, 0.8, 0.0, -0.3, 0.2);
  Obstacle standing(3.0, 0.3, -0.03, 0.0, 0.2);
  Obstacle same_way(3.0, 0.3, 0.4, 0.0, 0.25);
  Obstacle far(20.0, 0.3, -0.4, 0.0, 0.25);      // meets the robot after the horizon
  Obstacle aside(5.0, 1.8, -0.4, 0.0, 0.25);     // already far enough aside
  EXPECT_FALSE(lc.update(a.path, 2.0, {crosser, standing, same_way, far, aside}, a.field, p).active);
  // A bin whose filtered centre wanders toward the robot at 0.4 m/s: the tracker holds it
  // standing, and the lane is not shifted for it (the same track not held standing would).
  Obstacle bin = walker(5.0, 0.4, -0.4);
  bin.standing = true;
  EXPECT_FALSE(lc.update(a.path, 2.0, {bin}, a.field, p).active);
  bin.standing = false;
  EXPECT_TRUE(lc.update(a.path, 2.0, {bin}, a.field, p).active);
}

TEST(LaneChoice, DWAMovesAsideBeforeTheRolloutSeesTheWalker) {
  // Walker 4.5 m ahead at 0.35 m left, 0.4 m/s toward the robot: beyond the 2 s rollout (with
  // the robot at 0.3 m/s they close 1.4 m in 2 s). With lane choice the robot steers right at
  // once; without it, it keeps to the path.
  Scene s;
  std::vector<Obstacle> obs{walker(4.5, 0.35, -0.4)};
  DWAParams on;
  on.lane_min_travel = 0.0;  // one cycle: the walker at its velocity
  DWAParams off;
  off.use_lane_choice = false;
  ImprovedDWA with(on), without(off);
  double y_with = 0.0, y_without = 0.0;
  DWAResult r1, r2;
  with.compute(s.grid, Pose2D(0, 0, 0), 0.3, 0.0, s.path.data(), s.n(), obs, r1);
  without.compute(s.grid, Pose2D(0, 0, 0), 0.3, 0.0, s.path.data(), s.n(), obs, r2);
  ASSERT_FALSE(r1.trajectory.empty());
  ASSERT_FALSE(r2.trajectory.empty());
  y_with = r1.trajectory.back().y;
  y_without = r2.trajectory.back().y;
  EXPECT_LT(r1.w, 0.0) << r1.reason;  // turning right, away from the walker
  EXPECT_LT(y_with, y_without - 0.02);
  EXPECT_NE(r1.mode, DWAMode::kReplan);  // the shift is not a lateral error
  DWAParams trad;
  ASSERT_TRUE(DWAParams::preset("traditional", trad));
  EXPECT_FALSE(trad.use_lane_choice);
}

namespace {
Obstacle standingAt(double x, double y, int id = 11) {
  Obstacle o(x, y, 0.02, -0.01, 0.2);  // a standing track's wander
  o.standing = true;
  o.id = id;
  return o;
}
LaneChoiceParams withStandingGap(double gap = 0.8) {
  LaneChoiceParams p = atVelocity();
  p.standing_gap = gap;
  return p;
}
}  // namespace

TEST(LaneChoice, StandingTrackBesideThePathGetsRoomBeforeTheRobotIsLevel) {
  Alley a;
  LaneChoice lc;
  LaneChoiceParams p = withStandingGap();
  p.standing_static_gap = 0.0;  // room as far as the walls allow (max_offset)
  // A person waiting 0.7 m right of the path, 2 m ahead of the robot (s = 2 is x = 0).
  const auto& d = lc.update(a.path, 2.0, {standingAt(2.0, -0.7)}, a.field, p);
  ASSERT_TRUE(d.active);
  EXPECT_TRUE(d.standing);
  // Away from it (left), to standing_gap between the footprint's side and its disc.
  EXPECT_NEAR(d.offset, p.standing_gap - (0.7 - p.half_width - 0.2), 1e-9);
  EXPECT_NEAR(lc.offsetAt(2.0 + p.ramp_length, p), d.offset, 1e-12);
  EXPECT_NEAR(d.s_end, 4.0 + p.pass_length, 1e-6);
  // Held while the robot comes level with it and passes (the track then behind: none ahead),
  // then ramped out.
  EXPECT_TRUE(lc.update(a.path, 3.9, {standingAt(2.0, -0.7)}, a.field, p).active);
  EXPECT_TRUE(lc.update(a.path, 4.5, {standingAt(2.0, -0.7)}, a.field, p).active);
  EXPECT_NEAR(lc.offsetAt(4.5, p), d.offset, 1e-12);
  EXPECT_FALSE(lc.update(a.path, 4.0 + p.pass_length + p.ramp_length + 0.1, {standingAt(2.0, -0.7)}, a.field, p)
                   .active);
}

TEST(LaneChoice, StandingTrackRoomIsLimitedByTheStaticMap) {
  // The left wall 1.0 m from the path: the footprint's side keeps standing_static_gap from it.
  Alley a(1.0, -1.5);
  LaneChoice lc;
  LaneChoiceParams p = withStandingGap();
  const auto& d = lc.update(a.path, 2.0, {standingAt(3.0, -0.6)}, a.field, p);
  ASSERT_TRUE(d.active);
  EXPECT_GT(d.offset, 0.0);
  EXPECT_LE(d.offset + p.half_width + p.standing_static_gap, 1.0 + 1e-9);
  EXPECT_GE(d.offset + p.half_width + p.standing_static_gap, 1.0 - 0.05 - 1e-9);  // 0.05 m steps
  EXPECT_LT(d.offset, p.standing_gap - (0.6 - p.half_width - 0.2));
  // Closer to the wall than that already: no shift at all.
  Alley tight(0.45, -1.5);
  LaneChoice lc2;
  EXPECT_FALSE(lc2.update(tight.path, 2.0, {standingAt(3.0, -0.6)}, tight.field, p).active);
}

TEST(LaneChoice, StandingTracksOnThePathFarAsideOrFarAheadAreIgnored) {
  Alley a;
  LaneChoice lc;
  LaneChoiceParams p = withStandingGap();
  EXPECT_FALSE(lc.update(a.path, 2.0, {standingAt(3.0, 0.02)}, a.field, p).active);   // on the path
  EXPECT_FALSE(lc.update(a.path, 2.0, {standingAt(3.0, -0.4)}, a.field, p).active);   // its disc in the corridor
  EXPECT_FALSE(lc.update(a.path, 2.0, {standingAt(3.0, 1.9)}, a.field, p).active);    // room enough already
  EXPECT_FALSE(lc.update(a.path, 2.0, {standingAt(6.5, -0.7)}, a.field, p).active);   // beyond standing_distance
  EXPECT_FALSE(lc.update(a.path, 2.0, {standingAt(-1.0, -0.7)}, a.field, p).active);  // behind
  p.standing_gap = 0.0;  // off
  EXPECT_FALSE(lc.update(a.path, 2.0, {standingAt(3.0, -0.7)}, a.field, p).active);
}

TEST(LaneChoice, AnOncomingWalkerComesBeforeAStandingTrack) {
  Alley a;
  LaneChoice lc;
  LaneChoiceParams p = withStandingGap();
  // A standing track on the left would move the reference right; the walker on the right,
  // meeting the robot first, moves it left.
  const auto& d = lc.update(a.path, 2.0, {standingAt(3.0, 0.7), walker(5.0, -0.4, -0.4)}, a.field, p);
  ASSERT_TRUE(d.active);
  EXPECT_FALSE(d.standing);
  EXPECT_GT(d.offset, 0.0);
}

TEST(LaneChoice, DWASteersAwayFromAStandingTrackBesideThePath) {
  Scene s;
  std::vector<Obstacle> obs{standingAt(2.0, -0.65)};
  DWAParams on;
  DWAParams off;
  off.lane_standing_gap = 0.0;
  ImprovedDWA with(on), without(off);
  DWAResult r1, r2;
  with.compute(s.grid, Pose2D(0, 0, 0), 0.3, 0.0, s.path.data(), s.n(), obs, r1);
  without.compute(s.grid, Pose2D(0, 0, 0), 0.3, 0.0, s.path.data(), s.n(), obs, r2);
  ASSERT_FALSE(r1.trajectory.empty());
  ASSERT_FALSE(r2.trajectory.empty());
  EXPECT_GT(r1.w, 0.0) << r1.reason;  // turning left, away from it
  EXPECT_GT(r1.trajectory.back().y, r2.trajectory.back().y + 0.02);
  EXPECT_NE(r1.mode, DWAMode::kReplan);
  DWAParams bad;
  bad.lane_standing_gap = -0.1;
  EXPECT_NE(bad.validate().find("lane_standing_gap"), std::string::npos);
}

TEST(LaneChoice, ANewGoalOrATurnBackDropsTheHeldShiftAReplanKeepsIt) {
  // The shift for a standing track on the right is held after the track is lost (it ramps out
  // behind the track). A re-plan to the same goal the same way keeps it; a path to another goal,
  // or back the other way, is another lane: its reference is the path itself. (Held across a
  // turn-back, the left of the old path was the right of the new one, the robot's lateral
  // error to it stood above the re-plan threshold, and every re-plan gave the same path: the
  // standalone navigation node aborted each goal after controller_patience.)
  Scene s;
  std::vector<Obstacle> obs{standingAt(2.0, -0.65)};
  auto path_from = [](double x0, double x1) {
    std::vector<double> p;
    const int n = static_cast<int>(std::lround(std::fabs(x1 - x0) / 0.05));
    const double yaw = x1 > x0 ? 0.0 : M_PI;
    for (int i = 0; i <= n; ++i) {
      p.push_back(x0 + (x1 - x0) * i / n);
      p.push_back(0.0);
      p.push_back(yaw);
    }
    return p;
  };
  auto shifted = [&](const std::vector<double>& replan, bool reversed) {
    ImprovedDWA dwa{DWAParams()};
    DWAResult r;
    dwa.compute(s.grid, Pose2D(0, 0, 0), 0.3, 0.0, s.path.data(), s.n(), obs, r);
    EXPECT_GT(r.sub_goal.y, 0.05) << "the standing track's room: " << r.reason;
    const std::vector<Obstacle> none;
    dwa.compute(s.grid, Pose2D(0, 0, reversed ? M_PI : 0.0), 0.0, 0.0, replan.data(), replan.size() / 3, none, r);
    EXPECT_NE(r.mode, DWAMode::kReplan) << r.reason;
    return r.sub_goal.y;
  };
  std::vector<double> same = path_from(0.01, 10.0);  // a re-plan: another start, the same goal
  EXPECT_GT(shifted(same, false), 0.05);
  std::vector<double> other = path_from(0.0, 6.0);   // another goal ahead
  EXPECT_NEAR(shifted(other, false), 0.0, 1e-6);
  std::vector<double> back = path_from(0.0, -1.9);   // a turn back
  EXPECT_NEAR(shifted(back, true), 0.0, 1e-6);
}

TEST(LaneChoice, AnEnormousPathEndsTheSearchForRoom) {
  // A garbage path 3e15 m long with the robot halfway along and an object beside it just ahead:
  // there 0.1 m added to an arc length rounds away, and the search for room sampled by adding it
  // never ended (the whole DWA hung). Sampled by count it ends.
  std::vector<std::uint8_t> free_cells(80 * 80, 0);
  const GridView grid(free_cells.data(), 80, 80, 0.05, -2.0, -2.0);
  const double x = 1.5e15;
  const std::vector<double> far{0.0, 0.0, 0.0, 2.0 * x, 0.0, 0.0};
  const Obstacle object(x + 1.0, 0.6, 0.0, 0.0, 0.1);
  ImprovedDWA dwa;
  DWAResult out;
  dwa.compute(grid, Pose2D(x, 0.0, 0.0), 0.0, 0.0, far.data(), 2, {object}, out);  // returns: that is the test
  EXPECT_FALSE(out.reason.empty());
  EXPECT_EQ(out.v, 0.0);
}
