"""``rimless paper --quick`` end to end, the report tied to the model, and the animation."""

import json
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from rimless.cli import main

STEMS = ["fig3_gait_slope018", "fig4_gait_slope013", "fig4_gait_slope013_lowc",
         "fig5_slope_sweep", "fig6_bifurcation", "fig10_lyapunov", "fig7_continuation_slope",
         "fig8_continuation_c", "fig9_feasibility"]


# session-scoped, every test using it in this file, which is one xdist group (conftest.py):
# computed once per test run (a module-scoped fixture was set up twice in one worker, torn
# down between two parametrized tests; before conftest's groups reached the xdist workers,
# this one was computed on both workers, 83 s each)
@pytest.fixture(scope="session")
def paper_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    assert main(["paper", "--out", str(out), "--quick"]) == 0
    return out


def test_every_figure_and_data_file(paper_dir):
    for stem in STEMS:
        png, pdf, csv = (paper_dir / f"{stem}.{e}" for e in ("png", "pdf", "csv"))
        assert png.stat().st_size > 30_000, stem
        assert pdf.stat().st_size > 10_000, stem
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        assert pdf.read_bytes()[:5] == b"%PDF-"
        df = pd.read_csv(csv)
        # the Lyapunov scan has one row per slope of its window (9 in --quick)
        assert len(df) >= (9 if stem == "fig10_lyapunov" else 10), stem
    from PIL import Image
    for stem in STEMS:
        with Image.open(paper_dir / f"{stem}.png") as im:
            w, h = im.size
            assert w >= 900 and h >= 600  # 200 dpi
            assert im.info.get("dpi", (200,))[0] >= 150


@pytest.mark.parametrize("stem,columns", [
    ("fig3_gait_slope018", ["t", "th1", "th1dot", "ankle_angle", "radius"]),
    ("fig4_gait_slope013", ["t", "th1", "th1dot", "ankle_angle", "radius"]),
    ("fig5_slope_sweep", ["rd", "k", "slope", "class", "step", "step_period", "step_speed"]),
    ("fig6_bifurcation", ["c", "slope", "class", "step", "step_period", "th1dot_plus",
                          "t1_minus_t2", "tpe_minus_t2"]),
    ("fig10_lyapunov", ["slope", "status", "class", "lyapunov", "lyapunov_unc"]),
    ("fig9_feasibility", ["slope", "status", "normal_force_min", "unilateral_status"]),
])
def test_data_columns_and_values(paper_dir, stem, columns):
    df = pd.read_csv(paper_dir / f"{stem}.csv")
    assert set(columns) <= set(df.columns)
    num = df[[c for c in columns if df[c].dtype.kind == "f"]]
    if stem.startswith(("fig5", "fig6")):
        walking = df["class"].str.startswith("period-")
        assert np.isfinite(num[walking].to_numpy()).all()
    elif stem.startswith("fig10"):  # an exponent wherever the scan walked, none elsewhere
        assert (np.isfinite(df.lyapunov) == (df.lyapunov_status == "ok")).all()
        assert (df.lyapunov_unc[df.lyapunov_status == "ok"] >= 0).all()
    else:
        assert np.isfinite(num.to_numpy()).all()
    if stem == "fig6_bifurcation":  # Table I's c and c_low, derived from the doubling
        c_low = json.loads((paper_dir / "run.json").read_text())["config"]["c_low"]
        assert sorted(df.c.unique()) == [c_low, 5.0]
    if stem == "fig5_slope_sweep":
        assert sorted(df.rd.unique()) == [0.025, 0.035, 0.045]
        assert sorted(df.k.unique()) == [300, 500, 800, 1200]
        assert df.slope.min() == pytest.approx(0.05) and df.slope.max() == pytest.approx(0.35)
    if stem.startswith("fig3"):
        assert df.t.min() >= 20.0 and df.t.max() >= 29.9


def test_reports_exist_and_list_every_claim(paper_dir):
    md = (paper_dir / "report.md").read_text()
    html = (paper_dir / "report.html").read_text()
    assert len(md) > 3000 and len(html) > 100_000  # figures embedded
    from rimless.experiments.paper import physical  # its section's figures, where it ran
    extra = len(physical.FIGURES) if physical.availability() is None else 0
    # the paper's figures, the physical wheel's, the (slope, c) plane and its Lyapunov
    # panel, the basin map, the rough terrain's MFPT map: each embedded once, each one the
    # Markdown shows
    n_img = html.count("data:image/png;base64,")
    assert n_img == len(STEMS) + extra + 4
    assert n_img == md.count("![")
    for stem in ("plane_slope_c", "plane_lyapunov", "basins_slope013_c2"):
        assert f"]({stem}.png)" in md and (paper_dir / f"{stem}.png").is_file()
    claims = json.loads((paper_dir / "claims.json").read_text())["claims"]
    sections = {c["section"] for c in claims}
    assert sections == {"III-A", "III-B", "III-C"}
    assert len(claims) >= 10
    assert all(c["verdict"] in ("reproduced", "partly", "not reproduced") for c in claims)
    for c in claims:
        assert c["claim"][:40] in md


