"""opah.report: the offline HTML page, by data and in a real browser (headless Chromium).

The browser test drives Chromium over the DevTools protocol on a pipe
(``--remote-debugging-pipe``: commands on fd 3, replies on fd 4, NUL-separated JSON), so it
needs nothing beyond the standard library. It loads the report from a file:// URL and checks
that (1) no console error or uncaught exception occurs, (2) nothing but the file itself is
requested, (3) the 3-D plot is drawn: a screenshot of its region has many colours and the
optimal path's red. The harness itself is checked on pages that must fail. Skipped when no
Chromium binary is found (set OPAH_CHROMIUM to a binary to choose one).
"""

from __future__ import annotations

import base64
import io
import json
import os
import re
import select
import shutil
import subprocess
import tempfile
import time
import types
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("plotly")

import opah
from opah import report
from opah.curve.reference import ReferenceCurve

# WebGL without a GPU: SwiftShader through ANGLE (the automatic fallback is deprecated and
# warns; --enable-unsafe-swiftshader opts in explicitly). No sandbox: CI runs as root.
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-extensions",
    "--disable-background-networking",
    "--mute-audio",
)
# No WebGL at all: no GPU, and no software rasteriser to fall back to (--disable-gpu alone
# still gives WebGL through SwiftShader).
CHROMIUM_FLAGS_NO_WEBGL = (
    *(f for f in CHROMIUM_FLAGS if "swiftshader" not in f),
    "--disable-software-rasterizer",
)


@pytest.fixture(scope="module")
def result():
    return opah.plan(opah.examples.paper(1), samples=300, seed=0)


def _trapezoid(seed, m=80, duration=2.0, n_joints=7):
    rng = np.random.default_rng(seed)
    t = np.linspace(0.0, duration, m)
    ta = duration / 4
    vmax = rng.uniform(-1.0, 1.0, n_joints) / (duration - ta)
    tt = t[:, None]
    qd = np.where(
        tt < ta, vmax * tt / ta, np.where(tt > duration - ta, vmax * (duration - tt) / ta, vmax)
    )
    qdd = np.where(tt < ta, vmax / ta, np.where(tt > duration - ta, -vmax / ta, 0.0 * vmax))
    q = np.vstack([np.zeros(n_joints), np.cumsum((qd[1:] + qd[:-1]) / 2 * np.diff(t)[:, None], 0)])
    return types.SimpleNamespace(t=t, q=q, qd=qd, qdd=qdd)


# --- content, by data ----------------------------------------------------------------------


def _trace(fig, name):
    (tr,) = [t for t in fig.data if t.name == name]
    return tr


def test_scene_figure_holds_the_plan(result):
    fig = report.scene_figure(result, n=51, surface_grid=(5, 31), developable=False)
    t = np.linspace(0, 1, 51)
    pr = result.pair
    bp = pr.best is pr.partner
    name = result.curve_name(pr.polygon, bp)[2:]
    other = result.curve_name(pr.polygon, not bp)[2:]
    best = _trace(fig, f"optimal r<sub>{name}</sub>")
    np.testing.assert_array_equal(np.column_stack([best.x, best.y, best.z]), pr.best.evaluate(t))
    part = _trace(fig, f"partner r<sub>{other}</sub>")
    np.testing.assert_array_equal(np.column_stack([part.x, part.y, part.z]), pr.other.evaluate(t))
    # One faint CBC per polygon, each the λ = 0 curve (checked with the reference).
    cbc = [tr for tr in fig.data if tr.legendgroup == "cbc"]
    polys = result.scenario.polygons()
    assert len(cbc) == len(polys)
    for tr, p in zip(cbc, polys, strict=True):
        want = ReferenceCurve(p, (0, 0, 0)).derivative(t, 0)
        np.testing.assert_allclose(np.column_stack([tr.x, tr.y, tr.z]), want, atol=1e-12)
    surf = _trace(fig, "ruled surface")
    v, f = result.surface().to_mesh(5, 31)
    np.testing.assert_array_equal(np.column_stack([surf.x, surf.y, surf.z]), v)
    np.testing.assert_array_equal(np.column_stack([surf.i, surf.j, surf.k]), f)
    obst = _trace(fig, "obstacles")
    np.testing.assert_array_equal(
        np.column_stack([obst.x, obst.y, obst.z]), result.scenario.waypoints
    )


