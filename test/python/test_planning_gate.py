"""The planning gate (planning_gate.PlanningGate): when to plan, re-plan and give up, with the
navigation node's rules (move_base's, from NavParams) and the simulator's (EpisodeConfig's)."""
import math

import pytest

from orchard_plugins.planning_gate import PlanningGate, PlanningRules, local_planner_cause
from orchard_plugins.ros.nav_core import NavParams
from orchard_plugins.sim import EpisodeConfig


def _gate(**kw):
    """The navigation node's gate (move_base's rules) with these NavParams."""
    return PlanningGate(NavParams(**kw).planning_rules())


def _sim_gate(**kw):
    """The simulator's gate with these EpisodeConfig fields."""
    return PlanningGate(EpisodeConfig(**kw).planning_rules())


# ---------------------------------------------------------------------- the navigation node's rules
def test_gate_frequency_zero_plans_once_per_report():
    g = _gate()
    assert g.due(0.0) == "new goal"
    g.planned(0.0)
    assert g.due(0.1) is None                      # planner_frequency 0: no periodic plans
    g.request("no valid command")
    assert g.due(0.1) is None                      # nothing driven on this plan yet
    g.request("no valid command")
    assert g.due(0.2) is None and g.replans["no valid command"] == 0
    g.drove()
    assert g.due(0.3) == "no valid command"
    g.planned(0.3)
    g.request("blocked")                           # again nothing driven on the new plan
    g.request("no valid command")
    assert g.due(10.0) is None
    g.drove()
    assert g.due(10.1) == "blocked"                # the first pending cause is kept
    assert g.replans == {"lateral error": 0, "blocked": 1, "no valid command": 1}
    with pytest.raises(ValueError):
        g.request("bored")


def test_gate_frequency_throttles_and_renews_the_plan():
    g = _gate(planner_frequency=2.0)               # at most one plan per 0.5 s
    assert g.due(0.0) == "new goal"
    g.planned(0.0)
    g.request("no valid command")
    g.drove()
    assert [g.due(t) for t in (0.1, 0.2, 0.4)] == [None, None, None]
    assert g.due(0.5) == "no valid command"
    g.planned(0.5)
    assert g.due(0.9) is None
    assert g.due(1.0) == "periodic"                # renewed while following it, not a re-plan
    assert g.periodic == 1 and sum(g.replans.values()) == 1


def test_gate_new_map_plans_at_once_and_is_not_a_replan():
    g = _gate(planner_frequency=0.5)
    assert g.due(0.0) == "new goal"
    g.planned(0.0)
    g.new_map()
    assert not g.following                         # the plan was made on the old costmaps
    assert g.due(0.1) == "new map"                 # not throttled, not counted
    assert sum(g.replans.values()) == 0 and g.periodic == 0


def test_gate_max_replans():
    g = _gate(max_replans=2)
    g.due(0.0)
    g.planned(0.0)
    for i in range(3):
        g.drove()
        g.request("lateral error")
        assert g.due(1.0 + i) == "lateral error"
        g.planned(1.0 + i)
        assert (g.too_many_replans() is None) is (i < 2)
    assert "too many re-plans (3 > max_replans 2" in g.too_many_replans()


def test_gate_failed_plans_planner_patience_and_retries():
    g = _gate(planner_patience=1.0)                # max_planning_retries -1: time only
    assert g.due(0.0) == "new goal"
    assert g.failed(0.0, "no_path: x") is None
    for k in range(1, 10):                         # retried every control cycle
        t = 0.1 * k
        assert g.due(t) == "retry"
        assert g.failed(t, "no_path: x") is None
        assert g.planning and not g.following      # the robot waits, stopped
    assert g.expired(1.2) is None                  # judged at failed attempts, not every cycle
    assert g.due(1.2) == "retry"
    assert "no plan for 1.2 s (planner_patience 1.0 s): no_path: x" == g.failed(1.2, "no_path: x")
    g = _gate(max_planning_retries=2, planner_frequency=1.0)
    assert g.due(0.0) == "new goal"
    assert g.failed(0.0, "e") is None
    assert g.due(0.5) is None                      # retries at planner_frequency
    assert g.due(1.0) == "retry" and g.failed(1.0, "e") is None
    assert g.due(2.0) == "retry"
    assert "no plan after 3 attempts (max_planning_retries 2)" in g.failed(2.0, "e")
    g = _gate(max_planning_retries=0)
    g.due(0.0)
    assert g.failed(0.0, "e") is not None          # move_base: 0 retries, fail at once
    g = _gate(max_planning_retries=1)
    g.due(0.0)
    assert g.failed(0.0, "e") is None
    g.due(0.1)
    g.planned(0.1)                                 # success resets the count and the clock
    assert not g.planning and g.retries == 0 and g.following