@pytest.mark.parametrize("slope", ["0.18", "0.13"])
def test_report_numbers_equal_rimless_simulate(paper_dir, slope, capsys):
    """Ties the report to the model: the numbers it quotes are what `rimless simulate`
    prints for the same parameters."""
    quoted = json.loads((paper_dir / "claims.json").read_text())["gaits"][slope]
    assert main(["simulate", "--slope", slope, "--json"]) == 0
    sim = json.loads(capsys.readouterr().out)
    last = sim["steps"][-1]
    assert quoted["period"] == sim["period"]
    assert quoted["status"] == sim["status"]
    for key in ("th1dot_plus", "step_period", "step_speed", "r_min", "r_max",
                "normal_force_min"):
        assert quoted[key] == last[key], key
    md = (paper_dir / "report.md").read_text()
    assert f"{last['th1dot_plus']:.6f}" in md and f"{last['step_speed']:.6f}" in md


def test_report_html_renders_in_chromium(paper_dir, tmp_path):
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        pytest.skip("no Chromium installed (Debian's chromium package); .ci/run installs it")
    shot = tmp_path / "report.png"
    subprocess.run([chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
                    "--no-first-run", "--disable-background-networking",
                    "--disable-component-update", "--disable-sync",
                    f"--user-data-dir={tmp_path / 'profile'}", f"--screenshot={shot}",
                    "--window-size=1200,2000", (paper_dir / "report.html").as_uri()],
                   check=True, capture_output=True, timeout=120)
    from PIL import Image
    with Image.open(shot) as im:
        a = np.asarray(im.convert("L"), dtype=float)
    assert a.shape[0] >= 1000
    assert a.std() > 20  # not a blank page
    assert (a < 100).mean() > 0.005  # there is dark text and lines


@pytest.mark.parametrize("suffix", [".gif", ".mp4"])
def test_animation(tmp_path, suffix, capsys):
    out = tmp_path / f"walk{suffix}"
    assert main(["animate", "--out", str(out), "--seconds", "0.4", "--fps", "10",
                 "--slope", "0.18"]) == 0
    assert out.stat().st_size > 5_000
    if suffix == ".gif":
        from PIL import Image
        with Image.open(out) as im:
            assert im.n_frames >= 3
            assert im.info["duration"] == 100  # real time: 1/fps s per frame
    else:
        assert out.read_bytes()[4:8] == b"ftyp"


def test_animation_bad_input(capsys):
    assert main(["animate", "--out", "walk.avi"]) == 2
    assert "expected a .gif or .mp4" in capsys.readouterr().err


# ---- provenance and the --quick banner ---------------------------------------------------------
def _head(repo):
    return subprocess.run(["git", "-C", str(repo), "rev-parse", "HEAD"], capture_output=True,
                          text=True).stdout.strip()


def test_run_json_and_reports_carry_provenance(paper_dir):
    from datetime import datetime

    import rimless

    prov = json.loads((paper_dir / "run.json").read_text())["provenance"]
    assert set(prov) == {"package", "version", "revision", "command", "date"}
    assert prov["version"] == rimless.__version__
    # the command as the user would type it, not the test runner's argv
    assert prov["command"] == f"rimless paper --out {paper_dir} --quick"
    assert datetime.fromisoformat(prov["date"]).tzinfo is not None
    md = (paper_dir / "report.md").read_text()
    html = (paper_dir / "report.html").read_text()
    for text in (md, html):
        assert prov["revision"] in text and prov["command"] in text and prov["date"] in text
    assert json.loads((paper_dir / "claims.json").read_text())["provenance"] == prov


def test_quick_report_says_so_at_the_top(paper_dir):
    md = (paper_dir / "report.md").read_text().splitlines()
    assert md[0].startswith("# ")
    top = "\n".join(md[1:4])
    assert "Quick run" in top and "coarse grid" in top
    assert "class='banner'>Quick run" in (paper_dir / "report.html").read_text()


