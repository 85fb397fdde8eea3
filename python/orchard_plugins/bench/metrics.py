"""docs/benchmark_definition.md figures of one episode, and their summaries (mean and 95% interval) over episodes.

Per-episode figures come from plain arrays (:func:`episode_figures_from_series`), so they can be
checked on hand-made series with known answers; :mod:`.sim_adapter` reads the simulator's
``EpisodeLog`` into those arrays. Definitions (docs/benchmark_definition.md, "Figures"):

- lateral deviation: distance of the robot centre to the reference line (the alley centre line
  in S1/S3, the current global path elsewhere), sampled at 10 Hz; max and mean.
- oscillations: sign changes of the commanded angular velocity between peaks of |w| > 0.05 rad/s
  (``orchard_plugins.analysis.metrics.count_oscillations``), per 10 m travelled.
- decision time: wall-clock ms of one local planning cycle, median and 99th percentile.
- tracking error: distance of the driven trajectory to the (current) global path, sampled at
  10 Hz, mean and max; angular velocity tracking error mean |w_cmd - w_actual|.
- clearance: smallest distance of the footprint to a trunk surface over the episode.
- success: goal reached within the tolerances and three times the nominal time, no collision.

Summaries: a rate (success, collision) gets the Wilson score interval, every other figure the
Student-t interval of its mean; figures that do not exist for an episode (time to goal of a failed
run) are ``None`` and left out of that figure's mean, never replaced by a number.
"""
from __future__ import annotations

import math
from typing import Any, Dict, Iterable, List, Optional, Sequence

import numpy as np
from scipy import stats

__all__ = [
    "FIGURES",
    "RATE_FIGURES",
    "WORST_FIGURES",
    "SAMPLE_RATE_HZ",
    "resample",
    "deviation_stats",
    "oscillations_per_10m",
    "count_stops",
    "decision_stats",
    "mean_ci95",
    "wilson_ci95",
    "episode_figures_from_series",
    "summarize",
]

#: Every per-episode figure in results.json, in report order.
FIGURES = (
    "success_rate",
    "collision_rate",
    "trunk_collisions",
    "max_lateral_deviation_m",
    "mean_lateral_deviation_m",
    "oscillations_per_10m",
    "decision_ms_median",
    "decision_ms_p99",
    "mean_tracking_error_m",
    "max_tracking_error_m",
    "mean_w_tracking_error_rad_s",
    "min_clearance_m",
    "min_obstacle_clearance_m",
    "time_to_goal_s",
    "replans",
    "stops",
    "distance_m",
)
#: Figures that are 0/1 per episode and summarised as a rate with the Wilson interval.
RATE_FIGURES = ("success_rate", "collision_rate")
#: Figures whose worst episode is reported too (``<figure>_worst``: the max of a maximum, the
#: min of a minimum); goals on them are judged on the worst episode.
WORST_FIGURES = ("max_lateral_deviation_m", "max_tracking_error_m", "min_clearance_m",
                 "min_obstacle_clearance_m")
#: Lateral deviation and tracking error are sampled at this rate (docs/benchmark_definition.md), Hz.
SAMPLE_RATE_HZ = 10.0


def _finite(a) -> np.ndarray:
    a = np.asarray(a, dtype=float).reshape(-1)
    return a[np.isfinite(a)]


def resample(t, values, rate_hz: float = SAMPLE_RATE_HZ) -> np.ndarray:
    """``values`` (sampled at times ``t``, s) linearly interpolated at ``rate_hz`` from t[0]."""
    t = np.asarray(t, dtype=float).reshape(-1)
    v = np.asarray(values, dtype=float).reshape(-1)
    if t.size != v.size:
        raise ValueError(f"t has {t.size} samples but values has {v.size}")
    ok = np.isfinite(t) & np.isfinite(v)
    t, v = t[ok], v[ok]
    if t.size == 0:
        return np.zeros(0)
    if t.size == 1:
        return v.copy()
    if np.any(np.diff(t) <= 0):
        raise ValueError("t must increase strictly")
    grid = np.arange(t[0], t[-1] + 1e-9, 1.0 / rate_hz)
    return np.interp(grid, t, v)


