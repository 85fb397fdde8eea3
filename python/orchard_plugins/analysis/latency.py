"""Command latency: how late the base executes the commands, by cross-correlating the commanded
and the measured twist; and the zero-order hold of commands that the velocity figures share."""
from __future__ import annotations

import numpy as np
from scipy import signal

from .options import AnalysisOptions
from .run import Series

__all__ = ["estimate_latency", "zero_order_hold"]


def zero_order_hold(t_src: np.ndarray, values: np.ndarray, t: np.ndarray, timeout: float):
    """Zero-order hold of ``values`` at times ``t``; mask False before the first sample or when
    the held sample is older than ``timeout``."""
    i = np.searchsorted(t_src, t, side="right") - 1
    ok = i >= 0
    ic = np.clip(i, 0, len(t_src) - 1)
    ok &= (t - t_src[ic]) <= timeout
    return values[ic], ok


def estimate_latency(cmd: Series, odom: Series, opt: AnalysisOptions):
    """Command latency [s] by cross-correlation: on a grid of ``latency_step`` the commands are
    held (zero-order) and the odometry twist interpolated linearly; the lag L in
    [0, max_latency] maximising the Pearson correlation of cmd(t) with odom(t + L), averaged over
    v and w (a channel that does not vary is left out), is the latency. Its resolution is the
    grid step and, for steps in the twist, half an odometry period.

    Returns (L or None, peak correlation or None, reason when L is None)."""
    t0, t1 = max(cmd.t[0], odom.t[0]), min(cmd.t[-1], odom.t[-1])
    step = opt.latency_step
    if t1 - t0 < 4 * opt.max_latency:
        return None, None, (f"commands and odometry overlap {max(t1 - t0, 0):.1f} s, "
                            f"less than 4 x max_latency")
    grid = np.arange(t0, t1, step)
    nlag = int(round(opt.max_latency / step))
    n = grid.size
    score = np.zeros(nlag + 1)
    used = 0
    for key, eps in (("v", 1e-3), ("w", 1e-3)):
        c = cmd[key][np.clip(np.searchsorted(cmd.t, grid, side="right") - 1, 0, len(cmd) - 1)]
        o = np.interp(grid, odom.t, odom[key])
        if np.std(c) <= eps or np.std(o) <= eps:
            continue
        c = c - c.mean()
        o = o - o.mean()
        c1 = np.concatenate([[0.0], np.cumsum(c)])
        c2 = np.concatenate([[0.0], np.cumsum(c * c)])
        o1 = np.concatenate([[0.0], np.cumsum(o)])
        o2 = np.concatenate([[0.0], np.cumsum(o * o)])
        lags = np.arange(nlag + 1)
        m = n - lags
        # sum_k c[k] o[k + lag] for every lag at once (FFT), then the windowed Pearson r
        dots = signal.correlate(o, c, mode="full", method="fft")[n - 1:n + nlag]
        sa, saa = c1[m], c2[m]
        sb, sbb = o1[n] - o1[lags], o2[n] - o2[lags]
        cov = dots - sa * sb / m
        var = (saa - sa * sa / m) * (sbb - sb * sb / m)
        score += np.where(var > 0, cov / np.sqrt(np.where(var > 0, var, 1.0)), 0.0)
        used += 1
    if not used:
        return None, None, "commands or odometry twist do not vary: no latency to estimate"
    score /= used
    k = int(np.argmax(score))
    peak = float(score[k])
    if peak < 0.3:
        return None, peak, f"weak correlation of commands and odometry ({peak:.2f} < 0.3)"
    if k == nlag:
        return None, peak, f"correlation still rising at max_latency = {opt.max_latency} s"
    return k * step, peak, None
