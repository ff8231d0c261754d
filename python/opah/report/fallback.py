"""The report's 3-D scene for browsers without WebGL: a static image in the page itself.

plotly draws 3-D scenes with WebGL only; a browser without it (no GPU and no software
rasteriser, WebGL switched off, a remote desktop) would show an empty box. The page holds a
matplotlib rendering of the same scene (:func:`opah.plot.plot_candidates`, seen from the
plotly camera's direction) as a PNG data URI, shown instead when WebGL is missing — so the
page still fetches nothing.
"""

from __future__ import annotations

import base64
import html
import io
import json

import numpy as np

__all__ = ["fallback_png", "scene_html", "view_angles"]


def view_angles(eye: dict) -> tuple[float, float]:
    """matplotlib's (elev, azim) in degrees for a plotly camera eye {"x", "y", "z"}.

    >>> view_angles({"x": 1.0, "y": 1.0, "z": 0.0})
    (0.0, 45.0)
    """
    x, y, z = (float(eye[k]) for k in "xyz")
    return (
        float(np.degrees(np.arctan2(z, np.hypot(x, y)))),
        float(np.degrees(np.arctan2(y, x))),
    )


def fallback_png(result, eye: dict, *, dpi: int = 100) -> bytes | None:
    """The scene as PNG bytes (matplotlib), or None when matplotlib is not installed.

    Args:
        result: an :class:`opah.PlanResult`.
        eye: the plotly camera eye of the interactive scene (the image is seen from there).
        dpi: resolution; the figure is 8 × 6.4 in.
    """
    try:
        import matplotlib  # noqa: F401
    except ImportError:  # pragma: no cover - matplotlib is in the same "plot" extra
        return None
    from ..plot import plot_candidates

    elev, azim = view_angles(eye)
    fig = plot_candidates(result, max_pairs=20, elev=elev, azim=azim)
    buf = io.BytesIO()
    # No date or software tag: the same plan gives the same page, byte for byte.
    fig.savefig(buf, format="png", dpi=dpi, metadata={"Software": None})
    return buf.getvalue()


# The scene is drawn only when the browser gives a WebGL context; otherwise the image stays.
_SCRIPT = """<script type='text/javascript'>(function () {
  var c = document.createElement('canvas'), gl = null;
  try { gl = c.getContext('webgl') || c.getContext('experimental-webgl'); } catch (e) {}
  var fig = %s;
  if (gl) {
    document.getElementById(%s).hidden = true;
    document.getElementById(%s).hidden = false;
    Plotly.newPlot(%s, fig.data, fig.layout, %s);
  }
})();</script>"""


def scene_html(fig, png: bytes | None, div_id: str, config: dict) -> str:
    """The scene's HTML: the plotly div, the fallback image and the script choosing one.

    The image shows and the div is hidden until the script finds a WebGL context; then the
    interactive plot replaces the image. So without WebGL, or without JavaScript, the image
    stays.
    """
    import plotly.io as pio

    fallback_id = f"{div_id}-fallback"
    height = fig.layout.height or 700
    if png is None:
        fallback = (
            f"<p id='{fallback_id}' class='bad'>This browser has no WebGL, so the 3-D scene "
            "cannot be drawn (install matplotlib to embed a static image).</p>"
        )
    else:
        data = base64.b64encode(png).decode("ascii")
        fallback = (
            f"<figure id='{fallback_id}' style='margin:0'><img alt='the 3-D scene (static "
            f"image)' style='max-width:100%' src='data:image/png;base64,{data}'>"
            "<figcaption class='note'>A static image of the scene: this browser has no "
            "WebGL, which the interactive 3-D plot needs.</figcaption></figure>"
        )
    return "\n".join(
        [
            f"<div id='{html.escape(div_id)}' class='plotly-graph-div' hidden "
            f"style='height:{int(height)}px; width:100%;'></div>",
            fallback,
            _SCRIPT
            % (
                # "</" escaped: a name in the figure cannot end the script element.
                pio.to_json(fig, validate=False).replace("</", "<\\/"),
                json.dumps(fallback_id),
                json.dumps(div_id),
                json.dumps(div_id),
                json.dumps(config),
            ),
        ]
    )
