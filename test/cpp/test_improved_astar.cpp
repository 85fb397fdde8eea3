// Improved A* (eq. 5-6): exact paths on small maps, the penalty, every status, caching.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "orchard_plugins/improved_astar.h"
#include "orchard_plugins/inflation.h"

using namespace orchard_plugins;

namespace {
constexpr double kSqrt2 = 1.4142135623730951;
AStarParams traditional() {
  AStarParams p = AStarParams::preset("traditional");
  return p;
}
}  // namespace

TEST(ImprovedAStar, DiagonalOnEmptyMap) {
  std::vector<std::uint8_t> c(100, 0);
  ImprovedAStar a(traditional());
  const auto r = a.plan(GridView(c.data(), 10, 10, 1.0, 0, 0), Pose2D(0.5, 0.5, 0), Pose2D(9.5, 9.5, 1.0));
  ASSERT_TRUE(r.ok()) << r.message;
  ASSERT_EQ(r.poses.size(), 10u);
  EXPECT_NEAR(r.length, 9 * kSqrt2, 1e-12);
  // Tie-breaking toward the goal: only the cells on the path are expanded.
  EXPECT_EQ(r.expansions, 10);
  EXPECT_TRUE(std::isinf(r.min_clearance));
  for (std::size_t i = 0; i < r.poses.size(); ++i) {
    EXPECT_DOUBLE_EQ(r.poses[i].x, 0.5 + i);
    EXPECT_DOUBLE_EQ(r.poses[i].y, 0.5 + i);
  }
  EXPECT_NEAR(r.poses[0].yaw, M_PI / 4, 1e-12);
  EXPECT_DOUBLE_EQ(r.poses.back().yaw, 1.0);  // goal yaw on the last pose
}

TEST(ImprovedAStar, WallWithGapExactLength) {
  // 7 x 7 cells of 1 m, wall at x = 3 for y = 0..5, gap at y = 6. No corner cutting past the
  // wall's top cell, so the path is (0,0) -> (2,6) -> (3,6) -> (4,6) -> (6,0):
  // (2 sqrt2 + 4) + 1 + 1 + (2 sqrt2 + 4) = 4 sqrt2 + 10.
  std::vector<std::uint8_t> c(49, 0);
  for (int y = 0; y <= 5; ++y) c[y * 7 + 3] = cost::kLethal;
  AStarParams p = traditional();
  p.inscribed_radius = 0.5;
  ImprovedAStar a(p);
  const auto r = a.plan(GridView(c.data(), 7, 7, 1.0, 0, 0), Pose2D(0.5, 0.5, 0), Pose2D(6.5, 0.5, 0));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_NEAR(r.length, 4 * kSqrt2 + 10, 1e-9);
  EXPECT_FLOAT_EQ(static_cast<float>(r.min_clearance), 1.0f);
  // Dijkstra (h = 0) finds the same cost with more expansions.
  p.heuristic = Heuristic::kZero;
  ImprovedAStar dj(p);
  const auto rd = dj.plan(GridView(c.data(), 7, 7, 1.0, 0, 0), Pose2D(0.5, 0.5, 0), Pose2D(6.5, 0.5, 0));
  ASSERT_TRUE(rd.ok());
  EXPECT_NEAR(rd.length, r.length, 1e-9);
  EXPECT_GT(rd.expansions, r.expansions);
}

TEST(ImprovedAStar, PenaltyKeepsSafeDistance) {
  // 0.1 m cells, one obstacle cell at (20, 10), centre (2.05, 1.05), on the straight line.
  const int w = 41, h = 21;
  std::vector<std::uint8_t> c(w * h, 0);
  c[10 * w + 20] = cost::kLethal;
  const GridView g(c.data(), w, h, 0.1, 0, 0);
  ImprovedAStar trad(traditional());
  ImprovedAStar impr;  // defaults: r_safe 0.4, l3 1, alpha 10
  const auto rt = trad.plan(g, Pose2D(0.05, 1.05, 0), Pose2D(4.05, 1.05, 0));
  const auto ri = impr.plan(g, Pose2D(0.05, 1.05, 0), Pose2D(4.05, 1.05, 0));
  ASSERT_TRUE(rt.ok());
  ASSERT_TRUE(ri.ok());
  // The hard constraint alone lets the baseline pass at the first cell with d >= 0.25: 0.3 m.
  EXPECT_NEAR(rt.min_clearance, 0.3, 1e-6);
  EXPECT_GE(ri.min_clearance, 0.4 - 1e-6);
  EXPECT_GT(ri.expansions, 0);
  EXPECT_GE(ri.smoothing.vertices, 3);
}