def test_solid_obstacles_are_meshes():
    from opah.scene import Box, Capsule, ConvexHull, Point, Sphere

    sc = opah.Scenario(
        start=[0, 0, 0],
        goal=[10, 0, 0],
        obstacles=[
            Point([3, 4, 0]),
            Point([7, 4, 0]),
            Sphere([5, -3, 0], 1.0),
            Box([5, 0, 4], [1, 1, 1]),
            Capsule([2, -5, 0], [8, -5, 0], 0.5),
            ConvexHull([[5, 5, 5], [6, 5, 5], [5, 6, 5], [5, 5, 6]]),
        ],
        margin=0.1,
    )
    res = opah.plan(sc, samples=50)
    fig = report.scene_figure(res, n=11, surface_grid=(3, 11), developable=False)
    meshes = [tr for tr in fig.data if tr.name.startswith("obstacle ")]
    assert [m.name for m in meshes] == [
        "obstacle 2 (sphere)",
        "obstacle 3 (box)",
        "obstacle 4 (capsule)",
        "obstacle 5 (hull)",
    ]
    sphere = np.column_stack([meshes[0].x, meshes[0].y, meshes[0].z])
    np.testing.assert_allclose(np.linalg.norm(sphere - [5, -3, 0], axis=1), 1.0, atol=1e-12)
    box = np.column_stack([meshes[1].x, meshes[1].y, meshes[1].z])
    np.testing.assert_allclose(np.abs(box - [5, 0, 4]), 1.0, atol=1e-12)
    cap = np.column_stack([meshes[2].x, meshes[2].y, meshes[2].z])
    # Every capsule vertex is at distance 0.5 from the segment (2..8, -5, 0).
    s = np.clip(cap[:, 0], 2, 8)
    d = np.linalg.norm(cap - np.column_stack([s, np.full(len(s), -5.0), np.zeros(len(s))]), axis=1)
    np.testing.assert_allclose(d, 0.5, atol=1e-12)


def _script_srcs(text):
    return re.findall(r"<script\b[^>]*\bsrc\s*=", text, flags=re.I)


def test_report_is_self_contained_and_holds_the_tables(result, tmp_path):
    traj = (_trapezoid(1), _trapezoid(2))
    path = report.write_report(result, tmp_path / "report.html", trajectories=traj)
    text = path.read_text(encoding="utf-8")
    assert text.startswith("<!DOCTYPE html>")
    # Offline: no <script src=...> (local or remote), no remote stylesheet, image or font.
    assert _script_srcs(text) == []
    assert not re.search(
        r"<(link|img|iframe|source|embed)\b[^>]*(src|href)\s*=\s*['\"]?https?:", text, re.I
    )
    assert not re.search(r"@import|url\(\s*['\"]?https?:", text[: text.index("<script")])
    # plotly.js itself is inlined (once).
    assert text.count("plotly.js v") >= 1 and len(text) > 1_000_000
    assert text.count("Plotly.newPlot") == 4  # scene, Δ(t), dendrogram, joints
    # The CBC comparison: optimal, its pair and the CBC with their lengths.
    pr = result.pair
    k = pr.polygon
    cbc_len = ReferenceCurve(result.scenario.polygons()[k], (0, 0, 0)).length()
    table = text[text.index("<table id='comparison'>") :]
    table = table[: table.index("</table>")]
    for length in (pr.best.length(), pr.other.length(), cbc_len):
        assert f"<td>{length:.4f}</td>" in table
    assert table.count("<tr") == 4  # header + 3 rows
    # The best-pairs table: the first candidate row is the chosen pair.
    pairs = text[text.index("<table id='pairs'>") :]
    pairs = pairs[: pairs.index("</table>")]
    assert f"<td>{pr.op_sum:.4f}</td>" in pairs.split("</tr>")[1]
    assert "class='chosen'" in pairs.split("</tr>")[1]
    # The joint profiles: 2 trajectories × 7 joints × 3 rows.
    fig = report.profiles_figure(traj, ("r_15", "r_5"))
    assert len(fig.data) == 42
    np.testing.assert_array_equal(fig.data[7 + 3].y, traj[0].qd[:, 3])
    # Each joint's three traces (q, q̇, q̈ rows) share its legend name.
    q, qd, qdd = [tr for tr in fig.data if tr.name == "r_5 joint 2"]
    for tr, key in ((q, "q"), (qd, "qd"), (qdd, "qdd")):
        np.testing.assert_array_equal(tr.y, getattr(traj[1], key)[:, 1])
        np.testing.assert_array_equal(tr.x, traj[1].t)
        assert tr.line.dash == "dash"


