"""The route picture: trunks, rows, passes numbered in driving order, headland transitions,
tool-active segments, and (after a simulated run) the driven trajectory and the patch passes
driven over what was missed (labelled P1, P2, ...)."""
from __future__ import annotations

from typing import Optional

import numpy as np

__all__ = ["draw_route"]


def draw_route(route, path: str, trunks: Optional[np.ndarray] = None, trajectory: Optional[np.ndarray] = None,
               tool_on: Optional[np.ndarray] = None, title: str = "", patches=None,
               objects: Optional[np.ndarray] = None) -> str:
    """``objects`` (K, 3: x, y, radius): objects not in the map that stood still (S5's bins)."""
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    allp = route.poses[:, :2]
    span = np.ptp(allp, axis=0) + 4.0
    fig, ax = plt.subplots(figsize=(min(16, 3 + span[0] / 3), min(12, 2 + span[1] / 3)))
    if trunks is not None and len(trunks):
        ax.plot(trunks[:, 0], trunks[:, 1], "o", ms=3, color="saddlebrown", label="trunks")
    for k, (ox, oy, orad) in enumerate(np.asarray(objects if objects is not None else np.zeros((0, 3))).reshape(-1, 3)):
        ax.add_patch(plt.Circle((ox, oy), orad, color="0.35", alpha=0.8, label="objects not in the map" if k == 0 else None))
    for j, r in enumerate(route.rows):
        ln = r.line
        ax.plot(ln[:, 0], ln[:, 1], "-", color="green", lw=0.8, alpha=0.6, label="rows" if j == 0 else None)
        ax.annotate(f"row {j}", ln[0], xytext=(-28, -3), textcoords="offset points", fontsize=7, color="green")
    first_t = first_p = True
    for s in route.segments:
        xy = s.points[:, :2]
        if s.kind == "pass":
            ax.plot(xy[:, 0], xy[:, 1], "-", color="0.6", lw=1.0)
            on = s.active
            seg = np.where(on[:, None], xy, np.nan)
            ax.plot(seg[:, 0], seg[:, 1], "-", color="tab:orange", lw=3, alpha=0.8,
                    label="tool on" if first_p else None)
            first_p = False
        else:
            ax.plot(xy[:, 0], xy[:, 1], "--", color="tab:blue", lw=1.0,
                    label="headland transitions" if first_t else None)
            first_t = False
    for k, it in enumerate(route.items):
        mid = it.points[int(len(it.points) * 0.3)]      # 30 % along: a pass driven back is labelled apart
        ax.annotate("", xy=it.points[-1, :2], xytext=it.points[-8, :2] if len(it.points) > 8 else it.points[0, :2],
                    arrowprops=dict(arrowstyle="->", color="tab:orange"))
        ax.text(mid[0], mid[1], str(k + 1), fontsize=8, ha="center", va="center",
                bbox=dict(boxstyle="circle,pad=0.2", fc="white", ec="tab:orange"))
    for k, s in enumerate(patches.segments if patches is not None else []):
        xy = s.points[:, :2]
        if s.kind == "pass":
            ax.plot(xy[:, 0], xy[:, 1], "-", color="tab:purple", lw=3, alpha=0.8,
                    label="patch passes" if k <= 1 else None)
        else:
            ax.plot(xy[:, 0], xy[:, 1], ":", color="tab:purple", lw=1.0)
    for k, it in enumerate(patches.items if patches is not None else []):
        mid = it.points[len(it.points) // 2]
        ax.text(mid[0], mid[1], f"P{k + 1}", fontsize=8, ha="center", va="center",
                bbox=dict(boxstyle="round,pad=0.2", fc="white", ec="tab:purple"))
    if trajectory is not None:
        tr = np.asarray(trajectory)
        ax.plot(tr[:, 0], tr[:, 1], "-", color="k", lw=0.6, alpha=0.7, label="driven")
        if tool_on is not None:
            t2 = np.where(np.asarray(tool_on)[:, None], tr[:, :2], np.nan)
            ax.plot(t2[:, 0], t2[:, 1], "-", color="tab:red", lw=1.2, alpha=0.8, label="driven, tool on")
    st = route.segments[0].points[0]
    ax.plot(st[0], st[1], "k^", ms=8, label="start")
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    ax.set_title(title or f"coverage route: {len(route.items)} passes, {route.length:.1f} m, tool {route.tool.side}")
    ax.legend(loc="upper left", bbox_to_anchor=(1.0, 1.0), fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path