TEST(ImprovedAStar, ClearancePenaltyIsEquation6) {
  // P(d) = exp(alpha (r_safe - d)) inside r_safe, 0 from r_safe on (defaults alpha 10, r_safe 0.4)
  EXPECT_DOUBLE_EQ(clearancePenalty(10.0, 0.4, 0.0), std::exp(4.0));
  EXPECT_DOUBLE_EQ(clearancePenalty(10.0, 0.4, 0.3), std::exp(10.0 * (0.4 - 0.3)));
  EXPECT_EQ(clearancePenalty(10.0, 0.4, 0.4), 0.0);
  EXPECT_EQ(clearancePenalty(10.0, 0.4, 1.0), 0.0);
  EXPECT_EQ(clearancePenalty(10.0, 0.0, 0.0), 0.0);  // r_safe 0: no penalty anywhere
  // grows by e per 1 / alpha closer
  EXPECT_NEAR(clearancePenalty(10.0, 0.4, 0.1) / clearancePenalty(10.0, 0.4, 0.2), std::exp(1.0),
              1e-12);
  // in float (the search's distance field), r_safe - d is a float difference
  const float rs = 0.4f, d = 0.25f;
  EXPECT_EQ(clearancePenalty(10.0, rs, d), std::exp(10.0 * static_cast<double>(rs - d)));
}

TEST(ImprovedAStar, Deterministic) {
  std::vector<std::uint8_t> c(60 * 40, 0);
  for (const int i : {20 * 60 + 20, 10 * 60 + 30, 25 * 60 + 40, 30 * 60 + 12}) c[i] = cost::kLethal;
  const GridView g(c.data(), 60, 40, 0.05, -1, 2);
  ImprovedAStar a, b;
  const auto r1 = a.plan(g, Pose2D(-0.9, 2.1, 0), Pose2D(1.9, 3.9, 0));
  const auto r2 = b.plan(g, Pose2D(-0.9, 2.1, 0), Pose2D(1.9, 3.9, 0));
  const auto r3 = a.plan(g, Pose2D(-0.9, 2.1, 0), Pose2D(1.9, 3.9, 0));
  ASSERT_TRUE(r1.ok()) << r1.message;
  EXPECT_GT(r1.expansions, 0);
  ASSERT_EQ(r1.poses.size(), r2.poses.size());
  ASSERT_EQ(r1.poses.size(), r3.poses.size());
  for (std::size_t i = 0; i < r1.poses.size(); ++i) {
    EXPECT_EQ(r1.poses[i].x, r2.poses[i].x);
    EXPECT_EQ(r1.poses[i].y, r3.poses[i].y);
  }
  EXPECT_EQ(r1.expansions, r3.expansions);
  EXPECT_FALSE(r1.distance_field_cached);
  EXPECT_TRUE(r3.distance_field_cached);
  c[5] = cost::kLethal;  // a changed map is recomputed
  EXPECT_FALSE(a.plan(g, Pose2D(-0.9, 2.1, 0), Pose2D(1.9, 3.9, 0)).distance_field_cached);
}

