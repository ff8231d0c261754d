"""opah.plot: every figure holds opah's computed numbers (checked by data, not pixels).

The plotted arrays are compared with opah's own values (they must be the same arrays, so the
tolerance is exact or 1e-12 for values recomputed through another path) and, where the
quantity has an independent definition, with the numpy reference of opah.curve.reference or a
direct numpy computation in the test.
"""

from __future__ import annotations

import subprocess
import sys
import types

import numpy as np
import pytest

pytest.importorskip("matplotlib")

import opah
from opah import plot
from opah.curve.reference import ReferenceCurve
from opah.curve.reference import basis as ref_basis
from opah.curve.surface import RuledSurface
from opah.paper import figures as paper_figures

P = np.array([[0.0, 0.0, 0.0], [1.0, 2.0, 0.5], [3.0, 2.5, -1.0], [4.0, 0.0, 0.3]])


@pytest.fixture(scope="module")
def result():
    return opah.plan(opah.examples.paper(1), samples=300, seed=0)


def _by_gid(ax, gid):
    for line in ax.lines:
        if line.get_gid() == gid:
            return line
    raise AssertionError(f"no line with gid {gid!r}")


def test_no_pyplot_state_and_optional_import():
    import matplotlib
    import matplotlib.pyplot as plt

    backend = matplotlib.get_backend()
    before = plt.get_fignums()
    fig = plot.plot_basis()
    assert type(fig).__name__ == "Figure"
    assert type(fig.canvas).__name__ == "FigureCanvasAgg"
    # Our figures are not registered with pyplot and the backend is untouched.
    assert plt.get_fignums() == before
    assert matplotlib.get_backend() == backend
    # `import opah` must not pull in matplotlib or plotly (the plot extra is optional).
    code = "import sys, opah; print('matplotlib' in sys.modules, 'plotly' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split() == ["False", "False"]


def test_basis_lines_hold_the_basis():
    fig = plot.plot_basis()
    (ax,) = fig.axes
    for j, lam in enumerate(plot.PAPER_FIG1_SHAPES):
        t = _by_gid(ax, f"b0:{j}").get_xdata()
        want = opah.basis(t, lam)
        for i in range(4):
            y = _by_gid(ax, f"b{i}:{j}").get_ydata()
            np.testing.assert_array_equal(y, want[:, i])
            # Independently: paper Eq. 1 built as numpy polynomials (rounding only).
            np.testing.assert_allclose(y, ref_basis(t, lam)[:, i], rtol=0, atol=1e-14)
    # The three λ sets of Fig. 1's caption, in its line styles.
    assert plot.PAPER_FIG1_SHAPES == ((-1.5, 1.0, -0.8), (-1.0, -0.5, 1.5), (0.7, 1.5, 2.5))
    assert [_by_gid(ax, f"b0:{j}").get_linestyle() for j in range(3)] == ["-", "--", ":"]
    labels = ax.get_legend_handles_labels()[1]
    assert "$b_0$" in labels and "λ = (-1.5000, 1.0000, -0.8000)" in labels


def test_shape_effect_lines_are_the_curves():
    shapes = [(0, 0, 0), (0.5, -0.3, 1.2), (-1.0, 1.0, 0.0)]
    fig = plot.plot_shape_effect(P, shapes, n=51)
    (ax,) = fig.axes
    t = np.linspace(0, 1, 51)
    for k, lam in enumerate(shapes):
        xyz = np.array(_by_gid(ax, f"curve:{k}").get_data_3d()).T
        np.testing.assert_array_equal(xyz, opah.Curve(P, lam, domain="any").evaluate(t))
    # λ = 0 is the classical cubic Bézier: Bernstein polynomials written out here.
    b = np.stack([(1 - t) ** 3, 3 * t * (1 - t) ** 2, 3 * t**2 * (1 - t), t**3], axis=1)
    cbc = np.array(_by_gid(ax, "curve:0").get_data_3d()).T
    np.testing.assert_allclose(cbc, b @ P, rtol=0, atol=1e-13)  # coordinates ≤ 4: rounding
    # Planar input gives 2-D axes.
    fig2 = plot.plot_shape_effect(P[:, :2], shapes[:1], n=11)
    assert fig2.axes[0].name == "rectilinear"


