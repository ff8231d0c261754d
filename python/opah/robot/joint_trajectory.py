"""A sampled joint trajectory (what every time law returns) and its CSV form.

Samples t (m,) in s and q, qd, qdd (m, dof) in rad, rad/s, rad/s² (m, m/s, m/s² for prismatic
joints).
"""

from __future__ import annotations

import csv
import io
import os
from dataclasses import dataclass, field

import numpy as np

from .. import _atomic
from ..errors import OpahError

__all__ = ["JointTrajectory"]


@dataclass(frozen=True)
class JointTrajectory:
    """A sampled joint trajectory.

    Attributes:
        t: (m,) times (s), increasing from 0.
        q, qd, qdd: (m, dof) positions, velocities, accelerations.
        joint_names: names of the dof columns.
        law: "trapezoidal", "jerk_limited" or "time_optimal".
        waypoint_times: (k,) times at which the waypoints are reached (the waypoint laws),
            or None.
        info: extra data (e.g. ``points`` (n, 3) path in the base frame, ``ik`` IKSolution,
            ``time_scale`` applied to keep sampled limits).
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    qdd: np.ndarray
    joint_names: list[str]
    law: str
    waypoint_times: np.ndarray | None = None
    info: dict = field(default_factory=dict, repr=False)

    def __post_init__(self):
        # Shapes only (the laws build valid ones): a hand-made trajectory with no samples, or
        # with q, qd, qdd of other lengths, fails here instead of deep inside numpy.
        m = np.shape(self.t)
        if len(m) != 1 or m[0] < 1:
            raise OpahError(f"t: expected (m,) times with m ≥ 1 samples, got shape {m}")
        for name in ("q", "qd", "qdd"):
            shape = np.shape(getattr(self, name))
            if len(shape) != 2 or shape[0] != m[0]:
                raise OpahError(f"{name}: expected shape ({m[0]}, dof), got {shape}")

    @property
    def duration(self) -> float:
        return float(self.t[-1] - self.t[0])

    @property
    def dof(self) -> int:
        return self.q.shape[1]

    def __len__(self) -> int:
        return self.t.shape[0]

    def peak_velocity(self) -> np.ndarray:
        """(dof,) max |qd| over the samples."""
        return np.abs(self.qd).max(axis=0)

    def peak_acceleration(self) -> np.ndarray:
        """(dof,) max |qdd| over the samples."""
        return np.abs(self.qdd).max(axis=0)

    def to_dict(self) -> dict:
        """Plain lists (JSON-ready): law, duration, joint_names, t, q, qd, qdd, waypoint_times."""
        return {
            "law": self.law,
            "duration": self.duration,
            "joint_names": list(self.joint_names),
            "t": self.t.tolist(),
            "q": self.q.tolist(),
            "qd": self.qd.tolist(),
            "qdd": self.qdd.tolist(),
            "waypoint_times": None if self.waypoint_times is None else self.waypoint_times.tolist(),
        }

    def to_csv(self, path: str | os.PathLike | None = None) -> str:
        """Columns t, q_<joint>…, qd_<joint>…, qdd_<joint>… (SI units); one row per sample.

        Writes to ``path`` when given; returns the CSV text either way.
        """
        buf = io.StringIO()
        w = csv.writer(buf, lineterminator="\n")
        names = self.joint_names
        w.writerow(
            ["t"]
            + [f"q_{n}" for n in names]
            + [f"qd_{n}" for n in names]
            + [f"qdd_{n}" for n in names]
        )
        data = np.column_stack([self.t, self.q, self.qd, self.qdd])
        for row in data:
            w.writerow([repr(float(v)) for v in row])
        text = buf.getvalue()
        if path is not None:
            _atomic.write_text(path, text)
        return text
