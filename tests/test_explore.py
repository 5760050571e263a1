"""The explorer (``rimless explore``): its controls from the declared parameters, the URL
state, the server's start and stop, and the page driven in a real browser (headless
Chromium through playwright, skipped with the reason where either is missing)."""

import importlib.util
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
import urllib.request
from pathlib import Path

import numpy as np
import pytest

from rimless import models

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src"
HOPPER = "test_external_model:SPEC"


def _env():
    return dict(os.environ, PYTHONPATH=os.pathsep.join([str(SRC), str(ROOT / "tests")]),
                NUMBA_NUM_THREADS="1")


# ---- controls and URL state (no server) ------------------------------------------------
def test_bounds_are_the_params_class_own():
    """Each numeric control's bounds are values the params class accepts, and a step
    beyond each finite one is refused (the class's own validation, not a copied table):
    slope in (-pi/2, pi/2), legs in [3, 1000], rd between r2 and r1."""
    from rimless.explore.controls import controls_for

    spec = models.get("compliant")
    cls = spec.params_type
    cs = {c.name: c for c in controls_for(spec)}
    for c in cs.values():
        if c.kind not in ("float", "int"):
            continue
        for bound, sign in ((c.lo, -1), (c.hi, 1)):
            if math.isinf(bound):
                continue
            cls(**{c.name: int(bound) if c.kind == "int" else bound})
            beyond = bound + sign * (1 if c.kind == "int" else 1e-9 * max(1.0, abs(bound)))
            with pytest.raises(ValueError):
                cls(**{c.name: int(beyond) if c.kind == "int" else beyond})
        assert c.lo <= c.view_lo <= c.default <= c.view_hi <= c.hi
    assert cs["slope"].lo == pytest.approx(-math.pi / 2) and cs["slope"].hi == \
        pytest.approx(math.pi / 2)
    assert (cs["legs"].lo, cs["legs"].hi) == (3, 1000)
    assert cs["rd"].lo == pytest.approx(cls().r2) and cs["rd"].hi == pytest.approx(cls().r1)
    assert cs["contact"].kind == "choice" and cs["contact"].choices == (
        "bilateral", "unilateral", "flight")
    assert cs["kink_events"].kind == "flag" and cs["mu"].kind == "entry"


def test_a_control_cannot_leave_its_bounds():
    from rimless.explore.controls import clamp, controls_for

    cs = {c.name: c for c in controls_for(models.get("compliant"))}
    v, note = clamp(cs["slope"], 3.0)
    assert v == cs["slope"].hi and "outside" in note
    assert clamp(cs["legs"], 1)[0] == 3 and clamp(cs["legs"], 7.4) == (7, "")
    assert clamp(cs["c"], "abc")[0] == 5.0 and clamp(cs["c"], float("nan"))[0] == 5.0
    assert clamp(cs["contact"], "glue")[0] == "bilateral"


def test_the_url_holds_the_state_and_reopens_it():
    from rimless.explore.controls import (
        controls_for,
        default_settings,
        query_from_state,
        state_from_query,
    )

    spec = models.get("compliant")
    cs = controls_for(spec)
    values, settings, notes = state_from_query(spec, cs, "?slope=0.13&c=2.5&t_end=12&"
                                                         "contact=flight&kink_events=0")
    assert notes == [] and values["slope"] == 0.13 and values["c"] == 2.5
    assert values["contact"] == "flight" and values["kink_events"] is False
    q = query_from_state(cs, values, settings, default_settings(spec, cs))
    again, settings2, _ = state_from_query(spec, cs, q)
    assert again == values and settings2 == settings
    _, _, notes = state_from_query(spec, cs, "?slope=9&bogus=1")
    assert any("outside" in n for n in notes) and any("bogus" in n for n in notes)


