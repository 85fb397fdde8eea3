"""count_oscillations and lateral_errors against hand-worked cases and a brute-force reference."""
import numpy as np
import pytest

from orchard_plugins.analysis.metrics import (count_oscillations, cumulative_distance,
                                              lateral_errors, path_length, project_to_path)


def brute_distance(points, path):
    """Reference: distance of every point to every segment, minimum (plain loops)."""
    out = []
    for p in points:
        best = np.inf
        if len(path) == 1:
            best = np.hypot(*(p - path[0]))
        for a, b in zip(path[:-1], path[1:]):
            ab = b - a
            den = ab @ ab
            u = 0.0 if den == 0 else min(1.0, max(0.0, (p - a) @ ab / den))
            best = min(best, np.hypot(*(p - (a + u * ab))))
        out.append(best)
    return np.array(out)


# --- oscillations -------------------------------------------------------------------------------
@pytest.mark.parametrize("w, expected", [
    ([], 0),
    ([0.3], 0),
    ([0.3, 0.3, 0.3], 0),                       # steady turn
    ([0.0, 0.2, 0.0, 0.0], 0),                  # one swerve and back to straight
    ([0.2, -0.2], 1),
    ([0.2, 0.0, -0.2, 0.0, 0.2], 2),            # left-right-left through zero
    ([0.04, -0.04, 0.04, -0.04], 0),            # inside the dead band
    ([0.2, 0.04, -0.04, 0.2], 0),               # sign flips only inside the dead band
    ([0.2, np.nan, -0.2], 1),                   # NaN ignored
    ([0.06, -0.06, 0.06], 2),
])
def test_count_oscillations_cases(w, expected):
    assert count_oscillations(w) == expected


def test_count_oscillations_sine():
    # 5 periods of a 0.2 rad/s sine: 10 half-waves, 9 sign changes between them
    t = np.linspace(0, 5, 5001)[:-1]
    assert count_oscillations(0.2 * np.sin(2 * np.pi * t + 0.1)) == 9
    # below threshold: nothing
    assert count_oscillations(0.04 * np.sin(2 * np.pi * t)) == 0
    assert count_oscillations(0.2 * np.sin(2 * np.pi * t + 0.1), threshold=0.3) == 0


def test_count_oscillations_bad_threshold():
    with pytest.raises(ValueError, match="threshold"):
        count_oscillations([0.1, -0.1], threshold=-1)
    with pytest.raises(ValueError, match="threshold"):
        count_oscillations([0.1, -0.1], threshold=float("nan"))


# --- lateral errors -----------------------------------------------------------------------------
def test_lateral_straight_line_exact():
    path = np.array([[0.0, 0.0], [10.0, 0.0]])
    pts = np.array([[1.0, 0.1], [5.0, -0.25], [12.0, 0.0], [-3.0, 4.0]])
    np.testing.assert_allclose(lateral_errors(pts, path), [0.1, 0.25, 2.0, 5.0], atol=1e-12)
    np.testing.assert_allclose(lateral_errors(pts, path, signed=True), [0.1, -0.25, 2.0, 5.0],
                               atol=1e-12)
    d, s, along = project_to_path(pts, path)
    np.testing.assert_allclose(along, [1.0, 5.0, 10.0, 0.0], atol=1e-12)


def test_lateral_matches_brute_force_random_paths():
    rng = np.random.default_rng(7)
    for trial in range(20):
        m = rng.integers(1, 40)
        path = np.cumsum(rng.normal(0, 1.0, (m, 2)), axis=0)
        if trial % 3 == 0:      # a path folding back on itself
            path = np.vstack([path, path[::-1] + 0.3])
        pts = path.mean(axis=0) + rng.normal(0, 3.0, (200, 2))
        np.testing.assert_allclose(lateral_errors(pts, path), brute_distance(pts, path),
                                   atol=1e-9)


def test_lateral_circle_centre():
    a = np.linspace(0, 2 * np.pi, 400)
    path = np.c_[np.cos(a), np.sin(a)] * 2.0
    pts = np.array([[0.0, 0.0], [0.1, -0.05], [2.5, 0.0]])
    np.testing.assert_allclose(lateral_errors(pts, path), brute_distance(pts, path), atol=1e-9)


def test_lateral_degenerate_paths():
    one = np.array([[1.0, 1.0]])
    np.testing.assert_allclose(lateral_errors([[4.0, 5.0]], one), [5.0])
    repeated = np.array([[1.0, 1.0], [1.0, 1.0]])
    np.testing.assert_allclose(lateral_errors([[4.0, 5.0]], repeated), [5.0])
    assert lateral_errors(np.zeros((0, 2)), [[0, 0], [1, 0]]).shape == (0,)


@pytest.mark.parametrize("points, path, match", [
    ([[0.0, np.nan]], [[0, 0], [1, 0]], "points contains NaN"),
    ([[0.0, 0.0]], [[0, 0], [np.inf, 0]], "path contains NaN"),
    ([[0.0, 0.0]], np.zeros((0, 2)), "path is empty"),
    ([0.0, 0.0], [[0, 0], [1, 0]], r"points must be an \(N, 2\)"),
])
def test_lateral_bad_input(points, path, match):
    with pytest.raises(ValueError, match=match):
        lateral_errors(points, path)


def test_lengths():
    path = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [1.0, 2.0]])
    assert path_length(path) == pytest.approx(3.0)
    np.testing.assert_allclose(cumulative_distance([[0, 0], [3, 4]]), [0, 5])
    assert cumulative_distance(np.zeros((0, 2))).shape == (0,)


def test_side_of_a_one_pose_path_follows_its_yaw():
    # a single pose heading +y: a point at +x is on its right
    assert lateral_errors([[1.0, 0.0]], [[0.0, 0.0, np.pi / 2]], signed=True)[0] == \
        pytest.approx(-1.0)