def test_full_report_has_no_quick_banner():
    from rimless.experiments.paper.report import quick_banner
    from rimless.experiments.paper.run import PaperConfig

    assert quick_banner(PaperConfig(quick=False)) is None
    assert "coarse grid" in quick_banner(PaperConfig(quick=True))


def test_revision_is_the_projects_not_the_working_directorys(tmp_path, monkeypatch):
    import rimless
    from rimless.provenance import git_revision

    pkg = Path(rimless.__file__).resolve().parent
    other = tmp_path / "elsewhere"
    other.mkdir()
    git = ["git", "-c", "user.name=t", "-c", "user.email=t@t"]
    subprocess.run(git + ["init", "-q", str(other)], check=True)
    (other / "pyproject.toml").write_text('[project]\nname = "other"\n')
    subprocess.run(git + ["-C", str(other), "add", "."], check=True)
    subprocess.run(git + ["-C", str(other), "commit", "-qm", "x"], check=True)
    monkeypatch.chdir(other)
    rev = git_revision()
    assert _head(other) not in rev
    project = pkg.parent.parent
    if (project / ".git").exists():
        assert rev.split()[0] == _head(project)
    # a package folder inside somebody else's checkout: never that checkout's commit
    fake = other / "src" / "rimless"
    fake.mkdir(parents=True)
    assert _head(other) not in git_revision(fake)


def test_command_line_outside_the_cli(monkeypatch):
    from rimless.provenance import command_line

    monkeypatch.setattr("sys.argv", ["/x/bin/myscript.py", "--a", "b c"])
    assert command_line() == "/x/bin/myscript.py --a 'b c'"


# ---- the report's criteria ---------------------------------------------------------------------
def _curve(slopes, speeds, classes, n_last=4):
    from rimless import BatchResult

    df = pd.DataFrame({"slope": slopes, "class": classes, "step_speed_mean": speeds})
    last = np.repeat(np.asarray(speeds, float)[:, None, None], n_last, axis=1)
    return BatchResult(df, last, ("step_speed",), ("slope",))


def test_speed_jump_only_between_adjacent_walking_slopes():
    from rimless.experiments.paper.report import speed_jumps

    x = np.round(np.arange(0.10, 0.30001, 0.01), 6)
    v = 1.0 + 0.01 * np.arange(x.size)  # smooth: 0.01 m/s per grid step
    cls = ["period-1"] * x.size
    # a 2.5 % rise across a run of three failed slopes is no jump (no curve is there) ...
    for i in (5, 6, 7):
        cls[i] = "fell_back"
    v[8:] += 0.025 * v[4]
    # ... a +32 % rise between two adjacent walking slopes is
    v[15:] += 0.32 * v[14]
    jumps = [j for j in speed_jumps(_curve(x, v, cls), 4) if j["jump"]]
    assert [round(j["slope"], 4) for j in jumps] == [0.245]
    assert jumps[0]["rel"] == pytest.approx((v[15] - v[14]) / v[14], rel=1e-12)
    # the same rise with one failure between: not adjacent walking slopes, no jump
    cls[14] = "scuffing"
    assert not [j for j in speed_jumps(_curve(x, v, cls), 4) if j["jump"]]


def test_not_converged_never_counts_as_multi_periodic():
    from rimless.experiments.paper.report import claim_energy, claim_route, class_counts

    lo = class_counts(["period-1", "not_converged", "not_converged", "fell_back"])
    hi = class_counts(["period-1"] * 40)
    assert lo["not_converged"] == 2 and lo["period>1"] == 0 and lo["failed"] == 1
    c = claim_energy(lo, hi)
    assert "period > 1" in c.criterion and "not converged" in c.criterion
    lo2 = class_counts(["period-1", "period-2", "not_converged", "fell_back"])
    assert claim_energy(lo2, hi).verdict != c.verdict
    # Fig. 6: a diagram of period-1 and not-converged runs shows no multi-cycle gait
    nc = class_counts(["period-1"] * 5 + ["not_converged"] * 5)
    route = claim_route(nc, nc, 5.0, 2.5, [0.3], [0.01], [0.07], "none")
    assert route.verdict == "not reproduced"
    # a positive exponent on the scan is no chaotic gait of the diagram: the class decides
    p2 = class_counts(["period-1"] * 5 + ["period-2"] * 2 + ["not_converged"] * 3)
    assert claim_route(p2, p2, 5.0, 2.5, [0.3], [0.01], [0.07], "none").verdict == "partly"
    ch = class_counts(["period-1"] * 5 + ["period-2"] * 2 + ["aperiodic"] * 3)
    assert claim_route(ch, ch, 5.0, 2.5, [0.3], [0.01], [0.07], "none").verdict == \
        "reproduced"


