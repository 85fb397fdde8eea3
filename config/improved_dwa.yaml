# orchard_plugins/ImprovedDWAPlanner (move_base: ~ImprovedDWAPlanner/). Every DWAParams value
# here is the C++ default (include/orchard_plugins/improved_dwa.h), the tracker's those of
# ObstacleTrackerParams (obstacle_tracker.h); test/python/test_config_planners.py keeps them equal.
ImprovedDWAPlanner:
  preset: improved             # "improved" or "traditional" (every improvement off); fields below override
  # robot (dwa_local_planner names)
  max_vel_x: 0.5                    # [m/s] hardware forward speed limit
  min_vel_x: 0.0                    # [m/s] lowest forward speed (< 0 allows reversing)
  max_vel_theta: 1.0                # [rad/s] |w| limit
  acc_lim_x: 0.5                    # [m/s^2]
  acc_lim_theta: 1.5                # [rad/s^2]
  target_vel_x: 0.3                 # [m/s] operating speed: normal samples are capped to it
  footprint_length: 0.60            # [m] rectangle along x, centred on base_link (footprint_from_costmap: false only)
  footprint_width: 0.50             # [m] rectangle along y
  footprint_padding: 0.02           # [m] added on every side
  unwedge_depth: 0.05               # [m] wedged inside the padding (at most this deep): may take a rollout whose clearance only grows (0: off)
  min_trunk_clearance: 0.10         # [m] hard floor to lethal cells (trunks, objects not in the map) and standing tracks (0: the padding alone; traditional preset 0)
  min_person_clearance: 0.30        # [m] hard floor to a moving track while approaching it; with min_vel_x < 0 a stopped robot backs away from one that keeps coming (0: off; traditional preset 0)
  footprint_circle_spacing: 0.25    # [m] pitch of the covering circles
  # trajectory sampling
  vx_samples: 20                    # linear velocity samples of the window
  vth_samples: 41                   # angular velocity samples of the window
  sim_time: 2.0                     # [s] rollout horizon
  sim_granularity: 0.1              # [s] rollout time step (dwa_local_planner: a distance)
  controller_period: 0.1            # [s] control period (dynamic window, timers)
  publish_samples: false            # keep every sample (and score all fully) for display
  # goal
  xy_goal_tolerance: 0.2            # [m]
  yaw_goal_tolerance: 0.3           # [rad]
  # score weights (eq. 8; costs normalised to [0, 1])
  heading_weight: 1.0
  clearance_weight: 1.0
  velocity_weight: 0.5
  path_distance_weight: 1.0         # improved only (use_path_alignment)
  path_alignment_weight: 0.5        # improved only (use_path_alignment)
  escape_heading_weight: 2.0        # global heading weight of the escape candidates
  # critic settings
  clearance_cap: 0.6                # [m] traditional clearance range (cost 0 beyond)
  conflict_angle: 0.5236            # [rad] eq. 9 forward cone half-angle (30 deg)
  forward_clearance: 0.5            # [m] eq. 9 forward range at zero closing speed
  closing_gain: 1.0                 # [s] eq. 9 extra forward range per m/s of closing speed
  lateral_clearance: 0.1            # [m] eq. 9 tolerant range of lateral obstacles
  path_distance_scale: 0.5          # [m] path distance at which its cost saturates
  # fusion (closed loop with A*)
  lookahead: 0.5                    # [m] rolling sub-goal ahead of the projection
  replan_lateral_error: 0.3         # [m] re-plan trigger
  local_goal_margin: 0.3            # [m] traditional local goal: last path point this far inside the window
  # lateral threat (eq. 10) and hierarchical braking
  threat_alpha: 1.0                 # [-] alpha_t
  threat_warn_on: 0.25              # [1/s] T above this: warn (speed cap)
  threat_warn_off: 0.15             # [1/s] T below this: back to normal
  threat_stop_on: 0.6               # [1/s] T above this: emergency stop
  threat_stop_off: 0.4              # [1/s] T below this: stop -> warn
  threat_hold_time: 0.5             # [s] minimum time in a raised mode before lowering
  threat_range: 3.0                 # [m] obstacles farther ahead are not threats
  threat_horizon: 6.0               # [s] collision-course look-ahead
  threat_min_lateral: 0.05          # [m] floor of |d_lat| in eq. 10
  warn_speed_ratio: 0.5             # [-] warn caps v at this times target_vel_x
  emergency_decel: 1.0              # [m/s^2] braking of an emergency stop (where a stop ends)
  obstacle_margin: 0.05             # [m] added to a moving track's radius (size / velocity error)
  moving_speed_min: 0.1             # [m/s] slower tracks count as standing for the terminal check
  prediction_margin_rate: 0.05      # [m/s] growth of that margin with the prediction time
  lane_horizon: 12.0                # [s] an oncoming track meeting the robot within this shifts the reference aside
  lane_margin: 0.2                  # [m] wanted gap between the footprint's side and the oncoming track's disc
  lane_max_offset: 0.6              # [m] largest sideways shift of the reference
  lane_min_travel: 0.8              # [m] an oncoming track shifts the reference only after coming this far toward the robot since first seen (0: its velocity alone)
  lane_standing_gap: 0.8            # [m] wanted gap between the footprint's side and a standing track's disc beside the path (0: off)
  lane_standing_distance: 4.0       # [m] standing tracks at most this far ahead along the path are given that room
  lane_standing_static_gap: 0.4     # [m] that shift keeps the footprint's side this far from lethal cells
  # adaptive window expansion (escape)
  escape_no_progress_time: 3.0      # [s] without progress before escaping
  escape_progress_distance: 0.05    # [m] path progress that counts
  escape_braking_distance: 0.05     # [m] max braking distance of the escape velocity
  escape_min_vel: 0.05              # [m/s] escape velocity floor
  escape_hold_time: 2.0             # [s] escape lasts at least this long
  # rotate in place
  rotate_heading_threshold: 1.0     # [rad] heading error to the path that starts it
  rotate_exit_threshold: 0.3        # [rad] heading error that ends it
  # improvement switches (all false = traditional DWA, eq. 8 alone)
  use_rolling_subgoal: true         # heading to the rolling sub-goal (else local goal at window end)
  use_path_alignment: true          # path distance + path-tangent alignment critics
  use_conflict_cone: true           # eq. 9 clearance
  use_lateral_braking: true         # eq. 10 warn / stop
  use_window_expansion: true        # escape velocity candidates
  use_rotate_in_place: true
  use_replan_trigger: true
  use_terminal_check: true          # braking or driving on after a rollout must stay clear of moving tracks
  use_pass_ahead: true              # accelerating candidates when no constant-speed sample is admissible
  use_lane_choice: true             # shift the reference away from an oncoming track's corridor
  # adapter only (not in DWAParams)
  odom_topic: odom                  # current velocity (nav_msgs/Odometry)
  laser_topics: [scan]              # sensor_msgs/LaserScan topics fed to the obstacle tracker
  map_topic: map                    # static map: mapped trunks are not tracked ("" = no filtering)
  scan_timeout: 0.5                 # [s] tracks of an older scan are not used
  plan_retransform_distance: 0.02   # [m] map->odom change that re-transforms the plan
  plan_retransform_angle: 0.01      # [rad]
  publish_markers: true             # ~obstacles and ~mode markers
  footprint_from_costmap: true      # the local costmap's footprint (polygon or robot_radius, padded), followed at
                                    # run time; false: footprint_length x footprint_width overrides it
  tracker:                          # ObstacleTrackerParams
    range_min: 0.15                 # [m] shorter returns are ignored (RPLIDAR A1)
    range_max: 12.0                 # [m] longer returns are ignored
    static_margin: 0.15             # [m] points this close to a mapped obstacle are dropped
    range_noise_ratio: 0.01         # [-] 1-sigma range noise as a fraction of the range
    range_noise_min: 0.005          # [m] lower bound of that sigma
    breakpoint_lambda: 0.1745       # [rad] adaptive breakpoint angle (Borges-Aldon), 10 deg
    breakpoint_max_distance: 0.6    # [m] points farther apart are never one object
    min_cluster_points: 2           # clusters with fewer points are noise
    max_cluster_radius: 0.8         # [m] wider clusters (walls, hedges) are not tracked
    min_radius: 0.05                # [m] lower bound of the reported radius
    gate_chi2: 13.8                 # Mahalanobis^2 gate (2 dof; 13.8 = 99.9%)
    gate_max_distance: 1.0          # [m] Euclidean gate on top of the Mahalanobis one
    process_accel_noise: 0.5        # [m/s^2] white-acceleration sigma of the CV model
    measurement_noise: 0.03         # [m] 1-sigma of a cluster centre
    initial_velocity_sigma: 1.0     # [m/s] velocity sigma of a new track
    birth_hits: 3                   # associations before a track is reported
    death_misses: 5                 # consecutive scans without association before deletion
    max_dt: 1.0                     # [s] a longer gap between scans restarts all tracks
    bearing_noise_beams: 0.5        # [beams] 1-sigma of a cluster centre across the beam, in beam spacings at its range
    use_standing_test: true         # classify tracks standing / moving (Obstacle.standing)
    moving_min_age: 1.0             # [s] a younger track moves only by its displacement
    moving_speed_on: 0.15           # [m/s] an older standing track this fast ...
    moving_confirm_scans: 2         # ... in this many consecutive updates is moving
    moving_displacement: 0.5        # [m] a standing track this far from where it stands is moving; this far from its birth: it walked (the person floor holds)
    standing_anchor_time: 2.0       # [s] time constant of where it stands (mean position)
    standing_speed_off: 0.08        # [m/s] a moving track slower than this ...
    standing_time: 1.0              # [s] ... for this long is standing again
    rebirth_time: 2.0               # [s] how long a lost moving track is remembered (0: off)
    rebirth_distance: 0.6           # [m] a birth, or an unmatched cluster of a confirmed track that missed, this close to its prediction is it
    use_restart: true               # a confirmed track that missed restarts from an unmatched cluster within rebirth_distance (preset traditional: false)
