"""Closed-loop behaviour of the DWA on an ideal unicycle (eq. 2), self-contained.

Each test builds a small world grid (trunks as lethal discs), cuts a 4 m x 4 m local costmap
around the robot every cycle (10 Hz), applies the command with eq. 2 and compares the
traditional preset with the improved one where the issue asks for it.
"""
import numpy as np
import pytest

import orchard_plugins as op
from orchard_plugins import ImprovedDWA, Obstacle

RES = 0.05


class Grid:
    def __init__(self, costs, resolution, origin):
        self.costs, self.resolution, self.origin = costs, resolution, origin


def world(discs=(), boxes=(), x_range=(-4.0, 28.0), y_range=(-4.0, 4.0)):
    """Lethal discs (x, y, r) and boxes (x0, x1, y0, y1) on a 0.05 m grid."""
    nx = int(round((x_range[1] - x_range[0]) / RES))
    ny = int(round((y_range[1] - y_range[0]) / RES))
    xs = x_range[0] + (np.arange(nx) + 0.5) * RES
    ys = y_range[0] + (np.arange(ny) + 0.5) * RES
    X, Y = np.meshgrid(xs, ys)
    costs = np.zeros((ny, nx), np.uint8)
    for cx, cy, r in discs:
        costs[(X - cx) ** 2 + (Y - cy) ** 2 <= (r + RES / 2) ** 2] = 254
    for x0, x1, y0, y1 in boxes:
        costs[(X >= x0) & (X <= x1) & (Y >= y0) & (Y <= y1)] = 254
    return Grid(costs, RES, (x_range[0], y_range[0]))


def alley(jitter=0.0, seed=0, length=24.0):
    """Trunks of 0.15 m both sides of a 2 m alley along y = 0, every 2 m (planting jitter)."""
    rng = np.random.default_rng(seed)
    discs = [(tx + rng.normal(0, jitter), ty + rng.normal(0, jitter), 0.075)
             for ty in (-1.0, 1.0) for tx in np.arange(-2.0, length + 4.0, 2.0)]
    return world(discs)


def local_window(w, x, y, size=4.0):
    n = int(round(size / RES))
    ix = int(np.floor((x - size / 2 - w.origin[0]) / RES))
    iy = int(np.floor((y - size / 2 - w.origin[1]) / RES))
    out = np.zeros((n, n), np.uint8)
    H, W = w.costs.shape
    y0, x0, y1, x1 = max(iy, 0), max(ix, 0), min(iy + n, H), min(ix + n, W)
    if y1 > y0 and x1 > x0:
        out[y0 - iy:y1 - iy, x0 - ix:x1 - ix] = w.costs[y0:y1, x0:x1]
    return Grid(out, RES, (w.origin[0] + ix * RES, w.origin[1] + iy * RES))


def straight(x0, x1, y=0.0):
    xs = np.arange(x0, x1 + 1e-9, 0.05)
    return np.column_stack([xs, np.full_like(xs, y), np.zeros_like(xs)])


def closed_loop(dwa, w, path, start, steps, obstacles=lambda t: [], dt=0.1):
    x, y, yaw = start
    v = om = 0.0
    log = []
    for k in range(steps):
        cmd = dwa.compute(local_window(w, x, y), (x, y, yaw), (v, om), path, obstacles(k * dt))
        v, om = cmd.v, cmd.w
        log.append(dict(t=k * dt, x=x, y=y, yaw=yaw, v=v, w=om, mode=cmd.mode,
                        lat=cmd.lateral_error, replan=cmd.replan_needed, threat=cmd.threat))
        if cmd.mode == "goal_reached":
            break
        for _ in range(10):  # eq. 2 at 0.01 s
            x, y, yaw = op.propagate((x, y, yaw), v, om, dt / 10)
    return log


