// Obstacle tracker on synthetic scans ray-cast in the test: static filtering, clustering, birth
// and death, and the accuracy target (0.4 m crosser at 0.2 m/s, 1% range noise: speed within
// 0.05 m/s and heading within 15 deg after 1 s).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "orchard_plugins/obstacle_tracker.h"

using namespace orchard_plugins;

namespace {
constexpr double kPi = 3.141592653589793;

struct Disc {
  double x, y, r;
};

/// Range of the first disc hit by the ray from (sx, sy) at angle a; inf when none.
double castRay(double sx, double sy, double a, const std::vector<Disc>& discs) {
  const double dx = std::cos(a), dy = std::sin(a);
  double best = std::numeric_limits<double>::infinity();
  for (const Disc& d : discs) {
    const double fx = sx - d.x, fy = sy - d.y;
    const double b = fx * dx + fy * dy, c = fx * fx + fy * fy - d.r * d.r;
    const double disc = b * b - c;
    if (disc < 0.0) continue;
    const double t = -b - std::sqrt(disc);
    if (t > 0.0 && t < best) best = t;
  }
  return best;
}

/// RPLIDAR-like scan: 360 beams from -pi, noise 1% of range (>= 5 mm), returns beyond 12 m lost.
std::vector<float> scan(const Pose2D& s, const std::vector<Disc>& discs, std::mt19937& rng,
                        double noise_ratio = 0.01) {
  std::vector<float> r(360);
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int i = 0; i < 360; ++i) {
    const double a = s.yaw - kPi + i * (2.0 * kPi / 360.0);
    double d = castRay(s.x, s.y, a, discs);
    if (std::isfinite(d)) d += n01(rng) * std::max(0.005, noise_ratio * d);
    r[i] = (std::isfinite(d) && d < 12.0) ? static_cast<float>(d) : std::numeric_limits<float>::infinity();
  }
  return r;
}

/// Orchard trunks (0.15 m) on y = +-1 every 2 m, and a map of them at 0.05 m.
struct Orchard {
  std::vector<Disc> trunks;
  std::vector<std::uint8_t> cells;
  GridView grid;
  Orchard() {
    for (double x = -4.0; x <= 12.0; x += 2.0) {
      trunks.push_back({x, -1.0, 0.075});
      trunks.push_back({x, 1.0, 0.075});
    }
    const int w = 400, h = 120;  // x -5..15, y -3..3
    cells.assign(static_cast<std::size_t>(w) * h, 0);
    grid = GridView(cells.data(), w, h, 0.05, -5.0, -3.0);
    for (int y = 0; y < h; ++y)
      for (int x = 0; x < w; ++x) {
        double wx, wy;
        grid.cellToWorld(x, y, wx, wy);
        for (const Disc& d : trunks)
          if (std::hypot(wx - d.x, wy - d.y) <= d.r + 0.025) cells[grid.index(x, y)] = cost::kLethal;
      }
  }
};
}  // namespace

TEST(ObstacleTracker, CrosserSpeedAndHeadingAfterOneSecond) {
  Orchard o;
  int passed = 0;
  const int seeds = 10;
  for (int seed = 0; seed < seeds; ++seed) {
    std::mt19937 rng(seed);
    ObstacleTracker tracker;
    const Pose2D sensor(0.0, 0.0, 0.0);
    // 0.4 m obstacle crossing the alley 3 m ahead at 0.2 m/s (heading -90 deg), in full view
    // (emerging from behind a trunk, the occluded part biases the centre: see docs).
    const double vx = 0.0, vy = -0.2, x0 = 3.0, y0 = 0.9;
    TrackerResult res;
    const double rate = 8.0;  // Hz (RPLIDAR A1)
    for (int k = 0; k <= 8; ++k) {  // k = 8: 1 s after the first scan
      const double t = k / rate;
      std::vector<Disc> scene = o.trunks;
      scene.push_back({x0 + vx * t, y0 + vy * t, 0.2});
      const auto r = scan(sensor, scene, rng);
      res = tracker.update(r.data(), 360, -kPi, 2.0 * kPi / 360.0, sensor, 100.0 + t, o.grid);
      ASSERT_EQ(res.status, TrackerStatus::kOk) << res.reason;
    }
    ASSERT_EQ(res.tracks.size(), 1u) << "trunks must be filtered by the static map (seed " << seed << ")";
    const Obstacle& tr = res.tracks[0];
    const double speed = std::hypot(tr.vx, tr.vy);
    const double heading_err = std::fabs(std::atan2(std::sin(std::atan2(tr.vy, tr.vx) - std::atan2(vy, vx)),
                                                    std::cos(std::atan2(tr.vy, tr.vx) - std::atan2(vy, vx))));
    EXPECT_NEAR(speed, 0.2, 0.05) << "seed " << seed;
    EXPECT_LT(heading_err, 15.0 * kPi / 180.0) << "seed " << seed;
    EXPECT_NEAR(tr.radius, 0.2, 0.08);
    EXPECT_NEAR(tr.x, x0 + vx, 0.1);
    EXPECT_NEAR(tr.y, y0 + vy, 0.1);
    EXPECT_NEAR(tr.age, 1.0, 1e-9);
    EXPECT_GT(tr.covariance(2, 2), 0.0);
    if (std::fabs(speed - 0.2) <= 0.05 && heading_err < 15.0 * kPi / 180.0) ++passed;
  }
  EXPECT_EQ(passed, seeds);
}

