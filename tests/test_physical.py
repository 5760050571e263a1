"""The report's section "The physical wheel" (experiments/paper/physical.py), its figures and
the animation's flight and slip: the verdict logic on synthetic data both ways, the frame
drawing on states placed off the ground or sliding, and the section's quick run end to end
where this build has the physical contact."""

import math
from types import SimpleNamespace

import numpy as np
import pandas as pd
import pytest

from rimless.experiments.paper import physical as ph
from rimless.hybrid.options import PeriodOptions
from rimless.hybrid.result import BatchResult, Trajectory
from rimless.models.compliant.params import Params

AVAILABLE = ph.availability()
# runs too short for a gait class: no extension, no confirmation (as the animation runs)
SHORT = PeriodOptions(max_extension=0.0, confirm=False)
needs_flight = pytest.mark.skipif(AVAILABLE is not None, reason=str(AVAILABLE))


# ---- per-point summaries ---------------------------------------------------------------------
def test_step_summary_over_the_steps_a_run_has():
    T = np.array([[0.2, 0.2, 0.2, 0.2], [np.nan, np.nan, 0.25, 0.25],
                  [np.nan] * 4])
    F = np.array([[0.02, 0.0, 0.02, 0.0], [np.nan, np.nan, 0.05, 0.0], [np.nan] * 4])
    H = np.array([[1.0, 0.0, 0.0, 0.0], [np.nan, np.nan, 0.0, 0.0], [np.nan] * 4])
    S = np.array([[0.0, 1e-3, 0.0, 2e-3], [np.nan, np.nan, 0.0, 0.0], [np.nan] * 4])
    D = np.array([[1.0, 0.0, 1.0, 0.0], [np.nan, np.nan, 2.0, 0.0], [np.nan] * 4])
    s = ph.step_summary(T, F, H, S, D)
    np.testing.assert_allclose(s["flight_fraction"][:2], [0.04 / 0.8, 0.05 / 0.5], rtol=1e-15)
    np.testing.assert_allclose(s["bounding_share"][:2], [0.25, 0.0])
    np.testing.assert_allclose(s["slip_max"][:2], [2e-3, 0.0])
    np.testing.assert_allclose(s["touchdowns_mean"][:2], [0.5, 1.0])
    assert all(np.isnan(v[2]) for v in s.values())  # no step: no number


@pytest.mark.parametrize("status,f,b,expected", [
    ("ok", 0.0, 0.0, "ground"), ("ok", 0.1, 0.0, "flight"), ("ok", 0.1, 0.5, "bounding"),
    ("fell_back", np.nan, np.nan, "fell_back")])
def test_regime(status, f, b, expected):
    assert ph.regime(status, f, b) == expected


# ---- verdicts, both ways ---------------------------------------------------------------------
def _gait(contact="flight, no slip", status="ok", cls="period-1", f=0.05, rho=0.5):
    return {"contact": contact, "status": status, "class": cls, "flight_fraction": f,
            "th1dot_plus": 5.0, "step_period": 0.2, "step_speed": 1.0, "multiplier_abs": rho}


@pytest.mark.parametrize("phys,bil_cls,answer", [
    (_gait(), "period-1", "yes"),
    (_gait(cls="period-2"), "period-1", "no"),
    (_gait(status="impact_pulls", cls="impact_pulls"), "period-1", "no"),
    (_gait(), "period-2", "no"),  # the bilateral gait is no period-1 gait to survive
    (_gait(rho=1.2), "period-1", "no"),  # period-1 in the run, unstable as an orbit
    (_gait(rho=math.nan), "period-1", "no"),  # no Newton orbit
])
def test_verdict_survives(phys, bil_cls, answer):
    v = ph.verdict_survives(_gait(ph.BILATERAL, cls=bil_cls, f=0.0), phys)
    assert v.answer == answer and "period-1" in v.criterion


@pytest.mark.parametrize("phys,answer", [(_gait(f=0.05), "yes"), (_gait(f=0.0), "no"),
                                         (_gait(status="fell_back", f=math.nan), "no")])
def test_verdict_flight(phys, answer):
    assert ph.verdict_flight(phys).answer == answer


def _line(slopes, cls="period-1", status="ok", shift=0.0, flight=0.0, n=2):
    d = {"slope": slopes, "status": [status] * len(slopes), "class": [cls] * len(slopes),
         "flight_fraction": [flight] * len(slopes)}
    for j in range(n):
        d[f"th1_plus_{j}"] = np.full(len(slopes), -0.2 + shift)
        d[f"th1dot_plus_{j}"] = np.full(len(slopes), 5.0)
    return pd.DataFrame(d)


