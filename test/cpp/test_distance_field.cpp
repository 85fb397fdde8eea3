// Distance field and inflation: exact values on small maps, empty maps, the content cache.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "orchard_plugins/distance_field.h"
#include "orchard_plugins/inflation.h"

using orchard_plugins::DistanceField;
using orchard_plugins::GridView;
using orchard_plugins::InflationParams;
namespace cost = orchard_plugins::cost;

namespace {
// Brute force: min over obstacle cells of the Euclidean centre distance.
std::vector<float> bruteForce(const std::vector<std::uint8_t>& c, int w, int h, double res) {
  std::vector<float> d(c.size(), std::numeric_limits<float>::infinity());
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int oy = 0; oy < h; ++oy)
        for (int ox = 0; ox < w; ++ox)
          if (c[oy * w + ox] >= cost::kLethal && c[oy * w + ox] != cost::kUnknown) {
            const double e = std::hypot(x - ox, y - oy) * res;
            if (e < d[y * w + x]) d[y * w + x] = static_cast<float>(e);
          }
  return d;
}
}  // namespace

TEST(DistanceField, SingleObstacleExactValues) {
  // 5 x 4 grid, 0.1 m, obstacle at (1, 2).
  std::vector<std::uint8_t> c(20, 0);
  c[2 * 5 + 1] = cost::kLethal;
  DistanceField df;
  EXPECT_TRUE(df.update(GridView(c.data(), 5, 4, 0.1, -1.0, 2.0)));
  EXPECT_FLOAT_EQ(df.distance(1, 2), 0.0f);
  EXPECT_FLOAT_EQ(df.distance(2, 2), 0.1f);
  EXPECT_FLOAT_EQ(df.distance(2, 3), static_cast<float>(std::sqrt(2.0) * 0.1));
  EXPECT_FLOAT_EQ(df.distance(4, 0), static_cast<float>(std::sqrt(9.0 + 4.0) * 0.1));
  EXPECT_FLOAT_EQ(df.distance(0, 0), static_cast<float>(std::sqrt(1.0 + 4.0) * 0.1));
  // World lookup: cell (4, 0) spans x in [-0.6, -0.5), y in [2.0, 2.1).
  EXPECT_FLOAT_EQ(df.distanceAt(-0.55, 2.05), df.distance(4, 0));
  EXPECT_FLOAT_EQ(df.distanceAt(-1.01, 2.05), 0.0f);  // outside
  EXPECT_FLOAT_EQ(df.distanceAt(std::nan(""), 2.05), 0.0f);
  EXPECT_FLOAT_EQ(df.distance(5, 0), 0.0f);
  EXPECT_EQ(df.width(), 5);
  EXPECT_EQ(df.height(), 4);
  EXPECT_DOUBLE_EQ(df.originX(), -1.0);
  EXPECT_DOUBLE_EQ(df.originY(), 2.0);
  EXPECT_DOUBLE_EQ(df.resolution(), 0.1);
  EXPECT_TRUE(df.hasObstacles());
}

TEST(DistanceField, TwoObstaclesTakeTheNearer) {
  // 7 x 1 row: obstacles at 0 and 6 -> 0 1 2 3 2 1 0 cells.
  std::vector<std::uint8_t> c(7, 0);
  c[0] = c[6] = cost::kLethal;
  DistanceField df;
  df.update(GridView(c.data(), 7, 1, 1.0, 0, 0));
  const float expect[7] = {0, 1, 2, 3, 2, 1, 0};
  for (int x = 0; x < 7; ++x) EXPECT_FLOAT_EQ(df.distance(x, 0), expect[x]) << x;
}

