// The safety floors of the planners: the DWA's hard trunk floor (lethal cells, standing tracks)
// and person floor (a moving track while the robot approaches it), the stop when nothing keeps
// them, backing away from a person who keeps coming at a stopped robot, and the A*'s trunk floor
// where room exists.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "dwa_test_scene.h"
#include "orchard_plugins/critics/clearance_critic.h"
#include "orchard_plugins/improved_astar.h"
#include "orchard_plugins/improved_dwa.h"

using namespace orchard_plugins;

namespace {
TrajPose tp(double x, double y, double yaw) {
  TrajPose p;
  p.x = x;
  p.y = y;
  p.yaw = yaw;
  p.c = std::cos(yaw);
  p.s = std::sin(yaw);
  return p;
}

Trajectory single(const std::vector<TrajPose>& poses, double v) {
  Trajectory t;
  t.poses = poses.data();
  t.n = static_cast<int>(poses.size());
  t.v = v;
  t.v_end = v;
  t.w = 0.0;
  t.dt = 0.1;
  return t;
}

// Poses along y = y0 from x = 0.5 to 1.5 every 0.025 m (one of them at x = 1.025, abreast of the cell).
std::vector<TrajPose> passAt(double y0) {
  std::vector<TrajPose> poses;
  for (int k = 0; k <= 40; ++k) poses.push_back(tp(0.5 + 0.025 * k, y0, 0.0));
  return poses;
}
}  // namespace

// A round robot (radius 0.3: one covering circle, its clearance exact) passing a one-cell trunk:
// the lethal cell centred at (1.025, 0.525), its surface the cell's edge y = 0.5 (a costmap marks
// the cells a trunk overlaps: its surface is up to half a cell nearer than their centres). Along
// the cell's column the distance field is |dy| between cell centres and the bilinear
// interpolation is exact: abreast at y0 the clearance to the surface is 0.5 - y0 - 0.3.
TEST(PlannerFloors, ATrunkPassedAt8cmIsRejectedAt12cmKept) {
  test_support::CriticScene s;
  s.fp.radius = 0.3;
  s.lethalAt(1.01, 0.51);
  s.prepare();
  ClearanceCritic floor;
  floor.trunk_floor = 0.10;
  floor.prepare(s.ctx);
  EXPECT_NEAR(floor.staticRequired(), 0.125, 1e-12);  // to the cell centre
  const std::vector<TrajPose> at8 = passAt(0.5 - 0.3 - 0.08), at12 = passAt(0.5 - 0.3 - 0.12);
  // (The distance field is float: 1e-6.) To the cell centre: 0.08 + 0.025.
  EXPECT_NEAR(floor.staticClearance(tp(1.025, 0.5 - 0.3 - 0.08, 0.0)), 0.105, 1e-6);
  EXPECT_LT(floor.score(single(at8, 0.3), s.ctx), 0.0);
  EXPECT_EQ(floor.floorRejections(), 1);
  EXPECT_GE(floor.score(single(at12, 0.3), s.ctx), 0.0);
  EXPECT_NEAR(floor.lastMinClearance(), 0.145, 1e-6);
  // Without the floor only the padding (0.02 m) is kept: 0.08 m passes.
  ClearanceCritic padding_only;
  padding_only.prepare(s.ctx);
  EXPECT_GE(padding_only.score(single(at8, 0.3), s.ctx), 0.0);
  EXPECT_EQ(padding_only.floorRejections(), 0);
}

TEST(PlannerFloors, AStandingTrackKeepsTheTrunkFloor) {
  test_support::CriticScene s;
  s.fp.radius = 0.3;
  // A standing object (not in the map) of radius 0.1 beside the pass: abreast at x = 1.0 its
  // disc is 0.5 - 0.1 - 0.3 - y0 from the robot.
  s.obstacles = {Obstacle(1.0, 0.5, 0.0, 0.0, 0.1)};
  s.prepare();
  ClearanceCritic c;
  c.trunk_floor = 0.10;
  c.prepare(s.ctx);
  EXPECT_LT(c.score(single(passAt(0.5 - 0.1 - 0.3 - 0.08), 0.3), s.ctx), 0.0);
  EXPECT_GE(c.score(single(passAt(0.5 - 0.1 - 0.3 - 0.12), 0.3), s.ctx), 0.0);
}