@pytest.mark.parametrize("phys,answer", [
    (_line([0.09, 0.12, 0.15]), "yes"),
    (_line([0.09, 0.12, 0.15], shift=1e-12), "yes"),  # within 1e-10 relative
    (_line([0.09, 0.12, 0.15], shift=1e-8), "no"),
    (_line([0.09, 0.12, 0.15], flight=0.01), "no"),
    (_line([0.09, 0.12, 0.15], cls="period-2"), "no"),
])
def test_verdict_unchanged(phys, answer):
    def batch(frame):
        return BatchResult.from_pandas(frame, ("th1_plus", "th1dot_plus"), 2)

    bil = _line([0.05, 0.09, 0.12, 0.15, 0.2])
    phys = pd.concat([phys, _line([0.05, 0.2], status="fell_back", cls="fell_back")])
    v = ph.verdict_unchanged(batch(bil), batch(phys), 0.09, 0.15, 2, 1e-10, "flight, no slip")
    assert v.answer == answer  # the points outside [0.09, 0.15] never count


def _onsets(status, bounding, slip):
    return pd.DataFrame({"slope": [0.1, 0.2, 0.3], "status": status,
                         "bounding_share": bounding, "slip_max": slip})


def test_verdict_bounding_and_slips_both_ways():
    none = _onsets(["ok"] * 3, [0.0] * 3, [0.0] * 3)
    some = _onsets(["ok", "ok", "fell_back"], [0.0, 0.5, 1.0], [0.0, 1e-4, 1.0])
    assert ph.verdict_bounding(none, "c", 0.1).answer == "no"
    assert ph.verdict_slips(none, "c", 0.1).answer == "no"
    v = ph.verdict_bounding(some, "c", 0.1)
    assert v.answer == "yes" and "from slope 0.2 (1 of 3" in v.evidence  # the fall never counts
    v = ph.verdict_slips(some, "c", 0.1)
    assert v.answer == "yes" and "slips from slope 0.2" in v.evidence
    assert "falls or fails from slope 0.3" in v.evidence


# ---- the section without the physical contact ------------------------------------------------
def test_section_says_when_the_physical_contact_is_unavailable(tmp_path, monkeypatch):
    from rimless.experiments.paper.run import Outputs, PaperConfig, RunOptions

    monkeypatch.setattr(ph, "availability", lambda: "no flight mode in this build")
    o = Outputs(tmp_path)
    # the quick path on Table I's curve only (r_d 0.045, k 500), to keep the test short
    cfg = PaperConfig(quick=True, rds=(0.045,), ks=(500.0,))
    out = ph.run_physical(o, cfg, RunOptions())
    assert out["available"] is False
    text = (tmp_path / "physical.md").read_text()
    assert "unavailable: no flight mode in this build" in text
    assert '"available": false' in (tmp_path / "physical.json").read_text()
    assert o.numbers["physical"]["blocks"][0][0] == "h2"


# ---- figures ---------------------------------------------------------------------------------
def _frame(regimes, slips, rd=0.045, k=800.0):
    n = len(regimes)
    d = pd.DataFrame({"rd": rd, "k": k, "slope": np.round(np.linspace(0.1, 0.3, n), 6),
                      "status": [r if r not in ph_regimes() else "ok" for r in regimes],
                      "regime": regimes, "slips": slips,
                      "class": ["period-1" if r in ph_regimes() else r for r in regimes],
                      "flight_fraction": [0.1 if r in ("flight", "bounding") else 0.0
                                          for r in regimes],
                      "bounding_share": [1.0 if r == "bounding" else 0.0 for r in regimes]})
    for j in range(2):
        d[f"th1dot_plus_{j}"] = 5.0
    return d


def ph_regimes():
    from rimless.plotting.physical import REGIME_COLORS

    return tuple(REGIME_COLORS)


def test_fig6_colours_points_by_regime_and_rings_slips():
    from matplotlib.colors import to_hex

    from rimless.experiments.paper.run import PaperConfig
    from rimless.plotting.physical import REGIME_COLORS, fig_physical_fig6

    d = _frame(["ground", "flight", "bounding", "fell_back"], [False, True, False, False])
    fig = fig_physical_fig6({"a": BatchResult.from_pandas(d, ("th1dot_plus",), 2)},
                            PaperConfig(quick=True))
    top = fig.axes[0]
    by_color = {to_hex(ln.get_color()): sorted(set(np.round(ln.get_xdata(), 6)))
                for ln in top.get_lines() if ln.get_marker() == "."}
    assert by_color == {REGIME_COLORS["ground"]: [0.1], REGIME_COLORS["flight"]: [0.166667],
                        REGIME_COLORS["bounding"]: [0.233333]}
    rings = [ln for ln in top.get_lines() if ln.get_marker() == "o"]
    assert [list(np.round(ln.get_xdata(), 6)) for ln in rings] == [[0.166667]]
    strip = fig.axes[2]
    assert [list(np.round(ln.get_xdata(), 6)) for ln in strip.get_lines()] == [[0.3]]