def deviation_stats(t, distance, rate_hz: float = SAMPLE_RATE_HZ):
    """(max, mean) of |distance| (m) sampled at ``rate_hz``; (None, None) without samples."""
    d = np.abs(resample(t, distance, rate_hz))
    if d.size == 0:
        return None, None
    return float(d.max()), float(d.mean())


def oscillations_per_10m(w_cmd, distance_m: float, threshold: float = 0.05,
                         min_distance_m: float = 0.5) -> Optional[float]:
    """Oscillations of ``w_cmd`` (rad/s) per 10 m of ``distance_m`` travelled; None when the
    robot moved less than ``min_distance_m`` (a rate over no distance means nothing)."""
    from orchard_plugins.analysis.metrics import count_oscillations

    if not (distance_m >= min_distance_m):
        return None
    return 10.0 * count_oscillations(w_cmd, threshold=threshold) / float(distance_m)


def count_stops(t, v_cmd, *, v_stop: float = 0.01, v_moving: float = 0.05,
                min_duration_s: float = 0.3) -> int:
    """Times the robot was commanded to stand (|v| <= ``v_stop``) for at least
    ``min_duration_s`` after having moved (|v| >= ``v_moving``) and then moved again; the final
    stop at the goal does not count because no motion follows it."""
    t = np.asarray(t, dtype=float).reshape(-1)
    v = np.abs(np.asarray(v_cmd, dtype=float).reshape(-1))
    stops, moved, stop_start = 0, False, None
    for ti, vi in zip(t, v):
        if vi >= v_moving:
            if stop_start is not None and ti - stop_start >= min_duration_s:
                stops += 1
            stop_start = None
            moved = True
        elif vi <= v_stop and moved and stop_start is None:
            stop_start = ti
    return stops


def decision_stats(decision_ms):
    """(median, 99th percentile) of per-cycle decision times (ms); (None, None) without any."""
    d = _finite(decision_ms)
    if d.size == 0:
        return None, None
    return float(np.median(d)), float(np.percentile(d, 99))


def mean_ci95(values: Iterable[Optional[float]]):
    """(mean, [low, high], n) with the two-sided 95% Student-t interval of the mean.

    ``None`` and NaN values are left out. With one value there is no interval (None); with none,
    everything is None.
    """
    v = _finite([np.nan if x is None else x for x in values])
    n = int(v.size)
    if n == 0:
        return None, None, 0
    mean = float(v.mean())
    if n == 1:
        return mean, None, 1
    half = float(stats.t.ppf(0.975, n - 1) * v.std(ddof=1) / math.sqrt(n))
    return mean, [mean - half, mean + half], n


def wilson_ci95(successes: int, n: int):
    """(rate, [low, high]) with the 95% Wilson score interval; (None, None) when n == 0."""
    if n == 0:
        return None, None
    ci = stats.binomtest(int(successes), int(n)).proportion_ci(0.95, method="wilson")
    return successes / n, [float(ci.low), float(ci.high)]


