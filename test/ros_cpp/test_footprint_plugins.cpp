// Both plugins plan for the robot the costmap describes: a round robot (`robot_radius`) and a
// non-rectangular polygon (`footprint`) set on a real Costmap2DROS, footprint changes at run
// time, the explicit override, and the re-plan cause counts.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <costmap_2d/cost_values.h>
#include <geometry_msgs/Point.h>
#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>

#include "improved_astar_planner.h"
#include "improved_dwa_planner.h"
#include "ros_utils.h"
#include "test_fixtures.h"

namespace ot = orchard_test;
using orchard_plugins::DWAMode;
using orchard_plugins::ImprovedAStarPlanner;
using orchard_plugins::ImprovedDWAPlanner;

namespace {

constexpr double kX0 = 2.0, kY0 = 1.0, kPitch = 2.0, kTrunk = 0.075;

// The nose polygon of test/cpp/test_footprint.cpp: a 0.6 x 0.5 body with a tool to x = 0.6.
const char* kNose = "[[0.3, 0.25], [-0.3, 0.25], [-0.3, -0.25], [0.3, -0.25], [0.3, -0.05], [0.6, -0.05], "
                    "[0.6, 0.05], [0.3, 0.05]]";

/// What an inflation layer gives for `inscribed`: 253 within it of a lethal cell (the lattice's
/// trunks), the rest unchanged.
void markInscribed(costmap_2d::Costmap2D& cm, double inscribed) {
  for (unsigned j = 0; j < cm.getSizeInCellsY(); ++j)
    for (unsigned i = 0; i < cm.getSizeInCellsX(); ++i) {
      double wx, wy;
      cm.mapToWorld(i, j, wx, wy);
      if (cm.getCost(i, j) != costmap_2d::LETHAL_OBSTACLE &&
          ot::trunkDistance(cm, wx, wy, kX0, kY0, kPitch) - kTrunk <= inscribed)
        cm.setCost(i, j, costmap_2d::INSCRIBED_INFLATED_OBSTACLE);
    }
}

std::vector<geometry_msgs::Point> points(const std::vector<std::pair<double, double>>& xy) {
  std::vector<geometry_msgs::Point> out;
  for (const auto& v : xy) {
    geometry_msgs::Point pt;
    pt.x = v.first;
    pt.y = v.second;
    out.push_back(pt);
  }
  return out;
}

int posesOnInscribed(const costmap_2d::Costmap2D& cm, const std::vector<geometry_msgs::PoseStamped>& plan) {
  int n = 0;
  for (const auto& q : plan) {
    unsigned i, j;
    if (cm.worldToMap(q.pose.position.x, q.pose.position.y, i, j) &&
        cm.getCost(i, j) >= costmap_2d::INSCRIBED_INFLATED_OBSTACLE && cm.getCost(i, j) != costmap_2d::NO_INFORMATION)
      ++n;
  }
  return n;
}

class FootprintPluginTest : public ::testing::Test {
 protected:
  static void SetUpTestCase() {
    tf_.reset(new tf2_ros::Buffer());
    tf_->setUsingDedicatedThread(true);
    ot::setTransform(*tf_, "map", "base_link", 0.5, 2.0, 0.0, true);
    round_ = ot::bareCostmap("round_costmap", "map", 10.0, 6.0, *tf_,
                             [](ros::NodeHandle& nh) { nh.setParam("robot_radius", 0.46); });
    ot::drawOrchard(*round_->getCostmap(), kX0, kY0, kPitch, kTrunk);
    markInscribed(*round_->getCostmap(), 0.46);
    nose_ = ot::bareCostmap("nose_costmap", "map", 10.0, 6.0, *tf_,
                            [](ros::NodeHandle& nh) { nh.setParam("footprint", std::string(kNose)); });
  }
  static void TearDownTestCase() {
    round_.reset();
    nose_.reset();
    tf_.reset();
  }
  static void clear(costmap_2d::Costmap2D& cm) {
    for (unsigned j = 0; j < cm.getSizeInCellsY(); ++j)
      for (unsigned i = 0; i < cm.getSizeInCellsX(); ++i) cm.setCost(i, j, costmap_2d::FREE_SPACE);
  }
  /// A lethal cell at (x, y) of the map frame.
  static void lethalAt(costmap_2d::Costmap2D& cm, double x, double y) {
    unsigned i, j;
    ASSERT_TRUE(cm.worldToMap(x, y, i, j));
    cm.setCost(i, j, costmap_2d::LETHAL_OBSTACLE);
  }
  static std::vector<geometry_msgs::PoseStamped> straightPlan() {
    std::vector<geometry_msgs::PoseStamped> plan;
    for (int i = 0; i <= 70; ++i) plan.push_back(ot::poseStamped("map", 0.5 + 0.05 * i, 2.0));
    return plan;
  }
  /// One cycle from (0.5, 2.0) at rest: true when the planner says the robot is already in collision.
  static bool inCollision(ImprovedDWAPlanner& p) {
    geometry_msgs::Twist cmd;
    EXPECT_TRUE(p.setPlan(straightPlan()));
    const bool ok = p.computeVelocityCommands(cmd);
    const bool hit = p.lastResult().mode == DWAMode::kNoValidCommand &&
                     p.lastResult().reason.find("already in collision") != std::string::npos;
    EXPECT_TRUE(!hit || !ok);
    return hit;
  }
  static std::unique_ptr<tf2_ros::Buffer> tf_;
  static std::unique_ptr<costmap_2d::Costmap2DROS> round_, nose_;
};
std::unique_ptr<tf2_ros::Buffer> FootprintPluginTest::tf_;
std::unique_ptr<costmap_2d::Costmap2DROS> FootprintPluginTest::round_, FootprintPluginTest::nose_;

TEST_F(FootprintPluginTest, RoundRobotAStarKeepsOffInscribedCells) {
  // costmap_2d's inscribed radius for robot_radius 0.46 m, not the parameter's 0.25 m.
  // (plus costmap_2d's footprint_padding 0.01 m)
  EXPECT_NEAR(round_->getLayeredCostmap()->getInscribedRadius(), 0.46, 0.015);
  std::unique_ptr<ImprovedAStarPlanner> p(new ImprovedAStarPlanner());
  p->initialize("astar_round", round_.get());
  const auto start = ot::poseStamped("map", 0.5, 2.0), goal = ot::poseStamped("map", 9.0, 4.0);
  std::vector<geometry_msgs::PoseStamped> plan;
  ASSERT_TRUE(p->makePlan(start, goal, plan)) << p->lastResult().message;
  EXPECT_EQ(posesOnInscribed(*round_->getCostmap(), plan), 0);
  for (const auto& q : plan)
    ASSERT_GE(ot::trunkDistance(*round_->getCostmap(), q.pose.position.x, q.pose.position.y, kX0, kY0, kPitch) -
                  kTrunk, 0.46 - 0.05);
  // The user may ask for 253 cells (and the parameter's radius): the path then uses them.
  ros::NodeHandle nh("~/astar_round_allowed");
  nh.setParam("allow_inscribed", true);
  nh.setParam("footprint_from_costmap", false);
  std::unique_ptr<ImprovedAStarPlanner> q(new ImprovedAStarPlanner());
  q->initialize("astar_round_allowed", round_.get());
  ASSERT_TRUE(q->makePlan(start, goal, plan)) << q->lastResult().message;
  EXPECT_GT(posesOnInscribed(*round_->getCostmap(), plan), 0);
}

TEST_F(FootprintPluginTest, RoundRobotDWAUsesTheCostmapCircle) {
  // The shape is under test, not unwedging: a cell a few centimetres inside the footprint is a
  // collision only without unwedge_depth (which forgives up to 0.05 m by default).
  ros::NodeHandle("~/dwa_round").setParam("unwedge_depth", 0.0);
  ros::NodeHandle("~/dwa_round_override").setParam("unwedge_depth", 0.0);
  std::unique_ptr<ImprovedDWAPlanner> p(new ImprovedDWAPlanner());
  p->initialize("dwa_round", tf_.get(), round_.get());
  const orchard_plugins::Footprint f = p->footprint();
  EXPECT_TRUE(f.circular);
  EXPECT_NEAR(f.circle_radius, 0.46, 0.02);  // footprint_padding 0.01 m per coordinate
  // The 2 m lattice's trunk (2, 3) is 1.8 m away: clear. A cell 0.42 m to the left of the robot
  // is inside the circle, outside the 0.6 x 0.5 rectangle of the parameters.
  costmap_2d::Costmap2D& cm = *round_->getCostmap();
  lethalAt(cm, 0.5, 2.42);
  EXPECT_TRUE(inCollision(*p));
  ros::NodeHandle nh("~/dwa_round_override");
  nh.setParam("footprint_from_costmap", false);
  std::unique_ptr<ImprovedDWAPlanner> own(new ImprovedDWAPlanner());
  own->initialize("dwa_round_override", tf_.get(), round_.get());
  EXPECT_FALSE(own->footprint().circular);
  EXPECT_FALSE(inCollision(*own)) << own->lastResult().reason;
  ot::drawOrchard(cm, kX0, kY0, kPitch, kTrunk);
  markInscribed(cm, 0.46);
}

TEST_F(FootprintPluginTest, NonRectangularPolygonAndItsChangeAtRunTime) {
  costmap_2d::Costmap2D& cm = *nose_->getCostmap();
  clear(cm);
  std::unique_ptr<ImprovedDWAPlanner> p(new ImprovedDWAPlanner());
  p->initialize("dwa_nose", tf_.get(), nose_.get());
  EXPECT_FALSE(p->footprint().circular);
  EXPECT_EQ(p->footprint().vertices.size(), 8u);
  // costmap_2d's footprint_padding (0.01 m) moves every vertex out per coordinate.
  EXPECT_NEAR(p->footprint().circumradius, std::hypot(0.61, 0.06), 1e-6);
  // A cell under the tool, 0.47 m ahead: outside the rectangle.
  lethalAt(cm, 0.97, 2.0);
  EXPECT_TRUE(inCollision(*p));
  // The costmap's footprint changes (a tool folded away): the next cycle follows it.
  nose_->setUnpaddedRobotFootprint(points({{0.3, 0.25}, {-0.3, 0.25}, {-0.3, -0.25}, {0.3, -0.25}}));
  EXPECT_FALSE(inCollision(*p)) << p->lastResult().reason;
  EXPECT_EQ(p->footprint().vertices.size(), 4u);
  clear(cm);
}

TEST_F(FootprintPluginTest, AStarFollowsTheCostmapFootprintAndWarnsOnAnOverride) {
  costmap_2d::Costmap2D& cm = *nose_->getCostmap();
  clear(cm);
  const std::vector<geometry_msgs::Point> before = nose_->getUnpaddedRobotFootprint();
  std::unique_ptr<ImprovedAStarPlanner> p(new ImprovedAStarPlanner());
  p->initialize("astar_follow", nose_.get());
  const auto start = ot::poseStamped("map", 0.5, 2.0), goal = ot::poseStamped("map", 9.0, 4.0);
  std::vector<geometry_msgs::PoseStamped> plan;
  ASSERT_TRUE(p->makePlan(start, goal, plan)) << p->lastResult().message;
  EXPECT_NEAR(p->inscribedRadiusInUse(), nose_->getLayeredCostmap()->getInscribedRadius(), 1e-9);
  EXPECT_NEAR(p->params().inscribed_radius, 0.33, 1e-9);  // the parameter itself is kept
  // A wider robot at run time: the next plan uses its inscribed radius.
  nose_->setUnpaddedRobotFootprint(points({{0.4, 0.4}, {-0.4, 0.4}, {-0.4, -0.4}, {0.4, -0.4}}));
  ASSERT_TRUE(p->makePlan(start, goal, plan)) << p->lastResult().message;
  EXPECT_NEAR(p->inscribedRadiusInUse(), 0.41, 1e-6);  // 0.4 + costmap_2d's 0.01 padding
  // The explicit override keeps the parameter (and says once that it is another robot).
  ros::NodeHandle nh("~/astar_override");
  nh.setParam("footprint_from_costmap", false);
  std::unique_ptr<ImprovedAStarPlanner> own(new ImprovedAStarPlanner());
  own->initialize("astar_override", nose_.get());
  ASSERT_TRUE(own->makePlan(start, goal, plan)) << own->lastResult().message;
  EXPECT_NEAR(own->inscribedRadiusInUse(), 0.33, 1e-9);
  nose_->setUnpaddedRobotFootprint(before);
}

TEST_F(FootprintPluginTest, ReplanCausesAreTheCoresReasonsCounted) {
  EXPECT_EQ(orchard_plugins::ros_utils::causeKey("no admissible trajectory (41 of 820 samples collide)"),
            "no admissible trajectory");
  EXPECT_EQ(orchard_plugins::ros_utils::causeKey("lateral error above replan_lateral_error"),
            "lateral error above replan_lateral_error");
  EXPECT_EQ(orchard_plugins::ros_utils::causeKey(""), "unknown");
  costmap_2d::Costmap2D& cm = *nose_->getCostmap();
  clear(cm);
  std::unique_ptr<ImprovedDWAPlanner> p(new ImprovedDWAPlanner());
  p->initialize("dwa_causes", tf_.get(), nose_.get());
  EXPECT_TRUE(p->replanCauses().empty());
  lethalAt(cm, 0.6, 2.0);  // under the robot
  EXPECT_TRUE(inCollision(*p));
  EXPECT_TRUE(inCollision(*p));
  const auto causes = p->replanCauses();
  ASSERT_EQ(causes.size(), 1u);
  EXPECT_EQ(causes.begin()->first, "robot footprint already in collision with the local costmap");
  EXPECT_EQ(causes.begin()->second, 2u);
  clear(cm);
}

}  // namespace