def test_fig5_map_cells_follow_the_regimes():
    from rimless.experiments.paper.run import PaperConfig
    from rimless.plotting.physical import fig_physical_fig5

    cfg = PaperConfig(quick=True, rds=(0.045,), ks=(800.0,))
    d = _frame(["ground", "flight", "bounding", "fell_back"], [False, True, False, False])
    d.loc[1, "class"] = "period-2"
    fig = fig_physical_fig5({"a": BatchResult.from_pandas(d, ("th1dot_plus",), 2)}, cfg)
    img = fig.axes[0].get_images()[0].get_array()
    assert list(np.asarray(img)[0]) == [0, 1, 2, 3]  # ground, flight, bounding, fell
    assert [t.get_text() for t in fig.axes[0].texts] == ["2"]
    crosses = [ln for ln in fig.axes[0].get_lines() if ln.get_marker() == "x"]
    assert [list(np.round(ln.get_xdata(), 6)) for ln in crosses] == [[0.166667]]


def test_spans_of_a_mask():
    from rimless.plotting.physical import spans

    t = np.arange(8.0)
    assert spans(t, [0, 1, 1, 0, 0, 1, 0, 1]) == [(1.0, 2.0), (5.0, 5.0), (7.0, 7.0)]
    assert spans(t, np.zeros(8)) == []


# ---- the animation shows flight and slip -----------------------------------------------------
def _trajectory(lift=0.0, slide=0.0):
    """A short bilateral run with samples 40-49 lifted by ``lift`` [m] (flight) and samples
    60-69 given a hub velocity ``slide`` [m/s] along the slope (the contact point slips)."""
    from rimless.hybrid.simulate import simulate

    tr = simulate(Params(), 1.0, dense=0.01, period=SHORT).trajectory
    y = tr.y.copy()
    y[40:50, 1] += lift
    y[60:70, 4] += slide
    return Trajectory(tr.t, y, tr.step)


def test_animation_frames_draw_flight_and_slip():
    from rimless.plotting.animation import scene

    p = Params()
    idx = np.arange(0, 100, 4)  # a frame every 4 samples: 0, 4, ... 96
    tr = _trajectory(1e-3, 0.3)
    fig, draw, art = scene(p, tr, idx)
    seen = {}
    for i in range(idx.size):
        draw(i)
        seen[i] = (art["state"].get_text(), art["feet"][0].get_color(),
                   len(art["contact"].get_xdata()), len(art["gap"].get_xdata()),
                   len(art["trace"].get_xdata()), art["cursor"].get_xdata()[0])
    ground, flight, slide = seen[2], seen[11], seen[16]  # samples 8, 44, 64
    assert ground[:5] == ("", "tab:red", 1, 0, 0)
    assert flight[0].startswith("in flight (foot 1.000 mm") and flight[1] == "tab:green"
    assert flight[2:4] == (0, 2)  # no contact marker; the gap line down to the ground
    assert slide[0] == "sliding" and slide[2] == 1 and slide[4] == 2  # frames 60 and 64
    # the trace stays: frames 60, 64, 68 and 72 (whose interval 69-72 holds sliding 69)
    assert seen[24][4] == 4 and seen[19][0] == "" and seen[18][0] == "sliding"
    assert seen[11][5] == tr.t[44]  # the timeline's cursor at the frame's time
    spans = [p.get_x() for p in art["timeline"].patches]
    assert len(spans) == 2  # one flight, one slide


def test_animation_marks_a_flight_shorter_than_a_frame():
    """Samples 41-43 lifted, frames at samples 40 and 44: the frame at 44 shows the flight
    that happened since the one before (in its colour), without a gap line (the drawn state
    is on the ground)."""
    from rimless.hybrid.simulate import simulate
    from rimless.plotting.animation import scene

    tr = simulate(Params(), 1.0, dense=0.01, period=SHORT).trajectory
    y = tr.y.copy()
    y[41:44, 1] += 1e-3
    fig, draw, art = scene(Params(), Trajectory(tr.t, y, tr.step), np.array([36, 40, 44, 48]))
    seen = []
    for i in range(4):
        draw(i)
        seen.append((art["feet"][0].get_color(), len(art["gap"].get_xdata()),
                     art["state"].get_text()))
    assert seen == [("tab:red", 0, ""), ("tab:red", 0, ""),
                    ("tab:green", 0, "flew since the last frame"), ("tab:red", 0, "")]