def oscillations(ws, threshold=0.05):
    """Sign changes of w between peaks with |w| > threshold (the benchmark definition's definition)."""
    n, last = 0, 0
    for w in ws:
        if abs(w) > threshold:
            s = 1 if w > 0 else -1
            n += last != 0 and s != last
            last = s
    return n


@pytest.mark.slow
def test_alley_traditional_oscillates_more_and_improved_keeps_nearer_the_centre():
    path = straight(0.0, 20.0)
    osc = {"traditional": 0, "improved": 0}
    dev = {"traditional": [], "improved": []}
    for seed in range(4):
        w = alley(jitter=0.05, seed=seed)  # 5 cm planting error of the trunks
        for preset in osc:
            log = closed_loop(ImprovedDWA(preset=preset), w, path, (0.0, 0.2, 0.15), 700)
            # (The traditional planner may also dead-lock between two trunks: not asserted.)
            if preset == "improved":
                assert log[-1]["mode"] == "goal_reached", seed
            osc[preset] += oscillations([r["w"] for r in log])
            dev[preset] += [abs(r["y"]) for r in log[30:]]  # after the first 3 s of convergence
    assert osc["traditional"] > osc["improved"], osc
    assert np.mean(dev["improved"]) < np.mean(dev["traditional"]), \
        {k: np.mean(v) for k, v in dev.items()}


def test_lateral_crosser_on_collision_course_triggers_warn_then_stop():
    w = alley()
    path = straight(0.0, 20.0)
    # A 0.4 m obstacle steps out of the right-hand row at 0.2 m/s toward the robot's path.
    crosser = lambda t: [Obstacle(3.0, 1.6 - 0.2 * t, 0.0, -0.2, 0.2)]
    log = closed_loop(ImprovedDWA(), w, path, (0.0, 0.0, 0.0), 120, crosser)
    modes = [r["mode"] for r in log]
    assert "warn" in modes and "stop" in modes
    first_warn, first_stop = modes.index("warn"), modes.index("stop")
    assert first_warn < first_stop
    assert all(r["v"] == 0.0 and r["w"] == 0.0 for r in log if r["mode"] == "stop")
    # Once the crosser has gone by, the robot drives on.
    assert modes[-1] == "normal" and log[-1]["v"] > 0.1
    # No collision with the crosser at any step.
    for r in log:
        o = crosser(r["t"])[0]
        c, s = np.cos(r["yaw"]), np.sin(r["yaw"])
        lx, ly = c * (o.x - r["x"]) + s * (o.y - r["y"]), -s * (o.x - r["x"]) + c * (o.y - r["y"])
        assert np.hypot(max(abs(lx) - 0.3, 0), max(abs(ly) - 0.25, 0)) > o.radius


def test_trunk_beside_the_robot_and_a_crosser_off_course_do_not_brake():
    w = alley()
    path = straight(0.0, 20.0)
    dwa = ImprovedDWA()
    # A (tracked) trunk 0.3 m beside the robot's side, standing still.
    trunk = [Obstacle(0.5, 0.75, 0.0, 0.0, 0.075)]
    cmd = dwa.compute(local_window(w, 0.0, 0.0), (0.0, 0.0, 0.0), (0.3, 0.0), path, trunk)
    assert cmd.mode == "normal" and cmd.threat == 0.0
    # A crosser that has already passed behind the robot is no threat either.
    behind = [Obstacle(-1.0, -0.6, 0.0, -0.2, 0.2)]
    cmd = dwa.compute(local_window(w, 0.0, 0.0), (0.0, 0.0, 0.0), (0.3, 0.0), path, behind)
    assert cmd.mode == "normal" and cmd.threat == 0.0
    # The same crosser ahead and approaching is one: eq. 10 grows as the gap closes.
    t_far = dwa.lateral_threat((0, 0, 0), 0.3, Obstacle(2.0, 1.2, 0.0, -0.2, 0.2))
    t_near = dwa.lateral_threat((0, 0, 0), 0.3, Obstacle(1.6, 0.7, 0.0, -0.2, 0.2))
    assert 0.0 < t_far < t_near
    # T = alpha |v sin(theta)| / d_lat: d_lat = 0.7 - 0.25 - 0.2 = 0.25 m -> 0.2 / 0.25.
    assert t_near == pytest.approx(0.2 / 0.25)