TEST(ImprovedAStar, EveryBadInputHasItsStatus) {
  std::vector<std::uint8_t> c(100, 0);
  c[55] = cost::kLethal;  // cell (5, 5)
  const GridView g(c.data(), 10, 10, 1.0, 0, 0);
  ImprovedAStar a(traditional());
  const Pose2D s(0.5, 0.5, 0), e(9.5, 9.5, 0);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  EXPECT_EQ(a.plan(GridView(c.data(), 0, 10, 1.0, 0, 0), s, e).status, PlanStatus::kEmptyMap);
  EXPECT_EQ(a.plan(GridView(c.data(), 10, 10, 0.0, 0, 0), s, e).status, PlanStatus::kInvalidResolution);
  EXPECT_EQ(a.plan(GridView(c.data(), 10, 10, -1.0, 0, 0), s, e).status, PlanStatus::kInvalidResolution);
  EXPECT_EQ(a.plan(GridView(c.data(), 10, 10, nan, 0, 0), s, e).status, PlanStatus::kInvalidResolution);
  EXPECT_EQ(a.plan(GridView(nullptr, 10, 10, 1.0, 0, 0), s, e).status, PlanStatus::kInvalidMap);
  EXPECT_EQ(a.plan(GridView(c.data(), 10, 10, 1.0, inf, 0), s, e).status, PlanStatus::kInvalidMap);
  EXPECT_EQ(a.plan(g, Pose2D(nan, 0.5, 0), e).status, PlanStatus::kNonFiniteStart);
  EXPECT_EQ(a.plan(g, Pose2D(0.5, 0.5, inf), e).status, PlanStatus::kNonFiniteStart);
  EXPECT_EQ(a.plan(g, s, Pose2D(9.5, inf, 0)).status, PlanStatus::kNonFiniteGoal);
  EXPECT_EQ(a.plan(g, Pose2D(-0.1, 0.5, 0), e).status, PlanStatus::kStartOffMap);
  EXPECT_EQ(a.plan(g, Pose2D(0.5, 10.0, 0), e).status, PlanStatus::kStartOffMap);
  EXPECT_EQ(a.plan(g, s, Pose2D(10.5, 9.5, 0)).status, PlanStatus::kGoalOffMap);
  EXPECT_EQ(a.plan(g, Pose2D(5.5, 5.5, 0), e).status, PlanStatus::kStartOccupied);
  const auto go = a.plan(g, s, Pose2D(5.5, 5.5, 0));
  EXPECT_EQ(go.status, PlanStatus::kGoalOccupied);
  EXPECT_NE(go.message.find("not traversable"), std::string::npos);
  EXPECT_STREQ(planStatusName(go.status), "goal_occupied");
  // Within the inscribed radius is occupied too (hard constraint).
  AStarParams p = traditional();
  p.inscribed_radius = 1.5;  // cells at d = 1 and sqrt2 around (5, 5) are forbidden
  ImprovedAStar big(p);
  EXPECT_EQ(big.plan(g, s, Pose2D(6.5, 6.5, 0)).status, PlanStatus::kGoalOccupied);
  // A start within the inscribed radius (not lethal) is left outward by default ...
  const auto esc = big.plan(g, Pose2D(4.5, 5.5, 0), e);
  ASSERT_TRUE(esc.ok()) << esc.message;
  EXPECT_TRUE(esc.start_escaped);
  EXPECT_FLOAT_EQ(static_cast<float>(esc.min_clearance), 1.0f);
  // ... and refused without escape_start.
  p.escape_start = false;
  EXPECT_EQ(ImprovedAStar(p).plan(g, Pose2D(4.5, 5.5, 0), e).status, PlanStatus::kStartOccupied);
  p.escape_start = true;
  // Invalid parameters.
  p.l1 = 0.0;
  EXPECT_FALSE(p.validate().empty());
  EXPECT_EQ(ImprovedAStar(p).plan(g, s, e).status, PlanStatus::kInvalidParams);
  p = traditional();
  p.r_safe = nan;
  EXPECT_EQ(ImprovedAStar(p).plan(g, s, e).status, PlanStatus::kInvalidParams);
  EXPECT_THROW(AStarParams::preset("fancy"), std::invalid_argument);
}