def test_gate_patience_is_more_than_planner_patience_at_a_failed_attempt():
    g = _gate(planner_patience=1.0)
    g.due(0.0)
    g.failed(0.0, "e")
    assert g.due(1.0) == "retry"
    assert g.failed(1.0, "e") is None              # 1.0 s is not more than 1.0 s


def test_gate_a_plan_blocked_when_made_is_not_tested_again():
    g = _gate()
    g.due(0.0)
    assert g.blocked_test_due(0.0)                 # (a request now would wait for the new goal)
    g.planned(0.0, lambda: True)
    assert not g.blocked_test_due(0.1)
    g.drove()
    g.request("no valid command")
    assert g.due(0.2) == "no valid command"
    g.planned(0.2, lambda: False)
    assert g.blocked_test_due(0.3)
    g.request("blocked")                           # kept until a command was driven
    assert g.due(0.3) is None and g.pending == "blocked"
    g.drove()
    assert g.due(0.5) == "blocked"
    g.failed(0.5, "e")
    assert not g.blocked_test_due(0.6)             # no plan followed while failing


# ---------------------------------------------------------------------- the simulator's rules
def test_sim_rules_are_the_episode_config():
    r = EpisodeConfig(replan_min_interval_s=2.0, planner_patience_s=7.0).planning_rules()
    assert (r.min_interval, r.patience, r.period, r.max_replans, r.max_retries) == (2.0, 7.0, 0.0, None, -1)
    assert r == PlanningRules.simulator(2.0, 7.0)


def test_sim_gate_min_interval_between_attempts_and_asked_replans_dropped():
    g = _sim_gate()                                # replan_min_interval_s 1.0
    assert g.due(0.0) == "new goal"
    g.planned(0.0)
    assert not g.blocked_test_due(0.5)             # a re-plan could not run yet
    g.request("no valid command")
    assert g.due(0.5) is None and g.pending is None  # too soon: dropped, not kept
    assert g.due(1.0) is None                      # nothing is asked any more
    assert g.blocked_test_due(1.0)
    g.request("blocked")                           # no valid command driven needed
    assert g.due(1.0) == "blocked"
    g.planned(1.0)
    for i in range(200):                           # no limit on re-plans
        g.request("lateral error")
        assert g.due(2.0 + i) == "lateral error"
        g.planned(2.0 + i)
    assert g.too_many_replans() is None and g.replans["lateral error"] == 200


def test_sim_gate_a_new_goal_is_planned_at_once():
    g = _sim_gate()
    g.due(0.0)
    g.planned(0.0)
    g.new_goal()
    assert not g.following                         # no plan to the new waypoint yet: stand still
    assert g.due(0.3) == "new goal"
    g.planned(0.3)
    assert g.following


def test_sim_gate_a_failed_replan_keeps_the_old_path_and_is_retried_at_the_interval():
    g = _sim_gate()
    g.due(0.0)
    g.planned(0.0)
    g.request("blocked")
    assert g.due(2.0) == "blocked"
    assert g.failed(2.0, "no_path: x") is None     # never at a failed attempt: expired() says
    assert g.planning and g.following              # the robot goes on with the old path
    assert g.blocked_test_due(3.0) and g.due(2.9) is None
    assert g.due(3.0) == "retry"
    g.planned(3.0)
    assert not g.planning and g.expired(100.0) is None


def test_sim_gate_patience_runs_out_from_the_first_failure_in_any_cycle():
    g = _sim_gate(planner_patience_s=5.0)
    assert g.due(0.0) == "new goal"
    g.failed(0.0, "no_path: x")
    assert not g.following                         # no plan yet: stand still
    for t in (1.0, 2.0, 3.0, 4.0):
        assert g.due(t) == "retry"
        g.failed(t, "no_path: x")
        assert g.expired(t) is None
    assert g.expired(4.9) is None
    # 5 s after the first failure, in a cycle without an attempt
    assert g.expired(5.0) == "no plan for 5.0 s (planner_patience 5.0 s): no_path: x"
    g = _sim_gate(planner_patience_s=5.0)          # a new goal does not end a run of failures
    g.due(0.0)
    g.planned(0.0)
    g.request("blocked")
    g.due(1.0)
    g.failed(1.0, "e")
    g.new_goal()
    assert g.due(2.0) == "new goal"
    g.failed(2.0, "e")
    assert g.expired(5.9) is None and g.expired(6.0) is not None


def test_local_planner_cause():
    assert local_planner_cause("no_valid_command", 0.0, 0.5) == "no valid command"
    assert local_planner_cause("replan", -0.6, 0.5) == "lateral error"
    assert local_planner_cause("replan", 0.1, 0.5) == "blocked"          # no progress after an escape
    assert local_planner_cause("replan", math.nan, math.inf) == "blocked"
