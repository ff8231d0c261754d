"""The joint-profile figure: q, q̇, q̈ along the chosen pair (Figs. 6, 9, 12)."""

from __future__ import annotations

import numpy as np

from ..errors import ArrayShapeError, OpahError
from ..style import tex_name as tex
from ._base import new_figure

# --- Figs. 6, 9, 12: joint profiles --------------------------------------------------------


def trajectory_arrays(traj, name: str):
    """(t (m,), q, qd, qdd (m, n)) from an object with attributes t, q, qd, qdd."""
    out = []
    for attr in ("t", "q", "qd", "qdd"):
        if not hasattr(traj, attr):
            raise OpahError(
                f"{name}: expected a joint trajectory with attributes t, q, qd, qdd; "
                f"{type(traj).__name__} has no {attr!r}"
            )
        a = np.asarray(getattr(traj, attr), dtype=float)
        if not np.all(np.isfinite(a)):
            raise OpahError(f"{name}.{attr}: contains NaN or inf")
        out.append(a)
    t, q, qd, qdd = out
    if t.ndim != 1 or len(t) < 2:
        raise ArrayShapeError(f"{name}.t: expected shape (m,) with m ≥ 2, got {t.shape}")
    for attr, a in zip(("q", "qd", "qdd"), (q, qd, qdd), strict=True):
        if a.ndim != 2 or a.shape[0] != len(t):
            raise ArrayShapeError(
                f"{name}.{attr}: expected shape ({len(t)}, joints), got {a.shape}"
            )
    if not (q.shape == qd.shape == qdd.shape):
        raise ArrayShapeError(f"{name}: q, qd, qdd differ in shape")
    return t, q, qd, qdd


def plot_joint_profiles(trajectory, partner=None, *, names=("path", "its pair"), title=None):
    """Figs. 6, 9, 12: joint position, velocity and acceleration along the chosen pair.

    Args:
        trajectory: a joint trajectory (e.g. ``opah.robot``'s JointTrajectory): any object with
            ``t`` (m,) in s and ``q``, ``qd``, ``qdd`` (m, n) in rad, rad/s, rad/s².
        partner: optionally the pair partner's trajectory (dashed, as in the paper).
        names: the two paths' names (e.g. ("r_4", "r_14")).

    Returns:
        The Figure with three axes (q, q̇, q̈); ``axes[r].lines[j]`` is joint j of
        ``trajectory``, ``axes[r].lines[n + j]`` joint j of ``partner``.
    """
    series = [trajectory_arrays(trajectory, "trajectory")]
    if partner is not None:
        series.append(trajectory_arrays(partner, "partner"))
        if series[1][1].shape[1] != series[0][1].shape[1]:
            raise ArrayShapeError(
                f"partner: has {series[1][1].shape[1]} joints, trajectory has "
                f"{series[0][1].shape[1]}"
            )
    names = [tex(str(v)) for v in names]
    fig = new_figure((9.0, 8.0))
    axes = fig.subplots(3, 1, sharex=True)
    ylabels = ("position q (rad)", "velocity q̇ (rad/s)", "acceleration q̈ (rad/s²)")
    for s, (t, *vals) in enumerate(series):
        ls = "-" if s == 0 else "--"
        for r, (ax, arr) in enumerate(zip(axes, vals, strict=True)):
            for j in range(arr.shape[1]):
                ax.plot(
                    t,
                    arr[:, j],
                    color=f"C{j % 10}",
                    ls=ls,
                    lw=1.3,
                    label=f"joint {j + 1}" if (s == 0 and r == 0) else None,
                    gid=f"{('trajectory', 'partner')[s]}:{j}",
                )
    for ax, lab in zip(axes, ylabels, strict=True):
        ax.set_ylabel(lab)
        ax.grid(alpha=0.3)
    axes[-1].set_xlabel("time (s)")
    for s in range(len(series)):
        axes[0].plot([], [], color="0.2", ls="-" if s == 0 else "--", label=names[s])
    # Above the plot, not inside it: inside, it covered the joints' lines (joint 3 near π).
    axes[0].legend(
        fontsize="x-small", ncol=9, loc="lower left", bbox_to_anchor=(0.0, 1.01), borderaxespad=0
    )
    what = " and ".join(
        f"{nm} ({'solid' if s == 0 else 'dashed'})" for s, nm in enumerate(names[: len(series)])
    )
    fig.suptitle(title or f"Joint position, velocity and acceleration for the paths {what}")
    return fig