TEST(ImprovedAStar, ToleranceNoPathAndLimits) {
  // 10 x 10 of 1 m; a closed box of lethal cells around (7..9, 7..9) with (8, 8) inside free.
  std::vector<std::uint8_t> c(100, 0);
  for (int x = 6; x <= 9; ++x) c[6 * 10 + x] = cost::kLethal;
  for (int y = 6; y <= 9; ++y) c[y * 10 + 6] = cost::kLethal;
  const GridView g(c.data(), 10, 10, 1.0, 0, 0);
  AStarParams p = traditional();
  p.inscribed_radius = 0.5;
  ImprovedAStar a(p);
  const Pose2D s(0.5, 0.5, 0);
  const auto np = a.plan(g, s, Pose2D(8.5, 8.5, 0));
  EXPECT_EQ(np.status, PlanStatus::kNoPath);
  EXPECT_EQ(np.expansions, 100 - 7 - 9);  // the whole reachable area, then stop (no hang)
  // With a tolerance the planner ends at the nearest reachable cell: (8, 5) and (5, 8), centres
  // 3.0 m from (8.5, 8.5), tie; the lower index (8, 5) wins.
  p.default_tolerance = 3.2;
  a.setParams(p);
  const auto tol = a.plan(g, s, Pose2D(8.5, 8.5, 0.3));
  ASSERT_TRUE(tol.ok()) << tol.message;
  EXPECT_TRUE(tol.goal_adjusted);
  EXPECT_DOUBLE_EQ(tol.poses.back().x, 8.5);
  EXPECT_DOUBLE_EQ(tol.poses.back().y, 5.5);
  EXPECT_DOUBLE_EQ(tol.poses.back().yaw, 0.3);
  // A huge tolerance behaves like any tolerance larger than the map (the search square is
  // clamped to the grid; ceil(1.08e8 / 1) + 1 used to overflow int and find nothing).
  for (double huge : {1.08e8, 1e300}) {
    p.default_tolerance = huge;
    a.setParams(p);
    const auto big = a.plan(g, s, Pose2D(8.5, 8.5, 0.3));
    ASSERT_TRUE(big.ok()) << huge << ": " << big.message;
    EXPECT_DOUBLE_EQ(big.poses.back().x, 8.5);
    EXPECT_DOUBLE_EQ(big.poses.back().y, 5.5);
  }
  p.default_tolerance = 3.2;
  a.setParams(p);
  // An occupied goal within tolerance of a free cell.
  const auto occ = a.plan(g, s, Pose2D(6.5, 3.5, 0));
  ASSERT_TRUE(occ.ok());
  EXPECT_FALSE(occ.goal_adjusted);
  const auto occ2 = a.plan(g, s, Pose2D(6.5, 6.5, 0));  // the box corner, lethal
  ASSERT_TRUE(occ2.ok()) << occ2.message;
  EXPECT_TRUE(occ2.goal_adjusted);
  // Expansion cap.
  p.default_tolerance = 0.0;
  p.max_expansions = 5;
  a.setParams(p);
  EXPECT_EQ(a.plan(g, s, Pose2D(5.5, 0.5, 0)).status, PlanStatus::kExpansionLimit);
  // Unknown cells.
  c[0 * 10 + 3] = cost::kUnknown;
  c[1 * 10 + 3] = cost::kUnknown;
  p.max_expansions = 0;
  p.allow_unknown = true;
  a.setParams(p);
  EXPECT_NEAR(a.plan(g, s, Pose2D(5.5, 0.5, 0)).length, 5.0, 1e-12);
  p.allow_unknown = false;
  a.setParams(p);
  const auto ru = a.plan(g, s, Pose2D(5.5, 0.5, 0));
  ASSERT_TRUE(ru.ok());
  // Around the unknown pair without cutting its corners:
  // (0,0) (1,1) (2,2) (3,2) (4,2) (5,1) (5,0) = 3 sqrt2 + 3.
  EXPECT_NEAR(ru.length, 3.0 + 3.0 * kSqrt2, 1e-9);
}

TEST(ImprovedAStar, EscapeFromAnInflatedStartGoesOutward) {
  // 0.1 m cells, a trunk cell at (10, 10) and the inflated band (253) around it to 0.39 m, as a
  // costmap_2d global costmap. The robot starts at 0.2 m from the trunk, inside the band.
  const int w = 30, h = 21;
  std::vector<std::uint8_t> c(w * h, 0);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (std::hypot(x - 10, y - 10) * 0.1 <= 0.39) c[y * w + x] = cost::kInscribed;
  c[10 * w + 10] = cost::kLethal;
  ImprovedAStar a(AStarParams::preset("traditional"));
  const GridView g(c.data(), w, h, 0.1, 0, 0);
  const auto r = a.plan(g, Pose2D(1.25, 1.05, 0), Pose2D(2.55, 1.05, 0));
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_TRUE(r.start_escaped);
  // Clearance never decreases while the path is inside the band.
  DistanceField df;
  df.update(g);
  float prev = 0.0f;
  for (const auto& p : r.poses) {
    Cell cell;
    ASSERT_TRUE(g.worldToCell(p.x, p.y, cell));
    if (g.at(cell.x, cell.y) != cost::kInscribed) break;
    const float d = df.distance(cell.x, cell.y);
    EXPECT_GE(d, prev);
    prev = d;
  }
  // A lethal start is still refused.
  EXPECT_EQ(a.plan(g, Pose2D(1.05, 1.05, 0), Pose2D(2.55, 1.05, 0)).status, PlanStatus::kStartOccupied);
}

