"""``rimless paper --quick`` end to end, the report tied to the model, and the animation."""

import json
import shutil
import subprocess

import numpy as np
import pandas as pd
import pytest

from rimless.cli import main

STEMS = ["fig3_gait_slope018", "fig4_gait_slope013", "fig5_slope_sweep", "fig6_bifurcation",
         "fig7_continuation_slope", "fig8_continuation_c", "fig9_feasibility"]


@pytest.fixture(scope="module")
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
        assert len(df) > 10, stem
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
    ("fig6_bifurcation", ["slope", "class", "step", "step_period", "th1dot_plus",
                          "t1_minus_t2", "tpe_minus_t2"]),
    ("fig9_feasibility", ["slope", "status", "normal_force_min", "unilateral_status"]),
])
def test_data_columns_and_values(paper_dir, stem, columns):
    df = pd.read_csv(paper_dir / f"{stem}.csv")
    assert set(columns) <= set(df.columns)
    num = df[[c for c in columns if df[c].dtype.kind == "f"]]
    if stem.startswith(("fig5", "fig6")):
        walking = df["class"].str.startswith("period-")
        assert np.isfinite(num[walking].to_numpy()).all()
    else:
        assert np.isfinite(num.to_numpy()).all()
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
    assert html.count("data:image/png;base64,") == len(STEMS)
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