TEST(ObstacleTracker, MappedTrunksAreDroppedUnmappedOnesAreTracked) {
  Orchard o;
  std::mt19937 rng(1);
  ObstacleTracker with_map, without_map;
  const Pose2D sensor(1.0, 0.0, 0.3);
  TrackerResult a, b;
  for (int k = 0; k < 16; ++k) {
    const auto r = scan(sensor, o.trunks, rng);
    a = with_map.update(r.data(), 360, -kPi, 2.0 * kPi / 360.0, sensor, k * 0.125, o.grid);
    b = without_map.update(r.data(), 360, -kPi, 2.0 * kPi / 360.0, sensor, k * 0.125, GridView());
  }
  EXPECT_EQ(a.tracks.size(), 0u);
  EXPECT_EQ(a.n_dynamic_points, 0);
  EXPECT_GT(b.tracks.size(), 4u);  // every visible trunk becomes a (still) track
  for (const Obstacle& t : b.tracks) {
    // Still trunks within 5 m: velocity noise well below a walking obstacle's speed.
    if (std::hypot(t.x - sensor.x, t.y - sensor.y) < 5.0) EXPECT_LT(std::hypot(t.vx, t.vy), 0.1);
  }
}

namespace {
/// A scan swept while the laser turns on the spot at `w` [rad/s]: beam i leaves at time
/// i * dt from yaw0 + w i dt (360 beams in `period` s), from (x, y). `poses`: each beam's pose.
std::vector<float> turningScan(double x, double y, double yaw0, double w, double period,
                               const std::vector<Disc>& discs, std::mt19937& rng, std::vector<Pose2D>& poses) {
  std::vector<float> r(360);
  poses.clear();
  std::normal_distribution<double> n01(0.0, 1.0);
  for (int i = 0; i < 360; ++i) {
    const Pose2D p(x, y, yaw0 + w * i * period / 360.0);
    poses.push_back(p);
    double d = castRay(x, y, p.yaw - kPi + i * (2.0 * kPi / 360.0), discs);
    if (std::isfinite(d)) d += n01(rng) * std::max(0.005, 0.01 * d);
    r[i] = (std::isfinite(d) && d < 12.0) ? static_cast<float>(d) : std::numeric_limits<float>::infinity();
  }
  return r;
}
}  // namespace