TEST(ImprovedAStar, SameCellAndMemory) {
  std::vector<std::uint8_t> c(16, 0);
  ImprovedAStar a;
  const auto r = a.plan(GridView(c.data(), 4, 4, 0.5, 0, 0), Pose2D(0.1, 0.1, 0), Pose2D(0.2, 0.3, 2.0));
  ASSERT_TRUE(r.ok());
  ASSERT_GE(r.poses.size(), 2u);
  EXPECT_DOUBLE_EQ(r.poses.front().x, 0.1);
  EXPECT_DOUBLE_EQ(r.poses.back().y, 0.3);
  EXPECT_DOUBLE_EQ(r.poses.back().yaw, 2.0);
  EXPECT_GE(a.memoryBytes(), 16u * ImprovedAStar::kBytesPerCell);
}

namespace {
// A 10 x 6 m orchard lattice at 0.05 m: trunks of radius 0.1 m at x = 2, 4, 6, 8 and y = 1, 3,
// 5, inflated as costmap_2d does for a round robot of radius 0.46 m (INSCRIBED 253 up to 0.46 m).
struct InscribedLattice {
  std::vector<std::uint8_t> raw, cells;
  GridView grid;
  InscribedLattice() : raw(200 * 120, 0), cells(200 * 120, 0) {
    for (int y = 0; y < 120; ++y)
      for (int x = 0; x < 200; ++x) {
        const double wx = (x + 0.5) * 0.05, wy = (y + 0.5) * 0.05;
        for (double tx = 2.0; tx <= 8.0; tx += 2.0)
          for (double ty = 1.0; ty <= 5.0; ty += 2.0)
            if (std::hypot(wx - tx, wy - ty) <= 0.1) raw[static_cast<std::size_t>(y) * 200 + x] = cost::kLethal;
      }
    const GridView in(raw.data(), 200, 120, 0.05, 0.0, 0.0);
    DistanceField df;
    df.update(in);
    InflationParams ip;
    ip.inscribed_radius = 0.46;
    ip.inflation_radius = 0.55;
    inflateCosts(in, df, ip, cells.data());
    grid = GridView(cells.data(), 200, 120, 0.05, 0.0, 0.0);
  }
  int posesAtOrAbove(const std::vector<Pose2D>& poses, int c) const {
    int n = 0;
    for (const Pose2D& p : poses) {
      Cell k;
      if (grid.worldToCell(p.x, p.y, k) && grid.at(k.x, k.y) >= c && grid.at(k.x, k.y) != cost::kUnknown) ++n;
    }
    return n;
  }
};
}  // namespace