def test_verdict_within_uncertainty_says_so():
    from rimless.experiments.paper.report import Check, claim_rd025

    counts = {"period-1": 10, "period>1": 0, "aperiodic": 0, "not_converged": 0,
              "too_short": 0, "failed": 0}
    clear = claim_rd025([0.01, 0.03], [0.1, 0.2], counts)
    assert clear.verdict == "reproduced" and clear.note == ""
    close = claim_rd025([0.01, 0.05 - 1e-7], [0.1, 0.2], counts)
    assert close.verdict == "reproduced"
    assert "within its uncertainty" in close.note and "either way" in close.note
    chk = Check("x", 1.0, 0.9, 0.05)
    assert chk.passes and chk.decisive
    assert not Check("x", 1.0, 0.9, 0.2).decisive


def _period2_kw(**kw):
    base = dict(cls_table="period-1", cls_low="period-2", c_table=5.0, c_low=2.5,
                pd_values=[2.6969], mu_table=np.array([0.5, -0.3, -0.1]), summary="s")
    return {**base, **kw}


def _counts(**kw):
    base = {"period-1": 0, "period>1": 0, "aperiodic": 0, "not_converged": 0,
            "too_short": 0, "failed": 0}
    return {**base, **kw}


def _jumps(*slopes):
    from rimless.experiments.paper.report import Check

    return [{"slope": s, "lo": s - 0.0005, "hi": s + 0.0005, "rel": 0.3, "jump": True,
             "check": Check("c", 1.0, 0.1, 1e-6)} for s in slopes]


CLAIM_CASES = [  # (claim function, data giving one verdict, the same data changed)
    ("claim_period1", dict(cls="period-1", summary="s", multipliers=[0.4, 0.3]),
     dict(cls="period-2", summary="s", multipliers=[0.4, 0.3])),
    ("claim_period1", dict(cls="period-1", summary="s", multipliers=[0.4, 0.3]),
     dict(cls="period-1", summary="s", multipliers=[1.2, 0.3])),
    ("claim_mapping", dict(n_off=0, n_steps=100), dict(n_off=3, n_steps=100)),
    ("claim_radius", dict(r_lo=0.040, r_hi=0.044, rd=0.045, nf_min=1.0, r_unc=1e-6,
                          f_unc=1e-5),
     dict(r_lo=0.040, r_hi=0.0453, rd=0.045, nf_min=-0.8, r_unc=1e-6, f_unc=1e-5)),
    ("claim_period2", _period2_kw(), _period2_kw(cls_table="period-2")),
    ("claim_period2", _period2_kw(), _period2_kw(pd_values=[])),
    ("claim_energy", dict(lo=_counts(**{"period-1": 10, "period>1": 5}),
                          hi=_counts(**{"period-1": 40})),
     dict(lo=_counts(**{"period-1": 10, "not_converged": 5}), hi=_counts(**{"period-1": 40}))),
    ("claim_rd025", dict(spreads=[0.01, 0.02], slopes=[0.1, 0.2], counts=_counts()),
     dict(spreads=[0.01, 0.2], slopes=[0.1, 0.2], counts=_counts())),
    ("claim_rd035", dict(jumps={300.0: _jumps(0.26), 500.0: _jumps(0.28)},
                         counts_low=_counts(), step=0.001),
     dict(jumps={300.0: _jumps(0.29), 500.0: _jumps(0.27)}, counts_low=_counts(),
          step=0.001)),
    ("claim_rd045", dict(jumps={300.0: _jumps(0.26), 500.0: _jumps(0.27)}, top_035=0.1,
                         counts_low=_counts(**{"period>1": 30}), counts_low025=_counts(),
                         step=0.001),
     dict(jumps={300.0: _jumps(0.26), 500.0: _jumps(0.27)}, top_035=0.5,
          counts_low=_counts(**{"not_converged": 30}), counts_low025=_counts(), step=0.001)),
    ("claim_route", dict(counts_table=_counts(**{"period-1": 5}),
                         counts_low=_counts(**{"period-1": 5, "period>1": 3, "aperiodic": 2}),
                         c_table=5.0, c_low=2.5, lyap=[0.4], lyap_unc=[0.01],
                         lyap_slopes=[0.07], bifs=""),
     dict(counts_table=_counts(**{"period-1": 5}),
          counts_low=_counts(**{"period-1": 5, "period>1": 3, "not_converged": 2}),
          c_table=5.0, c_low=2.5, lyap=[0.4], lyap_unc=[0.01], lyap_slopes=[0.07], bifs="")),
    ("claim_t1t2", dict(dt_table=[0.001, 0.002], T_table=[0.2, 0.2], boundary_share=0.0,
                        dt_low=[], T_low=[], c_table=5.0, c_low=2.5),
     dict(dt_table=[0.03, 0.03], T_table=[0.2, 0.2], boundary_share=0.0, dt_low=[],
          T_low=[], c_table=5.0, c_low=2.5)),
    # the potential-energy-peak verdict (hand-written "partly" before): from the data now
    ("claim_pe_peak", dict(dpe_table=[0.004, 0.006], T_table=[0.2, 0.2], dpe_low=[],
                           T_low=[], c_table=5.0, c_low=2.5),
     dict(dpe_table=[0.02, 0.02], T_table=[0.2, 0.2], dpe_low=[], T_low=[], c_table=5.0,
          c_low=2.5)),
    ("claim_pe_peak", dict(dpe_table=[0.02, 0.02], T_table=[0.2, 0.2], dpe_low=[], T_low=[],
                           c_table=5.0, c_low=2.5),
     dict(dpe_table=[0.05, 0.06], T_table=[0.2, 0.2], dpe_low=[], T_low=[], c_table=5.0,
          c_low=2.5)),
]


