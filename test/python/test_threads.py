"""Core objects shared between Python threads (a ROS node calls one planner from several
callback threads): the bindings release the GIL, so every
call on one object runs under that object's own lock. Concurrent calls must neither crash nor
give other answers than the same calls made one after the other; separate objects still run
in parallel (no global lock; the speed-up is measured by scripts, not asserted here)."""
import threading

import numpy as np
import pytest

from orchard_plugins import Costmap, ImprovedAStar, ImprovedDWA, Obstacle, ObstacleTracker
from orchard_plugins import _core, _devices
from orchard_plugins.maps import orchard_lattice

THREADS = 4


def run_threads(work, n=THREADS):
    """work(i) on n threads started together; returns their results (re-raises the first error)."""
    barrier = threading.Barrier(n)
    out, errors = [None] * n, []

    def body(i):
        try:
            barrier.wait()
            out[i] = work(i)
        except BaseException as exc:  # noqa: B902 - reported to the test below
            errors.append(exc)

    threads = [threading.Thread(target=body, args=(i,)) for i in range(n)]
    for t in threads:
        t.start()
    for t in threads:
        t.join(timeout=300)
    assert not any(t.is_alive() for t in threads), "a thread hung"
    if errors:
        raise errors[0]
    return out


@pytest.fixture(scope="module")
def big_lattice():
    # The case: 200 x 100 m at 0.1 m (2 M cells), 2 m x 2 m lattice.
    return orchard_lattice(200.0, 100.0, resolution=0.1)


def lattice_queries():
    # Four different plans across the lattice, in the alleys (y = 2, 4, ...: between tree rows).
    return [((1.0, 2.0), (199.0, 98.0)), ((1.0, 98.0), (199.0, 2.0)),
            ((100.0, 2.0), (60.0, 96.0)), ((3.0, 50.0), (197.0, 40.0))]


def test_one_astar_shared_by_four_threads_gives_the_single_thread_plans(big_lattice):
    queries = lattice_queries()
    ref = [ImprovedAStar().plan(big_lattice, s, g).poses.copy() for s, g in queries]
    shared = ImprovedAStar()

    def work(i):
        plans = []
        for k in range(2):  # each thread plans its own query and then its neighbour's
            s, g = queries[(i + k) % THREADS]
            plans.append(shared.plan(big_lattice, s, g).poses.copy())
        return plans

    for i, plans in enumerate(run_threads(work)):
        for k, poses in enumerate(plans):
            np.testing.assert_array_equal(poses, ref[(i + k) % THREADS])


def test_separate_planners_per_thread_are_unaffected(big_lattice):
    queries = lattice_queries()
    ref = [ImprovedAStar().plan(big_lattice, s, g).length for s, g in queries]
    got = run_threads(lambda i: ImprovedAStar().plan(big_lattice, *queries[i]).length)
    assert got == ref


def test_distance_field_of_a_costmap_built_once_by_four_threads():
    cm = orchard_lattice(200.0, 100.0, resolution=0.1)
    ref = _core.DistanceField()
    ref.update(cm.costs, cm.resolution, cm.origin)
    fields = run_threads(lambda i: cm.distance_field())
    assert all(f is fields[0] for f in fields)  # one field, not four
    assert fields[0].compute_count == 1  # computed once, the others found it cached
    np.testing.assert_array_equal(fields[0].data, ref.data)


def test_one_distance_field_updated_by_four_threads_with_different_maps():
    maps = [orchard_lattice(60.0 + 10 * i, 40.0, resolution=0.05) for i in range(THREADS)]
    refs = []
    for m in maps:
        df = _core.DistanceField()
        df.update(m.costs, m.resolution, m.origin)
        refs.append(df.data.copy())
    shared = _core.DistanceField()
    lock = threading.Lock()  # held across update + copy: the test checks the field is never torn
    # `data` is a view, valid while no other thread updates the field (its documented contract):
    # every thread ends its unlocked updates before any thread reads data. Without this barrier
    # a thread still in its loop could replace the field between another's update and copy.
    unlocked_done = threading.Barrier(THREADS)

    def work(i):
        out = []
        for _ in range(3):
            shared.update(maps[i].costs, maps[i].resolution, maps[i].origin)
            out.append(shared.distance(5, 5))
        unlocked_done.wait()
        with lock:
            shared.update(maps[i].costs, maps[i].resolution, maps[i].origin)
            data = shared.data.copy()
        return out, data

    for i, (probes, data) in enumerate(run_threads(work)):
        np.testing.assert_array_equal(data, refs[i])
        assert all(np.isfinite(probes))


def dwa_scene(i):
    """Thread i's scene: a free 4 x 4 m window, a straight path, a crossing obstacle."""
    costs = np.zeros((80, 80), np.uint8)
    costs[10 + 5 * i, 60] = 254  # a different static cell per thread
    cm = Costmap(costs, 0.05, (-2.0, -2.0))
    xs = np.arange(0.0, 10.0, 0.05)
    path = np.column_stack([xs, np.full_like(xs, 0.05 * i), np.zeros_like(xs)])
    obstacles = [Obstacle(1.2 + 0.1 * i, 0.8, 0.0, -0.3, 0.2)]
    return cm, (0.0, 0.0, 0.05 * i), (0.2 + 0.02 * i, 0.0), path, obstacles


def dwa_answer(r):
    return (r.v, r.w, r.mode, r.reason, r.trajectory.tobytes(), tuple(sorted(r.scores.items())))


def test_one_dwa_shared_by_four_threads_gives_the_single_thread_commands():
    # Without the escape timer and the threat hysteresis the answer to a scene does not depend
    # on the calls before it (checked first, in a shuffled order); a shared planner must then
    # answer every thread's scene as a fresh planner does: each call a whole cycle, not
    # interleaved with another thread's.
    params = dict(use_window_expansion=False, use_lateral_braking=False)
    scenes = [dwa_scene(i) for i in range(THREADS)]
    ref = [dwa_answer(ImprovedDWA(**params).compute(*scene)) for scene in scenes]
    seq = ImprovedDWA(**params)
    order = np.random.default_rng(1).integers(0, THREADS, 40)
    assert [dwa_answer(seq.compute(*scenes[i])) for i in order] == [ref[i] for i in order]
    shared = ImprovedDWA(**params)

    def work(i):
        return [dwa_answer(shared.compute(*scenes[i])) for _ in range(60)]

    for i, answers in enumerate(run_threads(work)):
        wrong = sum(a != ref[i] for a in answers)
        assert wrong == 0, f"thread {i}: {wrong} of {len(answers)} answers differ from a single thread's"


def test_one_tracker_shared_by_four_threads_does_not_crash():
    tracker = ObstacleTracker()
    ranges = np.full(360, 5.0, np.float32)
    ranges[10:14] = 2.0

    def work(i):
        res = []
        for k in range(50):
            res.append(tracker.update(ranges, -np.pi, np.pi / 180, (0, 0, 0), 1.0 + 4 * k + i))
            if k % 10 == 0:
                tracker.reset()
        return len(res)

    assert run_threads(work) == [50] * THREADS


def test_one_protocol_decoder_shared_by_four_threads_counts_every_frame():
    dec = _devices.base.FrameDecoder()
    frame = _devices.base.encode(_devices.base.WheelCommand(100, -100), 3)

    def work(i):
        return sum(len(dec.feed(frame)) for _ in range(500))

    assert sum(run_threads(work)) == 4 * 500  # whole frames: feed calls are not interleaved
    assert dec.stats.crc_errors == 0
