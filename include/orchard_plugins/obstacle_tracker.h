// Laser scan -> moving-obstacle tracks: points on mapped obstacles dropped (static distance
// field), the rest clustered with an adaptive breakpoint distance, associated to tracks with a
// Mahalanobis gate, and filtered by a constant-velocity Kalman filter. Tracks are confirmed after
// `birth_hits` associations and deleted after `death_misses` scans without one.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "orchard_plugins/call_mutex.h"
#include "orchard_plugins/distance_field.h"
#include "orchard_plugins/grid.h"
#include "orchard_plugins/pose.h"

namespace orchard_plugins {

/// A (moving) obstacle as the DWA sees it: a disc with a constant velocity (map frame).
struct Obstacle {
  int id = -1;          ///< track id (-1 for an obstacle given by hand)
  double x = 0.0;       ///< [m]
  double y = 0.0;       ///< [m]
  double vx = 0.0;      ///< [m/s]
  double vy = 0.0;      ///< [m/s]
  double radius = 0.2;  ///< [m]
  double age = 0.0;     ///< [s] since the track was first seen
  int hits = 0;         ///< associations so far
  /// Covariance of the state (x, y, vx, vy) [m^2, m^2/s, m^2/s^2].
  Eigen::Matrix4d covariance = Eigen::Matrix4d::Zero();
  /// True for a track the tracker's standing test holds to be standing (ObstacleTrackerParams::
  /// use_standing_test): its velocity is the filter's, but not evidence enough to shift the
  /// lane for it (lane_choice.h), to free its cells in a blocked-path test or to be an eq. 10
  /// threat (dwa/threat.h). The DWA's rollout prediction and terminal check still use vx, vy.
  /// Obstacles given by hand: false.
  bool standing = false;
  /// True for a track the tracker has seen walk: its centre has been at least
  /// ObstacleTrackerParams::moving_displacement from where the track was born (a bin's centre
  /// wanders by less than its radius as the robot drives past; the standing test's fast-update
  /// flips do not count). A person who stops is still a person: the DWA keeps
  /// min_person_clearance to it while it drives toward it, standing or not
  /// (ClearanceCritic::person_floor). Obstacles given by hand: false.
  bool walked = false;

