"""The report folder of ``orchard-nav analyze``: summary.md, figures.json and the plots
(fig8_velocity.png, fig9_trajectory.png, fig12_tracking_error.png), like Xu et al.'s Figs. 8,
9/11 and 12."""
from __future__ import annotations

import json
from pathlib import Path
from typing import List

from .analyze import FIGURE_KEYS, AnalysisResult

__all__ = ["write_report", "summary_markdown", "UNITS"]

#: (label, unit, format) of each figure in summary.md
UNITS = {
    "mean_tracking_error_m": ("mean tracking error", "m", "{:.4f}"),
    "max_tracking_error_m": ("max tracking error", "m", "{:.4f}"),
    "p95_tracking_error_m": ("95th percentile tracking error", "m", "{:.4f}"),
    "distance_weighted_mean_tracking_error_m": ("mean tracking error over distance", "m",
                                                "{:.4f}"),
    "mean_waypoint_error_m": ("mean error at the key points", "m", "{:.4f}"),
    "max_waypoint_error_m": ("max error at the key points", "m", "{:.4f}"),
    "linear_velocity_tracking_error_mps": ("linear velocity tracking error, mean |v_cmd - v|",
                                           "m/s", "{:.4f}"),
    "angular_velocity_tracking_error_radps": ("angular velocity tracking error, mean "
                                              "|w_cmd - w|", "rad/s", "{:.4f}"),
    "linear_velocity_tracking_error_latency_compensated_mps": (
        "linear velocity tracking error, latency removed", "m/s", "{:.4f}"),
    "angular_velocity_tracking_error_latency_compensated_radps": (
        "angular velocity tracking error, latency removed", "rad/s", "{:.4f}"),
    "command_latency_s": ("command latency (cross-correlation)", "s", "{:.3f}"),
    "command_latency_correlation": ("correlation at that latency", "-", "{:.3f}"),
    "oscillations": ("oscillations (sign changes of w_cmd beyond the dead band)", "count", "{}"),
    "oscillations_per_10m": ("oscillations per 10 m", "1/10 m", "{:.2f}"),
    "stops": ("stops", "count", "{}"),
    "stopped_time_s": ("time stopped", "s", "{:.1f}"),
    "replans": ("re-plans", "count", "{}"),
    "goals": ("goals (plans with a new end point)", "count", "{}"),
    "plan_messages": ("global plan messages", "count", "{}"),
    "min_clearance_m": ("minimum clearance of the footprint", "m", "{:.3f}"),
    "min_clearance_centre_m": ("minimum clearance of the robot centre", "m", "{:.3f}"),
    "distance_m": ("distance travelled", "m", "{:.2f}"),
    "duration_s": ("duration", "s", "{:.1f}"),
    "tracking_samples": ("trajectory samples with a plan in force", "count", "{}"),
}


def summary_markdown(result: AnalysisResult) -> str:
    """The Markdown summary: figures table, what is missing and why, input problems."""
    lines: List[str] = ["# Run analysis", ""]
    inp = result.inputs
    if "bag" in inp:
        lines.append(f"Bag: `{inp['bag']}`  ")
    topics = inp.get("topics", {})
    if topics:
        lines.append("Topics: " + ", ".join(f"{k} `{v}`" for k, v in topics.items()) + "  ")
    lines.append(f"Time base: {inp.get('time_base')}; trajectory frame "
                 f"'{inp.get('trajectory_frame')}', plan frame(s) "
                 f"{', '.join(inp.get('plan_frames') or []) or '-'}; sampled at "
                 f"{inp.get('sample_rate_hz')} Hz")
    if "timings_s" in inp:
        tm = inp["timings_s"]
        lines[-1] += "  "
        lines.append(f"Analysis time: reading {tm['read']:.2f} s, figures {tm['figures']:.2f} s")
    lines += ["", "| figure | value | unit |", "|---|---:|---|"]
    for key in FIGURE_KEYS:
        label, unit, fmt = UNITS[key]
        v = result.figures.get(key)
        val = fmt.format(v) if v is not None else "missing"
        label = label.replace("|", "\\|")       # a pipe inside a table cell
        lines.append(f"| {label} (`{key}`) | {val} | {unit} |")
    if result.missing:
        lines += ["", "## Missing figures", ""]
        for key, why in result.missing.items():
            lines.append(f"- `{key}`: {why}")
    if result.problems:
        lines += ["", "## Input problems", ""]
        lines += [f"- {p}" for p in result.problems]
    if result.waypoint_errors is not None:
        lines += ["", "## Key points", "", "| # | x [m] | y [m] | error [m] |", "|---:|---:|---:|---:|"]
        for i, ((x, y), e) in enumerate(zip(result.waypoints, result.waypoint_errors), 1):
            lines.append(f"| {i} | {x:.3f} | {y:.3f} | {e:.4f} |")
    return "\n".join(lines) + "\n"


