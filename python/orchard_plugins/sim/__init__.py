"""Orchard simulator: worlds, moving obstacles, an RPLIDAR A1 model, a differential-drive robot,
costmap_2d-style costmaps and the closed loop that drives the project's planners.

The simulator knows nothing of what the planners will do: they see only the simulated scan, the
odometry and the localisation estimate. See docs/simulator.md for every model and parameter.
"""
from .collision import step_clearances, world_clearances
from ..costmaps import CostmapSpec, OrchardCostmaps
from .episode import OUTCOMES, EpisodeConfig, EpisodeLog
from .lidar import Lidar, LidarSpec, Scan
from .loop import build_world, run_episode
from .obstacles import KINDS, MovingObstacle, ObstacleSpec, draw_obstacles
from .physics import Physics, PhysicsSteps
from .pose_history import PoseHistory
from .robot import Robot, RobotSpec
from .world import OrchardSpec, OrchardWorld, StaticObject, draw_value, polyline_distance

__all__ = [
    "OrchardSpec", "OrchardWorld", "StaticObject", "draw_value", "polyline_distance",
    "ObstacleSpec", "MovingObstacle", "draw_obstacles", "KINDS",
    "LidarSpec", "Lidar", "Scan",
    "RobotSpec", "Robot",
    "CostmapSpec", "OrchardCostmaps",
    "EpisodeConfig", "EpisodeLog", "OUTCOMES", "run_episode", "build_world",
    "step_clearances", "world_clearances", "Physics", "PhysicsSteps", "PoseHistory",
]
