// The footprint: rectangle, circle and any polygon (convex or not) as costmap_2d accepts it,
// its radii, covering circles and collision test, and the DWA checking that shape.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "orchard_plugins/footprint.h"
#include "orchard_plugins/improved_dwa.h"

#include "dwa_test_scene.h"

using namespace orchard_plugins;
using orchard_plugins::test_support::Scene;

namespace {
// A "U": 0.8 x 0.8 m with a 0.4 x 0.4 m notch open to the front (+x), e.g. a robot straddling a
// row of plants. Not convex.
std::vector<std::pair<double, double>> uShape() {
  return {{0.4, 0.4}, {-0.4, 0.4}, {-0.4, -0.4}, {0.4, -0.4}, {0.4, -0.2}, {0.0, -0.2}, {0.0, 0.2}, {0.4, 0.2}};
}
// A 0.6 x 0.5 body with a nose reaching x = 0.6 (a tool in front).
std::vector<std::pair<double, double>> noseShape() {
  return {{0.3, 0.25}, {-0.3, 0.25}, {-0.3, -0.25}, {0.3, -0.25}, {0.3, -0.05}, {0.6, -0.05}, {0.6, 0.05}, {0.3, 0.05}};
}
// Every sampled point of the outline lies inside some covering circle.
void expectCovered(const Footprint& f) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int inside = 0;
  for (int k = 0; k < 20000; ++k) {
    const double x = u(rng), y = u(rng);
    if (f.localDistance(x, y) > 0.0) continue;
    ++inside;
    bool covered = false;
    for (std::size_t j = 0; j < f.cx.size() && !covered; ++j)
      covered = std::hypot(x - f.cx[j], y - f.cy[j]) <= f.circle_radius + 1e-12;
    ASSERT_TRUE(covered) << x << ", " << y;
  }
  EXPECT_GT(inside, 100);
}
}  // namespace

TEST(Footprint, DefaultRectangleKeepsTheCoveringGrid) {
  Footprint f;
  f.build();
  EXPECT_TRUE(f.centred_box);
  EXPECT_FALSE(f.circular);
  // 0.60 x 0.50 at pitch <= 0.25: 3 x 2 cells of 0.2 x 0.25.
  ASSERT_EQ(f.cx.size(), 6u);
  EXPECT_NEAR(f.circle_radius, 0.5 * std::hypot(0.2, 0.25), 1e-12);
  EXPECT_NEAR(f.circumradius, std::hypot(0.3, 0.25), 1e-12);
  EXPECT_NEAR(f.inscribed, 0.25, 1e-12);
  EXPECT_DOUBLE_EQ(f.halfLength(), 0.3);
  EXPECT_DOUBLE_EQ(f.halfWidth(), 0.25);
  const TrajPose p;  // at the origin, heading +x
  EXPECT_NEAR(f.distanceTo(p, 0.5, 0.0), 0.2, 1e-12);
  EXPECT_NEAR(f.distanceTo(p, 0.6, 0.65), std::hypot(0.3, 0.4), 1e-12);
  EXPECT_EQ(f.distanceTo(p, 0.1, 0.1), 0.0);
  expectCovered(f);
}

TEST(Footprint, RadiiFollowCostmap2dForAPolygon) {
  // costmap_2d::calculateMinAndMaxDistances: nearest edge, farthest vertex.
  const auto r = polygonRadii({{0.5, 0.2}, {-0.3, 0.2}, {-0.3, -0.2}, {0.5, -0.2}});
  EXPECT_NEAR(r.first, 0.2, 1e-12);
  EXPECT_NEAR(r.second, std::hypot(0.5, 0.2), 1e-12);
  Footprint f;
  f.polygon = noseShape();
  f.build();
  EXPECT_NEAR(f.inscribed, 0.25, 1e-12);
  EXPECT_NEAR(f.circumradius, std::hypot(0.6, 0.05), 1e-12);
  EXPECT_DOUBLE_EQ(f.halfLength(), 0.6);
}