def test_curvature_torsion_lines():
    shapes = [(0, 0, 0), (-1.5, 1.0, -0.8)]
    fig = plot.plot_curvature_torsion(P, shapes, n=101)
    ax_k, ax_t = fig.axes
    t = np.linspace(0, 1, 101)
    for k, lam in enumerate(shapes):
        c = opah.Curve(P, lam, domain="any")
        ref = ReferenceCurve(P, lam)
        yk = _by_gid(ax_k, f"curvature:{k}").get_ydata()
        yt = _by_gid(ax_t, f"torsion:{k}").get_ydata()
        np.testing.assert_array_equal(yk, c.curvature(t))
        np.testing.assert_array_equal(yt, c.torsion(t))
        # The reference's polynomial derivatives: agreement to rounding of Eqs. 3, 4.
        np.testing.assert_allclose(yk, ref.curvature(t), rtol=1e-10)
        np.testing.assert_allclose(yt, ref.torsion(t), rtol=1e-8, atol=1e-12)


def test_candidates_figure(result):
    fig = plot.plot_candidates(result, max_pairs=7, n=41)
    (ax,) = fig.axes
    t = np.linspace(0, 1, 41)
    polys = result.scenario.polygons()
    gids = [ln.get_gid() for ln in ax.lines]
    assert sum(g.startswith("cbc:") for g in gids if g) == len(polys)
    cand = np.flatnonzero(result.candidates["is_candidate"])[:7]
    assert sum(g.startswith("candidate") for g in gids if g) == 2 * len(cand)
    for i in cand:
        k = result.candidates["polygon"][i]
        xyz = np.array(_by_gid(ax, f"candidate*:{i}").get_data_3d()).T
        want = opah.Curve(polys[k], result.candidates["partner_shape"][i], domain="any")
        np.testing.assert_array_equal(xyz, want.evaluate(t))
    best = np.array(_by_gid(ax, "optimal").get_data_3d()).T
    np.testing.assert_array_equal(best, result.best.evaluate(t))
    other = np.array(_by_gid(ax, "partner").get_data_3d()).T
    np.testing.assert_array_equal(other, result.pair.other.evaluate(t))
    # The point obstacles are all drawn (one scatter).
    (pts,) = [c for c in ax.collections if c.get_gid() == "obstacles"]
    np.testing.assert_array_equal(np.array(pts._offsets3d).T, result.scenario.waypoints)
    k = result.pair.polygon
    best_name = result.curve_name(k, result.pair.best is result.pair.partner)
    assert any(best_name[2:] in lab for lab in ax.get_legend_handles_labels()[1])


def test_paths_and_lengths_of_the_paper_tables():
    for example, table in ((1, "II"), (2, "IV"), (3, "VI")):
        cmp_ = paper_figures.paper_comparison(example)
        assert cmp_["table"] == table
        fig = plot.plot_paths(cmp_["polygon"], cmp_["shapes"], labels=cmp_["labels"], n=31)
        t = np.linspace(0, 1, 31)
        assert len(fig.axes) == 3  # three views
        for ax in fig.axes:
            for j, lam in enumerate(cmp_["shapes"]):
                xyz = np.array(_by_gid(ax, f"path:{j}").get_data_3d()).T
                c = opah.Curve(cmp_["polygon"], lam, domain="any")
                np.testing.assert_array_equal(xyz, c.evaluate(t))
            # The CBC row (λ = 0) is black, as in the paper.
            assert _by_gid(ax, f"path:{len(cmp_['shapes']) - 1}").get_color() == "k"
        fig = plot.plot_lengths(
            cmp_["polygon"], cmp_["shapes"], labels=cmp_["labels"], reference=cmp_["lengths"]
        )
        (ax,) = fig.axes
        heights = np.array([b.get_height() for b in ax.patches])
        want = [opah.Curve(cmp_["polygon"], s, domain="any").length() for s in cmp_["shapes"]]
        np.testing.assert_array_equal(heights, want)
        # Independent: scipy quad on the reference polynomials, and the paper's 4-decimal
        # lengths (within 5e-5 of rounding plus the rounding of the printed λ, ≤ 2e-3 here).
        ref = [ReferenceCurve(cmp_["polygon"], s).length() for s in cmp_["shapes"]]
        np.testing.assert_allclose(heights, ref, rtol=1e-12)
        np.testing.assert_allclose(heights, cmp_["lengths"], atol=2e-3)
        assert ax.patches[-1].get_facecolor()[:3] == (0.0, 0.0, 0.0)
        # Bars encode magnitude: the axis starts at 0.
        assert ax.get_ylim()[0] == 0.0 and ax.get_ylim()[1] > heights.max()
    # Fig. 7's title counts its curves (not "several" over two and the CBC).
    fig = plot.plot_paths(cmp_["polygon"], [cmp_["shapes"][0], cmp_["shapes"][1], (0, 0, 0)], n=11)
    assert fig._suptitle.get_text() == "The path for 2 shape parameters λ and the CBC (black)"
    # Curve names in the tick labels are mathtext, never a raw "r_12".
    fig = plot.plot_lengths(
        cmp_["polygon"], cmp_["shapes"][:2], labels=["r_2 (optimal)", "r_12, x"]
    )
    ticks = [t.get_text() for t in fig.axes[0].get_xticklabels()]
    assert ticks == ["$r_{2}$ (optimal)", "$r_{12}$,\nx"]