def test_an_outside_model_gets_its_controls():
    """The kicked hopper of test_external_model (defined outside the package): a control
    per field, with the bounds its class accepts (e in (0, 1))."""
    sys.path.insert(0, str(ROOT / "tests"))
    try:
        spec = models.get(HOPPER)
    finally:
        sys.path.remove(str(ROOT / "tests"))
    from rimless.explore.controls import controls_for

    cs = {c.name: c for c in controls_for(spec)}
    assert list(cs) == ["e", "kick", "stride", "g"]
    assert 0 < cs["e"].lo < 1e-6 and 1 - 1e-6 < cs["e"].hi < 1


def test_the_compliant_drawing_puts_the_stance_foot_on_the_ground():
    """The compliant wheel's declared drawing at the start and along a run: the stance
    foot's circle touches the ground line (its lowest point on the slope: the contact
    constraint, to the integrator's tolerance) and every leg is l long."""
    from rimless.analysis import simulate
    from rimless.models.compliant.drawing import ARC_POINTS

    spec = models.get("compliant")
    p = spec.params_type(slope=0.18)
    res = simulate(p, 1.0, dense=0.05)
    c, s = math.cos(p.slope), math.sin(p.slope)
    for y in res.trajectory.y:
        g = spec.geometry(p, y, 0.0)
        foot = g["foot 0"]
        z = foot[:, 0] * s + foot[:, 1] * c  # the slope frame's normal coordinate
        # the arc's points lie on the circle, pi / (n - 1) apart: none is below its
        # bottom (on the ground: the constraint, to round-off), and the lowest is within
        # the sampling sag r1 (1 - cos(pi / (2 (n - 1)))) = 4.3e-4 m above it
        sag = p.r1 * (1 - math.cos(math.pi / (2 * (ARC_POINTS - 1))))
        assert -1e-9 <= z.min() <= sag + 1e-9
        for j in range(p.legs):
            assert np.hypot(*(g[f"leg {j}"][1] - g[f"leg {j}"][0])) == pytest.approx(p.l)