TEST(ObstacleTracker, ATurningLaserProjectedBeamByBeamLeavesMappedTrunksAlone) {
  // The robot turns on the spot at 0.9 rad/s in the orchard alley; a revolution takes 0.15 s.
  // One pose for the scan (the first beam's) puts the far trunks' returns beside the trunks,
  // out of the static margin: tracks of obstacles that are not there. The beams' own poses put
  // every return on its trunk.
  Orchard o;
  std::mt19937 rng(5);
  ObstacleTracker single, per_beam;
  std::vector<Pose2D> poses;
  std::size_t ghosts = 0;
  int dynamic_single = 0, dynamic_per_beam = 0;  // returns off the map's trunks
  TrackerResult a, b;
  for (int k = 0; k < 20; ++k) {
    const double t = k * 0.15;
    const auto r = turningScan(3.0, 0.0, 0.9 * t, 0.9, 0.15, o.trunks, rng, poses);
    a = single.update(r.data(), 360, -kPi, 2.0 * kPi / 360.0, poses.front(), t, o.grid);
    b = per_beam.update(r.data(), 360, -kPi, 2.0 * kPi / 360.0, poses.data(), t, o.grid);
    ASSERT_EQ(b.status, TrackerStatus::kOk) << b.reason;
    ghosts = std::max(ghosts, a.tracks.size());
    EXPECT_EQ(b.tracks.size(), 0u) << k;
    EXPECT_EQ(b.n_points, a.n_points);
    dynamic_single += a.n_dynamic_points;
    dynamic_per_beam += b.n_dynamic_points;  // a far trunk's edge in the range noise, now and then
  }
  EXPECT_GT(ghosts, 0u) << "a single pose should leave returns off the trunks";
  EXPECT_LT(10 * dynamic_per_beam, dynamic_single);
  // An unmapped object is still tracked from a turning laser, where it is.
  ObstacleTracker bin;
  std::vector<Disc> scene = o.trunks;
  scene.push_back({5.0, 0.3, 0.25});
  for (int k = 0; k < 6; ++k) {
    const double t = k * 0.15;
    const auto r = turningScan(3.0, 0.0, 0.9 * t, 0.9, 0.15, scene, rng, poses);
    b = bin.update(r.data(), 360, -kPi, 2.0 * kPi / 360.0, poses.data(), t, o.grid);
  }
  ASSERT_EQ(b.tracks.size(), 1u);
  EXPECT_NEAR(b.tracks[0].x, 5.0, 0.1);
  EXPECT_NEAR(b.tracks[0].y, 0.3, 0.1);
  // Bad beam poses: a non-finite one drops its beam; none finite is an invalid pose.
  const auto r = turningScan(3.0, 0.0, 0.0, 0.9, 0.15, scene, rng, poses);
  for (Pose2D& p : poses) p.x = std::nan("");
  b = bin.update(r.data(), 360, -kPi, 2.0 * kPi / 360.0, poses.data(), 10.0, o.grid);
  EXPECT_EQ(b.status, TrackerStatus::kInvalidPose);
  EXPECT_EQ(b.tracks.size(), 1u);  // kept
  b = bin.update(r.data(), 360, -kPi, 2.0 * kPi / 360.0, static_cast<const Pose2D*>(nullptr), 10.1, o.grid);
  EXPECT_EQ(b.status, TrackerStatus::kInvalidPose);
}

TEST(ObstacleTracker, BirthAfterNHitsDeathAfterMMisses) {
  ObstacleTrackerParams p;
  p.birth_hits = 3;
  p.death_misses = 4;
  ObstacleTracker tracker(p);
  std::mt19937 rng(2);
  const Pose2D sensor(0.0, 0.0, 0.0);
  const std::vector<Disc> scene{{2.0, 0.5, 0.2}};
  int k = 0;
  for (; k < 3; ++k) {
    const auto r = scan(sensor, scene, rng);
    const auto res = tracker.update(r.data(), 360, -kPi, 2.0 * kPi / 360.0, sensor, k * 0.1, GridView());
    EXPECT_EQ(res.tracks.size(), k + 1 >= 3 ? 1u : 0u) << k;
  }
  const std::vector<float> empty(360, std::numeric_limits<float>::infinity());
  for (int miss = 1; miss <= 4; ++miss, ++k) {
    const auto res = tracker.update(empty.data(), 360, -kPi, 2.0 * kPi / 360.0, sensor, k * 0.1, GridView());
    EXPECT_EQ(res.tracks.size(), miss < 4 ? 1u : 0u) << miss;
  }
}

