// Lane choice for an oncoming person: a decision over the next several seconds, longer than the
// DWA's rollout. A tracked obstacle walking toward the robot along the path is predicted to the
// meeting; the robot's reference (the path the heading, path-distance and alignment critics and
// the re-plan trigger measure against) is shifted sideways, away from the predicted corridor of
// the track, to the side with room in the local costmap, before the meeting and until the
// track is past. So the path critics stop pulling the robot back into the person's lane while
// the person is there, and the robot moves over early enough (the rollout alone sees the person
// only 2 s ahead, too late to change lanes at walking speeds). Velocity obstacles and TEB's
// homotopy classes make the same choice (which side to pass on) ahead of the local optimisation.
//
// A standing track beside the path (a person waiting in an inter-tree gap, a bin at the alley's
// edge) is given room the same way: the reference moves away from it, to `standing_gap` between
// the footprint's side and its disc, before the robot comes level with it. A person who steps
// out is seen to move only about half a second after they start (a standing track's filtered
// velocity lags the step), and from a standing start they then need longer to reach the
// robot's side: long enough for the DWA to stop short or pass ahead (dwa/threat.h).
#pragma once

#include <cmath>
#include <vector>

#include "orchard_plugins/distance_field.h"
#include "orchard_plugins/fusion.h"
#include "orchard_plugins/obstacle_tracker.h"

namespace orchard_plugins {

/// Settings of LaneChoice (the DWAParams lane_* fields).
struct LaneChoiceParams {
  double horizon = 12.0;       ///< [s] oncoming tracks that meet the robot within this are passed aside
  double margin = 0.2;         ///< [m] wanted gap between the footprint's side and the track's disc
  double max_offset = 0.6;     ///< [m] largest sideways shift of the reference
  double half_width = 0.27;    ///< [m] footprint half width plus padding
  double static_clearance = 0.33;  ///< [m] the shifted reference keeps this from lethal cells
  double speed_min = 0.1;      ///< [m/s] slower tracks are not oncoming walkers
  /// [m] a tracked obstacle is oncoming only once it has come this far toward the robot along
  /// the path since it was first seen (0: its velocity alone decides; obstacles without a track
  /// id are always taken at their velocity)
  double min_travel = 0.8;
  double nominal_speed = 0.3;  ///< [m/s] the robot's speed for the meeting prediction
  double ramp_length = 1.5;    ///< [m] the shift grows from 0 to full over this much path
  double pass_length = 1.0;    ///< [m] the full shift lasts this far past the track, then ramps back
  double standing_gap = 0.0;   ///< [m] wanted gap beside a standing track's disc (0: standing tracks ignored)
  double standing_distance = 4.0;  ///< [m] standing tracks at most this far ahead along the path are given room
  double standing_static_gap = 0.4;   ///< [m] that shift keeps the footprint's side this far from lethal cells
};

/// Chooses and holds a sideways shift of the reference path for the oncoming track that meets
/// the robot first. Stateful: the side chosen for a track is kept while that track is active.
class LaneChoice {
 public:
  struct Decision {
    bool active = false;
    double offset = 0.0;     ///< [m] full shift, + to the left of the path's direction
    double s_start = 0.0;    ///< [m] arc length where the ramp in starts
    double s_end = 0.0;      ///< [m] arc length where the full shift ends (ramp out after it)
    double t_meet = 0.0;     ///< [s] predicted time to the meeting
    int track = -1;          ///< index of the track in the input
    bool standing = false;   ///< the shift gives room to a standing track (not an oncoming one)
    double room = 0.0;       ///< [m] a standing shift's largest size that keeps its static gaps
  };

  void reset();
  /// A new path whose arc length is the old one's minus ds (a re-plan from the robot's pose):
  /// the held decision keeps its place along the ground.
  void rebase(double ds) {
    if (!d_.active || !std::isfinite(ds)) return;
    d_.s_start -= ds;
    d_.s_end -= ds;
  }
  /// One decision for the robot at arc length s_robot on `path`; `field` is the local costmap's
  /// distance field (the room on either side is looked up there).
  const Decision& update(const GlobalPath& path, double s_robot, const std::vector<Obstacle>& tracks,
                         const DistanceField& field, const LaneChoiceParams& p);
  const Decision& decision() const { return d_; }
  /// Shift [m] at arc length s under the current decision (0 when inactive).
  double offsetAt(double s, const LaneChoiceParams& p) const;
  /// `path` with every pose moved sideways by offsetAt(s) (into `out`); false when inactive.
  bool shifted(const GlobalPath& path, const LaneChoiceParams& p, GlobalPath& out);

 private:
  /// Largest shift toward `side` (at most max_offset) keeping `clearance` from lethal cells.
  double room(const GlobalPath& path, double s0, double s1, double side, const DistanceField& field,
              const LaneChoiceParams& p, double clearance) const;
  /// What standingDecision found.
  enum class Standing { kNone, kDecided, kNoRoom };
  /// The standing track beside the path ahead that the robot passes first and the shift that
  /// gives it room (kDecided, into `out`); kNoRoom when that track is there but no shift toward
  /// the free side keeps the static gap to the trunks and to the other standing tracks along the
  /// stretch the shift holds over; kNone when there is no such track. No oncoming track is active.
  Standing standingDecision(const GlobalPath& path, double s_robot, const std::vector<Obstacle>& tracks,
                            const DistanceField& field, const LaneChoiceParams& p, Decision& out,
                            int& side) const;
  /// The held shift still keeps, along the stretch of the local costmap ahead of s_robot, the
  /// footprint's side 0.05 m from every lethal cell (static_clearance; one 0.05 m room step of
  /// slack).
  bool heldHasRoom(const GlobalPath& path, double s_robot, const DistanceField& field,
                   const LaneChoiceParams& p) const;
  Decision d_;
  int side_ = 0;          ///< held side (-1 right, +1 left) of the held track
  int held_id_ = -2;      ///< track id the side is held for
  /// Where each track in view was first seen (min_travel); a track out of view is forgotten.
  struct FirstSeen {
    int id;
    double x, y;
  };
  std::vector<FirstSeen> first_seen_;
  std::vector<FirstSeen> seen_buf_;
  /// Updates first_seen_ with this cycle's tracks.
  void noteTracks(const std::vector<Obstacle>& tracks);
  /// Distance [m] the track has come along (tx, ty) since first seen, toward -(tx, ty);
  /// +infinity for a track without an id.
  double travelToward(const Obstacle& o, double tx, double ty) const;
  std::vector<double> buf_;
};

}  // namespace orchard_plugins
