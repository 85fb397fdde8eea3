#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>

#include "orchard_plugins/devices/diff_drive.h"

using namespace orchard_plugins;

TEST(WheelSpeeds, InverseOfEq1) {
  // v = 0.3, w = 1.0, B = 0.42: v_l = 0.3 - 0.21 = 0.09, v_r = 0.51.
  const WheelSpeeds s = wheelSpeedsFromTwist(0.3, 1.0, 0.42, 1.0);
  EXPECT_EQ(s.status, WheelCommandStatus::kOk);
  EXPECT_NEAR(s.left, 0.09, 1e-12);
  EXPECT_NEAR(s.right, 0.51, 1e-12);
  EXPECT_DOUBLE_EQ(s.scale, 1.0);
}

TEST(WheelSpeeds, SaturationKeepsCurvature) {
  // v_l = 0.79, v_r = 1.21 > 0.8: scale 0.8 / 1.21.
  const WheelSpeeds s = wheelSpeedsFromTwist(1.0, 1.0, 0.42, 0.8);
  EXPECT_EQ(s.status, WheelCommandStatus::kSaturated);
  EXPECT_NEAR(s.right, 0.8, 1e-12);
  EXPECT_NEAR(s.left, 0.79 * 0.8 / 1.21, 1e-12);
  const Twist2D t = twistFromWheelSpeeds(s.left, s.right, 0.42);
  EXPECT_NEAR(t.w / t.v, 1.0, 1e-12);  // curvature of the request
  EXPECT_FALSE(s.reason.empty());
}

TEST(WheelSpeeds, SpinInPlaceSaturates) {
  const WheelSpeeds s = wheelSpeedsFromTwist(0.0, 10.0, 0.42, 0.5);
  EXPECT_NEAR(s.left, -0.5, 1e-12);
  EXPECT_NEAR(s.right, 0.5, 1e-12);
}

TEST(WheelSpeeds, NonFiniteInputStops) {
  const WheelSpeeds s = wheelSpeedsFromTwist(std::nan(""), 0.1, 0.42, 1.0);
  EXPECT_EQ(s.status, WheelCommandStatus::kInvalidInput);
  EXPECT_EQ(s.left, 0.0);
  EXPECT_EQ(s.right, 0.0);
  const WheelSpeeds s2 = wheelSpeedsFromTwist(0.1, std::numeric_limits<double>::infinity(), 0.42, 1.0);
  EXPECT_EQ(s2.status, WheelCommandStatus::kInvalidInput);
}

TEST(WheelSpeeds, BadParametersThrow) {
  EXPECT_THROW(wheelSpeedsFromTwist(0.1, 0.1, 0.0, 1.0), std::invalid_argument);
  EXPECT_THROW(wheelSpeedsFromTwist(0.1, 0.1, 0.42, -1.0), std::invalid_argument);
  EXPECT_THROW(twistFromWheelSpeeds(0.1, 0.1, std::nan("")), std::invalid_argument);
}

TEST(Twist, Eq1) {
  const Twist2D t = twistFromWheelSpeeds(0.09, 0.51, 0.42);
  EXPECT_NEAR(t.v, 0.3, 1e-12);
  EXPECT_NEAR(t.w, 1.0, 1e-12);
}

TEST(Arc, QuarterCircle) {
  // v = 1, w = pi/2 for 1 s from the origin: radius 2/pi, ends at (2/pi, 2/pi), yaw pi/2.
  const Pose2D p = integrateArc(Pose2D(0, 0, 0), 1.0, M_PI / 2, 1.0);
  EXPECT_NEAR(p.x, 2.0 / M_PI, 1e-12);
  EXPECT_NEAR(p.y, 2.0 / M_PI, 1e-12);
  EXPECT_NEAR(p.yaw, M_PI / 2, 1e-12);
}

TEST(Arc, StraightAndNearStraightAgree) {
  const Pose2D a = integrateArc(Pose2D(1, 2, 0.3), 0.5, 0.0, 2.0);
  EXPECT_NEAR(a.x, 1 + std::cos(0.3), 1e-12);
  EXPECT_NEAR(a.y, 2 + std::sin(0.3), 1e-12);
  // Tiny turns, either side of the sinc series threshold: x = sin(w) / w ~ 1 - w^2/6,
  // y = (1 - cos(w)) / w ~ w / 2 (unit speed, 1 s).
  for (double w : {1e-6, 1.99e-4, 2.01e-4}) {
    const Pose2D b = integrateArc(Pose2D(0, 0, 0), 1.0, w, 1.0);
    EXPECT_NEAR(b.x, 1.0 - w * w / 6.0, 1e-12);
    EXPECT_NEAR(b.y, w / 2.0 - w * w * w / 24.0, 1e-15);
  }
}

TEST(Arc, ManySmallStepsEqualOneStep) {
  Pose2D p(0, 0, 0);
  for (int i = 0; i < 1000; ++i) p = integrateArc(p, 0.3, 0.7, 0.01);
  const Pose2D q = integrateArc(Pose2D(0, 0, 0), 0.3, 0.7, 10.0);
  EXPECT_NEAR(p.x, q.x, 1e-9);
  EXPECT_NEAR(p.y, q.y, 1e-9);
  EXPECT_NEAR(p.yaw, q.yaw, 1e-9);
}

TEST(Arc, WheelTravel) {
  // Left 0, right B * pi: turn by pi about the left wheel; centre moves by B along +y... to (0, B).
  const double B = 0.42;
  const Pose2D p = integrateWheelTravel(Pose2D(0, 0, 0), 0.0, B * M_PI, B);
  EXPECT_NEAR(p.x, 0.0, 1e-12);
  EXPECT_NEAR(p.y, B, 1e-12);
  EXPECT_NEAR(std::fabs(p.yaw), M_PI, 1e-12);
}
