// Dynamic window and eq. 2 pose update of the DWA's motion model.
#include <gtest/gtest.h>

#include <cmath>

#include "orchard_plugins/kinematics.h"

using namespace orchard_plugins;

TEST(DynamicWindow, ReachableInOnePeriodAndClipped) {
  KinematicLimits lim;  // v 0..0.5, |w| <= 1, a 0.5, alpha 1.5
  // From (0.3, 0): +-0.5*0.1 = 0.05 m/s, +-1.5*0.1 = 0.15 rad/s.
  DynamicWindow d = dynamicWindow(0.3, 0.0, lim, 0.1);
  EXPECT_NEAR(d.v_min, 0.25, 1e-12);
  EXPECT_NEAR(d.v_max, 0.35, 1e-12);
  EXPECT_NEAR(d.w_min, -0.15, 1e-12);
  EXPECT_NEAR(d.w_max, 0.15, 1e-12);
  // At the speed limits the window is clipped: from (0.48, 0.95): v <= 0.5, w <= 1.0.
  d = dynamicWindow(0.48, 0.95, lim, 0.1);
  EXPECT_NEAR(d.v_max, 0.5, 1e-12);
  EXPECT_NEAR(d.v_min, 0.43, 1e-12);
  EXPECT_NEAR(d.w_max, 1.0, 1e-12);
  EXPECT_NEAR(d.w_min, 0.80, 1e-12);
  // Standing still with min_vel_x = 0: no reversing.
  d = dynamicWindow(0.0, 0.0, lim, 0.1);
  EXPECT_DOUBLE_EQ(d.v_min, 0.0);
  EXPECT_NEAR(d.v_max, 0.05, 1e-12);
}

TEST(DynamicWindow, OutOfLimitsOrNanVelocityIsClampedNeverEmpty) {
  KinematicLimits lim;
  DynamicWindow d = dynamicWindow(2.0, -5.0, lim, 0.1);
  EXPECT_LE(d.v_min, d.v_max);
  EXPECT_LE(d.w_min, d.w_max);
  EXPECT_NEAR(d.v_max, 0.5, 1e-12);
  EXPECT_NEAR(d.w_min, -1.0, 1e-12);
  d = dynamicWindow(std::nan(""), std::nan(""), lim, 0.1);
  EXPECT_TRUE(d.contains(0.0, 0.0));
}

TEST(Kinematics, Eq2PoseUpdate) {
  // x' = x + v dt cos(yaw), y' = y + v dt sin(yaw), yaw' = yaw + w dt.
  const Pose2D p(1.0, 2.0, 0.5);
  const Pose2D q = propagate(p, 0.4, 0.3, 0.1);
  EXPECT_NEAR(q.x, 1.0 + 0.04 * std::cos(0.5), 1e-12);
  EXPECT_NEAR(q.y, 2.0 + 0.04 * std::sin(0.5), 1e-12);
  EXPECT_NEAR(q.yaw, 0.53, 1e-12);
  // Wraps the yaw.
  EXPECT_NEAR(propagate(Pose2D(0, 0, 3.1), 0.0, 1.0, 0.1).yaw, 3.2 - 2 * M_PI, 1e-12);
}

TEST(Kinematics, LimitsValidation) {
  KinematicLimits lim;
  EXPECT_EQ(lim.validate(), "");
  lim.min_vel_x = 0.6;  // above max_vel_x
  EXPECT_NE(lim.validate().find("min_vel_x"), std::string::npos);
  lim = KinematicLimits();
  lim.acc_lim_theta = 0.0;
  EXPECT_NE(lim.validate(), "");
  lim = KinematicLimits();
  lim.max_vel_x = std::nan("");
  EXPECT_NE(lim.validate(), "");
  EXPECT_NEAR(brakingDistance(0.3, 0.5), 0.09, 1e-12);
}
