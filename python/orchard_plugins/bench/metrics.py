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
- safety (:func:`safety_figures`, from the simulator's per-physics-step series): least
  clearance to a trunk, to a static object the map does not have, to a person while the robot
  drives toward them faster than the scenario's approach speed (and, apart, at any time: a
  person who walks into a standing robot), the time under each of the scenario's floors
  (:class:`SafetyFloors`), and safe success: success with no floor broken, the headline.

Summaries: a rate (success, collision) gets the Wilson score interval, every other figure the
Student-t interval of its mean; figures that do not exist for an episode (time to goal of a failed
run) are ``None`` and left out of that figure's mean, never replaced by a number.
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Dict, Iterable, List, Optional, Sequence

import numpy as np
from scipy import stats

__all__ = [
    "SafetyFloors",
    "FLOOR_NAMES",
    "SAFETY_KEYS",
    "safety_figures",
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

@dataclass(frozen=True)
class SafetyFloors:
    """The distances [m] a run must keep to count as a safe success (docs/benchmark_definition.md,
    the scenario's ``safety`` section): to a trunk, to a static object the map does not have,
    and to a person while the robot drives toward them faster than ``approach_speed`` [m/s]."""

    trunk_floor: float = 0.10
    static_floor: float = 0.10
    person_floor: float = 0.30
    approach_speed: float = 0.05

    def validate(self):
        for n in ("trunk_floor", "static_floor", "person_floor", "approach_speed"):
            v = getattr(self, n)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ValueError(f"SafetyFloors.{n} must be a finite number >= 0, got {v!r}")


#: Per-episode keys beside the figures that say which floors broke (:func:`safety_figures`).
SAFETY_KEYS = ("floors_broken", "first_breach_t", "safety_cause")
#: Floor -> the word failure causes use for it (``floor:person``).
FLOOR_NAMES = {"trunk_floor": "trunk", "static_floor": "static", "person_floor": "person"}

#: Every per-episode figure in results.json, in report order.
FIGURES = (
    "safe_success_rate",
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
    "min_trunk_clearance_m",
    "min_static_clearance_m",
    "min_person_clearance_approach_m",
    "min_person_clearance_m",
    "person_contact_not_approaching",
    "time_under_trunk_floor_s",
    "time_under_static_floor_s",
    "time_under_person_floor_s",
    "min_clearance_m",
    "min_obstacle_clearance_m",
    "time_to_goal_s",
    "replans",
    "stops",
    "distance_m",
)
#: Figures that are 0/1 per episode and summarised as a rate with the Wilson interval.
RATE_FIGURES = ("safe_success_rate", "success_rate", "collision_rate", "person_contact_not_approaching")
#: Figures whose worst episode is reported too (``<figure>_worst``: the min of a minimum, the
#: max of anything else); goals on them are judged on the worst episode.
WORST_FIGURES = ("max_lateral_deviation_m", "max_tracking_error_m", "min_clearance_m",
                 "min_obstacle_clearance_m", "min_trunk_clearance_m", "min_static_clearance_m",
                 "min_person_clearance_approach_m", "min_person_clearance_m",
                 "time_under_trunk_floor_s", "time_under_static_floor_s",
                 "time_under_person_floor_s")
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


def _least(a) -> Optional[float]:
    v = _finite(a)
    return float(v.min()) if v.size else None


def safety_figures(*, step_t, trunk, static=None, person=None, approach=None,
                   floors: Optional[SafetyFloors] = None, dt: Optional[float] = None) -> Dict[str, Any]:
    """The safety figures of one episode from its per-physics-step series.

    Args:
        step_t: (S,) [s] step times, increasing.
        trunk: (S,) [m] footprint clearance to the nearest trunk (inf: none near).
        static: (S,) [m] to the nearest static object the map does not have (None: none).
        person: (S, P) [m] to each person (None: no person).
        approach: (S, P) [m/s] the robot's speed toward each person.
        floors: the scenario's :class:`SafetyFloors` (None: the defaults).
        dt: [s] the step length (None: the median step of ``step_t``).

    Returns the figures ``min_trunk_clearance_m``, ``min_static_clearance_m``,
    ``min_person_clearance_approach_m`` (over the steps where the robot's speed toward that
    person exceeds ``floors.approach_speed``), ``min_person_clearance_m`` (every step),
    ``person_contact_not_approaching`` (1 when a person touched the footprint while the robot was
    not driving toward them), ``time_under_*_floor_s`` and, not figures, ``floors_broken`` (the
    floors broken, in the order they were first broken) and ``safety_cause`` (``floor:<first>``,
    or None).
    """
    floors = floors or SafetyFloors()
    t = np.asarray(step_t, dtype=float).reshape(-1)
    S = t.size
    if dt is None:   # one step: it ran from 0 (the simulator's steps are stamped at their ends)
        dt = float(np.median(np.diff(t))) if S > 1 else (float(t[0]) if S else 0.0)
    ct = np.asarray(trunk, dtype=float).reshape(S)
    cs = np.full(S, np.inf) if static is None else np.asarray(static, dtype=float).reshape(S)
    cp = np.zeros((S, 0)) if person is None else np.asarray(person, dtype=float)
    cp = cp.reshape(S, 1) if cp.ndim == 1 else cp.reshape(S, cp.shape[-1] if cp.ndim == 2 else -1)
    ap = np.zeros_like(cp) if approach is None else np.asarray(approach, dtype=float).reshape(cp.shape)
    closing = ap > floors.approach_speed
    cpa = np.where(closing, cp, np.inf).min(axis=1) if cp.shape[1] else np.full(S, np.inf)
    under = {"trunk_floor": ct < floors.trunk_floor, "static_floor": cs < floors.static_floor,
             "person_floor": cpa < floors.person_floor}
    first = {n: int(np.flatnonzero(u)[0]) for n, u in under.items() if u.any()}
    broken = sorted(first, key=lambda n: (first[n], list(FLOOR_NAMES).index(n)))
    walked_in = bool(((cp <= 0.0) & ~closing).any())
    return {
        "min_trunk_clearance_m": _least(ct),
        "min_static_clearance_m": _least(cs),
        "min_person_clearance_approach_m": _least(cpa),
        "min_person_clearance_m": _least(cp),
        "person_contact_not_approaching": 1.0 if walked_in else 0.0,
        "time_under_trunk_floor_s": float(under["trunk_floor"].sum() * dt),
        "time_under_static_floor_s": float(under["static_floor"].sum() * dt),
        "time_under_person_floor_s": float(under["person_floor"].sum() * dt),
        "floors_broken": [FLOOR_NAMES[n] for n in broken],
        "first_breach_t": float(t[first[broken[0]]]) if broken else None,
        "safety_cause": f"floor:{FLOOR_NAMES[broken[0]]}" if broken else None,
    }


def episode_figures_from_series(*, t, lateral_distance, path_distance, w_cmd, w_actual, v_cmd,
                                decision_ms, clearance, obstacle_clearance=None,
                                distance_m: float, outcome: str,
                                cause: str, time_to_goal_s: Optional[float], replans: int,
                                success: bool, safety: Optional[Dict[str, Any]] = None,
                                floors: Optional[SafetyFloors] = None) -> Dict[str, Any]:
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
        safety: the keyword arguments of :func:`safety_figures` but ``floors`` (the per-physics-
            step series); None: only the trunk figures, from ``clearance``.
        floors: the scenario's :class:`SafetyFloors` (None: the defaults).

    Safe success (``safe_success_rate``) is success with no floor broken; besides the figures
    the dict has ``floors_broken``, ``first_breach_t`` and ``safety_cause`` (see
    :func:`safety_figures`).
    """
    max_lat, mean_lat = deviation_stats(t, lateral_distance)
    max_trk, mean_trk = deviation_stats(t, path_distance)
    dm, dp = decision_stats(decision_ms)
    w_err = _finite(np.abs(np.asarray(w_cmd, float) - np.asarray(w_actual, float)))
    oclear = _finite([] if obstacle_clearance is None else obstacle_clearance)
    collided = outcome == "collision" or cause.startswith("collision")
    if safety is None:   # no per-step series: the cycle minima stand in for the steps
        tt = np.asarray(t, dtype=float).reshape(-1)
        safety = dict(step_t=tt, trunk=np.asarray(clearance, dtype=float).reshape(-1),
                      static=None, person=None, approach=None)
    safe = safety_figures(floors=floors, **safety)
    if safety.get("static") is None:
        safe["min_static_clearance_m"] = None
    if safety.get("person") is None or np.asarray(safety["person"]).size == 0:
        safe["min_person_clearance_m"] = safe["min_person_clearance_approach_m"] = None
    return {
        "safe_success_rate": 1.0 if success and not safe["floors_broken"] else 0.0,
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
        **{k: v for k, v in safe.items() if k in FIGURES},
        "min_clearance_m": safe["min_trunk_clearance_m"],   # the former name, kept for old readers
        "min_obstacle_clearance_m": float(oclear.min()) if oclear.size else None,
        "time_to_goal_s": None if time_to_goal_s is None or not success else float(time_to_goal_s),
        "replans": int(replans),
        "stops": count_stops(t, v_cmd),
        "distance_m": float(distance_m),
        "floors_broken": safe["floors_broken"],
        "first_breach_t": safe["first_breach_t"],
        "safety_cause": safe["safety_cause"],
    }


def _safe_ok(e: Dict[str, Any]) -> bool:
    """An episode's safe success (its plain success in documents from before the floors)."""
    v = e.get("safe_success_rate")
    return bool(e.get("success_rate") if v is None else v)


def _failure_cause(e: Dict[str, Any]) -> str:
    """A failure's cause: the simulator's, or the first floor broken for a run that arrived."""
    if e.get("success_rate") and e.get("safety_cause"):
        return str(e["safety_cause"])
    return str(e.get("cause"))


def summarize(episodes: Sequence[Dict[str, Any]]) -> Dict[str, Any]:
    """Summary of per-episode figure dicts: each figure's mean and ``<figure>_ci95`` [low, high],
    ``<figure>_n`` (episodes that have the figure), plus episode and failure counts, the
    failure list (seed, outcome, cause) and the count of each failure cause.

    A failure is an episode without safe success: a run that reached the goal but broke a floor
    is one, with the cause ``floor:<trunk|static|person>`` (``unsafe_successes`` counts them);
    a classified failure carries its class (``unavoidable:<floor>`` for an unavoidable one
    whose floor the oracle named). With classes, also ``no_safe_win`` (the unavoidable
    failures), ``no_safe_win_floors`` ({floor: count}) and ``winnable_safe_success_rate``
    (with ``_ci95`` and ``_n``): safe success over the episodes that have a safe win."""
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
        worst = (v.min() if name.startswith("min") else v.max()) if v.size else None
        out[f"{name}_worst"] = None if worst is None else float(worst)
    out["trunk_collisions_total"] = int(sum(e.get("trunk_collisions") or 0 for e in episodes))
    out["unsafe_successes"] = int(sum(1 for e in episodes if e.get("success_rate") and not _safe_ok(e)))
    failures: List[Dict[str, Any]] = []
    for e in episodes:
        if _safe_ok(e):
            continue
        f = {"seed": e.get("seed"), "outcome": e.get("outcome"), "cause": _failure_cause(e)}
        if e.get("failure_class"):
            floor = e.get("unavoidable_floor")
            f["class"] = f"{e['failure_class']}:{floor}" if floor else e["failure_class"]
        failures.append(f)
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
    if any(e.get("failure_class") for e in episodes):
        # the goals count safe success over the episodes that have a safe win: an unavoidable
        # one has none (an undecided search, oracle status "budget", counts as having one)
        none = [e for e in episodes if e.get("failure_class") == "unavoidable" and not _safe_ok(e)]
        floors: Dict[str, int] = {}
        for e in none:
            k = str(e.get("unavoidable_floor") or "contact")
            floors[k] = floors.get(k, 0) + 1
        n = len(episodes) - len(none)
        ok = sum(1 for e in episodes if _safe_ok(e))
        rate, ci = wilson_ci95(ok, n)
        out["no_safe_win"] = len(none)
        out["no_safe_win_floors"] = dict(sorted(floors.items()))
        out["winnable_safe_success_rate"], out["winnable_safe_success_rate_ci95"] = rate, ci
        out["winnable_safe_success_rate_n"] = n
    return out
