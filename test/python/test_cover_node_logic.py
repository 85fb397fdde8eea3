"""The cover node's goals and tool command from a route.json (no ROS needed)."""
import json

import numpy as np

from orchard_plugins.cli import main
from orchard_plugins.ros.cover_node import pass_goals, tool_on
from orchard_plugins.sim.world import OrchardSpec, OrchardWorld


def test_goals_per_pass_and_tool_on_exactly_over_the_active_span(tmp_path):
    world = OrchardWorld(OrchardSpec(rows=4, trees_per_row=6), np.random.default_rng(0))
    _, yml = world.write_map(str(tmp_path))
    assert main(["cover", yml, "--out", str(tmp_path / "o"), "--no-plot"]) == 0
    route = json.loads((tmp_path / "o" / "route.json").read_text())
    goals = pass_goals(route)
    assert len(goals) == len(route["passes"]) == 4
    for g, p in zip(goals, route["passes"]):
        assert np.allclose(g["entry"][:2], p["entry"], atol=1e-3) and np.allclose(g["exit"][:2], p["exit"], atol=1e-3)
        x0, x1 = world.tree_x(0), world.tree_x(5)
        y = g["entry"][1]
        assert tool_on(g, 0.5 * (x0 + x1), y)
        assert not tool_on(g, x0 - 0.5, y) and not tool_on(g, x1 + 0.5, y)     # run-in, run-out