TEST(ImprovedAStar, NoPoseOnInscribedCellsUnlessAllowed) {
  InscribedLattice m;
  const Pose2D start(0.5, 2.0, 0.0), goal(9.5, 4.0, 0.0);
  // The raw search keeps off 253; smoothing it with only the distance requirement (r_safe 0.4 <
  // the 0.46 m inscribed zone) cuts into it; with the cost limit it does not.
  AStarParams raw_p;
  raw_p.smooth = false;
  ImprovedAStar raw(raw_p);
  const PlanResult rr = raw.plan(m.grid, start, goal);
  ASSERT_TRUE(rr.ok()) << rr.message;
  EXPECT_EQ(m.posesAtOrAbove(rr.poses, cost::kInscribed), 0);
  std::vector<PathSmoother::Vec2> pts;
  for (const Pose2D& p : rr.poses) pts.emplace_back(p.x, p.y);
  PathSmoother sm(AStarParams().smootherParams());
  const int unlimited = m.posesAtOrAbove(sm.smooth(pts, 0.0, raw.distanceField()), cost::kInscribed);
  EXPECT_GT(unlimited, 0);
  CostLimit lim;
  lim.grid = &m.grid;
  lim.block = cost::kInscribed;
  EXPECT_EQ(m.posesAtOrAbove(sm.smooth(pts, 0.0, raw.distanceField(), nullptr, lim), cost::kInscribed), 0);
  EXPECT_FALSE(PathSmoother::segmentClear({1.0, 3.0}, {3.0, 3.0}, 0.0, raw.distanceField(), lim));
  EXPECT_TRUE(PathSmoother::segmentClear({1.0, 3.0}, {3.0, 3.0}, 0.0, raw.distanceField()));

  // The planner, default: no pose on 253 (smoothed) ...
  ImprovedAStar a;
  const PlanResult r = a.plan(m.grid, start, goal);
  ASSERT_TRUE(r.ok()) << r.message;
  EXPECT_EQ(m.posesAtOrAbove(r.poses, cost::kInscribed), 0);
  // ... and with allow_inscribed the distance alone decides (inscribed_radius 0.25 m): the
  // path is shorter and goes through 253 cells.
  AStarParams ap;
  ap.allow_inscribed = true;
  ImprovedAStar b(ap);
  const PlanResult rb = b.plan(m.grid, start, goal);
  ASSERT_TRUE(rb.ok()) << rb.message;
  EXPECT_GT(m.posesAtOrAbove(rb.poses, cost::kInscribed), 0);
  EXPECT_EQ(m.posesAtOrAbove(rb.poses, cost::kLethal), 0);
  // A goal on a 253 cell is refused (goal_occupied) unless allowed.
  EXPECT_EQ(a.plan(m.grid, start, Pose2D(2.0, 3.4, 0.0)).status, PlanStatus::kGoalOccupied);
  EXPECT_TRUE(b.plan(m.grid, start, Pose2D(2.0, 3.4, 0.0)).ok());
  // A start on a 253 cell is left by the escape chain; after it, no pose is on 253 again.
  const PlanResult re = a.plan(m.grid, Pose2D(2.0, 2.6, 0.0), goal);
  ASSERT_TRUE(re.ok()) << re.message;
  EXPECT_TRUE(re.start_escaped);
  std::size_t k = 0;
  while (k < re.poses.size() && m.posesAtOrAbove({re.poses[k]}, cost::kInscribed) > 0) ++k;
  EXPECT_GT(k, 0u);
  EXPECT_EQ(m.posesAtOrAbove(std::vector<Pose2D>(re.poses.begin() + static_cast<long>(k), re.poses.end()), cost::kInscribed), 0);
}

namespace {
// An alley 8 x 2 m (0.05 m cells) between two lethal walls, with a disc of radius 0.2 m at
// (4.0, object_y): a bin a little off the centre line y = 1.
std::vector<std::uint8_t> alleyWithObject(double object_y, int& w, int& h) {
  w = 160;
  h = 41;
  std::vector<std::uint8_t> c(static_cast<std::size_t>(w * h), 0);
  for (int x = 0; x < w; ++x) c[x] = c[static_cast<std::size_t>((h - 1) * w + x)] = cost::kLethal;
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (std::hypot((x + 0.5) * 0.05 - 4.0, (y + 0.5) * 0.05 - object_y) <= 0.2)
        c[static_cast<std::size_t>(y * w + x)] = cost::kLethal;
  return c;
}
// y of the path where it passes x = 4.
double yBesideTheObject(const PlanResult& r) {
  double best = 1e9, y = std::numeric_limits<double>::quiet_NaN();
  for (const Pose2D& p : r.poses)
    if (std::abs(p.x - 4.0) < best) best = std::abs(p.x - 4.0), y = p.y;
  return y;
}
}  // namespace

