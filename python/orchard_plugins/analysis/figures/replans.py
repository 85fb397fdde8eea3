"""Re-planning figures: re-plans, goals and plan messages, from the sequence of global plans."""
from __future__ import annotations

from typing import List

import numpy as np

from ..options import AnalysisOptions
from ..result import FigureSheet
from ..run import Plan, RunData

__all__ = ["replan_figures", "count_replans"]


def replan_figures(run: RunData, opt: AnalysisOptions, out: FigureSheet) -> None:
    if run.plans:
        out.fig["replans"], out.fig["goals"] = count_replans(run.plans, opt)
        out.fig["plan_messages"] = len(run.plans)
    else:
        out.miss(["replans", "goals", "plan_messages"],
                 f"no global plan: {run.missing_inputs.get('plan', 'no plan messages')}")


def count_replans(plans: List[Plan], opt: AnalysisOptions):
    """(re-plans, goals): a plan is new when it differs from the previous one; a new plan whose
    end point moved more than new_goal_distance is for a new goal, otherwise a re-plan."""
    real = [p for p in plans if len(p.poses)]
    if not real:
        return 0, 0
    replans, goals = 0, 1
    prev = real[0].poses
    for p in real[1:]:
        cur = p.poses
        if cur.shape == prev.shape and np.allclose(cur, prev, atol=1e-6):
            continue
        if np.hypot(*(cur[-1, :2] - prev[-1, :2])) > opt.new_goal_distance:
            goals += 1
        else:
            replans += 1
        prev = cur
    return replans, goals