@pytest.mark.parametrize("name,a,b", CLAIM_CASES,
                         ids=[f"{c[0]}-{i}" for i, c in enumerate(CLAIM_CASES)])
def test_every_verdict_follows_its_data(name, a, b):
    from rimless.experiments.paper import report

    fn = getattr(report, name)
    ca, cb = fn(**a), fn(**b)
    assert ca.verdict in report.VERDICTS and cb.verdict in report.VERDICTS
    assert ca.verdict != cb.verdict
    assert ca.criterion and ca.criterion == cb.criterion  # the rule is printed, unchanged


def test_report_prints_a_criterion_beside_every_verdict(paper_dir):
    claims = json.loads((paper_dir / "claims.json").read_text())["claims"]
    md = (paper_dir / "report.md").read_text()
    assert "| criterion | verdict |" in md
    for c in claims:
        assert len(c["criterion"]) > 20 and c["criterion"][:40] in md
    fig4, = [c["model"] for c in claims if c["claim"].startswith("At slope 0.13 rad")]
    fig6, = [c["model"] for c in claims if c["claim"].startswith("At r_d = 0.045 m, k = 800")]
    c_low = json.loads((paper_dir / "run.json").read_text())["config"]["c_low"]
    for text in (fig4, fig6):  # what the model gives at Table I's c and at c_low
        assert "c = 5" in text and f"c = {c_low:g}" in text
    assert "period doubling at c = 2.69" in fig4
    assert "Lyapunov" in fig6 and "confirmed chaotic" in fig6
    # c_low follows from that doubling by the stated rule, not from a value picked by hand
    from rimless.experiments.paper.run import C_LOW_FRACTION
    assert c_low == round(C_LOW_FRACTION * 2.696901, 4)   # the doubling the report quotes
    for c in claims:  # every criterion says where its numbers come from
        assert len(c["sources"]) > 10 and c["sources"][:30] in md


# ---- figure rules checkable from data ----------------------------------------------------------
def _diagram(n_last=4):
    rows = []
    for i, (x, cls, sweep) in enumerate([(0.10, "fell_back", "forward"),
                                         (0.11, "period-1", "forward"),
                                         (0.12, "period-2", "forward"),
                                         (0.13, "period-8", "forward"),
                                         (0.14, "aperiodic", "forward"),
                                         (0.15, "scuffing", "forward"),
                                         (0.12, "period-1", "backward"),
                                         (0.15, "scuffing", "backward")]):
        r = {"slope": x, "class": cls, "sweep": sweep,
             "status": cls if not cls.startswith(("period", "aperiodic")) else "ok"}
        for j in range(n_last):
            ok = r["status"] == "ok"
            r[f"th1dot_plus_{j}"] = 4.0 + i * 0.1 + 0.01 * j if ok else np.nan
            r[f"step_period_{j}"] = 0.2 + 0.001 * j if ok else np.nan
        rows.append(r)
    from rimless import BatchResult

    return BatchResult.from_pandas(pd.DataFrame(rows), ("th1dot_plus", "step_period"), n_last)