def test_dendrogram(result):
    from scipy.cluster import hierarchy

    fig = plot.plot_dendrogram(result, truncate=12, cut=False)
    (ax,) = fig.axes
    z = result.linkage
    want = hierarchy.dendrogram(z, truncate_mode="lastp", p=12, no_plot=True)
    segs = [c for c in ax.collections if c.get_segments()]
    drawn = np.concatenate([np.array(c.get_segments()) for c in segs])
    # 11 merges of 12 leaves, each a U of 4 points; the top is the root's height.
    assert len(drawn) == len(want["dcoord"]) == 11
    assert np.max(drawn[:, :, 1]) == pytest.approx(z[:, 2].max(), rel=1e-12)
    np.testing.assert_allclose(
        np.sort(drawn[:, 1, 1]), np.sort(np.array(want["dcoord"])[:, 1]), rtol=1e-12
    )
    # With the cut: the dashed line separates the number of clusters the planner found.
    fig = plot.plot_dendrogram(result)
    (ax,) = fig.axes
    k = len(
        np.unique(
            np.concatenate([result.candidates["cluster"], result.candidates["partner_cluster"]])
        )
    )
    (cut,) = [ln for ln in ax.lines if ln.get_linestyle() == "--"]
    h = cut.get_ydata()[0]
    assert np.sum(z[:, 2] > h) == k - 1


def test_surface_figure_holds_delta():
    a = opah.Curve(P, (0.3, -0.4, 1.1))
    b = opah.Curve(P, (-0.8, 0.9, 0.2))
    s = RuledSurface(a, b)
    fig = plot.plot_surface(s, nv=5, nt=61, names=("r_4", "r_14"))
    ax3, ax2, ax_c = fig.axes
    # Panel (c): the same ruled surface, rulings stretched so the strip is readable.
    assert ax_c.k_stretch >= 1 and "stretched" in ax_c.get_title()
    t = np.linspace(0, 1, 61)
    y = _by_gid(ax2, "delta").get_ydata()
    np.testing.assert_array_equal(y, s.developability(t))
    # Independently, Eq. 14 as a determinant of the reference's derivatives.
    ra, rb = ReferenceCurve(P, a.shape), ReferenceCurve(P, b.shape)
    m = np.stack(
        [
            ra.derivative(t, 1),
            rb.derivative(t, 0) - ra.derivative(t, 0),
            rb.derivative(t, 1) - ra.derivative(t, 1),
        ],
        axis=1,
    )
    np.testing.assert_allclose(y, np.linalg.det(m), rtol=0, atol=1e-12 * s.developability_bound)
    np.testing.assert_array_equal(np.array(_by_gid(ax3, "curve_a").get_data_3d()).T, a(t))
    np.testing.assert_array_equal(np.array(_by_gid(ax3, "curve_b").get_data_3d()).T, b(t))
    assert "not developable" in ax2.get_title()
    # A one-parameter partner is developable and the figure says so.
    dev = RuledSurface(a, opah.developable_partner(a, 2, 1.5))
    fig = plot.plot_surface(dev, nv=3, nt=21)
    assert fig.axes[1].get_title().endswith(": developable")
    with pytest.raises(opah.OpahError, match="surface"):
        plot.plot_surface(a)


def _trapezoid(n_joints=7, m=121, duration=2.0, seed=0):
    """Trapezoidal velocity profiles (accelerate, cruise, decelerate) per joint."""
    rng = np.random.default_rng(seed)
    t = np.linspace(0, duration, m)
    ta = duration / 4
    dist = rng.uniform(-1.0, 1.0, n_joints)
    vmax = dist / (duration - ta)
    qd = np.where(
        t[:, None] < ta,
        vmax * t[:, None] / ta,
        np.where(t[:, None] > duration - ta, vmax * (duration - t[:, None]) / ta, vmax),
    )
    qdd = np.where(
        t[:, None] < ta, vmax / ta, np.where(t[:, None] > duration - ta, -vmax / ta, 0 * vmax)
    )
    q = np.concatenate(
        [np.zeros((1, n_joints)), np.cumsum((qd[1:] + qd[:-1]) / 2 * np.diff(t)[:, None], axis=0)]
    )
    return types.SimpleNamespace(t=t, q=q, qd=qd, qdd=qdd)