  Obstacle() = default;
  Obstacle(double px, double py, double pvx, double pvy, double r)
      : x(px), y(py), vx(pvx), vy(pvy), radius(r) {}
  bool finite() const {
    return std::isfinite(x) && std::isfinite(y) && std::isfinite(vx) && std::isfinite(vy) &&
           std::isfinite(radius) && radius >= 0.0;
  }
};

/// Parameters of the tracker.
struct ObstacleTrackerParams {
  double range_min = 0.15;               ///< [m] shorter returns are ignored (RPLIDAR A1)
  double range_max = 12.0;               ///< [m] longer returns are ignored
  double static_margin = 0.15;           ///< [m] points this close to a mapped obstacle are dropped
  double range_noise_ratio = 0.01;       ///< [-] 1-sigma range noise as a fraction of the range
  double range_noise_min = 0.005;        ///< [m] lower bound of that sigma
  double breakpoint_lambda = 0.1745;     ///< [rad] adaptive breakpoint angle (Borges-Aldon), 10 deg
  double breakpoint_max_distance = 0.6;  ///< [m] points farther apart are never one object
  int min_cluster_points = 2;            ///< clusters with fewer points are noise
  double max_cluster_radius = 0.8;       ///< [m] wider clusters (walls, hedges) are not tracked
  double min_radius = 0.05;              ///< [m] lower bound of the reported radius
  double gate_chi2 = 13.8;               ///< Mahalanobis^2 gate (2 dof; 13.8 = 99.9%)
  double gate_max_distance = 1.0;        ///< [m] Euclidean gate on top of the Mahalanobis one
  double process_accel_noise = 0.5;      ///< [m/s^2] white-acceleration sigma of the CV model
  double measurement_noise = 0.03;       ///< [m] 1-sigma of a cluster centre (along the beam; floor across it)
  /// [beams] 1-sigma of a cluster centre across the beam, in beam spacings at its range: which
  /// beams hit a small object changes from scan to scan, so the centre jumps sideways by a
  /// fraction of the beam spacing (about 0.1 m at 6 m for a 1 degree lidar); 0: isotropic.
  double bearing_noise_beams = 0.5;
  double initial_velocity_sigma = 1.0;   ///< [m/s] velocity sigma of a new track
  int birth_hits = 3;                    ///< associations before a track is reported
  int death_misses = 5;                  ///< consecutive scans without association before deletion
  double max_dt = 1.0;                   ///< [s] a longer gap between scans restarts all tracks
  // --- standing or moving (a bin seen from a driving robot shows a filtered speed of up to
  // about 0.2 m/s: the cluster centre wanders as the visible arc changes; taken at its word, the
  // planners would treat a bin as a slow walker: lane shifts, threats, freed costmap cells) ---
  // Every track is born standing: a young track's velocity is mostly the noise of a partial
  // view (a bin first seen shows 0.3-0.9 m/s for about a second), so it is trusted only after
  // moving_min_age; a fast mover shows itself sooner by its displacement.
  bool use_standing_test = true;         ///< classify tracks standing / moving (Obstacle::standing)
  double moving_min_age = 1.0;           ///< [s] a younger track moves only by its displacement
  double moving_speed_on = 0.15;         ///< [m/s] an older standing track this fast ...
  int moving_confirm_scans = 2;          ///< ... in this many consecutive updates is moving
  double moving_displacement = 0.5;      ///< [m] a standing track this far from where it stands is moving
  double standing_anchor_time = 2.0;     ///< [s] time constant of "where it stands" (mean position)
  double standing_speed_off = 0.08;      ///< [m/s] a moving track slower than this ...
  double standing_time = 1.0;            ///< [s] ... for this long is standing again
  // --- re-birth: a walker is lost for a few scans behind a trunk or another object and found
  // again as a new track; born standing and young, it would be a bin for moving_min_age and
  // the lane choice would let go of it. A moving track's motion is remembered for rebirth_time
  // after its deletion; a track born near where it would be by now is the same object (its id
  // too). A confirmed track that misses a scan while an unmatched cluster lies this close to its
  // prediction (a person who stood, then walked off out of the gate) restarts from that cluster
  // under its own id. ---
  double rebirth_time = 2.0;             ///< [s] how long a lost moving track is remembered (0: off)
  double rebirth_distance = 0.6;         ///< [m] a birth, or an unmatched cluster of a confirmed track that missed, this close to its prediction is it
  /// The restart of a confirmed track that missed (above); off in the traditional preset,
  /// whose tracker stays the one the paper's baseline was measured with.
  bool use_restart = true;

  /// `out` = the defaults of preset `name` ("improved" or empty: the defaults; "traditional":
  /// use_restart off); false for an unknown name.
  static bool preset(const std::string& name, ObstacleTrackerParams& out);

  /// Empty string when consistent, otherwise what is wrong.
  std::string validate() const;
};

/// Status of one tracker update.
enum class TrackerStatus { kOk, kInvalidScan, kInvalidPose, kStaleStamp, kInvalidParams };
const char* trackerStatusName(TrackerStatus s);

/// Result of one tracker update.
struct TrackerResult {
  TrackerStatus status = TrackerStatus::kOk;
  std::string reason;              ///< empty when ok
  std::vector<Obstacle> tracks;    ///< confirmed tracks
  int n_points = 0;                ///< valid returns in the scan
  int n_dynamic_points = 0;        ///< after dropping the mapped obstacles
  int n_clusters = 0;              ///< clusters that passed the size checks
  int n_tentative = 0;             ///< tracks not yet confirmed
  int n_restarts = 0;              ///< confirmed tracks whose filter restarted from a cluster outside its gate
  double compute_ms = 0.0;         ///< [ms]
};

/// The tracker. Keeps its tracks between updates; reset() forgets them.
class ObstacleTracker {
 public:
  /// The per-object lock of a caller sharing this object between threads (see call_mutex.h);
  /// the Python bindings hold it for every call. Separate objects never contend.
  std::mutex& callMutex() const { return call_mutex_.m; }
  explicit ObstacleTracker(const ObstacleTrackerParams& params = ObstacleTrackerParams());

  const ObstacleTrackerParams& params() const { return params_; }
  /// Empty string when accepted, otherwise why not (the old parameters stay).
  std::string setParams(const ObstacleTrackerParams& params);
  void reset();