def test_bifurcation_failures_only_in_the_strip():
    import matplotlib.colors as mc

    from rimless.plotting.figures import _FAIL_COLOR, period_color, plot_bifurcation

    df = _diagram()
    fig, axes = plot_bifurcation(df, "slope", n_last=4)
    strip = [a for a in fig.axes if a not in list(axes)]
    assert len(strip) == 1
    failed = {0.10, 0.15}
    for ax in axes:
        for line in ax.get_lines():
            assert not failed & {round(float(v), 6) for v in line.get_xdata()}
            assert np.isfinite(np.asarray(line.get_ydata(), float)).all()
    marked = {round(float(v), 6) for ln in strip[0].get_lines() for v in ln.get_xdata()}
    assert marked == failed
    assert {t.get_text() for t in strip[0].get_yticklabels()} == {"fell back", "scuffing"}
    shapes = {ln.get_marker() for ln in strip[0].get_lines()}
    assert len(shapes) == 2  # one marker per failure status
    # period classes: eight distinct colours, none the failures' colour
    cols = [mc.to_hex(period_color(p)) for p in range(1, 9)]
    assert len(set(cols)) == 8 and mc.to_hex(_FAIL_COLOR) not in cols
    # backward sweeps hollow, forward filled
    back = [ln for ln in axes[0].get_lines() if "(backward)" in ln.get_label()]
    fwd = [ln for ln in axes[0].get_lines() if "(forward)" in ln.get_label()]
    assert back and fwd
    assert all(ln.get_markerfacecolor() == "none" for ln in back)
    assert all(ln.get_markerfacecolor() != "none" for ln in fwd)
    import matplotlib.pyplot as plt
    plt.close(fig)


def _store(ks=(300.0, 800.0), slopes=(0.1, 0.11, 0.12, 0.13, 0.14, 0.15, 0.16)):
    import xarray as xr

    from rimless.models.compliant.model import SPEC
    from rimless.sweeps.engine import status_codes

    codes = status_codes(SPEC)
    st = np.zeros((len(ks), len(slopes)), dtype=np.int8)
    per = np.ones_like(st, dtype=np.int16)
    per[0, 2] = 2
    per[1, 3] = 0
    st[1, 0] = codes.index("fell_back")
    spd = np.full(st.shape, 1.0)
    return xr.Dataset({"status": (("k", "slope"), st), "period": (("k", "slope"), per),
                       "step_speed_mean": (("k", "slope"), spd)},
                      coords={"k": list(ks), "slope": list(slopes)},
                      attrs={"status_codes": json.dumps(codes)})


def test_sweep_maps_categorical_axes_colours_and_legend():
    import matplotlib.colors as mc
    import matplotlib.pyplot as plt

    from rimless.plotting.figures import plot_sweep_maps

    fig = plot_sweep_maps(_store(), "slope", "k")
    ax = fig.axes[0]
    # two k values: two equal categorical cells, labelled with the values
    assert list(ax.get_yticks()) == [0.0, 1.0]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["300", "800"]
    assert ax.get_ylim()[1] - ax.get_ylim()[0] == pytest.approx(2.0)
    names = [t.get_text() for t in ax.get_legend().get_texts()]
    assert names == ["period-1", "period-2", "no period", "fell back"]
    faces = {n: mc.to_hex(p.get_facecolor()) for n, p in
             zip(names, ax.get_legend().get_patches())}
    assert faces["period-1"] != faces["period-2"]
    assert len(set(faces.values())) == 4
    plt.close(fig)


def test_sweep_maps_select_exactly():
    from rimless import ParameterError
    from rimless.plotting.figures import plot_sweep_maps

    ds = _store(ks=(300.0, 500.0, 800.0)).expand_dims(c=[2.5, 5.0])
    import matplotlib.pyplot as plt
    plt.close(plot_sweep_maps(ds, "slope", "k", {"c": 5.0}))
    with pytest.raises(ParameterError, match="2.5, 5"):
        plot_sweep_maps(ds, "slope", "k", {"c": 3.5})