# ---- the server --------------------------------------------------------------------------
def _start(*args, cwd=None):
    proc = subprocess.Popen([sys.executable, "-m", "rimless", "explore", "--port", "0",
                             "--no-browser", *args], env=_env(), cwd=cwd or ROOT,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = proc.stdout.readline()
    m = re.search(r"http://127\.0\.0\.1:(\d+)/", line)
    if not m:
        proc.kill()
        _, err = proc.communicate()
        raise AssertionError(line + err)
    return proc, m.group(0)


def _stop(proc):
    proc.send_signal(signal.SIGTERM)
    try:
        _, err = proc.communicate(timeout=20)
    except subprocess.TimeoutExpired:
        proc.kill()
        proc.communicate()
        raise
    return proc.returncode, err


@pytest.mark.skipif(importlib.util.find_spec("dash") is None,
                    reason="dash is not installed (the 'explore' extra)")
def test_the_server_serves_within_seconds_and_stops_on_sigterm():
    """``rimless explore --port 0 --no-browser`` answers its page within seconds (wall
    time to a first HTTP 200 measured and bounded loosely: the start is imports and the
    layout, no engine), listens on 127.0.0.1 only, and exits 0 on SIGTERM."""
    t0 = time.perf_counter()
    proc, url = _start()
    try:
        with urllib.request.urlopen(url, timeout=30) as r:
            assert r.status == 200 and b"rimless explore" in r.read()
        with urllib.request.urlopen(url + "_dash-layout", timeout=30) as r:
            layout = r.read().decode()
        served = time.perf_counter() - t0
        assert '"name":"slope"' in layout and '"name":"contact"' in layout
        assert served < 60, served  # a loaded CI machine; about 2 s here
    finally:
        rc, err = _stop(proc)
    assert rc == 0, err
    assert "stopped" in err and "Traceback" not in err


@pytest.mark.skipif(importlib.util.find_spec("dash") is None,
                    reason="dash is not installed (the 'explore' extra)")
def test_an_outside_model_is_served_with_its_controls():
    proc, url = _start("--model", HOPPER, cwd=ROOT / "tests")
    try:
        with urllib.request.urlopen(url + "_dash-layout", timeout=30) as r:
            layout = r.read().decode()
        for name in ("e", "kick", "stride", "g"):
            assert f'"name":"{name}"' in layout
    finally:
        rc, err = _stop(proc)
    assert rc == 0, err


# ---- the page in a browser ---------------------------------------------------------------
CHROMIUM = shutil.which("chromium") or shutil.which("chromium-browser")
MEASURE = """() => {
    window.rimlessMarks = [];
    const start = () => { window.rimlessT0 = performance.now(); };
    document.addEventListener('keydown', start, true);
    document.addEventListener('mousedown', start, true);
    new MutationObserver(() => {
        const t0 = window.rimlessT0;
        requestAnimationFrame(() => window.rimlessMarks.push(performance.now() - t0));
    }).observe(document.querySelector('#updated'),
               {childList: true, subtree: true, characterData: true});
}"""


@pytest.mark.slow
@pytest.mark.skipif(CHROMIUM is None, reason="no Chromium installed (Debian's chromium "
                                             "package); .ci/run installs it")
@pytest.mark.skipif(importlib.util.find_spec("playwright") is None
                    or importlib.util.find_spec("dash") is None,
                    reason="playwright or dash is not installed (the 'test' and 'explore' "
                           "extras)")
def test_the_page_in_a_browser(tmp_path):
    """Drive the page: c set to 2.5, the slope moved from 0.18 to 0.13 with its slider
    (keys), the class reads period-2 (Fig. 4 at c = 2.5 in the README); a long diagram
    runs in the background while the page answers a control, and is cancelled; a small
    one runs to its end and a click on it sets the slope; the URL reopens the same
    parameters; export writes its files; every panel shows a plot (screenshots); no
    request leaves 127.0.0.1. Times from a control change to the updated panels are
    printed (wall time, reported only, never asserted: it depends on the machine)."""
    from playwright.sync_api import sync_playwright

    shots = Path(os.environ.get("RIMLESS_EXPLORE_SHOTS", tmp_path))
    shots.mkdir(parents=True, exist_ok=True)
    proc, url = _start("--out", str(tmp_path))
    outside = []
    timings = {}
    try:
        with sync_playwright() as pw:
            browser = pw.chromium.launch(executable_path=CHROMIUM,
                                         args=["--no-sandbox", "--disable-gpu"])
            page = browser.new_page(viewport={"width": 1400, "height": 1300})
            page.on("request", lambda r: None if r.url.startswith(url) or
                    r.url.startswith("data:") else outside.append(r.url))
            # a short run and a small diagram (8 values) keep the test cheap
            page.goto(url + "?t_end=25&dfrom=0.12&dto=0.19&dnum=8")
            klass = page.locator("#klass")
            page.wait_for_function("(document.querySelector('#klass') || {}).innerText "
                                   "== 'period-1'", timeout=120_000)

            # in the page: the time of the control's event (the key or click that changes
            # it), and of the first frame drawn after the panels' stamp changed
            page.evaluate(MEASURE)

            def changed(action, what):
                before = page.inner_text("#updated")
                n = page.evaluate("window.rimlessMarks.length")
                action()
                page.wait_for_function(
                    "b => document.querySelector('#updated').innerText != b", arg=before,
                    timeout=60_000)
                page.wait_for_function("n => window.rimlessMarks.length > n", arg=n)
                took = page.evaluate("window.rimlessMarks[window.rimlessMarks.length - 1]")
                server = re.search(r"in (\d+) ms", page.inner_text("#updated"))
                timings.setdefault(what, []).append(
                    (round(took / 1e3, 3), int(server.group(1)) / 1e3 if server else None))

            c_box = page.locator("#control-c input[type=number]")

            def set_c():
                c_box.fill("2.5")
                c_box.press("Enter")

            changed(set_c, "c to 2.5")
            slider = page.locator("#control-slope [role=slider]")
            for _ in range(5):  # 0.18 -> 0.13 in steps of 0.01
                changed(lambda: slider.press("ArrowLeft"), "slope one step")
            page.wait_for_function("document.querySelector('#klass').innerText == "
                                   "'period-2'", timeout=60_000)
            assert klass.inner_text() == "period-2"
            assert page.locator("#control-slope input[type=number]").input_value() == "0.13"
            query = page.evaluate("location.search")
            assert "slope=0.13" in query and "c=2.5" in query
            # a long diagram runs in the background: the page still answers a control
            # while it runs, and it is cancelled
            def set_box(selector, text):
                box = page.locator(selector)
                box.fill(text)
                box.press("Enter")

            set_box("#set-dnum", "200")  # (the diagram's settings: no panel changes)
            page.wait_for_function("location.search.includes('dnum=200')")
            page.click("#diagram-run")
            status = "document.querySelector('#diagram-status').innerText"
            page.wait_for_function(f"{status}.startsWith('running')", timeout=60_000)
            changed(lambda: set_box("#control-c input[type=number]", "2.6"),
                    "c during the diagram")
            assert page.inner_text("#diagram-status").startswith("running")
            page.click("#diagram-cancel")
            page.wait_for_function(f"{status}.startsWith('cancelled')", timeout=60_000)
            assert int(page.get_attribute("#diagram-progress", "value")) < 200
            changed(lambda: set_box("#control-c input[type=number]", "2.5"), "c back")
            set_box("#set-dnum", "8")
            page.wait_for_function("location.search.includes('dnum=8')")
            assert klass.inner_text() == "period-2"
            # the small diagram, to its end
            page.click("#diagram-run")
            page.wait_for_function("document.querySelector('#diagram-status').innerText"
                                   ".startsWith('done')", timeout=120_000)
            strip = page.locator("#diagram .scatterlayer .trace").last.locator("path.point")
            assert strip.count() == 8
            changed(lambda: strip.nth(2).click(force=True), "diagram click")
            slope = float(page.locator("#control-slope input[type=number]").input_value())
            assert slope == pytest.approx(0.12 + 2 * 0.01, abs=1e-9)
            assert f"slope={slope!r}" in page.evaluate("location.search")
            for name in ("gait", "walker", "series", "returnmap", "multipliers", "diagram"):
                page.locator(f"#panel-{name}").screenshot(path=str(shots / f"{name}.png"))
            # the walker moves: two pictures 0.3 s apart differ
            first = page.locator("#walker").screenshot()
            time.sleep(0.3)
            assert page.locator("#walker").screenshot() != first
            # the link reopens the same parameters
            link = page.url
            other = browser.new_page()
            other.goto(link)
            other.wait_for_function("((document.querySelector('#klass') || {}).innerText "
                                    "|| '') != ''", timeout=60_000)
            assert other.locator("#control-c input[type=number]").input_value() == "2.5"
            assert float(other.locator("#control-slope input[type=number]")
                         .input_value()) == slope
            # export
            page.click("#export")
            page.wait_for_function("document.querySelector('#export-msg').innerText"
                                   ".startsWith('wrote')", timeout=60_000)
            assert "rimless simulate --slope" in page.inner_text("#export-msg")
            # bad input: a slope beyond pi/2 is refused (the value stays, with a note); on
            # level ground the wheel stops: the status and reason in the panels
            set_box("#control-slope input[type=number]", "9")
            page.wait_for_function("document.querySelector('#notes').innerText"
                                   ".includes('kept')", timeout=60_000)
            assert "slope: expected a number in [-1.5708, 1.5708]" in page.inner_text("#notes")
            assert float(page.locator("#control-slope input[type=number]")
                         .input_value()) == slope
            changed(lambda: set_box("#control-slope input[type=number]", "0"), "slope 0")
            assert page.inner_text("#klass") == "fell_back"
            assert "fell_back (" in page.inner_text("#run-status")
            for name in ("gait", "walker"):
                page.locator(f"#panel-{name}").screenshot(path=str(shots / f"{name}-bad.png"))
            browser.close()
    finally:
        rc, err = _stop(proc)
    assert rc == 0, err
    assert outside == []
    written = sorted(p.suffix for p in tmp_path.glob("rimless-explore-*"))
    assert written == [".html", ".json"]
    for name in ("gait", "walker", "series", "returnmap", "multipliers", "diagram"):
        assert (shots / f"{name}.png").stat().st_size > 5000
    # (page, server) seconds per change: the page's from the control's event (key or
    # mouse) to the panels drawn (the next animation frame after their stamp changed), the
    # server's its analysis and figures
    (shots / "timings.json").write_text(json.dumps(timings, indent=1))
    print("control change to updated panels [s] (page, server):", timings)


def test_a_refused_or_failed_run_is_shown_with_its_status_and_reason():
    """Parameters the model refuses (rd outside (r2, r1)) and a run that falls (a wheel
    on a level ground stops: fell_back) are results with a status and a reason; every
    panel's figure says so instead of staying blank."""
    from rimless.explore.compute import analyse
    from rimless.explore.figures import (
        multipliers_figure,
        return_map_figure,
        series_figure,
        walker_figure,
        walker_frames,
    )

    spec = models.get("compliant")
    bad = analyse(spec, {"rd": 0.2}, 5.0, 2.0)
    assert bad.status == "bad_input" and "rd" in bad.reason
    fell = analyse(spec, {"slope": 0.0}, 5.0, 2.0)
    assert fell.status == "fell_back" and fell.klass == "fell_back" and fell.reason
    assert fell.multipliers == [] and "fell_back" in fell.orbit_note
    for res in (bad, fell):
        figs = [walker_figure(res, walker_frames(res), "s"), series_figure(res, spec, ("th1",)),
                return_map_figure(res, spec, "th1dot"), multipliers_figure(res)]
        for f in figs:
            assert f["data"] or f["layout"].get("annotations"), f
    assert bad.reason in walker_figure(bad, None, "s")["layout"]["annotations"][0]["text"]


def test_the_diagram_runs_in_the_background_and_is_cancelled():
    """A diagram job runs in its own thread, reports its progress and stops after the
    chunk under way when cancelled; a new job cancels the one under way."""
    from rimless.explore.compute import DiagramJob, Jobs

    spec = models.get("rigid")
    grid = list(np.linspace(0.05, 0.3, 400))
    jobs = Jobs()
    job = jobs.start(DiagramJob(spec, {}, "slope", grid, "thdot", 5.0, 2.0, chunk=2))
    deadline = time.process_time() + 60
    while job.done == 0 and job.thread.is_alive() and time.process_time() < deadline:
        time.sleep(0.01)
    other = jobs.start(DiagramJob(spec, {}, "slope", grid[:2], "thdot", 5.0, 2.0))
    job.thread.join(60)
    snap = job.snapshot()
    assert snap["state"] == "cancelled" and 0 < snap["done"] < len(grid)
    assert "cancelled after" in snap["reason"]
    other.thread.join(60)
    done = other.snapshot()
    assert done["state"] == "done" and done["done"] == 2
    assert [v for v, _, _ in done["points"]] == grid[:2]
    assert all(k and len(last) == 16 for _, k, last in done["points"])


def test_the_printed_command_gives_the_pages_result(capsys):
    """The export's ``rimless simulate`` command line, run, classifies the gait as the
    page does (c = 2.5, slope 0.13: period 2; the README's Fig. 4 at c = 2.5)."""
    import json as _json
    import shlex

    from rimless.cli import main
    from rimless.explore.app import cli_commands
    from rimless.explore.compute import analyse
    from rimless.explore.controls import controls_for, state_from_query

    spec = models.get("compliant")
    cs = controls_for(spec)
    values, settings, _ = state_from_query(spec, cs, "?slope=0.13&c=2.5&t_end=25")
    page = analyse(spec, values, settings.t_end, settings.transient)
    simulate_cmd = cli_commands(spec, cs, values, settings, "compliant")[0]
    assert simulate_cmd == "rimless simulate --slope 0.13 --c 2.5 --t-end 25.0"
    assert main([*shlex.split(simulate_cmd)[1:], "--json"]) == 0
    out = _json.loads(capsys.readouterr().out)
    assert out["period"] == page.period == 2 and out["status"] == page.status == "ok"