TEST(Footprint, RoundRobotIsOneExactCircle) {
  Footprint f;
  f.radius = 0.3;
  f.build();
  EXPECT_TRUE(f.circular);
  ASSERT_EQ(f.cx.size(), 1u);
  EXPECT_DOUBLE_EQ(f.circle_radius, 0.3);
  EXPECT_DOUBLE_EQ(f.inscribed, 0.3);
  EXPECT_DOUBLE_EQ(f.circumradius, 0.3);
  const TrajPose p;
  // (0.28, 0.22) is inside the default rectangle but 0.356 m from the centre.
  EXPECT_NEAR(f.distanceTo(p, 0.28, 0.22), std::hypot(0.28, 0.22) - 0.3, 1e-12);
  EXPECT_EQ(f.distanceTo(p, 0.1, -0.1), 0.0);
  // costmap_2d's robot_radius footprint (makeFootprintFromRadius: 16 points on the circle).
  Footprint g;
  for (int i = 0; i < 16; ++i) g.polygon.emplace_back(0.46 * std::cos(i * M_PI / 8), 0.46 * std::sin(i * M_PI / 8));
  g.build();
  EXPECT_TRUE(g.circular);
  EXPECT_NEAR(g.circle_radius, 0.46, 1e-12);
  // The same padded as costmap_2d does (0.01 m per coordinate): still that circle.
  Footprint h;
  for (const auto& v : g.polygon)
    h.polygon.emplace_back(v.first + (v.first > 1e-12 ? 0.01 : v.first < -1e-12 ? -0.01 : 0.0),
                           v.second + (v.second > 1e-12 ? 0.01 : v.second < -1e-12 ? -0.01 : 0.0));
  h.build();
  EXPECT_TRUE(h.circular);
  EXPECT_NEAR(h.circle_radius, std::hypot(0.46 * std::cos(M_PI / 4) + 0.01, 0.46 * std::sin(M_PI / 4) + 0.01), 1e-9);
  // An 8-vertex star is not round.
  Footprint star;
  for (int i = 0; i < 8; ++i) star.polygon.emplace_back((i % 2 ? 0.2 : 0.4) * std::cos(i * M_PI / 4), (i % 2 ? 0.2 : 0.4) * std::sin(i * M_PI / 4));
  star.build();
  EXPECT_FALSE(star.circular);
  // A square (4 equal-radius vertices) stays a polygon.
  Footprint sq;
  sq.polygon = {{0.2, 0.2}, {-0.2, 0.2}, {-0.2, -0.2}, {0.2, -0.2}};
  sq.build();
  EXPECT_FALSE(sq.circular);
  EXPECT_NEAR(sq.inscribed, 0.2, 1e-12);
}

TEST(Footprint, NonConvexPolygonLeavesItsNotchFree) {
  Footprint f;
  f.polygon = uShape();
  f.circle_spacing = 0.1;
  f.build();
  EXPECT_FALSE(f.circular);
  EXPECT_FALSE(f.centred_box);
  const TrajPose p;
  // A point in the notch: 0.2 m from its side walls, outside the outline.
  EXPECT_NEAR(f.distanceTo(p, 0.3, 0.0), 0.2, 1e-12);
  EXPECT_EQ(f.localDistance(-0.2, 0.0), 0.0);
  EXPECT_EQ(f.localDistance(0.3, 0.3), 0.0);
  // No covering circle centre lies in the notch (its 4 x 4 cells are left out).
  for (std::size_t j = 0; j < f.cx.size(); ++j)
    EXPECT_FALSE(f.cx[j] > 0.0 && std::fabs(f.cy[j]) < 0.2) << f.cx[j] << ", " << f.cy[j];
  EXPECT_EQ(f.cx.size(), 64u - 16u);
  expectCovered(f);
  // Rotated pose: world point that is the notch point after a quarter turn.
  TrajPose q;
  q.yaw = M_PI / 2;
  q.c = 0.0;
  q.s = 1.0;
  EXPECT_NEAR(f.distanceTo(q, 0.0, 0.3), 0.2, 1e-12);
}

TEST(Footprint, ClearanceAgainstADistanceField) {
  Scene s;
  // One lethal cell at (0.325, 0.025): in the U's notch, ahead of the rectangle's nose.
  s.cells[s.grid.index(46, 40)] = cost::kLethal;
  DistanceField df;
  df.update(s.grid);
  Footprint u;
  u.polygon = uShape();
  u.circle_spacing = 0.1;
  u.build();
  const double cu = u.clearance(df, 0.0, 0.0, 0.0);
  EXPECT_GT(cu, 0.1);  // 0.2 m walls minus circle overhang and cell size
  EXPECT_FALSE(u.collides(df, 0.0, 0.0, 0.0));
  // The same robot turned a quarter: the cell is under its side.
  EXPECT_TRUE(u.collides(df, 0.0, 0.0, M_PI / 2));
  // Its bounding box would be in collision.
  Footprint box;
  box.length = box.width = 0.8;
  box.build();
  EXPECT_TRUE(box.collides(df, 0.0, 0.0, 0.0));
  // A cell at (0.475, 0.025): the nose reaches it, the plain rectangle does not.
  s.cells[s.grid.index(46, 40)] = 0;
  s.cells[s.grid.index(49, 40)] = cost::kLethal;
  df.update(s.grid);
  Footprint nose;
  nose.polygon = noseShape();
  nose.build();
  Footprint rect;
  rect.build();
  EXPECT_TRUE(nose.collides(df, 0.0, 0.0, 0.0));
  EXPECT_FALSE(rect.collides(df, 0.0, 0.0, 0.0));
}