@pytest.fixture(scope="module")
def motion(result):
    """The optimal path's real Gen3 motions (trapezoidal, time-optimal) and its arm clearance."""
    from opah.robot import arm_clearance, gen3

    trap = result.joint_trajectory(n_points=40)
    fast = result.joint_trajectory(time_law="time_optimal", n_points=40)
    arm = arm_clearance(gen3(), trap[0], result.scenario.obstacles, trap[0].info["placement"])
    return trap, fast, arm


def test_report_new_sections(result, motion, tmp_path):
    from scipy.cluster import hierarchy

    trap, fast, arm = motion
    path = report.write_report(
        result, tmp_path / "r.html", trajectories=trap, time_optimal=fast, arm=arm
    )
    text = path.read_text(encoding="utf-8")
    assert text.count("Plotly.newPlot") == 5
    # Joint-profile captions: time law, placement, durations and limits, from the motions.
    joints = text[text.index("<h2>Joint profiles</h2>") : text.index("<h2>Time-optimal")]
    assert "trapveltraj" in joints and "acceleration time 0.333 of each segment" in joints
    assert html_escape(repr(trap[0].info["placement"])) in joints
    assert f"{trap[0].duration:.3f} s" in joints and f"{trap[1].duration:.3f} s" in joints
    assert "|q̈| ≤ (4.94, 4.94, 4.94, 4.94, 9.5, 9.5, 9.5) rad/s²" in joints and "1.396" in joints
    fastsec = text[text.index("<h2>Time-optimal") : text.index("<h2>Whole-arm")]
    assert "TOPP-RA" in fastsec and f"{fast[0].duration:.3f} s" in fastsec
    # The arm table: one row per Gen3 link, the numbers of the ArmClearance.
    table = text[text.index("<h2>Whole-arm") :]
    table = table[: table.index("</table>")]
    assert table.count("<tr") == 1 + len(arm.links)
    for lc in arm.links:
        assert f"<td class='l'>{lc.link}</td><td>{lc.distance * 1e3:.2f}</td>" in table
    # The arm's verdict is at the top, beside the plan's status (red when a link collides).
    top = text[: text.index("<h2>Scene</h2>")]
    assert html_escape(arm.reason()) in top
    assert ("<p class='bad'>Whole arm:" in top) == (arm.collides or arm.ok is False)
    # The dendrogram: scipy's U-shapes of the plan's linkage.
    fig = report.dendrogram_figure(result)
    merges = [tr for tr in fig.data if tr.name == "merge"]
    k = len(
        np.unique(
            np.concatenate([result.candidates["cluster"], result.candidates["partner_cluster"]])
        )
    )
    d = hierarchy.dendrogram(result.linkage, truncate_mode="lastp", p=k, no_plot=True)
    assert len(merges) == len(d["dcoord"])
    np.testing.assert_array_equal(merges[0].y, d["dcoord"][0])
    (cut,) = [tr for tr in fig.data if tr.name.startswith("cut")]
    assert np.sum(result.linkage[:, 2] > cut.y[0]) == k - 1


def html_escape(text):
    import html

    return html.escape(text)


def test_report_from_json_and_infeasible(result, tmp_path):
    src = tmp_path / "result.json"
    result.to_json(src)
    # The report takes a PlanResult; the file is read once, by the caller (the CLI).
    p = report.write_report(opah.PlanResult.from_json(src), tmp_path / "a.html")
    assert "Plotly.newPlot" in p.read_text(encoding="utf-8")
    with pytest.raises(
        opah.OpahError, match=r"result: expected an opah\.PlanResult, got PosixPath"
    ):
        report.write_report(src, tmp_path / "b.html")
    d = report.surface_figure(result, nt=21)
    np.testing.assert_array_equal(
        d.data[0].y, result.surface().developability(np.linspace(0, 1, 21))
    )
    bad = opah.plan(opah.examples.paper(1, margin=50.0), samples=20)
    assert bad.status == "infeasible"
    text = report.write_report(bad, tmp_path / "bad.html").read_text(encoding="utf-8")
    assert "infeasible" in text and "id='comparison'" not in text
    with pytest.raises(opah.OpahError, match="result"):
        report.write_report(42, tmp_path / "x.html")