def test_joint_profiles():
    a, b = _trapezoid(seed=1), _trapezoid(seed=2, m=90, duration=2.5)
    fig = plot.plot_joint_profiles(a, b, names=("r_4", "r_14"))
    axes = fig.axes
    assert len(axes) == 3
    for r, key in enumerate(("q", "qd", "qdd")):
        for j in range(7):
            la = _by_gid(axes[r], f"trajectory:{j}")
            lb = _by_gid(axes[r], f"partner:{j}")
            np.testing.assert_array_equal(la.get_xdata(), a.t)
            np.testing.assert_array_equal(la.get_ydata(), getattr(a, key)[:, j])
            np.testing.assert_array_equal(lb.get_ydata(), getattr(b, key)[:, j])
            assert la.get_linestyle() == "-" and lb.get_linestyle() == "--"
    assert "$r_{14}$" in axes[0].get_legend_handles_labels()[1]
    assert "(rad/s)" in axes[1].get_ylabel()
    # One trajectory alone is fine; a malformed one is an error naming the argument.
    assert len(plot.plot_joint_profiles(a).axes[0].lines) == 7 + 1
    bad = types.SimpleNamespace(t=a.t, q=a.q, qd=a.qd[:-1], qdd=a.qdd)
    with pytest.raises(opah.ArrayShapeError, match=r"partner\.qd"):
        plot.plot_joint_profiles(a, bad)
    with pytest.raises(opah.OpahError, match=r"trajectory.*qdd"):
        plot.plot_joint_profiles(types.SimpleNamespace(t=a.t, q=a.q, qd=a.qd))


def test_bad_arguments_name_themselves():
    with pytest.raises(opah.ArrayShapeError, match="shapes"):
        plot.plot_basis([[1.0, 2.0]])
    with pytest.raises(opah.OpahError, match="n:"):
        plot.plot_basis(n=1)
    with pytest.raises(opah.OpahError, match="labels"):
        plot.plot_paths(P, [(0, 0, 0)], labels=["a", "b"])
    with pytest.raises(opah.OpahError, match="result"):
        plot.plot_candidates(object())
    with pytest.raises(opah.OpahError, match="fmt"):
        paper_figures.figures_main(1, "unused", "jpg")


def test_figures_main_writes_every_figure(result, tmp_path):
    traj = (_trapezoid(seed=3), _trapezoid(seed=4))
    paths = paper_figures.figures_main(
        1, tmp_path / "figs", "svg", result=result, trajectories=traj
    )
    names = [p.name for p in paths]
    for stem in (
        "fig01_basis",
        "fig02_shape_effect",
        "fig03_curvature_torsion",
        "fig04_candidates",
        "fig06_joint_profiles",
        "fig07_paths_paper",
        "fig08_lengths_paper",
        "fig07_paths_plan",
        "fig08_lengths_plan",
        "dendrogram",
        "fig15_surface_paper",
        "fig16_developable_paper",
        "fig15_surface_plan",
    ):
        assert f"{stem}.svg" in names
    for p in paths:
        assert p.exists() and p.stat().st_size > 1000
        assert p.read_text(encoding="utf-8").lstrip().startswith("<?xml")


def test_figures_main_for_an_infeasible_plan(tmp_path):
    bad = opah.plan(opah.examples.paper(1, margin=50.0), samples=20)
    assert bad.status == "infeasible"
    paths = paper_figures.figures_main(1, tmp_path, "png", result=bad, dpi=30)
    names = {p.stem for p in paths}
    # The paper's own figures are drawn; those of the (missing) chosen pair are not.
    assert {"fig01_basis", "fig07_paths_paper", "fig15_surface_paper"} <= names
    assert not any(n.endswith("_plan") or n == "dendrogram" for n in names)
    assert all(p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for p in paths)


# --- layout: what was seen overlapping in the rendered PNGs ----------------------------------


def _extent(fig, artist):
    return artist.get_window_extent(fig.canvas.get_renderer())


