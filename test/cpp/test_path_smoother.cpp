// Eq. 7 smoothing: resampling, corner geometry, the clearance rule, simplification.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "orchard_plugins/path_smoother.h"

using namespace orchard_plugins;
using Vec2 = PathSmoother::Vec2;

namespace {
struct Map {
  int w, h;
  double res;
  std::vector<std::uint8_t> c;
  DistanceField df;
  Map(int w_, int h_, double r) : w(w_), h(h_), res(r), c(static_cast<std::size_t>(w_ * h_), 0) {}
  void set(int x, int y) { c[y * w + x] = cost::kLethal; }
  const DistanceField& field() {
    df.update(GridView(c.data(), w, h, res, 0, 0));
    return df;
  }
};
}  // namespace

TEST(PathSmoother, ResampleStraightLine) {
  const auto p = PathSmoother::resample({Vec2(0, 0), Vec2(1, 0)}, 0.25, 0.7);
  ASSERT_EQ(p.size(), 5u);
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(p[i].x, 0.25 * i, 1e-12);
    EXPECT_NEAR(p[i].y, 0.0, 1e-12);
  }
  EXPECT_NEAR(p[2].yaw, 0.0, 1e-12);
  EXPECT_DOUBLE_EQ(p.back().yaw, 0.7);
  // Spacing is uniform and <= step: 1.1 m at 0.25 -> 5 intervals of 0.22.
  const auto q = PathSmoother::resample({Vec2(0, 0), Vec2(1.1, 0)}, 0.25, 0.0);
  ASSERT_EQ(q.size(), 6u);
  EXPECT_NEAR(q[1].x, 0.22, 1e-12);
}

TEST(PathSmoother, RightAngleCornerFollowsTheBezier) {
  Map m(60, 60, 0.05);  // no obstacles: every distance is +inf
  SmootherParams sp;
  sp.simplify = false;  // in free space the L would otherwise be one straight shortcut
  PathSmoother s(sp);
  SmoothStats st;
  const auto p = s.smooth({Vec2(0.1, 0.1), Vec2(2.1, 0.1), Vec2(2.1, 2.1)}, 1.5, m.field(), &st);
  EXPECT_EQ(st.vertices, 3);
  EXPECT_EQ(st.corners_full, 1);
  // Cut s = min(0.5 * 2, max_corner_cut 1) = 1: A = (1.1, 0.1), B = (2.1, 1.1), control points
  // (1.767, 0.1) and (2.1, 0.433); B(0.5) = (1/8)(A + 3 C1 + 3 C2 + B) = (1.85, 0.35).
  double best = 1e9, corner = 1e9;
  for (const auto& q : p) {
    best = std::min(best, std::hypot(q.x - 1.85, q.y - 0.35));
    corner = std::min(corner, std::hypot(q.x - 2.1, q.y - 0.1));
  }
  EXPECT_LT(best, 0.03);
  EXPECT_GT(corner, 0.3);  // the raw corner is cut
  EXPECT_DOUBLE_EQ(p.front().x, 0.1);
  EXPECT_DOUBLE_EQ(p.back().y, 2.1);
  EXPECT_DOUBLE_EQ(p.back().yaw, 1.5);
  // Uniform spacing of about one resolution.
  for (std::size_t i = 1; i < p.size(); ++i) {
    const double ds = std::hypot(p[i].x - p[i - 1].x, p[i].y - p[i - 1].y);
    EXPECT_LE(ds, 0.05 + 1e-9);
    EXPECT_GT(ds, 0.04);
  }
}

TEST(PathSmoother, CornerShrinksInsteadOfBreakingClearance) {
  // Obstacle on the inside of the corner, cell (33, 11) centred at (1.675, 0.575): the full curve
  // passes about 0.34 m from it, the raw polyline keeps >= 0.45 m.
  Map m(60, 60, 0.05);
  m.set(33, 11);
  const auto& df = m.field();
  const std::vector<Vec2> raw{Vec2(0.025, 0.025), Vec2(2.125, 0.025), Vec2(2.125, 2.125)};
  float raw_min = 1e9f;
  for (int i = 0; i <= 100; ++i) {
    raw_min = std::min(raw_min, df.distanceAt(0.025 + 2.1 * i / 100.0, 0.025));
    raw_min = std::min(raw_min, df.distanceAt(2.125, 0.025 + 2.1 * i / 100.0));
  }
  ASSERT_GE(raw_min, 0.4f);
  SmootherParams sp;
  sp.simplify = false;
  SmoothStats st;
  const auto p = PathSmoother(sp).smooth(raw, 0.0, df, &st);
  EXPECT_EQ(st.corners_full, 0);
  EXPECT_EQ(st.corners_reduced + st.corners_raw, 1);
  for (const auto& q : p) EXPECT_GE(df.distanceAt(q.x, q.y), 0.4f) << q.x << ", " << q.y;
}

TEST(PathSmoother, SimplifyMergesStaircaseButNotThroughObstacles) {
  Map m(40, 40, 0.1);
  // A staircase of cell centres from (0, 0) to (20, 10) in free space -> one segment.
  std::vector<Vec2> stair;
  int x = 0, y = 0;
  stair.emplace_back(0.05, 0.05);
  while (x < 20) {
    ++x;
    if (x % 2 == 0) ++y;
    stair.emplace_back(0.05 + 0.1 * x, 0.05 + 0.1 * y);
  }
  PathSmoother s;
  EXPECT_EQ(s.simplify(stair, m.field()).size(), 2u);
  // An L around an obstacle at (1.05, 0.55): the diagonal shortcut is refused.
  m.set(10, 5);
  std::vector<Vec2> l;
  for (int i = 0; i <= 20; ++i) l.emplace_back(0.05 + 0.1 * i, 0.05);
  for (int i = 1; i <= 20; ++i) l.emplace_back(2.05, 0.05 + 0.1 * i);
  const auto v = s.simplify(l, m.field());
  EXPECT_GE(v.size(), 3u);
  for (std::size_t i = 1; i < v.size(); ++i)
    EXPECT_TRUE(PathSmoother::segmentClear(v[i - 1], v[i], 0.4, m.df));
}

TEST(PathSmoother, Validate) {
  SmootherParams p;
  EXPECT_TRUE(p.validate().empty());
  p.corner_fraction = 0.7;
  EXPECT_FALSE(p.validate().empty());
  p = SmootherParams();
  p.resample_step = -1;
  EXPECT_FALSE(p.validate().empty());
}
