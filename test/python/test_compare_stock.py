"""The stock-comparison script's pieces that need no navigation stack: every route's world is a
valid simulator configuration with what the route says in it, every stack's launch arguments are
move_base_sim.launch's, and the table's format."""
import math
import pathlib
import re

import yaml

from orchard_plugins.ros import compare_stock as cs
from orchard_plugins.ros.sim_node import SimCore

ROOT = pathlib.Path(__file__).resolve().parents[2]


def test_every_route_is_a_valid_simulator_world(tmp_path):
    for route in cs.ROUTES:
        params = yaml.safe_load(cs._world_file(route, 0, tmp_path).read_text())
        sim = SimCore(params)
        assert tuple(sim.robot.pose) == (1.0, 2.0, 0.0)
        assert len(sim.world.trunks) == 10 * 19
        assert (sim.world.width, sim.world.height) == (40.0, 20.0)
        if route == "crosser":
            assert len(sim.obstacles) == 1 and not sim.obstacles[0].is_box
        if route == "parked":
            boxes, ids = sim.world.boxes()
            assert ids == ["tractor"] and tuple(boxes[0, :2]) == (9.0, 2.0)
            assert not sim.world.occupancy()[40, 180]  # not in the map: (9, 2) at 0.05 m cells


def test_stack_arguments_are_launch_arguments():
    launch = (ROOT / "launch" / "move_base_sim.launch").read_text()
    declared = set(re.findall(r'<arg name="([a-z_]+)"', launch))
    for args, routes, _ in cs.STACKS.values():
        assert set(routes) <= set(cs.ROUTES)
        for a in args:
            assert a.split(":=")[0] in declared, a
    # Equal terms: the same limits and planning rate for both.
    assert set(cs.EQUAL_TERMS) <= set(cs.STACKS["ours"][0])
    assert set(cs.EQUAL_TERMS) <= set(cs.STACKS["stock"][0])


def test_markdown_table():
    rows = [{"route": "lattice", "stack": "ours", "result": "Goal reached", "time": 148.61,
             "distance": 44.12, "rotation": 5.3, "trunk_clearance": 0.4912,
             "object_clearance": math.inf, "collisions": 0},
            {"route": "lattice", "stack": "stock", "result": "move_base did not come up"}]
    t = cs.markdown(rows).splitlines()
    assert t[2] == "| lattice | ours | Goal reached | 148.6 | 44.1 | 5.3 | 0.49 | - | 0 |"
    assert t[3] == "| lattice | stock | move_base did not come up | - | - | - | - | - | - |"