TEST(ObstacleTracker, BadInputHasAStatusAndKeepsTheTracks) {
  ObstacleTracker tracker;
  std::mt19937 rng(3);
  const Pose2D sensor(0.0, 0.0, 0.0);
  const std::vector<Disc> scene{{2.0, 0.0, 0.2}};
  for (int k = 0; k < 3; ++k) {
    const auto r = scan(sensor, scene, rng);
    tracker.update(r.data(), 360, -kPi, 2.0 * kPi / 360.0, sensor, k * 0.1, GridView());
  }
  std::vector<float> garbage(360, std::numeric_limits<float>::quiet_NaN());
  garbage[5] = -1.0f;
  garbage[6] = std::numeric_limits<float>::infinity();
  auto res = tracker.update(garbage.data(), 360, -kPi, 2.0 * kPi / 360.0, sensor, 0.3, GridView());
  EXPECT_EQ(res.status, TrackerStatus::kOk);  // no returns: a miss, not an error
  EXPECT_EQ(res.n_points, 0);
  EXPECT_EQ(res.tracks.size(), 1u);
  res = tracker.update(garbage.data(), 360, -kPi, 2.0 * kPi / 360.0,
                       Pose2D(std::nan(""), 0.0, 0.0), 0.4, GridView());
  EXPECT_EQ(res.status, TrackerStatus::kInvalidPose);
  EXPECT_EQ(res.tracks.size(), 1u);
  res = tracker.update(garbage.data(), 360, -kPi, 2.0 * kPi / 360.0, sensor, 0.2, GridView());
  EXPECT_EQ(res.status, TrackerStatus::kStaleStamp);
  res = tracker.update(garbage.data(), 360, -kPi, 2.0 * kPi / 360.0, sensor, std::nan(""), GridView());
  EXPECT_EQ(res.status, TrackerStatus::kStaleStamp);
  res = tracker.update(nullptr, 0, -kPi, 0.01, sensor, 0.5, GridView());
  EXPECT_EQ(res.status, TrackerStatus::kInvalidScan);
  res = tracker.update(garbage.data(), 360, std::nan(""), 0.01, sensor, 0.5, GridView());
  EXPECT_EQ(res.status, TrackerStatus::kInvalidScan);
  ObstacleTrackerParams bad;
  bad.range_max = -1.0;
  EXPECT_NE(tracker.setParams(bad), "");
  EXPECT_EQ(tracker.params().range_max, ObstacleTrackerParams().range_max);
}

TEST(ObstacleTracker, TwoObstaclesKeepTheirIdentities) {
  ObstacleTracker tracker;
  std::mt19937 rng(4);
  const Pose2D sensor(0.0, 0.0, 0.0);
  int id_a = -1, id_b = -1;
  for (int k = 0; k < 16; ++k) {
    const double t = k * 0.125;
    const std::vector<Disc> scene{{2.0 + 0.2 * t, 1.0, 0.2}, {2.0, -1.0 + 0.3 * t, 0.2}};
    const auto r = scan(sensor, scene, rng);
    const auto res = tracker.update(r.data(), 360, -kPi, 2.0 * kPi / 360.0, sensor, t, GridView());
    if (res.tracks.size() == 2) {
      const auto& a = res.tracks[0].y > 0.0 ? res.tracks[0] : res.tracks[1];
      const auto& b = res.tracks[0].y > 0.0 ? res.tracks[1] : res.tracks[0];
      if (id_a < 0) {
        id_a = a.id;
        id_b = b.id;
      }
      EXPECT_EQ(a.id, id_a);
      EXPECT_EQ(b.id, id_b);
    }
  }
  EXPECT_GE(id_a, 0);
}

namespace {
/// Drives `tracker` over `seconds` at 8 Hz: the sensor at sensor(t), the scene at scene(t);
/// calls check(t, result) after every update.
template <class Sensor, class Scene, class Check>
void drive(ObstacleTracker& tracker, const Orchard& o, std::mt19937& rng, double t0, double seconds,
           Sensor sensor, Scene scene, Check check) {
  for (int k = 0; k * 0.125 <= seconds + 1e-9; ++k) {
    const double t = t0 + k * 0.125;
    std::vector<Disc> s = o.trunks;
    for (const Disc& d : scene(t)) s.push_back(d);
    const Pose2D sp = sensor(t);
    const auto r = scan(sp, s, rng);
    const auto res = tracker.update(r.data(), 360, -kPi, 2.0 * kPi / 360.0, sp, 100.0 + t, o.grid);
    ASSERT_EQ(res.status, TrackerStatus::kOk) << res.reason;
    check(t, res);
  }
}
}  // namespace