def _plots(result: AnalysisResult, out: Path) -> List[str]:
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    made = []
    s = result.series
    t0 = min((s[k][0] for k in ("cmd_t", "odom_t", "traj_t") if k in s and len(s[k])),
             default=0.0)
    if "cmd_t" in s or "odom_t" in s:          # Fig. 8: v and w, commanded and actual
        fig, ax = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
        for i, (key, unit) in enumerate((("v", "m/s"), ("w", "rad/s"))):
            if "cmd_t" in s:
                ax[i].step(s["cmd_t"] - t0, s[f"cmd_{key}"], where="post", lw=1.0,
                           label=f"{key} commanded (/cmd_vel)")
            if "odom_t" in s:
                ax[i].plot(s["odom_t"] - t0, s[f"odom_{key}"], lw=0.8, alpha=0.8,
                           label=f"{key} actual (odometry)")
            ax[i].set_ylabel(f"{key} [{unit}]")
            ax[i].grid(alpha=0.3)
            ax[i].legend(loc="upper right", fontsize=8)
        lat = result.figures.get("command_latency_s")
        ax[0].set_title("Commanded and actual velocities" +
                        (f" (latency {lat:.3f} s)" if lat is not None else ""))
        ax[1].set_xlabel("time [s]")
        fig.tight_layout()
        fig.savefig(out / "fig8_velocity.png", dpi=110)
        plt.close(fig)
        made.append("fig8_velocity.png")
    if "traj_xy" in s or result.plans:        # Figs. 9 / 11: trajectory and plans
        fig, ax = plt.subplots(figsize=(8, 7))
        occ = result.occupancy
        if occ is not None and occ.origin[2] == 0.0:
            h, w = occ.occupied.shape
            ox, oy, _ = occ.origin
            ax.imshow(occ.occupied, origin="lower", cmap="Greys", alpha=0.6,
                      extent=(ox, ox + w * occ.resolution, oy, oy + h * occ.resolution))
        for i, p in enumerate(result.plans):
            ax.plot(p.poses[:, 0], p.poses[:, 1], color="tab:blue",
                    lw=1.8 if i == 0 else 0.6, alpha=1.0 if i == 0 else 0.35,
                    label="global plan" if i == 0 else ("later plans" if i == 1 else None))
        if "traj_xy" in s:
            ax.plot(s["traj_xy"][:, 0], s["traj_xy"][:, 1], color="tab:red", lw=1.2,
                    label="driven trajectory")
        if result.waypoints is not None:
            ax.plot(result.waypoints[:, 0], result.waypoints[:, 1], "k^", ms=5,
                    label="key points")
        ax.set_aspect("equal", adjustable="datalim")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title("Driven trajectory and global plan")
        fig.tight_layout()
        fig.savefig(out / "fig9_trajectory.png", dpi=110)
        plt.close(fig)
        made.append("fig9_trajectory.png")
    if "track_err" in s:                      # Fig. 12: tracking error over distance
        fig, ax = plt.subplots(figsize=(9, 4))
        ax.plot(s["track_dist"], s["track_signed"], lw=0.9, label="lateral error (left +)")
        m = result.figures.get("mean_tracking_error_m")
        if m is not None:
            ax.axhline(m, color="k", ls="--", lw=0.8, label=f"mean |error| {m:.3f} m")
            ax.axhline(-m, color="k", ls="--", lw=0.8)
        ax.set_xlabel("distance travelled [m]")
        ax.set_ylabel("tracking error [m]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
        ax.set_title("Tracking error to the global plan over distance")
        fig.tight_layout()
        fig.savefig(out / "fig12_tracking_error.png", dpi=110)
        plt.close(fig)
        made.append("fig12_tracking_error.png")
    return made


def write_report(result: AnalysisResult, out_dir, *, plots: bool = True) -> List[Path]:
    """Writes summary.md, figures.json and (with ``plots``) the PNG figures into ``out_dir``
    (created). Returns the files written."""
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    written = []
    made = _plots(result, out) if plots else []
    data = result.to_json()
    data["plots"] = made
    (out / "figures.json").write_text(json.dumps(data, indent=2, allow_nan=False) + "\n")
    text = summary_markdown(result)
    if made:
        text += "\n## Plots\n\n" + "\n".join(f"![{m}]({m})" for m in made) + "\n"
    (out / "summary.md").write_text(text)
    written += [out / "figures.json", out / "summary.md"] + [out / m for m in made]
    return written
