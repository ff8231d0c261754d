"""Figures drawn from opah's own numbers (matplotlib; install ``opah[plot]``).

Every function returns a :class:`matplotlib.figure.Figure` built without pyplot: it is
attached to an Agg canvas of its own, so importing or calling this package never changes the
global backend or pyplot's figure list (no window opens, nothing leaks between figures). Save
with ``fig.savefig("name.png")``; in Jupyter a returned figure displays as usual.

The figures (the paper's numbering, Bulut, Robotica 2022), one module per subject:

====================================  ========================================================
:func:`plot_basis`                    Fig. 1: b0..b3 (Eq. 1) for several λ (``curves``)
:func:`plot_shape_effect`             Fig. 2: one control polygon under several λ
:func:`plot_curvature_torsion`        Fig. 3: κ(t) and τ(t) (Eqs. 3, 4) for several λ
:func:`plot_candidates`               Fig. 4: the candidate curves among the obstacles (``plan``)
:func:`plot_joint_profiles`           Figs. 6, 9, 12: q, q̇, q̈ of the chosen pair (``joints``)
:func:`plot_paths`                    Figs. 7, 10, 13: one polygon's path for several λ vs. CBC
:func:`plot_lengths`                  Figs. 8, 11, 14: their lengths (bars), CBC in black
:func:`plot_dendrogram`               the hierarchical clustering of the kept curves (``plan``)
:func:`plot_surface`                  Figs. 15–20: a robot-pose ruled surface and Δ(t)
====================================  ========================================================

The paper's own figure set (which λ, which polygon, which figure number) and the
``opah figures`` driver are in :mod:`opah.paper.figures`. Coordinates are in scenario units
(the paper's are unitless), t ∈ [0, 1] is the curve parameter, joint angles are in rad and
time in s.
"""

from ..scene.tessellation import obstacle_geometry
from .curves import (
    PAPER_FIG1_SHAPES,
    plot_basis,
    plot_curvature_torsion,
    plot_lengths,
    plot_paths,
    plot_shape_effect,
)
from .joints import plot_joint_profiles
from .plan import plot_candidates, plot_dendrogram
from .surface import plot_surface

__all__ = [
    "PAPER_FIG1_SHAPES",
    "obstacle_geometry",
    "plot_basis",
    "plot_candidates",
    "plot_curvature_torsion",
    "plot_dendrogram",
    "plot_joint_profiles",
    "plot_lengths",
    "plot_paths",
    "plot_shape_effect",
    "plot_surface",
]