TEST(ObstacleTracker, StandingTestABinSeenFromADrivingRobotStands) {
  // A 0.3 m bin in the alley, the robot driving toward and past it at 0.3 m/s: its track must
  // be reported standing on every scan (a moving one would make the lane choice shift the
  // robot aside for it and the blocked-path test free its cells), whatever the filter's
  // velocity (which reaches 0.4 m/s here: the test fails with the standing test off).
  Orchard o;
  for (int seed = 0; seed < 5; ++seed) {
    std::mt19937 rng(100 + seed);
    ObstacleTracker tracker;
    int reported = 0;
    drive(tracker, o, rng, 0.0, 12.0, [](double t) { return Pose2D(-2.0 + 0.3 * t, 0.0, 0.0); },
          [](double) { return std::vector<Disc>{{3.0, 0.35, 0.15}}; },
          [&](double t, const TrackerResult& res) {
            for (const Obstacle& tr : res.tracks) {
              ++reported;
              EXPECT_TRUE(tr.standing) << "seed " << seed << " t " << t << " speed " << std::hypot(tr.vx, tr.vy);
              // nor seen to walk: the person floor is for people, a bin keeps the trunk floor
              EXPECT_FALSE(tr.walked) << "seed " << seed << " t " << t;
            }
          });
    EXPECT_GT(reported, 50) << "seed " << seed;
  }
}

TEST(ObstacleTracker, StandingTestAStandingPersonWhoStartsWalkingIsMovingWithinASecond) {
  // S3's crosser: standing in a gap of the tree row, then walking across the alley at 0.2 m/s.
  Orchard o;
  for (int seed = 0; seed < 10; ++seed) {
    std::mt19937 rng(200 + seed);
    ObstacleTracker tracker;
    const double t_go = 3.0;
    double t_moving = -1.0;
    Obstacle last;
    drive(tracker, o, rng, 0.0, t_go + 2.0, [](double) { return Pose2D(0.0, 0.0, 0.0); },
          [&](double t) { return std::vector<Disc>{{3.0, 0.9 - 0.2 * std::max(0.0, t - t_go), 0.2}}; },
          [&](double t, const TrackerResult& res) {
            ASSERT_LE(res.tracks.size(), 1u);
            if (res.tracks.empty()) return;
            const Obstacle& tr = res.tracks[0];
            if (t < t_go) EXPECT_TRUE(tr.standing) << "seed " << seed << " t " << t;
            if (t >= t_go && !tr.standing && t_moving < 0.0) t_moving = t;
            last = tr;
          });
    ASSERT_GT(t_moving, 0.0) << "seed " << seed << ": never reported moving";
    EXPECT_LE(t_moving - t_go, 1.0) << "seed " << seed;
    EXPECT_FALSE(last.standing);
    EXPECT_NEAR(std::hypot(last.vx, last.vy), 0.2, 0.08) << "seed " << seed;
  }
}

TEST(ObstacleTracker, StandingTestAFastYoungMoverMovesByItsDisplacement) {
  // First seen walking at 1 m/s: moving before moving_min_age, from its displacement.
  Orchard o;
  std::mt19937 rng(300);
  ObstacleTracker tracker;
  double t_moving = -1.0, t_first = -1.0;
  drive(tracker, o, rng, 0.0, 1.5, [](double) { return Pose2D(0.0, 0.0, 0.0); },
        [](double t) { return std::vector<Disc>{{2.0 + 1.0 * t, -0.4, 0.2}}; },
        [&](double t, const TrackerResult& res) {
          if (res.tracks.empty()) return;
          if (t_first < 0.0) t_first = t;
          if (!res.tracks[0].standing && t_moving < 0.0) t_moving = t;
        });
  ASSERT_GE(t_first, 0.0);
  ASSERT_GT(t_moving, 0.0);
  EXPECT_LT(t_moving, tracker.params().moving_min_age);
}