# --- in a real browser -----------------------------------------------------------------------


def _chromium() -> str | None:
    for cand in (os.environ.get("OPAH_CHROMIUM"), "chromium", "chromium-browser", "google-chrome"):
        if cand and (path := shutil.which(cand)):
            return path
    return None


class _Browser:
    """Headless Chromium driven over the DevTools protocol on a pipe (fds 3 and 4)."""

    def __init__(self, binary: str, width=1280, height=1000, flags=CHROMIUM_FLAGS):
        to_child_r, self._w = os.pipe()
        self._r, from_child_w = os.pipe()

        def wire():  # in the child, before exec: the protocol fds must be 3 and 4
            os.dup2(to_child_r, 3)
            os.dup2(from_child_w, 4)

        self._profile = tempfile.mkdtemp(prefix="opah-chromium-")
        self.stderr = tempfile.TemporaryFile()
        self.proc = subprocess.Popen(
            [
                binary,
                *flags,
                "--remote-debugging-pipe",
                f"--user-data-dir={self._profile}",
                f"--window-size={width},{height}",
                "about:blank",
            ],
            preexec_fn=wire,
            pass_fds=(3, 4),
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=self.stderr,
        )
        os.close(to_child_r)
        os.close(from_child_w)
        self._buf, self._id, self.events = b"", 0, []
        target = self.send("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.session = self.send("Target.attachToTarget", {"targetId": target, "flatten": True})[
            "sessionId"
        ]
        for method in ("Runtime.enable", "Log.enable", "Page.enable", "Network.enable"):
            self.send(method, session=True)
        self.send(
            "Emulation.setDeviceMetricsOverride",
            {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False},
            session=True,
        )

    def _message(self, deadline):
        while b"\0" not in self._buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("no reply from Chromium")
            if select.select([self._r], [], [], left)[0]:
                chunk = os.read(self._r, 1 << 20)
                if not chunk:
                    self.stderr.seek(0)
                    raise RuntimeError(
                        "Chromium exited: " + self.stderr.read()[-2000:].decode(errors="replace")
                    )
                self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def send(self, method, params=None, session=False, timeout=60):
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = self.session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while True:
            reply = self._message(deadline)
            if reply.get("id") == self._id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)

    def wait_for(self, event, timeout=60):
        deadline = time.monotonic() + timeout
        while not any(e.get("method") == event for e in self.events):
            self.events.append(self._message(deadline))

    def evaluate(self, expression, timeout=60):
        r = self.send(
            "Runtime.evaluate",
            {"expression": expression, "awaitPromise": True, "returnByValue": True},
            session=True,
            timeout=timeout,
        )
        if "exceptionDetails" in r:
            raise RuntimeError(f"page script failed: {r['exceptionDetails']}")
        return r["result"].get("value")

    def load(self, path: Path):
        self.events.clear()
        self.send("Page.navigate", {"url": path.resolve().as_uri()}, session=True)
        self.wait_for("Page.loadEventFired")

    def errors(self) -> list[str]:
        out = []
        for e in self.events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.exceptionThrown":
                d = p["exceptionDetails"]
                out.append(
                    "exception: " + d.get("exception", {}).get("description", d.get("text", ""))
                )
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                out.append(
                    "console.error: "
                    + " ".join(str(a.get("value", a.get("description"))) for a in p["args"])
                )
            elif m == "Log.entryAdded" and p["entry"]["level"] == "error":
                out.append("log error: " + p["entry"]["text"])
        return out

    def requests(self) -> list[str]:
        """The URLs requested, but for data: URIs (decoded from the page itself)."""
        return [
            e["params"]["request"]["url"]
            for e in self.events
            if e.get("method") == "Network.requestWillBeSent"
            and not e["params"]["request"]["url"].startswith("data:")
        ]

    def screenshot(self, selector: str) -> np.ndarray:
        """(h, w, 3) uint8 pixels of the element's box, in page coordinates."""
        rect = self.evaluate(
            f"(() => {{ const r = document.querySelector({json.dumps(selector)})"
            ".getBoundingClientRect();"
            " return [r.x + scrollX, r.y + scrollY, r.width, r.height]; })()"
        )
        x, y, w, h = rect
        clip = {"x": x, "y": y, "width": w, "height": h, "scale": 1}
        shot = self.send(
            "Page.captureScreenshot",
            {"format": "png", "clip": clip, "captureBeyondViewport": True},
            session=True,
        )
        from PIL import Image

        img = Image.open(io.BytesIO(base64.b64decode(shot["data"]))).convert("RGB")
        return np.asarray(img)

    def close(self):
        try:
            self.send("Browser.close", timeout=10)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()  # only the process this test started
            self.proc.wait()
        os.close(self._w)
        os.close(self._r)
        self.stderr.close()
        shutil.rmtree(self._profile, ignore_errors=True)