TEST(Footprint, BadShapesAreRefused) {
  Footprint f;
  f.polygon = {{0.1, 0.1}, {-0.1, 0.1}};
  EXPECT_NE(f.validate().find(">= 3 vertices"), std::string::npos);
  f.polygon = {{0.1, 0.1}, {-0.1, 0.1}, {NAN, 0.0}};
  EXPECT_NE(f.validate().find("NaN"), std::string::npos);
  f.polygon = {{0.1, 0.0}, {0.2, 0.0}, {0.3, 0.0}};
  EXPECT_NE(f.validate().find("zero area"), std::string::npos);
  f.polygon.clear();
  f.radius = -0.1;
  EXPECT_NE(f.validate().find("radius"), std::string::npos);
  // An invalid shape builds the default rectangle (never an empty footprint).
  f.build();
  EXPECT_TRUE(f.centred_box);
  EXPECT_EQ(f.cx.size(), 6u);
  ImprovedDWA dwa;
  EXPECT_FALSE(dwa.setFootprint({{0.1, 0.1}}, 0.0).empty());
  EXPECT_TRUE(dwa.footprint().centred_box);  // the previous footprint stays
  EXPECT_FALSE(dwa.setFootprint({}, std::nan("")).empty());
}

TEST(Footprint, DWAChecksTheShapeItIsGiven) {
  Scene s;
  DWAResult r;
  auto inCollision = [&](ImprovedDWA& dwa) {
    dwa.reset();
    dwa.compute(s.grid, Pose2D(0, 0, 0), 0.0, 0, s.path.data(), s.n(), s.none, r);
    return r.mode == DWAMode::kNoValidCommand && r.reason.find("already in collision") != std::string::npos;
  };
  // Any lethal cell under the footprint is a collision here (no unwedging: that is DWAWedged.*).
  DWAParams strict;
  strict.unwedge_depth = 0.0;
  // A lethal cell at (0.475, 0.025): under the nose, ahead of the 0.6 x 0.5 rectangle.
  s.cells[s.grid.index(49, 40)] = cost::kLethal;
  ImprovedDWA dwa(strict);
  EXPECT_FALSE(inCollision(dwa)) << r.reason;
  ASSERT_EQ(dwa.setFootprint(noseShape()), "");
  EXPECT_TRUE(inCollision(dwa)) << r.reason;
  // setParams keeps the shape.
  DWAParams p = dwa.params();
  p.footprint_padding = 0.03;
  EXPECT_EQ(dwa.setParams(p), "");
  EXPECT_TRUE(inCollision(dwa));
  EXPECT_DOUBLE_EQ(dwa.footprint().padding, 0.03);
  // Back to the rectangle.
  ASSERT_EQ(dwa.setFootprint({}), "");
  EXPECT_FALSE(inCollision(dwa)) << r.reason;
  s.cells[s.grid.index(49, 40)] = 0;

  // Round robot of radius 0.3: a cell at (0.275, 0.225) is under the rectangle's corner, 0.355 m
  // from the centre.
  s.cells[s.grid.index(45, 44)] = cost::kLethal;
  ImprovedDWA round(strict);
  EXPECT_TRUE(inCollision(round));
  ASSERT_EQ(round.setFootprint({}, 0.3), "");
  EXPECT_TRUE(round.footprint().circular);
  EXPECT_FALSE(inCollision(round)) << r.reason;
  s.cells[s.grid.index(45, 44)] = 0;

  // Non-convex: a cell in the U's notch is no collision; a trunk there while it drives on is
  // passed through the notch only if the rollouts use the U too.
  s.cells[s.grid.index(46, 40)] = cost::kLethal;
  ImprovedDWA u;
  DWAParams pu = u.params();
  pu.footprint_circle_spacing = 0.1;
  ASSERT_EQ(u.setParams(pu), "");
  ASSERT_EQ(u.setFootprint(uShape()), "");
  EXPECT_FALSE(inCollision(u)) << r.reason;
  ImprovedDWA box;
  DWAParams pb = box.params();
  pb.footprint_length = pb.footprint_width = 0.8;
  ASSERT_EQ(box.setParams(pb), "");
  EXPECT_TRUE(inCollision(box));
}