def narrow_gap_world(half_gap=0.36):
    # A wall across the alley at x in [2.0, 2.6] with a gap of 2 * half_gap around y = 0.
    return world(boxes=[(2.0, 2.6, half_gap, 1.2), (2.0, 2.6, -1.2, -half_gap)])


def test_narrow_gap_traditional_deadlocks_window_expansion_passes():
    # 0.07 m each side of the footprint: the traditional DWA and the improved one without the
    # window expansion stall before the gap; the expansion's escape takes the robot through.
    w = narrow_gap_world(0.32)
    path = straight(0.0, 5.0)
    trad = closed_loop(ImprovedDWA(preset="traditional"), w, path, (0.0, 0.0, 0.0), 400)
    assert trad[-1]["mode"] != "goal_reached" and trad[-1]["x"] < 2.0  # stuck before the gap
    # The expansion's escape, with the padding alone (0.07 m is inside the trunk floor).
    no_exp = closed_loop(ImprovedDWA(use_window_expansion=False, min_trunk_clearance=0.0), w, path,
                         (0.0, 0.0, 0.0), 400)
    assert no_exp[-1]["x"] < 2.0
    imp = closed_loop(ImprovedDWA(min_trunk_clearance=0.0), w, path, (0.0, 0.0, 0.0), 400)
    assert imp[-1]["mode"] == "goal_reached"
    assert "escape" in [r["mode"] for r in imp]
    # With the trunk floor (0.10 m) the gap has no room: the robot stops before it and asks for
    # another path.
    floor = closed_loop(ImprovedDWA(), w, path, (0.0, 0.0, 0.0), 400)
    assert floor[-1]["x"] < 2.0 - 0.3 + 1e-6
    assert any(r["replan"] for r in floor)


def test_a_gap_with_room_is_driven_through_without_stalling():
    # 0.11 m each side: the clearance critic's common arc keeps the improved DWA moving, with no
    # escape needed (scored over its own horizon only, the slowest rollout was the cheapest
    # before the gap and the robot without the window expansion stood there); the traditional
    # DWA still stalls.
    w = narrow_gap_world(0.36)
    path = straight(0.0, 5.0)
    trad = closed_loop(ImprovedDWA(preset="traditional"), w, path, (0.0, 0.0, 0.0), 400)
    assert trad[-1]["mode"] != "goal_reached" and trad[-1]["x"] < 2.0
    # The common arc on the padding alone: 0.11 m is within half a cell of the trunk floor, which
    # the floor keeps to the lethal cells' centres (0.125 m here) with that half cell added.
    no_exp = closed_loop(ImprovedDWA(use_window_expansion=False, min_trunk_clearance=0.0), w, path,
                         (0.0, 0.0, 0.0), 400)
    assert no_exp[-1]["mode"] == "goal_reached"
    assert "escape" not in [r["mode"] for r in no_exp]


def test_detour_beyond_replan_lateral_error_raises_replan():
    w = world()
    path = straight(0.0, 10.0)
    dwa, trad = ImprovedDWA(), ImprovedDWA(preset="traditional")
    # The robot is pushed aside along a 0.45 m bump (as by an unmapped object).
    for x in np.arange(0.0, 4.0, 0.1):
        y = 0.45 * np.exp(-((x - 2.0) / 0.6) ** 2)
        pose = (x, y, 0.0)
        cmd = dwa.compute(local_window(w, x, y), pose, (0.3, 0.0), path)
        assert cmd.replan_needed == (abs(y) > 0.3), (x, y)
        assert (cmd.mode == "replan") == (abs(y) > 0.3)
        assert cmd.lateral_error == pytest.approx(y, abs=1e-9)
        assert not trad.compute(local_window(w, x, y), pose, (0.3, 0.0), path).replan_needed


