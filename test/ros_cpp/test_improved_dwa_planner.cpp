// orchard_plugins/ImprovedDWAPlanner inside a Costmap2DROS (odom frame) with a plan in the map
// frame: tf2 moves the plan, the robot drives along it, stops at the goal, asks for a re-plan on
// a lateral error above replan_lateral_error (computeVelocityCommands false), and takes
// dynamic_reconfigure changes only when DWAParams::validate() accepts them.
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include <geometry_msgs/Twist.h>
#include <gtest/gtest.h>

#include "improved_dwa_planner.h"
#include "test_fixtures.h"
#ifdef ORCHARD_WITH_MBF
#include <mbf_msgs/ExePathResult.h>
#endif

namespace ot = orchard_test;
using orchard_plugins::DWAMode;
using orchard_plugins::ImprovedDWAPlanner;

namespace {

// map -> odom is (1.0, 0.5, 0); the plan runs along y_map = 2.5 (y_odom = 2.0) from x_map = 2.0
// to 5.5 (x_odom 1.0 to 4.5).
constexpr double kMapOdomX = 1.0, kMapOdomY = 0.5;

class DWAPlannerTest : public ::testing::Test {
 protected:
  static void SetUpTestCase() {
    tf_.reset(new tf2_ros::Buffer());
    tf_->setUsingDedicatedThread(true);  // filled by hand: lookups with a timeout may wait
    ot::setTransform(*tf_, "map", "odom", kMapOdomX, kMapOdomY, 0.0, true);
    setRobot(1.0, 2.0, 0.0);
    costmap_ = ot::bareCostmap("dwa_costmap", "odom", 6.0, 5.0, *tf_);
    costmap_2d::Costmap2D& cm = *costmap_->getCostmap();
    for (unsigned j = 0; j < cm.getSizeInCellsY(); ++j)
      for (unsigned i = 0; i < cm.getSizeInCellsX(); ++i) cm.setCost(i, j, costmap_2d::FREE_SPACE);
  }
  static void TearDownTestCase() {
    costmap_.reset();
    tf_.reset();
  }
  /// odom -> base_link, stamped now (Costmap2DROS::getRobotPose reads the latest).
  static void setRobot(double x, double y, double yaw) {
    ros::Duration(0.002).sleep();  // a new stamp: tf2 ignores a repeated one
    ot::setTransform(*tf_, "odom", "base_link", x, y, yaw, false);
  }
  static std::vector<geometry_msgs::PoseStamped> straightPlan() {
    std::vector<geometry_msgs::PoseStamped> plan;
    for (int i = 0; i <= 70; ++i) plan.push_back(ot::poseStamped("map", 2.0 + 0.05 * i, 2.5));
    return plan;
  }
  static std::unique_ptr<ImprovedDWAPlanner> planner(const std::string& name) {
    std::unique_ptr<ImprovedDWAPlanner> p(new ImprovedDWAPlanner());
    p->initialize(name, tf_.get(), costmap_.get());
    return p;
  }
  static std::unique_ptr<tf2_ros::Buffer> tf_;
  static std::unique_ptr<costmap_2d::Costmap2DROS> costmap_;
};
std::unique_ptr<tf2_ros::Buffer> DWAPlannerTest::tf_;
std::unique_ptr<costmap_2d::Costmap2DROS> DWAPlannerTest::costmap_;

TEST_F(DWAPlannerTest, DrivesAlongThePlanTransformedIntoTheLocalFrame) {
  auto p = planner("dwa_drive");
  setRobot(1.0, 2.0, 0.0);
  ASSERT_TRUE(p->setPlan(straightPlan()));
  geometry_msgs::Twist cmd;
  ASSERT_TRUE(p->computeVelocityCommands(cmd)) << p->lastResult().reason;
  // From standstill the dynamic window allows acc_lim_x * controller_period = 0.05 m/s.
  EXPECT_GT(cmd.linear.x, 0.0);
  EXPECT_LE(cmd.linear.x, 0.05 + 1e-9);
  EXPECT_LT(std::fabs(cmd.angular.z), 0.2);
  EXPECT_FALSE(p->isGoalReached());
  EXPECT_EQ(p->lastResult().mode, DWAMode::kNormal) << p->lastResult().reason;
  // The sub-goal is lookahead (0.5 m) ahead on the plan, in the odom frame.
  EXPECT_NEAR(p->lastResult().sub_goal.x, 1.5, 0.06);
  EXPECT_NEAR(p->lastResult().sub_goal.y, 2.0, 1e-6);
  EXPECT_NEAR(p->lastResult().lateral_error, 0.0, 1e-6);
}

TEST_F(DWAPlannerTest, StopsAndReportsTheGoalReached) {
  auto p = planner("dwa_goal");
  setRobot(4.42, 2.03, 0.05);  // within xy_goal_tolerance 0.2 m and yaw_goal_tolerance 0.3 rad
  ASSERT_TRUE(p->setPlan(straightPlan()));
  geometry_msgs::Twist cmd;
  EXPECT_TRUE(p->computeVelocityCommands(cmd)) << p->lastResult().reason;
  EXPECT_EQ(p->lastResult().mode, DWAMode::kGoalReached);
  EXPECT_TRUE(p->isGoalReached());
  EXPECT_DOUBLE_EQ(cmd.linear.x, 0.0);
  EXPECT_DOUBLE_EQ(cmd.angular.z, 0.0);
  // A new plan clears it.
  setRobot(1.0, 2.0, 0.0);
  ASSERT_TRUE(p->setPlan(straightPlan()));
  EXPECT_FALSE(p->isGoalReached());
}

TEST_F(DWAPlannerTest, LateralErrorAboveTheRedLineAsksForANewPlan) {
  auto p = planner("dwa_replan");
  setRobot(2.0, 2.5, 0.0);  // 0.5 m beside the plan > replan_lateral_error 0.3 m
  ASSERT_TRUE(p->setPlan(straightPlan()));
  geometry_msgs::Twist cmd;
  EXPECT_FALSE(p->computeVelocityCommands(cmd));
  EXPECT_EQ(p->lastResult().mode, DWAMode::kReplan) << p->lastResult().reason;
  EXPECT_NEAR(std::fabs(p->lastResult().lateral_error), 0.5, 0.03);
  EXPECT_DOUBLE_EQ(cmd.linear.x, 0.0);
  setRobot(1.0, 2.0, 0.0);
}

TEST_F(DWAPlannerTest, NoPlanOrNoTransformFailsWithoutCommand) {
  auto p = planner("dwa_noplan");
  setRobot(1.0, 2.0, 0.0);
  geometry_msgs::Twist cmd;
  cmd.linear.x = 1.0;
  EXPECT_FALSE(p->computeVelocityCommands(cmd));
  EXPECT_DOUBLE_EQ(cmd.linear.x, 0.0);
  EXPECT_FALSE(p->setPlan({}));
  EXPECT_FALSE(p->computeVelocityCommands(cmd));
  std::vector<geometry_msgs::PoseStamped> elsewhere = straightPlan();
  for (auto& q : elsewhere) q.header.frame_id = "nowhere";
  ASSERT_TRUE(p->setPlan(elsewhere));
  EXPECT_FALSE(p->computeVelocityCommands(cmd));
  EXPECT_DOUBLE_EQ(cmd.linear.x, 0.0);
  EXPECT_FALSE(p->isGoalReached());
}

TEST_F(DWAPlannerTest, DynamicReconfigureValidatesAndTakesEffect) {
  auto p = planner("dwa_dyn");
  const std::string ns = ros::this_node::getName() + "/dwa_dyn";
  std::string echoed;
  ASSERT_TRUE(ot::reconfigure(ns, "target_vel_x", 0.2, &echoed));
  EXPECT_DOUBLE_EQ(p->params().target_vel_x, 0.2);
  EXPECT_EQ(echoed, "0.2");
  // target_vel_x above max_vel_x (0.5) is in the .cfg's range but fails validate(): refused.
  ASSERT_TRUE(ot::reconfigure(ns, "target_vel_x", 0.9, &echoed));
  EXPECT_DOUBLE_EQ(p->params().target_vel_x, 0.2);
  EXPECT_EQ(echoed, "0.2");
  // The threat thresholds out of order: refused.
  ASSERT_TRUE(ot::reconfigure(ns, "threat_warn_on", 0.1));
  EXPECT_DOUBLE_EQ(p->params().threat_warn_on, 0.25);
  // Switching the re-plan trigger off changes what the next cycle does with a lateral error.
  ASSERT_TRUE(ot::reconfigure(ns, "use_replan_trigger", false));
  EXPECT_FALSE(p->params().use_replan_trigger);
  setRobot(2.0, 2.5, 0.0);
  ASSERT_TRUE(p->setPlan(straightPlan()));
  geometry_msgs::Twist cmd;
  EXPECT_TRUE(p->computeVelocityCommands(cmd)) << p->lastResult().reason;
  EXPECT_NE(p->lastResult().mode, DWAMode::kReplan);
  ASSERT_TRUE(ot::reconfigure(ns, "use_replan_trigger", true));
  EXPECT_FALSE(p->computeVelocityCommands(cmd));
  EXPECT_EQ(p->lastResult().mode, DWAMode::kReplan);
  setRobot(1.0, 2.0, 0.0);
  // An integer field.
  ASSERT_TRUE(ot::reconfigure(ns, "vx_samples", 7, &echoed));
  EXPECT_EQ(p->params().vx_samples, 7);
}

TEST_F(DWAPlannerTest, PresetTraditionalSurvivesTheReconfigureServer) {
  ros::NodeHandle("~/dwa_trad").setParam("preset", std::string("traditional"));
  auto p = planner("dwa_trad");
  EXPECT_FALSE(p->params().use_conflict_cone);
  EXPECT_FALSE(p->params().use_rolling_subgoal);
  bool cone = true;
  EXPECT_TRUE(ros::NodeHandle("~/dwa_trad").getParam("use_conflict_cone", cone));
  EXPECT_FALSE(cone);
}

#ifdef ORCHARD_WITH_MBF
TEST_F(DWAPlannerTest, MoveBaseFlexInterface) {
  auto p = planner("dwa_mbf");
  mbf_costmap_core::CostmapController& mbf = *p;
  setRobot(1.0, 2.0, 0.0);
  ASSERT_TRUE(mbf.setPlan(straightPlan()));
  geometry_msgs::TwistStamped vel, cmd;
  std::string message;
  const auto pose = ot::poseStamped("odom", 1.0, 2.0);
  EXPECT_EQ(mbf.computeVelocityCommands(pose, vel, cmd, message), mbf_msgs::ExePathResult::SUCCESS)
      << message;
  EXPECT_GT(cmd.twist.linear.x, 0.0);
  EXPECT_FALSE(mbf.isGoalReached(0.2, 0.3));
  EXPECT_TRUE(mbf.cancel());
  EXPECT_EQ(mbf.computeVelocityCommands(pose, vel, cmd, message), mbf_msgs::ExePathResult::CANCELED);
  EXPECT_DOUBLE_EQ(cmd.twist.linear.x, 0.0);
  ASSERT_TRUE(mbf.setPlan(straightPlan()));
  EXPECT_EQ(mbf.computeVelocityCommands(pose, vel, cmd, message), mbf_msgs::ExePathResult::SUCCESS);
  const auto beside = ot::poseStamped("odom", 2.0, 2.5);
  EXPECT_EQ(mbf.computeVelocityCommands(beside, vel, cmd, message),
            mbf_msgs::ExePathResult::MISSED_PATH);
}
#endif

TEST(DWAPlannerUninitialized, FailsCleanly) {
  ImprovedDWAPlanner p;
  geometry_msgs::Twist cmd;
  EXPECT_FALSE(p.setPlan({}));
  EXPECT_FALSE(p.computeVelocityCommands(cmd));
  EXPECT_FALSE(p.isGoalReached());
#ifdef ORCHARD_WITH_MBF
  geometry_msgs::TwistStamped vel, out;
  std::string message;
  EXPECT_EQ(p.computeVelocityCommands(geometry_msgs::PoseStamped(), vel, out, message),
            mbf_msgs::ExePathResult::NOT_INITIALIZED);
#endif
}

}  // namespace