TEST(ObstacleTracker, StandingTestAWalkerWhoStopsStandsAgainAndTheTestCanBeOff) {
  Orchard o;
  std::mt19937 rng(400);
  ObstacleTracker tracker;
  const double t_stop = 3.0;
  bool moved = false, last_standing = false;
  double t_standing = -1.0;
  drive(tracker, o, rng, 0.0, t_stop + 3.0, [](double) { return Pose2D(0.0, 0.0, 0.0); },
        [&](double t) { return std::vector<Disc>{{2.0 + 0.5 * std::min(t, t_stop), -0.5, 0.25}}; },
        [&](double t, const TrackerResult& res) {
          if (res.tracks.empty()) return;
          moved = moved || !res.tracks[0].standing;
          last_standing = res.tracks[0].standing;
          if (t > t_stop && last_standing && t_standing < 0.0) t_standing = t;
        });
  EXPECT_TRUE(moved);
  EXPECT_TRUE(last_standing);
  EXPECT_LE(t_standing - t_stop, tracker.params().standing_time + 1.0);

  // It walked 1.5 m: standing again, it is still a person (Obstacle::walked stays); before its
  // first 0.5 m from where its track was born (moving_displacement, 0.5 m/s: 1 s), not yet.
  {
    ObstacleTracker again;
    std::mt19937 rng3(400);
    bool walked_early = false, walked_end = false;
    drive(again, o, rng3, 0.0, t_stop + 3.0, [](double) { return Pose2D(0.0, 0.0, 0.0); },
          [&](double t) { return std::vector<Disc>{{2.0 + 0.5 * std::min(t, t_stop), -0.5, 0.25}}; },
          [&](double t, const TrackerResult& res) {
            if (res.tracks.empty()) return;
            if (t < 0.6) walked_early = walked_early || res.tracks[0].walked;
            walked_end = res.tracks[0].walked && res.tracks[0].standing;
          });
    EXPECT_FALSE(walked_early);
    EXPECT_TRUE(walked_end);
  }

  ObstacleTrackerParams off;
  off.use_standing_test = false;
  ObstacleTracker raw(off);
  std::mt19937 rng2(400);
  drive(raw, o, rng2, 0.0, 2.0, [](double) { return Pose2D(0.0, 0.0, 0.0); },
        [](double t) { return std::vector<Disc>{{2.0 + 0.5 * t, -0.5, 0.25}}; },
        [&](double, const TrackerResult& res) {
          for (const Obstacle& tr : res.tracks) EXPECT_FALSE(tr.standing);
        });
  ObstacleTrackerParams bad;
  bad.standing_speed_off = 0.3;  // above moving_speed_on
  EXPECT_NE(bad.validate(), "");
  bad = ObstacleTrackerParams();
  bad.bearing_noise_beams = -1.0;
  EXPECT_NE(bad.validate(), "");
}

TEST(ObstacleTracker, RebirthAWalkerLostForASecondIsMovingWhenFoundAgain) {
  // Hidden for 1 s (behind a trunk or another object: the track dies after death_misses), the
  // walker comes back where it would be: the new track keeps its velocity and moves from its
  // first report. With rebirth_time 0 it is born standing, a bin for moving_min_age.
  Orchard o;
  auto walker = [](double t) {
    if (t >= 2.0 && t < 3.0) return std::vector<Disc>{};
    return std::vector<Disc>{{2.0 + 0.4 * t, -0.4, 0.2}};
  };
  for (double rebirth : {2.0, 0.0}) {
    ObstacleTrackerParams p;
    p.rebirth_time = rebirth;
    ObstacleTracker tracker(p);
    std::mt19937 rng(500);
    int first_id = -1, again_id = -1;
    bool lost = false, seen_again = false, first_report_standing = false;
    double first_report_speed = 0.0;
    drive(tracker, o, rng, 0.0, 4.5, [](double) { return Pose2D(0.0, 0.0, 0.0); }, walker,
          [&](double t, const TrackerResult& res) {
            if (res.tracks.empty()) {
              lost = lost || first_id >= 0;
              return;
            }
            ASSERT_EQ(res.tracks.size(), 1u) << "t " << t;
            const Obstacle& tr = res.tracks[0];
            if (first_id < 0) first_id = tr.id;
            if (lost && !seen_again) {
              seen_again = true;
              again_id = tr.id;
              first_report_standing = tr.standing;
              first_report_speed = std::hypot(tr.vx, tr.vy);
            }
          });
    ASSERT_TRUE(lost) << "rebirth_time " << rebirth << ": the walker was never lost";
    ASSERT_TRUE(seen_again) << "rebirth_time " << rebirth << ": the walker was not tracked again";
    if (rebirth > 0.0) {
      EXPECT_FALSE(first_report_standing);
      EXPECT_NEAR(first_report_speed, 0.4, 0.15);
      EXPECT_EQ(again_id, first_id) << "found again, the walker is the same object";
    } else {
      EXPECT_TRUE(first_report_standing);
      EXPECT_NE(again_id, first_id);
    }
  }
}

// A person walking toward the sensor in stretches of 1.5 s at 0.45 m/s with 4 s pauses.
static double stopAndGoWalkerX(double t) {
  double x = 9.0, tt = t;
  for (int k = 0; k < 4 && tt > 0.0; ++k) {
    const double go = std::min(tt, 1.5);
    x -= 0.45 * go;
    tt -= 1.5 + 4.0;
  }
  return x;
}

