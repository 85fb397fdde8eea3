"""When the global planner runs, and when failing plans give up: one set of rules for the
simulator's closed loop (``sim/loop.py``) and the navigation node (``ros/nav_node.py``), so the
benchmark measures the planning logic the robot runs. No ROS, no planner: the loops tell the
gate what happened (a new goal or map, a re-plan asked for, a plan made or failed, a command
driven) and ask it what to do (plan now? run the blocked-path test? give up?).

The two loops differ in parameters (``PlanningRules``), not in code:

- the navigation node has move_base's rules (``PlanningRules.move_base``): planner_frequency,
  planner_patience, max_planning_retries, max_replans, one asked re-plan per plan until a valid
  command was driven, a plan blocked when made not tested again, the robot stopped while no plan
  is made;
- the simulator's (``PlanningRules.simulator``): at most one plan attempt per
  ``replan_min_interval_s``, ``planner_patience_s`` from the first failure, no re-plan limit,
  a failed re-plan keeps the old path.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Optional

__all__ = ["PlanningRules", "PlanningGate", "REPLAN_CAUSES", "local_planner_cause"]

#: Causes of a re-plan asked for during a goal (counted against max_replans).
REPLAN_CAUSES = ("lateral error", "blocked", "no valid command")
#: Causes planned at once, whatever the interval since the previous plan.
IMMEDIATE = ("new goal", "new map")


@dataclass(frozen=True)
class PlanningRules:
    """The parameters of the planning rules (``PlanningGate``)."""

    #: [s] no plan attempt sooner than this after the previous one (a new goal or map excepted):
    #: an asked re-plan and the retry of a failed plan wait for it
    min_interval: float = 0.0
    #: [s] the plan is renewed this often while it is followed ("periodic", not a re-plan); 0: never
    period: float = 0.0
    #: an asked re-plan runs only once per plan: the next waits until a valid command has been
    #: driven on the new plan (the same report from the same spot would give the same plan
    #: every control cycle)
    one_replan_per_plan: bool = False
    #: an asked re-plan that may not run yet waits for its turn (move_base: the planner thread
    #: takes it when it may); False: it is dropped (the simulator's DWA and blocked test ask
    #: again every cycle while their reason lasts)
    asked_replans_wait: bool = True
    #: [s] failing plans give up after this long since the first failure of the run (a new goal
    #: does not end the run; a plan made does)
    patience: float = 5.0
    #: the patience is judged every control cycle and has run out at ``patience`` s (the
    #: simulator ends the episode in that cycle, whether or not a plan was tried in it); False:
    #: it is judged at each failed attempt and has run out after more than ``patience`` s
    #: (move_base's planner thread)
    patience_each_cycle: bool = False
    #: failed attempts in a row before giving up: more than this many (-1: no limit)
    max_retries: int = -1
    #: asked re-plans of one goal before giving up: more than this many (None: no limit)
    max_replans: Optional[int] = None
    #: a plan that is already blocked when it is made is not tested again (its re-plan would
    #: give the same plan); False: it is tested like any other
    skip_blocked_plan: bool = False
    #: a failed re-plan keeps the old plan, which the robot goes on following; False: the robot
    #: waits, stopped, for a plan (move_base)
    keep_path_on_failure: bool = False

    @classmethod
    def move_base(cls, planner_frequency: float, planner_patience: float, max_planning_retries: int,
                  max_replans: int) -> "PlanningRules":
        """move_base's rules, without its recovery behaviours (the goal is aborted where
        move_base would recover). ``planner_frequency`` > 0: the plan is renewed every
        1 / planner_frequency s and no plan runs sooner than that after the previous one;
        0 (plan on a new goal and when asked): an asked re-plan runs at once, one per plan, and a
        failed plan is retried every control cycle."""
        f = float(planner_frequency)
        period = 1.0 / f if f > 0 else 0.0
        return cls(min_interval=period, period=period, one_replan_per_plan=period == 0,
                   asked_replans_wait=True, patience=planner_patience, patience_each_cycle=False,
                   max_retries=max_planning_retries, max_replans=max_replans, skip_blocked_plan=True,
                   keep_path_on_failure=False)

    @classmethod
    def simulator(cls, replan_min_interval_s: float, planner_patience_s: float) -> "PlanningRules":
        """The simulator's rules: at most one plan attempt per ``replan_min_interval_s`` (a new
        waypoint excepted), a failed plan retried at that interval and the episode ended as
        "no_plan" ``planner_patience_s`` after the first failure, no limit on re-plans, a failed
        re-plan keeps the old path."""
        return cls(min_interval=replan_min_interval_s, period=0.0, one_replan_per_plan=False,
                   asked_replans_wait=False, patience=planner_patience_s, patience_each_cycle=True,
                   max_retries=-1, max_replans=None, skip_blocked_plan=False, keep_path_on_failure=True)


def local_planner_cause(mode: str, lateral_error: float, replan_lateral_error: float) -> str:
    """The cause of a re-plan the local planner asks for: "no valid command" for its mode
    ``no_valid_command``; else (mode ``replan``) "lateral error" when the lateral error is above
    ``replan_lateral_error``, otherwise "blocked" (no progress after an escape)."""
    if mode == "no_valid_command":
        return "no valid command"
    return "lateral error" if abs(lateral_error) > replan_lateral_error else "blocked"


class PlanningGate:
    """When the global planner runs during a goal, and when failing plans give up, by ``rules``.

    - A new goal is planned at once, and so is the goal again on a new map (``new_goal``,
      ``new_map``).
    - A re-plan is asked for (``request``) with one of REPLAN_CAUSES; it runs no sooner than
      ``min_interval`` after the previous attempt, and with ``one_replan_per_plan`` only once a
      valid command has been driven on the current plan (``drove``). A pending request is not
      replaced by another.
    - With ``period`` > 0 the plan is renewed that often ("periodic").
    - A failed plan is retried (no sooner than ``min_interval`` after the attempt); failing
      plans give up after ``patience`` s since the first failure or more than ``max_retries``
      failures in a row, and more than ``max_replans`` asked re-plans give up the goal.

    A loop calls ``due(now)`` where it may plan and plans when it returns a cause, then reports
    ``planned`` or ``failed``; the blocked-path test is worth running when
    ``blocked_test_due(now)``; ``following`` says whether there is a plan to drive on.
    """

    def __init__(self, rules: PlanningRules):
        self.rules = rules
        self.replans = {c: 0 for c in REPLAN_CAUSES}   # asked re-plans run, by cause
        self.periodic = 0
        self.pending: Optional[str] = "new goal"
        self.last_plan: Optional[float] = None  # [s] time of the last successful plan
        self.has_plan = False                   # a plan to the current goal has been made
        self.acted = True                       # a valid command was driven on the current plan
        self.blocked_at_plan = False            # the current plan was blocked when it was made
        self.fail_since: Optional[float] = None
        self.retries = 0
        self.last_error = ""
        self._last_try: Optional[float] = None  # [s] time of the last plan attempt

    # ------------------------------------------------------------------ what happened
    def new_goal(self):
        """A new goal (waypoint): plan at once. A run of failures goes on (the patience runs
        from its first failure)."""
        self.pending = "new goal"
        self.has_plan = False
        self.acted = True
        self.blocked_at_plan = False

    def new_map(self):
        """The costmaps were rebuilt (a new /map): the plan is gone; plan again at once."""
        self.pending = "new map"
        self.has_plan = False

    def request(self, cause: str):
        """Ask for a re-plan (one of REPLAN_CAUSES); a pending request is not replaced."""
        if cause not in REPLAN_CAUSES:
            raise ValueError(f"unknown re-plan cause {cause!r}")
        if self.pending is None:
            self.pending = cause

    def drove(self):
        """A valid command was sent on the current plan."""
        self.acted = True

    def planned(self, now: float, is_blocked: Optional[Callable[[], bool]] = None):
        """The plan asked for by due() succeeded. ``is_blocked``: the blocked-path test of the
        new plan, called when the rules skip plans blocked when made (``skip_blocked_plan``)."""
        self.last_plan = now
        self.has_plan = True
        self.acted = False
        self.fail_since = None
        self.retries = 0
        self.blocked_at_plan = bool(self.rules.skip_blocked_plan and is_blocked is not None and is_blocked())

    def failed(self, now: float, error: str) -> Optional[str]:
        """The plan asked for by due() failed: the text to give up with, or None to retry
        (always None with ``patience_each_cycle``: ``expired`` says when)."""
        if self.fail_since is None:
            self.fail_since = now
        self.retries += 1
        self.last_error = error
        if self.rules.patience_each_cycle:
            return None
        return self._give_up(now, now - self.fail_since > self.rules.patience)

    # ------------------------------------------------------------------ what to do
    def due(self, now: float) -> Optional[str]:
        """The cause of the plan to run now, or None. An asked cause returned here is counted."""
        r = self.rules
        if self.pending in IMMEDIATE or (self.fail_since is not None and self.pending is None):
            cause = self.pending or "retry"
        elif self.pending is not None:
            cause = self.pending
        elif r.period > 0 and self.last_plan is not None and now - self.last_plan >= r.period:
            cause = "periodic"
        else:
            return None
        if cause not in IMMEDIATE and not self._may_try(now):
            if not r.asked_replans_wait and cause in REPLAN_CAUSES:
                self.pending = None
            return None
        self._last_try = now
        if cause in self.replans:
            self.replans[cause] += 1
        elif cause == "periodic":
            self.periodic += 1
        self.pending = None
        return cause

    def blocked_test_due(self, now: float) -> bool:
        """Whether a blocked-path test of the current plan can make a difference now: there is a
        plan being followed, not one already blocked when made, and (where an asked re-plan is
        dropped rather than kept waiting) a re-plan could run now."""
        if self.blocked_at_plan:
            return False
        if self.fail_since is not None and not self.rules.keep_path_on_failure:
            return False
        return self.rules.asked_replans_wait or self._may_try(now)

    def too_many_replans(self) -> Optional[str]:
        n = sum(self.replans.values())
        if self.rules.max_replans is not None and n > self.rules.max_replans:
            return f"too many re-plans ({n} > max_replans {self.rules.max_replans}: {self.summary()})"
        return None

    def expired(self, now: float) -> Optional[str]:
        """With ``patience_each_cycle``: the text to give up with once failing plans have run
        out of patience (or retries), else None; to be asked every control cycle."""
        if not self.rules.patience_each_cycle or self.fail_since is None:
            return None
        return self._give_up(now, now - self.fail_since >= self.rules.patience)

    @property
    def planning(self) -> bool:
        """True while the last plan failed."""
        return self.fail_since is not None

    @property
    def following(self) -> bool:
        """True while there is a plan to drive on (a failed re-plan keeps it only with
        ``keep_path_on_failure``)."""
        return self.has_plan and (self.fail_since is None or self.rules.keep_path_on_failure)

    def summary(self) -> str:
        return ", ".join(f"{k}: {v}" for k, v in self.replans.items()) + f", periodic: {self.periodic}"

    # ------------------------------------------------------------------ rules
    def _may_try(self, now: float) -> bool:
        """An attempt other than for a new goal or map may run now."""
        ref = self._last_try
        if ref is None:
            return True
        r = self.rules
        if r.min_interval > 0 and now - ref < r.min_interval:
            return False
        return not (r.one_replan_per_plan and self.fail_since is None and not self.acted)

    def _give_up(self, now: float, out_of_patience: bool) -> Optional[str]:
        r = self.rules
        if out_of_patience:
            waited = now - self.fail_since
            return f"no plan for {waited:.1f} s (planner_patience {r.patience:.1f} s): {self.last_error}"
        if 0 <= r.max_retries < self.retries:
            return (f"no plan after {self.retries} attempts (max_planning_retries "
                    f"{r.max_retries}): {self.last_error}")
        return None