TEST(DistanceField, NoObstacleIsInfinite) {
  std::vector<std::uint8_t> c(12, 0);
  c[3] = cost::kUnknown;  // unknown is not an obstacle
  c[4] = cost::kInscribed;  // below the default threshold
  DistanceField df;
  df.update(GridView(c.data(), 4, 3, 0.05, 0, 0));
  EXPECT_FALSE(df.hasObstacles());
  for (float v : df.data()) EXPECT_TRUE(std::isinf(v) && v > 0);
  // With threshold 253 the inscribed cell becomes an obstacle.
  EXPECT_TRUE(df.update(GridView(c.data(), 4, 3, 0.05, 0, 0), cost::kInscribed));
  EXPECT_FLOAT_EQ(df.distance(0, 1), 0.0f);
  EXPECT_FLOAT_EQ(df.distance(0, 0), 0.05f);
}

TEST(DistanceField, MatchesBruteForceOnRandomMaps) {
  std::mt19937 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    const int w = 1 + static_cast<int>(rng() % 23);
    const int h = 1 + static_cast<int>(rng() % 19);
    const double density = (rng() % 100) / 400.0;
    std::vector<std::uint8_t> c(static_cast<std::size_t>(w * h));
    std::uniform_real_distribution<double> u(0, 1);
    for (auto& v : c) v = u(rng) < density ? cost::kLethal : (u(rng) < 0.1 ? cost::kUnknown : 0);
    DistanceField df;
    df.update(GridView(c.data(), w, h, 0.05, 0, 0));
    const auto ref = bruteForce(c, w, h, 0.05);
    for (std::size_t i = 0; i < c.size(); ++i) {
      if (std::isinf(ref[i])) {
        EXPECT_TRUE(std::isinf(df.data()[i]));
      } else {
        EXPECT_NEAR(df.data()[i], ref[i], 1e-6) << "trial " << trial << " cell " << i;
      }
    }
  }
}

TEST(DistanceField, CachesUnchangedMaps) {
  std::vector<std::uint8_t> c(100, 0);
  c[55] = cost::kLethal;
  DistanceField df;
  GridView g(c.data(), 10, 10, 0.05, 0, 0);
  EXPECT_TRUE(df.update(g));
  EXPECT_FALSE(df.update(g));
  EXPECT_EQ(df.computeCount(), 1u);
  EXPECT_DOUBLE_EQ(df.lastComputeMs(), 0.0);
  c[12] = cost::kLethal;  // contents changed
  EXPECT_TRUE(df.update(g));
  EXPECT_FLOAT_EQ(df.distance(2, 1), 0.0f);
  EXPECT_FALSE(df.update(g));
  g.origin_x = 1.0;  // origin changed
  EXPECT_TRUE(df.update(g));
  g.resolution = 0.1;  // resolution changed
  EXPECT_TRUE(df.update(g));
  EXPECT_FLOAT_EQ(df.distance(3, 1), 0.1f);
  EXPECT_TRUE(df.update(g, 200));  // threshold changed
  GridView g2(c.data(), 20, 5, 0.1, 1.0, 0);  // same bytes, other shape
  EXPECT_TRUE(df.update(g2));
  EXPECT_EQ(df.width(), 20);
  df.invalidate();
  EXPECT_TRUE(df.update(g2));
  EXPECT_EQ(df.computeCount(), 7u);
}

TEST(DistanceField, InvalidGridClears) {
  DistanceField df;
  std::vector<std::uint8_t> c(4, 0);
  EXPECT_TRUE(df.update(GridView(c.data(), 2, 2, 0.0, 0, 0)));
  EXPECT_EQ(df.width(), 0);
  EXPECT_TRUE(df.data().empty());
  EXPECT_FLOAT_EQ(df.distance(0, 0), 0.0f);
  EXPECT_FLOAT_EQ(df.distanceAt(0.01, 0.01), 0.0f);
}

