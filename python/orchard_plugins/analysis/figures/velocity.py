"""Velocity figures: oscillations of the commanded turn rate, velocity tracking errors of the
odometry twist against the commands (raw and with the command latency removed) and the latency
itself (Xu et al., Fig. 8)."""
from __future__ import annotations

import numpy as np

from ..latency import estimate_latency, zero_order_hold
from ..metrics import count_oscillations
from ..options import AnalysisOptions
from ..result import FigureSheet
from ..run import RunData

__all__ = ["VELOCITY_KEYS", "velocity_figures"]


VELOCITY_KEYS = ("linear_velocity_tracking_error_mps", "angular_velocity_tracking_error_radps",
                 "linear_velocity_tracking_error_latency_compensated_mps",
                 "angular_velocity_tracking_error_latency_compensated_radps",
                 "command_latency_s", "command_latency_correlation")


def velocity_figures(run: RunData, opt: AnalysisOptions, out: FigureSheet) -> None:
    """Oscillations, velocity tracking errors, command latency."""
    cmd, odom, f = run.cmd, run.odom, out.fig
    if cmd is None or len(cmd) == 0:
        out.miss(VELOCITY_KEYS + ("oscillations", "oscillations_per_10m"),
                 f"no commands: {run.missing_inputs.get('commands', 'no command messages')}")
        return
    f["oscillations"] = count_oscillations(cmd["w"], opt.oscillation_threshold)
    dist = f["distance_m"]
    if dist is not None and dist >= 0.5:
        f["oscillations_per_10m"] = f["oscillations"] * 10.0 / dist
    elif dist is not None:
        out.miss(["oscillations_per_10m"], f"the robot travelled only {dist:.2f} m")
    out.series.update(cmd_t=cmd.t, cmd_v=cmd["v"], cmd_w=cmd["w"])
    if odom is None or len(odom) < 2:
        out.miss(VELOCITY_KEYS, "no odometry twist: "
                 + run.missing_inputs.get("odometry", "fewer than 2 odometry messages"))
        return

    def errors(shift: float):
        """mean |cmd(t - shift) - odom(t)| for v and w, or None without any pair."""
        t = odom.t - shift
        cv, ok = zero_order_hold(cmd.t, cmd["v"], t, opt.cmd_timeout)
        cw, _ = zero_order_hold(cmd.t, cmd["w"], t, opt.cmd_timeout)
        ok &= t <= cmd.t[-1] + opt.cmd_timeout
        if not ok.any():
            return None
        return (float(np.abs(cv[ok] - odom["v"][ok]).mean()),
                float(np.abs(cw[ok] - odom["w"][ok]).mean()))

    raw = errors(0.0)
    if raw is None:
        out.miss(VELOCITY_KEYS, "no odometry sample while a command was in force "
                 f"(cmd_timeout {opt.cmd_timeout} s)")
        return
    f["linear_velocity_tracking_error_mps"], f["angular_velocity_tracking_error_radps"] = raw
    lat, corr, why = estimate_latency(cmd, odom, opt)
    f["command_latency_correlation"] = corr
    comp = ["linear_velocity_tracking_error_latency_compensated_mps",
            "angular_velocity_tracking_error_latency_compensated_radps"]
    if lat is None:
        out.miss(["command_latency_s"] + comp, why)
        if corr is None:
            out.miss(["command_latency_correlation"], why)
        return
    f["command_latency_s"] = float(lat)
    shifted = errors(lat)
    if shifted is None:
        out.miss(comp, "no odometry sample while a shifted command was in force")
    else:
        f[comp[0]], f[comp[1]] = shifted