// A person (radius 0.2) ahead on the robot's line walks away at 0.1 m/s; the robot (radius 0.3)
// drives at 0.3 m/s: after 2 s it is at x = 0.6, the person at x0 + 0.2, their clearance x0 - 0.9.
TEST(PlannerFloors, ThePersonFloorHoldsWhileTheRobotApproaches) {
  test_support::CriticScene s;
  s.fp.radius = 0.3;
  s.prepare();
  std::vector<TrajPose> drive;
  for (int k = 1; k <= 20; ++k) drive.push_back(tp(0.03 * k, 0.0, 0.0));
  ClearanceCritic c, off;
  c.person_floor = 0.30;
  s.obstacles = {Obstacle(1.15, 0.0, 0.1, 0.0, 0.2)};  // ends 0.25 m apart
  c.prepare(s.ctx);
  off.prepare(s.ctx);
  EXPECT_LT(c.score(single(drive, 0.3), s.ctx), 0.0);
  EXPECT_GE(off.score(single(drive, 0.3), s.ctx), 0.0);
  s.obstacles = {Obstacle(1.25, 0.0, 0.1, 0.0, 0.2)};  // ends 0.35 m apart
  c.prepare(s.ctx);
  EXPECT_GE(c.score(single(drive, 0.3), s.ctx), 0.0);
  // Standing while a person walks up to 0.2 m (from x = 1.1 at -0.2 m/s): the robot does not
  // approach, the floor does not apply (only contact, the padding, would reject it).
  std::vector<TrajPose> stand(20, tp(0.0, 0.0, 0.0));
  s.obstacles = {Obstacle(1.1, 0.0, -0.2, 0.0, 0.2)};
  c.prepare(s.ctx);
  EXPECT_GE(c.score(single(stand, 0.0), s.ctx), 0.0);
}

// A person who walked and stopped (the tracker's Obstacle::walked, zero velocity) is still a
// person: driving at them the robot keeps the person floor, not the trunk floor; a standing
// object never seen to walk keeps the trunk floor only.
TEST(PlannerFloors, APersonWhoStoppedKeepsThePersonFloor) {
  test_support::CriticScene s;
  s.fp.radius = 0.3;
  s.prepare();
  std::vector<TrajPose> drive;
  for (int k = 1; k <= 20; ++k) drive.push_back(tp(0.03 * k, 0.0, 0.0));  // ends at x = 0.6
  ClearanceCritic c;
  c.trunk_floor = 0.10;
  c.person_floor = 0.30;
  Obstacle stopped(1.3, 0.0, 0.0, 0.0, 0.2);  // ends 0.2 m apart: the trunk floor is kept
  s.obstacles = {stopped};
  c.prepare(s.ctx);
  EXPECT_GE(c.score(single(drive, 0.3), s.ctx), 0.0);
  stopped.walked = true;
  s.obstacles = {stopped};
  c.prepare(s.ctx);
  EXPECT_LT(c.score(single(drive, 0.3), s.ctx), 0.0);
  EXPECT_EQ(c.floorRejections(), 1);
  // Standing 0.25 m from them, inside the person floor (no speed toward them) is admissible.
  std::vector<TrajPose> stand(20, tp(0.0, 0.0, 0.0));
  s.obstacles = {Obstacle(0.75, 0.0, 0.0, 0.0, 0.2)};
  s.obstacles[0].walked = true;
  c.prepare(s.ctx);
  EXPECT_GE(c.score(single(stand, 0.0), s.ctx), 0.0);
}