# ---- with the physical contact ---------------------------------------------------------------
def _check_section(tmp_path, out, pcfg):
    labels = [lab for lab, _ in pcfg.variants()]
    n_verdicts = 5 * len(pcfg.mus) + 4 * pcfg.trailing_contact
    assert out["available"]
    for stem in ph.FIGURES:
        assert (tmp_path / f"{stem}.png").stat().st_size > 30_000
        assert (tmp_path / f"{stem}.pdf").read_bytes()[:5] == b"%PDF-"
    tab = pd.read_csv(tmp_path / "physical_table.csv")
    assert set(ph.TABLE_COLUMNS) <= set(tab.columns)
    assert set(tab.contact) == {ph.BILATERAL} | set(labels)
    assert (tab[tab.contact == ph.BILATERAL].flight_fraction.dropna() == 0).all()
    gait = pd.read_csv(tmp_path / "physical_gait_slope018.csv")
    assert list(gait.contact) == [ph.BILATERAL] + labels
    answers = {v["answer"] for v in out["verdicts"]}
    assert answers <= {"yes", "no"} and len(out["verdicts"]) == n_verdicts
    md = (tmp_path / "physical.md").read_text()
    assert all(v["criterion"] in md and v["evidence"] in md for v in out["verdicts"])
    assert [f"{s}.png" for s in ph.FIGURES] == [b[1] for b in out["blocks"] if b[0] == "img"]
    import json
    saved = json.loads((tmp_path / "physical.json").read_text())
    assert [v["answer"] for v in saved["verdicts"]] == [v["answer"] for v in out["verdicts"]]


@needs_flight
def test_small_section_writes_its_files_and_verdicts(tmp_path):
    """The section on three slopes of Table I's curve, one friction coefficient."""
    from rimless.experiments.paper.run import Outputs, PaperConfig, RunOptions

    cfg = PaperConfig(quick=True, slope_min=0.1, slope_max=0.2, rds=(0.045,), ks=(500.0,))
    pcfg = ph.PhysicalConfig(quick=True, mus=(1.0,))
    out = ph.run_physical(Outputs(tmp_path), cfg, RunOptions(), pcfg=pcfg)
    _check_section(tmp_path, out, pcfg)
    # the trailing foot in contact with flight (issue 24 item 3) walks Fig. 3's gait
    gait = pd.read_csv(tmp_path / "physical_gait_slope018.csv").set_index("contact")
    assert gait.loc[ph.TRAILING_LABEL, "status"] == "ok"
    assert gait.loc[ph.TRAILING_LABEL, "flight_fraction"] > 0


@pytest.mark.slow
@needs_flight
def test_quick_section_writes_its_files_and_verdicts(tmp_path):
    """The section as ``rimless paper --quick`` runs it."""
    from rimless.experiments.paper.run import Outputs, PaperConfig, RunOptions

    out = ph.run_physical(Outputs(tmp_path), PaperConfig(quick=True), RunOptions())
    _check_section(tmp_path, out, ph.PhysicalConfig(quick=True))


@needs_flight
def test_animation_of_the_physical_wheel_shows_its_flight(tmp_path):
    """At Table I, slope 0.18 the physical wheel flies on part of each step (the ground
    would have to pull): frames in flight are drawn as such."""
    from rimless.hybrid.simulate import simulate
    from rimless.plotting.animation import scene

    p = Params(contact="flight")
    tr = simulate(p, 0.5, dense=2e-3, period=SHORT).trajectory  # two steps, each flies
    idx = np.arange(0, tr.t.size, 10)
    fig, draw, art = scene(p, tr, idx)
    texts = []
    for i in range(idx.size):
        draw(i)
        texts.append(art["state"].get_text())
    assert any(t.startswith("in flight") for t in texts)
    assert any(t == "" for t in texts)


@needs_flight
@pytest.mark.parametrize("mu", [math.inf, 1.0])
def test_flight_seen_from_the_states_matches_the_flight_record(mu):
    """The figures and the animation see flight from the sampled states (clearance and
    normal contact velocity, plotting.physical.flight_mask); the contact model counts it in
    its events (record flight_time). Over the gait after the transient both shares of the
    time in the air agree to the sampling: each flight's two ends are each located to one
    sample interval dt, so per step the sampled share can be off by 2 dt / step period."""
    from rimless.hybrid.simulate import simulate
    from rimless.plotting.physical import flight_mask

    dt = 2e-3
    p = Params(contact="flight") if math.isinf(mu) else Params(contact="flight", mu=mu)
    r = simulate(p, 25.0, dense=dt)
    tr, s = r.trajectory, r.steps
    keep = tr.t >= 20.0
    first = int(np.searchsorted(s.t, 20.0))
    recorded = s.flight_time[first:].sum() / s.step_period[first:].sum()
    assert recorded > 0.1  # the gait flies: the comparison is not vacuous
    sampled = flight_mask(SimpleNamespace(t=tr.t[keep], y=tr.y[keep], mode=None), p).mean()
    assert abs(sampled - recorded) <= 2 * dt / s.step_period[first:].mean()
