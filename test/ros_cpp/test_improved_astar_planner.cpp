// orchard_plugins/ImprovedAStarPlanner inside a Costmap2DROS: plans through a small orchard
// (0.15 m trunks at x = 2, 4, 6, 8 m and y = 1, 3, 5 m of a 10 x 6 m costmap), refuses goals in a
// trunk or off the map, honours default_tolerance, and takes dynamic_reconfigure changes only
// when AStarParams::validate() accepts them.
#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nav_msgs/Path.h>

#include "improved_astar_planner.h"
#include "test_fixtures.h"
#ifdef ORCHARD_WITH_MBF
#include <mbf_msgs/GetPathResult.h>
#endif

namespace ot = orchard_test;
using orchard_plugins::ImprovedAStarPlanner;
using orchard_plugins::PlanStatus;

namespace {

constexpr double kX0 = 2.0, kY0 = 1.0, kPitch = 2.0, kTrunk = 0.075;

class AStarPlannerTest : public ::testing::Test {
 protected:
  static void SetUpTestCase() {
    tf_.reset(new tf2_ros::Buffer());
    tf_->setUsingDedicatedThread(true);  // filled by hand: lookups with a timeout may wait
    ot::setTransform(*tf_, "map", "base_link", 0.5, 2.0, 0.0, true);
    costmap_ = ot::bareCostmap("astar_costmap", "map", 10.0, 6.0, *tf_);
    ot::drawOrchard(*costmap_->getCostmap(), kX0, kY0, kPitch, kTrunk);
  }
  static void TearDownTestCase() {
    costmap_.reset();
    tf_.reset();
  }
  static std::unique_ptr<ImprovedAStarPlanner> planner(const std::string& name) {
    std::unique_ptr<ImprovedAStarPlanner> p(new ImprovedAStarPlanner());
    p->initialize(name, costmap_.get());
    return p;
  }
  static std::unique_ptr<tf2_ros::Buffer> tf_;
  static std::unique_ptr<costmap_2d::Costmap2DROS> costmap_;
};
std::unique_ptr<tf2_ros::Buffer> AStarPlannerTest::tf_;
std::unique_ptr<costmap_2d::Costmap2DROS> AStarPlannerTest::costmap_;

TEST_F(AStarPlannerTest, PlansThroughTheOrchardKeepingRSafe) {
  auto p = planner("astar_plain");
  const auto start = ot::poseStamped("map", 0.5, 2.0);
  const auto goal = ot::poseStamped("map", 9.0, 4.0, 1.2);
  std::vector<geometry_msgs::PoseStamped> plan;
  double cost = -1.0;
  ASSERT_TRUE(p->makePlan(start, goal, plan, cost)) << p->lastResult().message;
  ASSERT_GE(plan.size(), 10u);
  EXPECT_EQ(p->lastResult().status, PlanStatus::kOk);
  EXPECT_NEAR(plan.front().pose.position.x, 0.5, 0.05);
  EXPECT_NEAR(plan.front().pose.position.y, 2.0, 0.05);
  // The goal pose itself (position and orientation) ends the plan.
  EXPECT_DOUBLE_EQ(plan.back().pose.position.x, 9.0);
  EXPECT_DOUBLE_EQ(plan.back().pose.position.y, 4.0);
  EXPECT_DOUBLE_EQ(plan.back().pose.orientation.z, goal.pose.orientation.z);
  // cost is the path length: at least the straight line, at most the L1 detour.
  EXPECT_GE(cost, std::hypot(8.5, 2.0));
  EXPECT_LE(cost, 8.5 + 2.0 + 0.5);
  EXPECT_NEAR(cost, p->lastResult().length, 1e-9);
  for (const auto& q : plan) {
    EXPECT_EQ(q.header.frame_id, "map");
    // r_safe 0.4 m from every trunk's surface: the 2 m lattice leaves room for it everywhere.
    EXPECT_GE(ot::trunkDistance(*costmap_->getCostmap(), q.pose.position.x, q.pose.position.y,
                                kX0, kY0, kPitch) - kTrunk, 0.4 - 0.05)
        << "at (" << q.pose.position.x << ", " << q.pose.position.y << ")";
  }
}

TEST_F(AStarPlannerTest, GoalInATrunkIsRefused) {
  auto p = planner("astar_trunk");
  std::vector<geometry_msgs::PoseStamped> plan(3);
  EXPECT_FALSE(p->makePlan(ot::poseStamped("map", 0.5, 2.0), ot::poseStamped("map", 6.0, 3.0), plan));
  EXPECT_TRUE(plan.empty());
  EXPECT_EQ(p->lastResult().status, PlanStatus::kGoalOccupied) << p->lastResult().message;
}

TEST_F(AStarPlannerTest, DefaultToleranceMovesABlockedGoalToAFreeCell) {
  ros::NodeHandle("~/astar_tolerance").setParam("default_tolerance", 0.5);
  auto p = planner("astar_tolerance");
  std::vector<geometry_msgs::PoseStamped> plan;
  ASSERT_TRUE(p->makePlan(ot::poseStamped("map", 0.5, 2.0), ot::poseStamped("map", 6.0, 3.0), plan))
      << p->lastResult().message;
  EXPECT_TRUE(p->lastResult().goal_adjusted);
  const auto& end = plan.back().pose.position;
  EXPECT_LE(std::hypot(end.x - 6.0, end.y - 3.0), 0.5 + 1e-6);
  EXPECT_GT(std::hypot(end.x - 6.0, end.y - 3.0), kTrunk);
  unsigned mx, my;
  ASSERT_TRUE(costmap_->getCostmap()->worldToMap(end.x, end.y, mx, my));
  EXPECT_EQ(costmap_->getCostmap()->getCost(mx, my), costmap_2d::FREE_SPACE);
}

TEST_F(AStarPlannerTest, BadGoalsGiveANamedStatusNotACrash) {
  auto p = planner("astar_bad");
  std::vector<geometry_msgs::PoseStamped> plan;
  const auto start = ot::poseStamped("map", 0.5, 2.0);
  EXPECT_FALSE(p->makePlan(start, ot::poseStamped("map", 20.0, 3.0), plan));
  EXPECT_EQ(p->lastResult().status, PlanStatus::kGoalOffMap);
  EXPECT_FALSE(p->makePlan(start, ot::poseStamped("map", -0.5, 3.0), plan));
  EXPECT_EQ(p->lastResult().status, PlanStatus::kGoalOffMap);
  auto nan_goal = ot::poseStamped("map", 5.0, 2.0);
  nan_goal.pose.position.x = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(p->makePlan(start, nan_goal, plan));
  EXPECT_EQ(p->lastResult().status, PlanStatus::kNonFiniteGoal);
  // A goal in another frame is refused (the plugin plans in the costmap's frame only).
  EXPECT_FALSE(p->makePlan(start, ot::poseStamped("odom", 5.0, 2.0), plan));
  EXPECT_TRUE(plan.empty());
  // Start in a trunk.
  EXPECT_FALSE(p->makePlan(ot::poseStamped("map", 4.0, 3.0), ot::poseStamped("map", 9.0, 4.0), plan));
  EXPECT_EQ(p->lastResult().status, PlanStatus::kStartOccupied);
}

TEST_F(AStarPlannerTest, PublishesThePlan) {
  auto p = planner("astar_pub");
  nav_msgs::Path::ConstPtr got;
  ros::NodeHandle nh;
  boost::function<void(const nav_msgs::Path::ConstPtr&)> cb =
      [&got](const nav_msgs::Path::ConstPtr& m) { got = m; };
  ros::Subscriber sub = nh.subscribe<nav_msgs::Path>(ros::this_node::getName() + "/astar_pub/plan", 1, cb);
  for (int i = 0; i < 50 && sub.getNumPublishers() == 0; ++i) ros::Duration(0.05).sleep();
  std::vector<geometry_msgs::PoseStamped> plan;
  ASSERT_TRUE(p->makePlan(ot::poseStamped("map", 0.5, 2.0), ot::poseStamped("map", 9.0, 2.0), plan));
  for (int i = 0; i < 50 && !got; ++i) ros::Duration(0.05).sleep();
  ASSERT_TRUE(got);
  EXPECT_EQ(got->poses.size(), plan.size());
  EXPECT_EQ(got->header.frame_id, "map");
}

TEST_F(AStarPlannerTest, DynamicReconfigureValidatesAndSwaps) {
  auto p = planner("astar_dyn");
  const std::string ns = ros::this_node::getName() + "/astar_dyn";
  std::string echoed;
  // Invalid (inside the .cfg's range [0, 0.5], but validate() wants corner_fraction > 0):
  // refused, the old value kept and reported back.
  ASSERT_TRUE(ot::reconfigure(ns, "corner_fraction", 0.0, &echoed));
  EXPECT_DOUBLE_EQ(p->params().corner_fraction, 0.5);
  EXPECT_EQ(echoed, "0.5");
  ASSERT_TRUE(ot::reconfigure(ns, "l1", 0.0, &echoed));  // l1 must be > 0
  EXPECT_DOUBLE_EQ(p->params().l1, 1.0);
  // Valid: taken, and used by the next plan.
  ASSERT_TRUE(ot::reconfigure(ns, "default_tolerance", 0.5, &echoed));
  EXPECT_DOUBLE_EQ(p->params().default_tolerance, 0.5);
  EXPECT_EQ(echoed, "0.5");
  std::vector<geometry_msgs::PoseStamped> plan;
  EXPECT_TRUE(p->makePlan(ot::poseStamped("map", 0.5, 2.0), ot::poseStamped("map", 6.0, 3.0), plan));
  ASSERT_TRUE(ot::reconfigureString(ns, "heuristic", "zero", &echoed));
  EXPECT_EQ(p->params().heuristic, orchard_plugins::Heuristic::kZero);
  ASSERT_TRUE(ot::reconfigureString(ns, "heuristic", "sideways", &echoed));
  EXPECT_EQ(p->params().heuristic, orchard_plugins::Heuristic::kZero);
  EXPECT_EQ(echoed, "zero");
  ASSERT_TRUE(ot::reconfigure(ns, "smooth", false));
  EXPECT_FALSE(p->params().smooth);
  // Every value is back on the parameter server, as the server reports it.
  double corner_fraction = 0.0;
  EXPECT_TRUE(ros::NodeHandle("~/astar_dyn").getParam("corner_fraction", corner_fraction));
  EXPECT_DOUBLE_EQ(corner_fraction, 0.5);
}

TEST_F(AStarPlannerTest, PresetTraditionalSurvivesTheReconfigureServer) {
  // The server must start from the loaded parameters (preset applied), not the .cfg defaults.
  ros::NodeHandle("~/astar_trad").setParam("preset", std::string("traditional"));
  auto p = planner("astar_trad");
  EXPECT_DOUBLE_EQ(p->params().l3, 0.0);
  EXPECT_FALSE(p->params().smooth);
  double l3 = -1.0;
  EXPECT_TRUE(ros::NodeHandle("~/astar_trad").getParam("l3", l3));
  EXPECT_DOUBLE_EQ(l3, 0.0);
}

#ifdef ORCHARD_WITH_MBF
TEST_F(AStarPlannerTest, MoveBaseFlexInterface) {
  auto p = planner("astar_mbf");
  mbf_costmap_core::CostmapPlanner& mbf = *p;
  std::vector<geometry_msgs::PoseStamped> plan;
  double cost = 0.0;
  std::string message;
  const auto start = ot::poseStamped("map", 0.5, 2.0);
  EXPECT_EQ(mbf.makePlan(start, ot::poseStamped("map", 9.0, 4.0), 0.0, plan, cost, message),
            mbf_msgs::GetPathResult::SUCCESS);
  EXPECT_GT(cost, 8.0);
  EXPECT_EQ(mbf.makePlan(start, ot::poseStamped("map", 6.0, 3.0), 0.0, plan, cost, message),
            mbf_msgs::GetPathResult::INVALID_GOAL);
  EXPECT_FALSE(message.empty());
  // The request's tolerance overrides default_tolerance (0 here) for that call only.
  EXPECT_EQ(mbf.makePlan(start, ot::poseStamped("map", 6.0, 3.0), 0.5, plan, cost, message),
            mbf_msgs::GetPathResult::SUCCESS);
  EXPECT_EQ(mbf.makePlan(start, ot::poseStamped("map", 6.0, 3.0), 0.0, plan, cost, message),
            mbf_msgs::GetPathResult::INVALID_GOAL);
  EXPECT_EQ(mbf.makePlan(start, ot::poseStamped("map", 20.0, 3.0), 0.0, plan, cost, message),
            mbf_msgs::GetPathResult::OUT_OF_MAP);
}
#endif

TEST(AStarPlannerUninitialized, MakePlanFailsCleanly) {
  ImprovedAStarPlanner p;
  std::vector<geometry_msgs::PoseStamped> plan(2);
  EXPECT_FALSE(p.makePlan(ot::poseStamped("map", 0, 0), ot::poseStamped("map", 1, 1), plan));
  EXPECT_TRUE(plan.empty());
}

}  // namespace