TEST(ImprovedAStar, KeepSideTakesTheDetourOnTheKeptSideWhereTheFootprintFits) {
  int w, h;
  // The object 0.05 m right of the centre line: the left gap (0.85 m) is the wider one, the
  // right (0.7 m) still fits the 0.33 m inscribed radius on both sides.
  const auto c = alleyWithObject(0.95, w, h);
  const GridView g(c.data(), w, h, 0.05, 0, 0);
  const Pose2D start(0.5, 1.0, 0.0), goal(7.5, 1.0, 0.0);
  auto plan = [&](int side, const GridView& grid, const Pose2D& to, double tol = 0.0) {
    AStarParams p;
    p.keep_side = side;
    p.default_tolerance = tol;
    p.min_trunk_clearance = 0.0;  // the gaps are measured against inscribed_radius alone
    ImprovedAStar a(p);
    return a.plan(grid, start, to);
  };
  const auto either = plan(0, g, goal), right = plan(-1, g, goal), left = plan(1, g, goal);
  ASSERT_TRUE(either.ok() && right.ok() && left.ok()) << either.message << right.message << left.message;
  EXPECT_GT(yBesideTheObject(either), 1.15);  // the cheaper side: the wider gap
  EXPECT_LT(yBesideTheObject(right), 0.75);   // kept right although the gap is narrower
  EXPECT_GT(yBesideTheObject(left), 1.15);
  EXPECT_GE(right.min_clearance, 0.33 - 1e-6);
  // Where the kept side is too narrow for the footprint (object 0.3 m right: 0.45 m gap), the
  // other side is taken: a preference, not a rule.
  const auto c2 = alleyWithObject(0.7, w, h);
  const auto narrow = plan(-1, GridView(c2.data(), w, h, 0.05, 0, 0), goal);
  ASSERT_TRUE(narrow.ok()) << narrow.message;
  EXPECT_GT(yBesideTheObject(narrow), 0.9);
  // A goal on the object moved within the tolerance: to the kept side.
  const Pose2D on_object(4.0, 0.95, 0.0);
  const auto tol_right = plan(-1, g, on_object, 0.7), tol_left = plan(1, g, on_object, 0.7);
  ASSERT_TRUE(tol_right.ok() && tol_left.ok()) << tol_right.message << tol_left.message;
  EXPECT_TRUE(tol_right.goal_adjusted);
  EXPECT_LT(tol_right.poses.back().y, 0.75);
  EXPECT_GT(tol_left.poses.back().y, 1.15);
  // Off by default, and checked.
  EXPECT_EQ(AStarParams().keep_side, 0);
  AStarParams bad;
  bad.keep_side = 2;
  EXPECT_NE(bad.validate().find("keep_side"), std::string::npos);
  bad.keep_side = -1;
  bad.keep_side_weight = -1.0;
  EXPECT_NE(bad.validate().find("keep_side_weight"), std::string::npos);
}

TEST(ImprovedAStar, KeepSideBandLeavesTheKeptSideWhenItsGapIsClosedAndTheWayRoundIsTheNextAlley) {
  // Two 2 m alleys, y 0-2 and 2-4, the wall between them open for x 3.4-4.6 (a tree gap); in
  // the upper alley a 0.2 m disc at (4.0, 2.7). Kept right, the way round on that side is
  // through the gap, 0.87 m off the line: with the band (0.8 m) that costs as the other side
  // and the path takes the left of the object; without a band it takes the gap.
  const int w = 160, h = 81;
  std::vector<std::uint8_t> c(static_cast<std::size_t>(w * h), 0);
  for (int x = 0; x < w; ++x) {
    c[static_cast<std::size_t>(x)] = c[static_cast<std::size_t>((h - 1) * w + x)] = cost::kLethal;
    const double wx = (x + 0.5) * 0.05;
    if (wx < 3.4 || wx > 4.6) c[static_cast<std::size_t>(40 * w + x)] = cost::kLethal;
  }
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      if (std::hypot((x + 0.5) * 0.05 - 4.0, (y + 0.5) * 0.05 - 2.7) <= 0.2)
        c[static_cast<std::size_t>(y * w + x)] = cost::kLethal;
  const GridView g(c.data(), w, h, 0.05, 0, 0);
  auto yAtTheObject = [&](double band) {
    AStarParams p;
    p.keep_side = -1;
    p.keep_side_weight = 20.0;  // the left of the object costs more than the detour's length
    p.keep_side_band = band;
    p.min_trunk_clearance = 0.0;  // the gaps are measured against inscribed_radius alone
    ImprovedAStar a(p);
    const auto r = a.plan(g, Pose2D(0.5, 3.0, 0.0), Pose2D(7.5, 3.0, 0.0));
    EXPECT_TRUE(r.ok()) << r.message;
    return yBesideTheObject(r);
  };
  EXPECT_GT(yAtTheObject(0.8), 2.9);    // the left of the object
  EXPECT_LT(yAtTheObject(100.0), 2.4);  // through the gap
}