def _start_browser(flags):
    binary = _chromium()
    if binary is None:
        pytest.skip("no Chromium binary found (install Debian's chromium or set OPAH_CHROMIUM)")
    pytest.importorskip("PIL", reason="Pillow decodes the screenshots")
    return _Browser(binary, width=1400, flags=flags)  # where a clipped axis title was seen


@pytest.fixture(scope="module")
def browser():
    b = _start_browser(CHROMIUM_FLAGS)
    yield b
    b.close()


@pytest.fixture(scope="module")
def browser_without_webgl():
    b = _start_browser(CHROMIUM_FLAGS_NO_WEBGL)
    yield b
    b.close()


_HAS_WEBGL = (
    "(() => { const c = document.createElement('canvas');"
    " return !!(c.getContext('webgl') || c.getContext('experimental-webgl')"
    " || c.getContext('webgl2')); })()"
)


_WAIT_FOR_PLOT = """new Promise((resolve, reject) => {
  const t0 = Date.now();
  (function poll() {
    const gd = document.getElementById(%s);
    const ready = gd && gd._fullLayout && gd.querySelector('canvas');
    if (ready) requestAnimationFrame(() => requestAnimationFrame(() => setTimeout(() => resolve(true), 300)));
    else if (Date.now() - t0 > 30000) resolve(false);
    else setTimeout(poll, 100);
  })();
})"""


def _colours(pixels: np.ndarray) -> int:
    return len(np.unique(pixels.reshape(-1, 3), axis=0))