  /// One scan: `ranges[i]` at angle angle_min + i * angle_increment in the sensor frame, the
  /// sensor pose in the map frame, the stamp [s], and the static map (may be invalid: no
  /// filtering). Non-finite or out-of-range ranges are no returns. A non-finite pose or a stamp
  /// not after the previous one leaves the tracks untouched and reports the status.
  TrackerResult update(const float* ranges, int n, double angle_min, double angle_increment,
                       const Pose2D& sensor_pose, double stamp, const GridView& static_map);
  /// The same with one sensor pose per beam (`beam_poses[i]` for `ranges[i]`, n of them): the
  /// scan projected at each beam's time, as laser_geometry's high-fidelity projection does for
  /// costmap_2d. A laser turning with the robot sweeps its revolution from a changing pose; one
  /// pose for the whole scan moves the far returns of a trunk off the trunk by up to range x
  /// the turn during the scan (0.5 m at 4 m for a 0.9 rad/s turn and a 0.15 s revolution), and
  /// the returns that leave the static margin are tracked as obstacles that are not there.
  /// Beams with a non-finite pose are no returns; none finite is an invalid pose.
  TrackerResult update(const float* ranges, int n, double angle_min, double angle_increment,
                       const Pose2D* beam_poses, double stamp, const GridView& static_map);

 private:
  struct Track {
    int id = 0;
    Eigen::Vector4d x = Eigen::Vector4d::Zero();
    Eigen::Matrix4d P = Eigen::Matrix4d::Identity();
    double radius = 0.2;
    double first_stamp = 0.0;
    /// The speed test trusts the velocity from moving_min_age after this (the birth, or the
    /// last restart of the filter).
    double speed_trust_stamp = 0.0;
    int hits = 0;
    int misses = 0;
    bool confirmed = false;
    // Standing test: where it stands (mean position; set at birth and whenever it stands
    // again, from the positions counted in anchor_hits), consecutive fast updates, and the
    // stamp since which a moving track is slow (negative: not slow).
    bool standing = true;
    Eigen::Vector2d anchor = Eigen::Vector2d::Zero();
    int anchor_hits = 1;
    int fast_updates = 0;
    double slow_since = -1.0;
    /// Where it was born, and whether it has been moving_displacement from there (Obstacle::walked).
    Eigen::Vector2d birth = Eigen::Vector2d::Zero();
    bool walked = false;
  };
  struct Cluster {
    Eigen::Vector2d mean;  // centroid of the returns
    Eigen::Vector2d away;  // unit vector from the sensor to the centroid
    double radius;
    Eigen::Matrix2d R;     // measurement covariance of the centre (along / across the beam)
    /// The laser sees the near side only: for beams spread evenly across a disc of radius r,
    /// the mean depth of the returns is pi/4 r in front of its centre.
    Eigen::Vector2d centre(double r) const { return mean + (0.7853981633974483 * r) * away; }
  };
  /// A lost moving track, remembered for re-birth (its state at deletion, at `stamp`).
  struct Lost {
    Eigen::Vector2d p, v;
    double stamp;
    double first_stamp;
    int id;
    bool walked;
  };
  void predict(double dt);
  /// `poses`: one pose (per_beam false) or n (one per beam).
  TrackerResult updateFrom(const float* ranges, int n, double angle_min, double angle_increment,
                           const Pose2D* poses, bool per_beam, double stamp, const GridView& static_map);
  void extractClusters(const float* ranges, int n, double angle_min, double angle_increment,
                       const Pose2D* poses, bool per_beam, TrackerResult& out);
  Obstacle toObstacle(const Track& t, double stamp) const;
  /// The standing test of a track just updated at `stamp` (dt since its previous update).
  void classify(Track& t, double stamp, double dt) const;

  ObstacleTrackerParams params_;
  DistanceField static_field_;
  std::vector<Track> tracks_;
  std::vector<Lost> lost_;
  std::vector<Cluster> clusters_;
  std::vector<Eigen::Vector2d> points_;  // scratch: dynamic points of the scan, in scan order
  std::vector<int> point_beam_;          // scratch: beam index of each point
  std::vector<double> range_scratch_;    // scratch: range of each point
  std::vector<std::pair<std::size_t, std::size_t>> seg_scratch_;
  std::vector<std::tuple<double, std::size_t, std::size_t>> pair_scratch_;
  double last_stamp_ = 0.0;
  bool have_stamp_ = false;
  int next_id_ = 1;
  CallMutex call_mutex_;
};

}  // namespace orchard_plugins