def episode_figures_from_series(*, t, lateral_distance, path_distance, w_cmd, w_actual, v_cmd,
                                decision_ms, clearance, obstacle_clearance=None,
                                distance_m: float, outcome: str,
                                cause: str, time_to_goal_s: Optional[float], replans: int,
                                success: bool) -> Dict[str, Any]:
    """Every figure of :data:`FIGURES` for one episode, from its time series.

    Args:
        t: control-cycle times (s), strictly increasing.
        lateral_distance: distance of the robot centre to the reference line per cycle (m).
        path_distance: distance of the robot centre to the current global path per cycle (m).
        w_cmd, w_actual, v_cmd: commanded and actual angular (rad/s), commanded linear (m/s).
        decision_ms: wall-clock time of each local planning cycle (ms).
        clearance: smallest footprint-to-trunk-surface distance per step (m).
        obstacle_clearance: the same to every other object per step (m; inf or None: none).
        distance_m: distance driven (m); outcome / cause: the simulator's verdict.
        time_to_goal_s: simulated time to the goal, None when it was not reached.
        replans: global re-plans after the first plan.
        success: goal reached within tolerance and time limit without collision.
    """
    max_lat, mean_lat = deviation_stats(t, lateral_distance)
    max_trk, mean_trk = deviation_stats(t, path_distance)
    dm, dp = decision_stats(decision_ms)
    w_err = _finite(np.abs(np.asarray(w_cmd, float) - np.asarray(w_actual, float)))
    clear = _finite(clearance)
    oclear = _finite([] if obstacle_clearance is None else obstacle_clearance)
    collided = outcome == "collision" or cause.startswith("collision")
    return {
        "success_rate": 1.0 if success else 0.0,
        "collision_rate": 1.0 if collided else 0.0,
        "trunk_collisions": 1 if collided and "trunk" in cause else 0,
        "max_lateral_deviation_m": max_lat,
        "mean_lateral_deviation_m": mean_lat,
        "oscillations_per_10m": oscillations_per_10m(w_cmd, distance_m),
        "decision_ms_median": dm,
        "decision_ms_p99": dp,
        "mean_tracking_error_m": mean_trk,
        "max_tracking_error_m": max_trk,
        "mean_w_tracking_error_rad_s": float(w_err.mean()) if w_err.size else None,
        "min_clearance_m": float(clear.min()) if clear.size else None,
        "min_obstacle_clearance_m": float(oclear.min()) if oclear.size else None,
        "time_to_goal_s": None if time_to_goal_s is None or not success else float(time_to_goal_s),
        "replans": int(replans),
        "stops": count_stops(t, v_cmd),
        "distance_m": float(distance_m),
    }


def summarize(episodes: Sequence[Dict[str, Any]]) -> Dict[str, Any]:
    """Summary of per-episode figure dicts: each figure's mean and ``<figure>_ci95`` [low, high],
    ``<figure>_n`` (episodes that have the figure), plus episode and failure counts, the
    failure list (seed, outcome, cause) and the count of each failure cause."""
    out: Dict[str, Any] = {"episodes": len(episodes)}
    for name in FIGURES:
        values = [e.get(name) for e in episodes]
        if name in RATE_FIGURES:
            present = [v for v in values if v is not None]
            rate, ci = wilson_ci95(int(round(sum(present))), len(present))
            out[name], out[f"{name}_ci95"], out[f"{name}_n"] = rate, ci, len(present)
        else:
            mean, ci, n = mean_ci95(values)
            out[name], out[f"{name}_ci95"], out[f"{name}_n"] = mean, ci, n
    for name in WORST_FIGURES:
        v = _finite([np.nan if e.get(name) is None else e[name] for e in episodes])
        worst = (v.max() if name.startswith("max") else v.min()) if v.size else None
        out[f"{name}_worst"] = None if worst is None else float(worst)
    out["trunk_collisions_total"] = int(sum(e.get("trunk_collisions") or 0 for e in episodes))
    failures: List[Dict[str, Any]] = [
        {"seed": e.get("seed"), "outcome": e.get("outcome"), "cause": e.get("cause"),
         **({"class": e["failure_class"]} if e.get("failure_class") else {})}
        for e in episodes if not e.get("success_rate")]
    out["failures"] = failures
    out["failed"] = len(failures)
    classes: Dict[str, int] = {}
    for f in failures:
        if "class" in f:
            classes[f["class"]] = classes.get(f["class"], 0) + 1
    if classes:
        out["failure_classes"] = classes
    causes: Dict[str, int] = {}
    for f in failures:
        causes[str(f["cause"])] = causes.get(str(f["cause"]), 0) + 1
    out["failure_causes"] = dict(sorted(causes.items(), key=lambda kv: (-kv[1], kv[0])))
    return out