def test_report_in_chromium(result, motion, tmp_path, browser):
    trap, fast, arm = motion
    path = report.write_report(
        result, tmp_path / "report.html", trajectories=trap, time_optimal=fast, arm=arm
    )
    browser.load(path)
    assert browser.evaluate(_WAIT_FOR_PLOT % json.dumps("scene3d")), "the 3-D plot never appeared"
    assert browser.evaluate("typeof Plotly") == "object"
    n_plots = browser.evaluate("document.querySelectorAll('.js-plotly-plot').length")
    assert n_plots == 5
    # The 2-D plots (SVG) have their lines: Δ(t) (2 traces), the joints of both time laws
    # (2 paths × 7 joints × 3 rows) and the dendrogram (its merges and the cut).
    ids = ["developability", "joints", "joints_time_optimal", "dendrogram"]
    n_lines = browser.evaluate(
        json.dumps(ids) + ".map(id => document.getElementById(id)"
        ".querySelectorAll('.scatterlayer .trace').length)"
    )
    n_dendro = len(report.dendrogram_figure(result).data)
    assert n_lines == [2, 42, 42, n_dendro]
    # The arm-clearance table is on the page, one row per link.
    rows = browser.evaluate(
        "Array.from(document.querySelectorAll('h2')).find(h => h.textContent === "
        "'Whole-arm clearance').nextElementSibling.nextElementSibling.querySelectorAll('tr')"
        ".length"
    )
    assert rows == 1 + len(arm.links)
    # At 1400 px no y-axis title is cut off at the figure's left edge or runs into its tick
    # labels: (title left − figure left, first tick label left − title right) both ≥ 0.
    gaps = browser.evaluate(
        "Array.from(document.querySelectorAll('.js-plotly-plot')).flatMap(gd => {"
        "  const t = gd.querySelector('.g-ytitle text'); if (!t) return [];"
        "  const r = t.getBoundingClientRect(), g = gd.getBoundingClientRect();"
        "  const ticks = Array.from(gd.querySelectorAll('.yaxislayer-above .ytick text'))"
        "    .map(e => e.getBoundingClientRect().left);"
        "  return [[r.left - g.left, Math.min(...ticks) - r.right]]; })"
    )
    assert len(gaps) == 2 and all(a >= 0 and b >= 0 for a, b in gaps), gaps
    assert browser.errors() == []
    # Nothing fetched: the only request is the page itself.
    assert browser.requests() == [path.resolve().as_uri()]
    assert browser.evaluate(_HAS_WEBGL) is True
    assert browser.evaluate("document.getElementById('scene3d-fallback').hidden") is True
    px = browser.screenshot("#scene3d")
    assert px.shape[0] >= 600 and px.shape[1] >= 800
    # Nothing of the scene is cut at the figure's left or bottom edge (the axis titles and
    # tick labels once were): those borders are the page's white.
    assert np.all(px[-6:] > 245) and np.all(px[:, :6] > 245)
    plot_area = px[40:, : int(px.shape[1] * 0.75)]  # left of the legend, below the title
    # Drawn by WebGL: the scene's background, grid, obstacles and curves give many colours
    # (a blank or failed WebGL canvas gives a handful), and the optimal path's red is there.
    assert _colours(plot_area) > 200
    red = (plot_area[..., 0] > 180) & (plot_area[..., 1] < 80) & (plot_area[..., 2] < 80)
    assert red.sum() > 200
    bg = np.all(plot_area > 245, axis=-1).mean()
    assert bg < 0.9  # not mostly white


def test_report_without_webgl_shows_the_static_scene(result, tmp_path, browser_without_webgl):
    """No GPU and no software rasteriser: WebGL is really missing, and the page shows its
    embedded image of the scene instead of an empty plot, fetching nothing and logging no
    error."""
    b = browser_without_webgl
    path = report.write_report(result, tmp_path / "report.html")
    b.load(path)
    b.evaluate("new Promise(r => setTimeout(() => r(1), 500))")
    assert b.evaluate(_HAS_WEBGL) is False
    assert b.evaluate("document.getElementById('scene3d').hidden") is True
    assert b.evaluate("document.querySelector('#scene3d canvas')") is None  # not plotted
    img = b.evaluate(
        "(() => { const i = document.querySelector('#scene3d-fallback img');"
        " return [i.complete, i.naturalWidth, i.naturalHeight, i.src.slice(0, 22)]; })()"
    )
    assert img == [True, 800, 640, "data:image/png;base64,"]
    px = b.screenshot("#scene3d-fallback img")
    assert px.shape[:2] == (640, 800)
    assert _colours(px) > 200  # a drawing, not a blank or broken image
    red = (px[..., 0] > 200) & (px[..., 1] < 60) & (px[..., 2] < 60)  # the optimal path
    assert red.sum() > 200
    # The 2-D plots (SVG, no WebGL) still draw.
    assert b.evaluate("document.querySelectorAll('.js-plotly-plot').length") == 2
    assert b.errors() == []
    assert b.requests() == [path.resolve().as_uri()]


def test_harness_sees_failures(tmp_path, browser):
    """The checks above can fail: an error, a fetch and a blank plot region are all seen."""
    page = tmp_path / "bad.html"
    page.write_text(
        "<!DOCTYPE html><html><body><div id='blank' style='width:900px;height:600px'></div>"
        "<img src='missing.png'><script>console.error('boom'); undefined_function();</script>"
        "</body></html>",
        encoding="utf-8",
    )
    browser.load(page)
    browser.evaluate("new Promise(r => setTimeout(() => r(1), 300))")
    errs = browser.errors()
    assert any("boom" in e for e in errs)
    assert any("undefined_function" in e for e in errs)
    assert any(u.endswith("missing.png") for u in browser.requests())
    assert _colours(browser.screenshot("#blank")) <= 2