def test_blocked_path_asks_for_a_new_plan():
    w = world(discs=[(2.5, 0.0, 0.3)])
    log = closed_loop(ImprovedDWA(), w, straight(0.0, 6.0), (0.0, 0.0, 0.0), 300)
    assert any(r["replan"] for r in log)
    assert all(r["mode"] != "goal_reached" for r in log)


def test_path_behind_the_robot_rotates_in_place():
    w = world()
    path = straight(0.0, 3.0)[::-1].copy()  # starts under the robot and leads backwards
    path[:, 2] = np.pi
    cmd = ImprovedDWA().compute(local_window(w, 3.0, 0.0), (3.0, 0.0, 0.0), (0.0, 0.0), path)
    assert cmd.mode == "rotate" and cmd.v == 0.0 and abs(cmd.w) > 0.0
    # Rotating in place brings it round, then it drives along the path to the goal.
    log = closed_loop(ImprovedDWA(), w, path, (3.0, 0.0, 0.0), 200)
    assert log[-1]["mode"] == "goal_reached"
    cmd = ImprovedDWA(preset="traditional").compute(local_window(w, 3.0, 0.0), (3.0, 0.0, 0.0),
                                                    (0.0, 0.0), path)
    assert cmd.mode in op.DWA_MODES and np.isfinite(cmd.v) and np.isfinite(cmd.w)


def test_robot_already_in_collision_is_a_safe_stop():
    w = world(discs=[(0.2, 0.0, 0.1)])
    cmd = ImprovedDWA().compute(local_window(w, 0.0, 0.0), (0.0, 0.0, 0.0), (0.3, 0.2),
                                straight(0.0, 5.0))
    assert (cmd.v, cmd.w, cmd.mode) == (0.0, 0.0, "no_valid_command")
    assert "collision" in cmd.reason
    cmd = ImprovedDWA().compute(local_window(world(), 0.0, 0.0), (0.0, 0.0, 0.0), (0.3, 0.2),
                                straight(0.0, 5.0), [Obstacle(0.1, 0.0, 0.0, 0.0, 0.2)])
    assert cmd.mode == "no_valid_command" and "obstacle" in cmd.reason


def test_goal_tolerances_and_reset():
    w = world()
    path = straight(0.0, 2.0)
    dwa = ImprovedDWA()
    cmd = dwa.compute(local_window(w, 1.9, 0.05), (1.9, 0.05, 0.1), (0.0, 0.0), path)
    assert (cmd.mode, cmd.v, cmd.w) == ("goal_reached", 0.0, 0.0)
    cmd = dwa.compute(local_window(w, 1.9, 0.05), (1.9, 0.05, 1.0), (0.0, 0.0), path)
    assert cmd.mode == "rotate" and cmd.w < 0.0
    dwa.reset()


def test_moving_obstacle_is_checked_at_the_same_future_time():
    w = world()
    path = straight(0.0, 10.0)
    dwa = ImprovedDWA(use_lateral_braking=False, publish_samples=True)
    # Standing 1.0 m ahead on the path (0.5 m gap): the fast straight rollouts hit it.
    cmd = dwa.compute(local_window(w, 0, 0), (0, 0, 0), (0.3, 0.0), path,
                      [Obstacle(1.0, 0.0, 0.0, 0.0, 0.2)])
    hits_static = int((cmd.sample_costs < 0).sum())
    assert hits_static > 0
    # The same obstacle moving away at 0.5 m/s is never reached: nothing is rejected.
    cmd = dwa.compute(local_window(w, 0, 0), (0, 0, 0), (0.3, 0.0), path,
                      [Obstacle(1.0, 0.0, 0.5, 0.0, 0.2)])
    assert int((cmd.sample_costs < 0).sum()) == 0