// The planner's approach threshold is half the benchmark's 0.05 m/s: creeping at 0.04 m/s toward
// a person 0.2 m away is approaching them (a sample just under the benchmark's threshold is not
// the robot's true speed toward them); 0.02 m/s is not.
TEST(PlannerFloors, CreepingTowardAPersonInsideTheFloorIsApproaching) {
  EXPECT_LT(ClearanceCritic::kApproachSpeed, 0.05);
  test_support::CriticScene s;
  s.fp.radius = 0.3;
  s.prepare();
  ClearanceCritic c;
  c.person_floor = 0.30;
  Obstacle person(0.7, 0.0, 0.0, 0.0, 0.2);  // 0.2 m from the robot's disc, standing
  person.walked = true;
  s.obstacles = {person};
  c.prepare(s.ctx);
  auto creep = [](double v) {
    std::vector<TrajPose> poses;
    for (int k = 1; k <= 20; ++k) poses.push_back(tp(v * 0.1 * k, 0.0, 0.0));
    return poses;
  };
  const std::vector<TrajPose> at4 = creep(0.04), at2 = creep(0.02);
  EXPECT_LT(c.score(single(at4, 0.04), s.ctx), 0.0);
  EXPECT_GE(c.score(single(at2, 0.02), s.ctx), 0.0);
}

// The rectangle robot at 0.3 m/s; a gap 0.3 m ahead of its front whose lethal cells leave 0.075 m
// to each side of the footprint: every normal rollout enters it.
TEST(PlannerFloors, NoSampleKeepsTheFloorAStopThatSaysSo) {
  test_support::Scene s;
  for (int ix = 0; ix < 80; ++ix) {
    const double x = -2.0 + (ix + 0.5) * 0.05;
    if (x < 0.6 || x > 1.6) continue;
    for (int iy = 0; iy < 80; ++iy) {
      const double y = -2.0 + (iy + 0.5) * 0.05;
      if (std::fabs(y) >= 0.32) s.cells[iy * 80 + ix] = cost::kLethal;  // centres at |y| = 0.325
    }
  }
  DWAParams p;
  p.use_window_expansion = false;
  p.use_rotate_in_place = false;
  ImprovedDWA dwa(p);
  DWAResult r;
  dwa.compute(s.grid, Pose2D(0, 0, 0), 0.3, 0.0, s.path.data(), s.n(), s.none, r);
  EXPECT_EQ(r.mode, DWAMode::kNoValidCommand);
  EXPECT_EQ(r.v, 0.0);
  EXPECT_EQ(r.n_admissible, 0);
  EXPECT_NE(r.reason.find("safety floor"), std::string::npos) << r.reason;
  EXPECT_NE(r.reason.find("min_trunk_clearance 0.1 m"), std::string::npos) << r.reason;
  // Without the floor the padding alone lets it in.
  p.min_trunk_clearance = 0.0;
  ImprovedDWA old(p);
  old.compute(s.grid, Pose2D(0, 0, 0), 0.3, 0.0, s.path.data(), s.n(), s.none, r);
  EXPECT_GT(r.n_admissible, 0) << r.reason;
  EXPECT_GT(r.v, 0.0);
}

namespace {
// A stopped robot at the origin facing +x; a person (radius 0.25) 1.2 m ahead walks at it at
// 0.4 m/s. `wall_x`: lethal cells behind the robot from there back (0: none).
DWAResult personComing(double min_vel_x, double wall_x) {
  test_support::Scene s;
  if (wall_x != 0.0)
    for (int ix = 0; ix < 80; ++ix)
      if (-2.0 + (ix + 0.5) * 0.05 <= wall_x)
        for (int iy = 0; iy < 80; ++iy) s.cells[iy * 80 + ix] = cost::kLethal;
  DWAParams p;
  p.min_vel_x = min_vel_x;
  ImprovedDWA dwa(p);
  DWAResult r;
  const std::vector<Obstacle> person{Obstacle(1.2, 0.0, -0.4, 0.0, 0.25)};
  dwa.compute(s.grid, Pose2D(0, 0, 0), 0.0, 0.0, s.path.data(), s.n(), person, r);
  return r;
}
}  // namespace

TEST(PlannerFloors, APersonComingAtAStoppedRobotBacksItAwayWhenTheBackIsFree) {
  const DWAResult r = personComing(-0.2, 0.0);
  // From standing, one control period at acc_lim_x 0.5 m/s^2 reaches -0.05 m/s.
  EXPECT_LT(r.v, 0.0) << r.reason;
  EXPECT_GE(r.v, -0.05 - 1e-9);
  EXPECT_EQ(r.mode, DWAMode::kEscape);
  EXPECT_NE(r.reason.find("backing away"), std::string::npos) << r.reason;
  ASSERT_GT(r.trajectory.size(), 1u);
  EXPECT_LT(r.trajectory.back().x, 0.0);
}

