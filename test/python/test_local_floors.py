"""The DWA's safety floors in closed loop on an ideal unicycle (the helpers of
test_local_closed_loop.py): a path that shaves a trunk is driven at the trunk floor
(``min_trunk_clearance``), and a person who walks at a stopped robot is given room: it backs away
where the space behind is free (``min_vel_x`` < 0), it stays where it is not, and it never drives
at them inside the person floor (``min_person_clearance``). Clearances are the footprint's true
distance (the 0.6 m x 0.5 m rectangle to the disc), as the benchmark measures them."""
import math

import numpy as np

import orchard_plugins as op
from orchard_plugins import ImprovedDWA, Obstacle
from test_local_closed_loop import closed_loop, local_window, straight, world

HL, HW = 0.30, 0.25


def rect_to_disc(x, y, yaw, cx, cy, r):
    c, s = math.cos(yaw), math.sin(yaw)
    lx, ly = c * (cx - x) + s * (cy - y), -s * (cx - x) + c * (cy - y)
    return math.hypot(max(abs(lx) - HL, 0.0), max(abs(ly) - HW, 0.0)) - r


TRUNK = (5.0, HW + 0.075 + 0.05, 0.075)  # its surface 0.05 m from the side of a robot on y = 0


def least_trunk_clearance(log):
    return min(rect_to_disc(e["x"], e["y"], e["yaw"], *TRUNK) for e in log)


def test_a_path_that_shaves_a_trunk_is_driven_at_the_trunk_floor():
    w = world([TRUNK])
    path = straight(0.0, 10.0)
    floors = closed_loop(ImprovedDWA(), w, path, (0.0, 0.0, 0.0), 600)
    padding_only = closed_loop(ImprovedDWA(min_trunk_clearance=0.0), w, path, (0.0, 0.0, 0.0), 600)
    assert floors[-1]["mode"] == "goal_reached"
    assert padding_only[-1]["mode"] == "goal_reached"
    assert least_trunk_clearance(floors) >= 0.10
    # The padding alone (0.02 m) let it shave the trunk.
    assert least_trunk_clearance(padding_only) < 0.10


PERSON_R = 0.25


def person_at(t, stop_after=4.0):
    """A person 2 m ahead walking at the robot at 0.3 m/s for 4 s, then standing (centre x = 0.8)."""
    tt = min(t, stop_after)
    moving = t < stop_after
    return [Obstacle(2.0 - 0.3 * tt, 0.0, -0.3 if moving else 0.0, 0.0, PERSON_R)]


def run_person(min_vel_x, wall=None, steps=60):
    w = world(boxes=[wall] if wall else ())
    return closed_loop(ImprovedDWA(min_vel_x=min_vel_x), w, straight(0.0, 10.0), (0.0, 0.0, 0.0), steps,
                       obstacles=person_at)


def approach_clearance(log, walking=True):
    """Least clearance to the person over the steps the robot drives toward them faster than
    0.05 m/s, while they walk (the person floor: a moving track) or once they stand (a standing
    track, which the DWA keeps at the trunk floor: it cannot tell a person standing still from a
    bin)."""
    least = math.inf
    for e in log:
        (p,) = person_at(e["t"])
        if (math.hypot(p.vx, p.vy) > 0.0) != walking:
            continue
        bearing = math.atan2(p.y - e["y"], p.x - e["x"]) - e["yaw"]
        if e["v"] * math.cos(bearing) > 0.05:
            least = min(least, rect_to_disc(e["x"], e["y"], e["yaw"], p.x, p.y, PERSON_R))
    return least


def test_a_person_walking_at_a_stopped_robot_backs_it_away_when_the_back_is_free():
    log = run_person(-0.2)
    xs = np.array([e["x"] for e in log])
    assert xs.min() < -0.15, "it backed away"
    assert any(e["mode"] == "escape" and e["v"] < 0 for e in log)
    assert approach_clearance(log) >= 0.30
    assert approach_clearance(log, walking=False) >= 0.10
    # Standing still instead, the person (stopping at x = 0.8) would be 0.25 m from its front.
    (p,) = person_at(log[-1]["t"])
    end = log[-1]
    assert rect_to_disc(end["x"], end["y"], end["yaw"], p.x, p.y, PERSON_R) > 0.25


def test_with_a_wall_behind_the_robot_stays_and_never_drives_at_the_person():
    # Lethal cells from x = -0.42 back: the rear (x = -0.3) keeps 0.1 m already; backing away
    # would break the trunk floor.
    log = run_person(-0.2, wall=(-4.0, -0.42, -4.0, 4.0))
    xs = np.array([e["x"] for e in log])
    assert xs.min() > -0.03
    assert approach_clearance(log) >= 0.30
    assert approach_clearance(log, walking=False) >= 0.10


def test_without_reverse_in_the_limits_it_stops_and_waits():
    log = run_person(0.0)
    xs = np.array([e["x"] for e in log])
    assert xs.min() >= -1e-9
    assert approach_clearance(log) >= 0.30
    assert approach_clearance(log, walking=False) >= 0.10