def _overlap(a, b) -> bool:
    return a.x0 < b.x1 and b.x0 < a.x1 and a.y0 < b.y1 and b.y0 < a.y1


def test_tiny_delta_has_no_offset_text_under_the_title():
    """A developable surface's Δ(t) is ~1e-17: its axis carries the power of ten in its label,
    not in matplotlib's offset text, which printed over panel (b)'s two-line title."""
    a = opah.Curve(P, (0.3, -0.4, 1.1))
    fig = plot.plot_surface(RuledSurface(a, opah.developable_partner(a, 2, 1.5)), nv=3, nt=21)
    ax2 = fig.axes[1]
    fig.canvas.draw()
    assert ax2.yaxis.get_offset_text().get_text() == ""
    e = int(ax2.get_ylabel().split("10^{")[1].split("}")[0])
    lo, hi = ax2.get_ylim()
    assert 10.0**e <= max(abs(lo), abs(hi)) < 10.0 ** (e + 1)
    # The tick labels are the ticks divided by 10^e.
    ticks = ax2.get_yticks()
    labels = [t.get_text().replace("−", "-") for t in ax2.get_yticklabels()]
    np.testing.assert_allclose([float(s) for s in labels], ticks / 10.0**e, rtol=1e-6, atol=0)
    # A Δ(t) of ordinary size keeps the plain label.
    fig = plot.plot_surface(RuledSurface(a, opah.Curve(P, (-0.8, 0.9, 0.2))), nv=3, nt=21)
    assert fig.axes[1].get_ylabel() == "developability degree Δ(t)"


def _pixels(fig) -> np.ndarray:
    fig.canvas.draw()
    return np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()


def test_control_point_labels_clear_the_tick_labels():
    """Fig. 2 on every polygon of Example 1: no pixel of a P_i label is also a pixel of a
    tick label (each found as what changes when only it is hidden; 3-D text has no reliable
    window extent)."""
    from matplotlib.ticker import NullFormatter

    for poly in opah.examples.paper(1).polygons():
        fig = plot.plot_shape_effect(poly)
        ax = fig.axes[0]
        _pixels(fig)
        fig.set_layout_engine("none")  # laid out once: hiding text must not move the rest
        full = _pixels(fig)
        labels = [t for t in ax.texts if t.get_text().strip().startswith("$P_")]
        assert len(labels) == 4
        for t in labels:
            t.set_visible(False)
        of_labels = np.any(_pixels(fig) != full, axis=-1)
        for t in labels:
            t.set_visible(True)
        for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
            axis.set_major_formatter(NullFormatter())
        of_ticks = np.any(_pixels(fig) != full, axis=-1)
        assert of_labels.sum() > 100 and of_ticks.sum() > 100  # both were found
        assert not np.any(of_labels & of_ticks)


def test_joint_legend_is_outside_the_plot():
    a, b = _trapezoid(seed=1), _trapezoid(seed=2)
    fig = plot.plot_joint_profiles(a, b, names=("r_4", "r_14"))
    fig.canvas.draw()
    ax = fig.axes[0]
    leg = _extent(fig, ax.get_legend())
    assert leg.y0 >= _extent(fig, ax.patch).y1 - 0.5  # above the axes, covering no line
    assert not _overlap(leg, _extent(fig, fig._suptitle))


def test_paper_surface_names_say_which_curve_is_changed():
    """Figs. 16, 18, 20: the developable pair keeps one curve of Figs. 15/17/19 and changes
    one λ of it (§5); the unchanged curve has its name and λ, the changed one is primed and
    differs from it in exactly one λ — it is not the partner of the ruled pair."""
    for ex, spec in paper_figures.PAPER_SURFACES.items():
        ruled = dict(zip(spec["curves"], spec["ruled"], strict=True))
        names, lams = spec["developable_curves"], spec["developable"]
        kept = [n for n in names if n in ruled]
        (primed,) = [k for k, n in enumerate(names) if n not in ruled]
        assert len(kept) == 1, ex
        k_kept = names.index(kept[0])
        assert lams[k_kept] == ruled[kept[0]], ex
        base = names[primed].split("′")[0]
        assert base in ruled, ex
        changed = [i for i in range(3) if lams[primed][i] != ruled[base][i]]
        assert len(changed) == 1 and f"λ{changed[0] + 1} changed" in names[primed], ex
        other = next(n for n in ruled if n != base)
        assert lams[primed][changed[0]] == ruled[other][changed[0]], ex  # the partner's λ