def test_phase_portrait_draws_impacts_dashed_not_as_flow():
    import matplotlib.pyplot as plt

    from rimless.plotting.paper import phase_portrait

    df = pd.DataFrame({"step": [0, 0, 0, 1, 1, 1, 2, 2],
                       "th1": [0.5, 0.0, 0.3, -0.2, 0.1, 0.3, -0.2, 0.0],
                       "th1dot": [3.0, 2.5, 3.5, 4.0, 3.1, 3.5, 4.0, 3.0]})
    fig, ax = plt.subplots()
    phase_portrait(ax, df)
    flow, jump = ax.get_lines()
    fx = np.asarray(flow.get_xdata(), float)
    # the flow breaks at each impact: no segment joins the end of a step to the next start
    runs = np.split(fx, np.flatnonzero(np.isnan(fx)))
    assert len(runs) == 3
    assert jump.get_linestyle() == "--"
    jx = np.asarray(jump.get_xdata(), float)
    assert list(jx[np.isfinite(jx)]) == [0.3, -0.2, 0.3, -0.2]
    plt.close(fig)


def test_branch_labels_merge_where_they_would_overlap():
    import matplotlib.pyplot as plt

    from rimless.analysis import Branch
    from rimless.analysis.continuation import Bifurcation, BranchPoint
    from rimless.plotting.figures import plot_branch

    def branch(x0, x1, folds):
        b = Branch("slope", 1)
        for x in np.linspace(x0, x1, 20):
            b.points.append(BranchPoint(x, np.array([0.0, 3 + 10 * x, 0.0]),
                                        np.array([0.5, 0.1, 0.1]), 1))
        b.bifurcations += [Bifurcation("fold", f, np.array([0.0, 3 + 10 * f, 0.0]),
                                       np.array([1.0]), 1) for f in folds]
        return b
    down = branch(0.06, 0.2, [0.0652, 0.0679, 0.0736])  # three close together
    up = branch(0.2, 0.35, [0.0744, 0.30])  # a fourth close one on the other branch
    fig, ax = plt.subplots()
    plot_branch([down, up], ax=ax)
    texts = sorted(t.get_text() for t in ax.texts)
    assert texts == ["4 folds 0.0652-0.0744", "fold 0.3"]
    plt.close(fig)


# ---- options pass through ----------------------------------------------------------------------
def test_run_options_reach_every_simulation():
    """A step budget of 5 (SolverOptions.max_steps) is visible in every stage's runs."""
    from rimless import PeriodOptions, SolverOptions
    from rimless.experiments.paper import run as paper

    run = paper.RunOptions(period=PeriodOptions(transient=0.0),
                           solver=SolverOptions(max_steps=5))
    cfg = paper.PaperConfig(quick=True, slope_min=0.18, slope_max=0.19, rds=(0.045,),
                            ks=(800.0,), lyap_window=(0.18, 0.18), c_low=2.5)  # not derived
    res, df = paper.gait_data(0.18, cfg, run)
    assert res.steps.n == 5 and df.t.min() < 1.0  # transient 0 s: data from the start
    assert (paper.sweep_data(cfg, False, run).summary.n_steps == 5).all()
    assert (paper.diagram_low_c(cfg, False, run).summary.n_steps == 5).all()
    assert (paper.lyapunov_scan(cfg, False, run).summary.n_steps == 5).all()
    sweep = paper.sweep_data(cfg, False, run)
    for d in paper.feasibility(cfg, sweep, False, run):
        assert (d.summary.n_steps <= 5).all()
    assert (paper.sensitivity(cfg, run).n_steps == 5).all()
    import inspect
    sig = inspect.signature(paper.run_paper)
    assert sig.parameters["period"].kind is inspect.Parameter.KEYWORD_ONLY
    assert sig.parameters["solver"].kind is inspect.Parameter.KEYWORD_ONLY


def test_feasibility_lift_offs_only_in_the_strip():
    import matplotlib.pyplot as plt

    from rimless.experiments.paper.run import PaperConfig
    from rimless.plotting.paper import fig_feasibility

    df6 = pd.DataFrame({"slope": [0.1, 0.2, 0.3], "status": ["ok"] * 3,
                        "normal_force_min": [1.0, -2.0, -5.0],
                        "friction_ratio_max": [0.5, 0.4, 0.3]})
    uni = (pd.DataFrame({"slope": [0.1, 0.2, 0.3], "status": ["ok", "lift_off", "lift_off"],
                         "normal_force_min": [0.8, np.nan, np.nan]}),
           pd.DataFrame({"slope": [0.1, 0.2, 0.3], "status": ["lift_off"] * 3,
                         "normal_force_min": [np.nan] * 3}))
    fig = fig_feasibility(df6, uni, PaperConfig(quick=True))
    data, strip = fig.axes[0], fig.axes[1]
    for line in data.get_lines():
        assert np.isfinite(np.asarray(line.get_ydata(), float)).all()
    walkers = [float(x) for ln in data.get_lines() if ln.get_label().startswith("unilateral")
               for x in ln.get_xdata()]
    assert walkers == [0.1]  # only the run that walks has a force on the data axis
    lifted = sorted(float(x) for ln in strip.get_lines() for x in ln.get_xdata())
    assert lifted == [0.1, 0.2, 0.2, 0.3, 0.3]
    plt.close(fig)