TEST(PlannerFloors, APersonComingAtAStoppedRobotWithTheBackBlockedStops) {
  // Lethal cells from x = -0.375 back: the rear (x = -0.3) is 0.05-0.075 m from them, inside
  // the trunk floor already; backing off would only bring it closer.
  const DWAResult r = personComing(-0.2, -0.375);
  EXPECT_EQ(r.v, 0.0) << r.reason;
  EXPECT_EQ(r.w, 0.0);
  EXPECT_NE(r.reason.find("space behind is not free"), std::string::npos) << r.reason;
}

TEST(PlannerFloors, WithoutReverseInTheLimitsTheRobotStopsAndSaysWhy) {
  const DWAResult r = personComing(0.0, 0.0);
  EXPECT_EQ(r.v, 0.0);
  EXPECT_NE(r.reason.find("reversing is outside the limits"), std::string::npos) << r.reason;
}

TEST(PlannerFloors, TraditionalPresetHasNoFloors) {
  DWAParams t;
  ASSERT_TRUE(DWAParams::preset("traditional", t));
  EXPECT_EQ(t.min_trunk_clearance, 0.0);
  EXPECT_EQ(t.min_person_clearance, 0.0);
  EXPECT_EQ(AStarParams::preset("traditional").min_trunk_clearance, 0.0);
  DWAParams bad;
  bad.min_trunk_clearance = -0.1;
  EXPECT_NE(bad.validate().find("min_trunk_clearance"), std::string::npos);
  bad = DWAParams();
  bad.min_person_clearance = NAN;
  EXPECT_FALSE(bad.validate().empty());
}

// A* on 0.05 m cells: one lethal cell on the straight line (centre (2.025, 1.025)). The clearance
// penalty alone passes it at about r_safe (0.4 m); the floor keeps inscribed_radius + 0.10.
TEST(PlannerFloors, AStarKeepsTheTrunkFloorWhereRoomExists) {
  const int w = 81, h = 41;
  std::vector<std::uint8_t> c(w * h, 0);
  c[20 * w + 40] = cost::kLethal;
  const GridView g(c.data(), w, h, 0.05, 0, 0);
  AStarParams p;
  ImprovedAStar with(p);
  const auto r = with.plan(g, Pose2D(0.025, 1.025, 0), Pose2D(4.025, 1.025, 0));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_GE(r.min_clearance, p.inscribed_radius + p.min_trunk_clearance - 1e-6);
  EXPECT_EQ(r.message.find("min_trunk_clearance"), std::string::npos) << r.message;
  p.min_trunk_clearance = 0.0;
  ImprovedAStar without(p);
  const auto r0 = without.plan(g, Pose2D(0.025, 1.025, 0), Pose2D(4.025, 1.025, 0));
  ASSERT_TRUE(r0.ok()) << r0.message;
  EXPECT_LT(r0.min_clearance, 0.43 - 1e-6);
}

TEST(PlannerFloors, AStarWithoutRoomForTheFloorPlansOnTheInscribedRadiusAndSaysSo) {
  // Walls on rows 0 and 15 (centres y = 0.025, 0.775): the corridor's cells are at most 0.35 m
  // from a wall, above inscribed_radius 0.33 but below 0.43.
  const int w = 81, h = 16;
  std::vector<std::uint8_t> c(w * h, 0);
  for (int ix = 0; ix < w; ++ix) c[ix] = c[15 * w + ix] = cost::kLethal;
  const GridView g(c.data(), w, h, 0.05, 0, 0);
  ImprovedAStar a{AStarParams()};
  const auto r = a.plan(g, Pose2D(0.525, 0.375, 0), Pose2D(3.525, 0.375, 0));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.min_clearance, 0.35, 1e-6);
  EXPECT_NE(r.message.find("planned on inscribed_radius alone"), std::string::npos) << r.message;
}
