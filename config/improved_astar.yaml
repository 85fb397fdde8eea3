# orchard_plugins/ImprovedAStarPlanner (move_base: ~ImprovedAStarPlanner/). Every value here is
# the C++ default of AStarParams (include/orchard_plugins/improved_astar.h);
# test/python/test_config_planners.py keeps the two equal. Eq. 5: f = l1 g + l2 h + l3 P,
# eq. 6: P(d) = exp(alpha (r_safe - d)) for d < r_safe.
ImprovedAStarPlanner:
  preset: improved        # "improved" or "traditional" (l3 = 0, no smoothing); fields below override
  l1: 1.0                 # [-] weight of the path length g
  l2: 1.0                 # [-] weight of the heuristic h
  l3: 1.0                 # [1/m] weight of the clearance penalty P (0 = traditional A*)
  alpha: 10.0             # [1/m] growth rate of P inside r_safe
  r_safe: 0.4             # [m] safety distance (paper)
  inscribed_radius: 0.33  # [m] cells closer than this to an obstacle are never on a path
  min_trunk_clearance: 0.10  # [m] trunk floor where room exists: first d >= inscribed_radius + this, else inscribed_radius alone (0 = off; traditional 0)
  path_check_clearance: 0.3  # [m] blocked-path test: a path point closer than this to an obstacle re-plans (0 = lethal only)
  allow_unknown: true     # unknown cells are traversable
  allow_inscribed: false  # cells of cost INSCRIBED (253) may be on a path (search and smoothing)
  default_tolerance: 0.0  # [m] plan to the nearest free cell within this of a blocked goal
  keep_side: 0            # side of the start-goal line a detour takes: 1 left, -1 right, 0 either (a one-sided weeding tool)
  keep_side_band: 0.8     # [m] how far the kept side reaches (beyond it a step costs as on the other side)
  keep_side_weight: 5.0   # [1/m] cost per metre of a step on the other side, per metre of offset (capped at 1 m)
  escape_start: true      # a start inside the inflated (not lethal) zone is left outward
  heuristic: octile       # octile | euclidean | zero
  lethal_cost: 254        # [cost] cells at or above this are obstacles
  max_expansions: 0       # [-] cap on expansions (0 = none)
  smooth: true            # eq. 7 Bezier smoothing
  resample_step: 0.0      # [m] pose spacing of the smoothed path (0 = one cell)
  corner_fraction: 0.5    # [-] share of a segment a corner curve may use
  max_corner_cut: 1.0     # [m] farthest a curve may start before its corner
  # adapter only (not in AStarParams)
  footprint_from_costmap: true  # inscribed_radius = the layered costmap's, read at every plan; false: the parameter
  publish_clearance: true # publish ~clearance (eq. 6 penalty as an OccupancyGrid) when listened to