def test_markdown_sections_become_report_blocks():
    """An analysis section's Markdown renders through the report's blocks: headings,
    paragraphs, one block per list item, pipe tables (header, separator dropped, rows) and
    images on their own line."""
    from rimless.experiments.paper.report import _md, markdown_blocks

    text = ("## The plane\n\nfirst line\nsecond line.\n\n- a: 1\n  continued\n- b: 2\n\n"
            "| x | y |\n|---|---|\n| 1 | 2 |\n| 3 | 4 |\n\n![the caption](plane.png)\n\n"
            "*the caption*\n\n### Below\ntail")
    blocks = markdown_blocks(text)
    assert blocks == [("h2", "The plane"), ("p", "first line second line."),
                      ("p", "- a: 1 continued"), ("p", "- b: 2"),
                      ("table", ["x", "y"], [["1", "2"], ["3", "4"]]),
                      ("img", "plane.png", "the caption"), ("h3", "Below"), ("p", "tail")]
    md = _md(blocks)
    assert "### Below" in md and "| 3 | 4 |" in md and "![the caption](plane.png)" in md


def test_report_has_the_rough_terrain_section(paper_dir):
    text = (paper_dir / "report.md").read_text()
    assert "## Rough terrain" in text and "terrain_mfpt_kc.png" in text
    assert (paper_dir / "terrain_mfpt_sd.csv").exists()


def test_rd035_and_rd045_count_jumps_alike():
    """One rule for "the curves have high-slope jumps" at both r_d (issue 24): at least
    half of the k, above the paper's 0.25 rad."""
    from rimless.experiments.paper.report import claim_rd035, claim_rd045

    one = {300.0: _jumps(0.26), 500.0: [], 800.0: [], 1200.0: []}
    two = {300.0: _jumps(0.26), 500.0: _jumps(0.27), 800.0: [], 1200.0: []}
    assert claim_rd035(one, _counts(), 0.001).verdict == "not reproduced"
    assert claim_rd035(two, _counts(), 0.001).verdict == "partly"
    quiet = dict(counts_low=_counts(), counts_low025=_counts(), step=0.001)
    assert claim_rd045(one, 0.0, **quiet).verdict == "not reproduced"
    assert claim_rd045(two, 0.0, **quiet).verdict == "partly"
    # a jump at 0.2425 (k 300 of the full run) is no high-slope jump for either
    below = {k: _jumps(0.2425) for k in (300.0, 500.0, 800.0, 1200.0)}
    assert claim_rd035(below, _counts(), 0.001).verdict == "not reproduced"
    assert claim_rd045(below, 0.0, **quiet).verdict == "not reproduced"


def test_plane_shows_the_second_branch_at_slope_010():
    """Table I at slope 0.10: the paper's start walks on a period-1 branch whose period
    doubling (c 2.74008, the continuation in c from c = 5) is not the PD curve's crossing
    there (2.39243, the full run's curve); the figure draws it as a filled diamond."""
    from rimless.experiments.paper.plane import PlaneConfig, _start_pd
    from rimless.plotting.figures import plot_plane

    cfg = PlaneConfig(quick=True)
    d = _start_pd(cfg, 0.045, 500.0, 0.10, [2.39243])
    assert d["c"] == pytest.approx(2.74008, abs=1e-4) and d["on_curve"] is False
    assert _start_pd(cfg, 0.045, 500.0, 0.10, [d["c"]])["on_curve"] is True
    classes = pd.DataFrame({"slope": [0.1, 0.1], "c": [2.0, 5.0],
                            "class": ["period-2", "period-1"]})

    class NoCurve:
        points: list = []

    fig = plot_plane([{"rd": 0.045, "k": 500.0, "classes": classes, "pd": NoCurve(),
                       "folds": [], "start_pd": [d]}], c_table=5.0)
    marks = [ln for ln in fig.axes[0].get_lines() if ln.get_marker() == "D"]
    assert len(marks) == 1 and marks[0].get_xdata()[0] == 0.10
    assert marks[0].get_markerfacecolor() not in ("none", "None")
    labels = fig.axes[0].get_legend_handles_labels()[1]
    assert "PD of the start's branch, off the PD curve" in labels