TEST(ObstacleTracker, AStopAndGoWalkerKeepsItsIdThroughEveryStart) {
  // Standing, the filter becomes sure of where the walker is; each start then leaves its gate
  // within a few scans. The track must go on with the same id (the lane choice judges by id how
  // far a person has come), move again within 1.5 s of each start and not be doubled by a
  // second track.
  Orchard o;
  const auto walker_x = stopAndGoWalkerX;
  for (int seed = 0; seed < 5; ++seed) {
    ObstacleTracker tracker;
    std::mt19937 rng(600 + seed);
    int first_id = -1, ids = 0;
    bool moving_after_start[3] = {false, false, false};
    drive(tracker, o, rng, 0.0, 20.0, [](double) { return Pose2D(0.0, 0.0, 0.0); },
          [&](double t) { return std::vector<Disc>{{walker_x(t), 0.1, 0.25}}; },
          [&](double t, const TrackerResult& res) {
            for (const Obstacle& tr : res.tracks) {
              if (std::hypot(tr.x - walker_x(t), tr.y - 0.1) > 0.6) continue;
              if (first_id < 0) first_id = tr.id;
              if (tr.id != first_id) ++ids;
              // The starts at 5.5, 11 and 16.5 s: moving again within 1.5 s (0.5 m of displacement takes 1.1 s).
              for (int k = 0; k < 3; ++k) {
                const double ts = 5.5 * (k + 1);
                if (t >= ts && t <= ts + 1.5 && !tr.standing) moving_after_start[k] = true;
              }
            }
          });
    ASSERT_GE(first_id, 0) << "seed " << seed << ": the walker was never tracked";
    EXPECT_EQ(ids, 0) << "seed " << seed << ": reports of the walker under another id";
    for (int k = 0; k < 3; ++k) EXPECT_TRUE(moving_after_start[k]) << "seed " << seed << " start " << k + 1;
  }
}

TEST(ObstacleTracker, TheTraditionalPresetsTrackerDoesNotRestart) {
  // The paper's baseline keeps the tracker it was measured with: no restart of a track that left
  // its gate (use_restart off), so the stop-and-go walker's starts are new tracks there, and
  // restarts happen with the improved preset.
  ObstacleTrackerParams trad, improved;
  ASSERT_TRUE(ObstacleTrackerParams::preset("traditional", trad));
  ASSERT_TRUE(ObstacleTrackerParams::preset("improved", improved));
  EXPECT_FALSE(trad.use_restart);
  EXPECT_TRUE(improved.use_restart);
  ObstacleTrackerParams unknown;
  EXPECT_FALSE(ObstacleTrackerParams::preset("fast", unknown));
  Orchard o;
  int restarts[2] = {0, 0}, ids[2] = {0, 0};
  for (int k = 0; k < 2; ++k) {
    for (int seed = 0; seed < 3; ++seed) {
      ObstacleTracker tracker(k == 0 ? trad : improved);
      std::mt19937 rng(600 + seed);
      int first_id = -1;
      drive(tracker, o, rng, 0.0, 20.0, [](double) { return Pose2D(0.0, 0.0, 0.0); },
            [&](double t) { return std::vector<Disc>{{stopAndGoWalkerX(t), 0.1, 0.25}}; },
            [&](double t, const TrackerResult& res) {
              restarts[k] += res.n_restarts;
              for (const Obstacle& tr : res.tracks) {
                if (std::hypot(tr.x - stopAndGoWalkerX(t), tr.y - 0.1) > 0.6) continue;
                if (first_id < 0) first_id = tr.id;
                if (tr.id != first_id) ++ids[k];
              }
            });
    }
  }
  EXPECT_EQ(restarts[0], 0);
  EXPECT_GT(ids[0], 0) << "without the restart the walker's starts are new tracks";
  EXPECT_GT(restarts[1], 0);
  EXPECT_EQ(ids[1], 0);
}

TEST(ObstacleTracker, RebirthParametersAreValidated) {
  ObstacleTrackerParams p;
  p.rebirth_time = -1.0;
  EXPECT_NE(p.validate().find("rebirth"), std::string::npos);
  p.rebirth_time = 2.0;
  p.rebirth_distance = 0.0;
  EXPECT_NE(p.validate().find("rebirth"), std::string::npos);
  p.rebirth_distance = 0.6;
  EXPECT_TRUE(p.validate().empty());
}
