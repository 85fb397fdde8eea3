# move_base with the two orchard_plugins planners (their own parameters: improved_astar.yaml,
# improved_dwa.yaml). planner_frequency 0 plans once per goal: a new global plan comes when the
# local planner returns false, which ImprovedDWAPlanner does when the lateral error exceeds
# replan_lateral_error (the paper's feedback re-planning) or when it cannot find a command.
# sim.launch loads this file into the standalone orchard_nav_node too, which reads
# controller_frequency, controller_patience, planner_frequency, planner_patience and
# max_planning_retries with move_base's meaning (it aborts the goal where move_base recovers).
base_global_planner: orchard_plugins/ImprovedAStarPlanner
base_local_planner: orchard_plugins/ImprovedDWAPlanner
controller_frequency: 10.0      # [Hz] the paper's control rate
controller_patience: 5.0        # [s] without a valid command before recovery
planner_frequency: 0.0          # [Hz] 0: plan on a new goal and when the local planner asks
planner_patience: 5.0           # [s] without a valid plan before recovery
max_planning_retries: 3
oscillation_timeout: 10.0       # [s]
oscillation_distance: 0.2       # [m]
conservative_reset_dist: 3.0    # [m]
clearing_rotation_allowed: true
recovery_behavior_enabled: true
shutdown_costmaps: false
make_plan_clear_costmap: false
make_plan_add_unreachable_goal: false