TEST(DistanceField, HashSeesEveryByte) {
  std::vector<std::uint8_t> a(77, 3);
  const auto h0 = DistanceField::hashBytes(a.data(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    a[i] = 4;
    EXPECT_NE(DistanceField::hashBytes(a.data(), a.size()), h0) << i;
    a[i] = 3;
  }
}

TEST(Inflation, CostmapLikeValues) {
  // 1 m x 0.05 m strip at 0.05 m: obstacle at x = 0.
  const int w = 20;
  std::vector<std::uint8_t> c(w, 0);
  c[0] = cost::kLethal;
  c[19] = cost::kUnknown;
  c[15] = 100;  // a cost beyond the inflation radius is kept
  DistanceField df;
  GridView g(c.data(), w, 1, 0.05, 0, 0);
  df.update(g);
  InflationParams p;  // 0.39 inscribed, 0.55 radius, 10 /m
  std::vector<std::uint8_t> out(w);
  ASSERT_TRUE(orchard_plugins::inflateCosts(g, df, p, out.data()));
  EXPECT_EQ(out[0], cost::kLethal);
  EXPECT_EQ(out[19], cost::kUnknown);
  for (int x = 1; x <= 7; ++x) EXPECT_EQ(out[x], cost::kInscribed) << x;  // d = 0.05 .. 0.35
  // d = 0.40: 252 * exp(-10 * 0.01) = 228.02 -> 228
  EXPECT_EQ(out[8], 228);
  // d = 0.55: 252 * exp(-1.6) = 50.88 -> 50
  EXPECT_EQ(out[11], 50);
  EXPECT_EQ(out[12], 0);  // d = 0.60 > radius
  EXPECT_EQ(out[15], 100);
  // Invalid params or a mismatched field are refused.
  p.inflation_radius = -1;
  EXPECT_FALSE(p.validate().empty());
  EXPECT_FALSE(orchard_plugins::inflateCosts(g, df, p, out.data()));
  DistanceField other;
  EXPECT_FALSE(orchard_plugins::inflateCosts(g, other, InflationParams(), out.data()));
}

TEST(DistanceField, TallMapUsesWideCounters) {
  // 70000 rows (beyond the 16-bit column counters of the sparse path), 4 columns, one obstacle.
  const int w = 4, h = 70000;
  std::vector<std::uint8_t> c(static_cast<std::size_t>(w) * h, 0);
  c[static_cast<std::size_t>(100) * w + 1] = cost::kLethal;
  DistanceField df;
  df.update(GridView(c.data(), w, h, 1.0, 0, 0));
  EXPECT_FLOAT_EQ(df.distance(1, 100), 0.0f);
  EXPECT_FLOAT_EQ(df.distance(3, 100), 2.0f);
  EXPECT_FLOAT_EQ(df.distance(1, 69999), 69899.0f);
  EXPECT_FLOAT_EQ(df.distance(0, 0), static_cast<float>(std::hypot(1.0, 100.0)));
}

TEST(DistanceField, SparseAndDenseColumnsAgree) {
  // Few obstacle columns (sparse path) vs the same obstacles plus a full row (dense path): the
  // cells far from the extra row keep their distances.
  const int w = 50, h = 40;
  std::vector<std::uint8_t> a(w * h, 0);
  a[10 * w + 7] = a[30 * w + 40] = cost::kLethal;
  std::vector<std::uint8_t> b = a;
  for (int x = 0; x < w; ++x) b[39 * w + x] = cost::kLethal;
  DistanceField da, db;
  da.update(GridView(a.data(), w, h, 0.1, 0, 0));
  db.update(GridView(b.data(), w, h, 0.1, 0, 0));
  const auto ra = bruteForce(a, w, h, 0.1), rb = bruteForce(b, w, h, 0.1);
  for (int i = 0; i < w * h; ++i) {
    EXPECT_NEAR(da.data()[i], ra[i], 1e-6);
    EXPECT_NEAR(db.data()[i], rb[i], 1e-6);
  }
  EXPECT_GT(da.memoryBytes(), static_cast<std::size_t>(w * h * 4));
}
