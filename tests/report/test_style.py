"""The names and colours that the figures and the report share (opah.style)."""

from __future__ import annotations

import pytest

from opah.style import PALETTE, html_name, split_curve_name, tex_name


def test_curve_names_in_mathtext_and_html():
    assert split_curve_name("r_14 (optimal)") == ("14", " (optimal)")
    assert split_curve_name("CBC") is None and split_curve_name("r_x") is None
    assert tex_name("r_14") == "$r_{14}$"
    assert tex_name("r_3 (optimal)") == "$r_{3}$ (optimal)"
    assert tex_name("CBC r_3") == "CBC r_3"
    assert html_name("r_14") == "r<sub>14</sub>"
    assert html_name("r_2 <pair> & more") == "r<sub>2</sub> &lt;pair&gt; &amp; more"
    assert html_name("<b>") == "&lt;b&gt;"


def test_palette_is_matplotlibs_default_cycle():
    mpl = pytest.importorskip("matplotlib")
    from matplotlib.colors import to_hex

    colors = mpl.rcParamsDefault["axes.prop_cycle"].by_key()["color"]
    assert list(PALETTE) == [to_hex(c) for c in colors]
