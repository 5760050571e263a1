"""``report.html`` renders (issue 26.6): the markdown through a real renderer
(markdown-it-py), a table of contents, the claims table linking to the embedded figures;
checked in headless Chromium, which must lay out the table and the headings."""

import json
import re
import shutil
import subprocess

import numpy as np
import pytest

from rimless.experiments.paper.report import _blocks_html_demo, render_html


def _png(path, color):
    from PIL import Image

    Image.new("RGB", (240, 120), color).save(path)


@pytest.fixture
def page(tmp_path):
    _png(tmp_path / "fig3_gait.png", (40, 90, 200))
    _png(tmp_path / "fig6_bif.png", (200, 90, 40))
    text = _blocks_html_demo()
    out = render_html(text, tmp_path)
    (tmp_path / "report.html").write_text(out)
    return tmp_path / "report.html", out


def test_markdown_is_rendered_not_shown(page):
    _, out = page
    body = out.split("<body>", 1)[1]
    assert "**" not in body and "`" not in body  # emphasis and code rendered, not literal
    assert "<strong>" in body and "<code>" in body
    assert body.count("<table>") == 1 and "<th>verdict</th>" in body
    assert "<td class='reproduced'>reproduced</td>" in body
    assert "<td class='partly'>partly (not decisive" in body
    assert "<p class='banner'>Quick run (--quick)" in body
    # only a verdict cell takes a verdict's colour, not a criterion that begins with one
    assert "<td>reproduced when the run is period-1</td>" in body


def test_table_of_contents_and_figure_links(page):
    _, out = page
    nav = re.search(r"<nav class='toc'>(.*?)</nav>", out, flags=re.S)
    assert nav is not None
    ids = re.findall(r'<h[23] id="([^"]+)"', out)
    assert ids and re.findall(r"href='#([^']+)'", nav.group(1)) == ids
    # the claims table's figure cells link to the embedded figures
    assert '<a href="#fig-fig3_gait">fig3_gait</a>' in out
    assert "<figure id='fig-fig3_gait'>" in out and "<figure id='fig-fig6_bif'>" in out
    assert out.count("data:image/png;base64,") == 2
    assert "<em>Fig. 3: the gait.</em>" not in out  # the caption line is the figcaption


_LAYOUT = """<script>
const r = e => { const b = e.getBoundingClientRect();
  return [b.left, b.top, b.width, b.height, parseFloat(getComputedStyle(e).fontSize)]; };
document.body.insertAdjacentHTML("beforeend", "<pre id='layout'>" + JSON.stringify({
  table: r(document.querySelector("table")),
  rows: document.querySelectorAll("table tr").length,
  h1: r(document.querySelector("h1")), h2: [...document.querySelectorAll("h2")].map(r),
  p: r(document.querySelector("p")), toc: r(document.querySelector("nav.toc")),
  good: r(document.querySelector("td.reproduced"))}) + "</pre>");
</script>"""


def test_report_html_lays_out_in_chromium(page, tmp_path):
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    if chromium is None:
        pytest.skip("no Chromium installed (Debian's chromium package); .ci/run installs it")
    path, out = page
    probe = tmp_path / "probe.html"
    probe.write_text(out.replace("</body>", _LAYOUT + "</body>"))
    args = [chromium, "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic",
            "--no-first-run", "--disable-background-networking", "--disable-component-update",
            "--disable-sync", f"--user-data-dir={tmp_path / 'profile'}",
            "--window-size=1200,1400", "--hide-scrollbars"]
    dom = subprocess.run([*args, "--dump-dom", probe.as_uri()], check=True,
                         capture_output=True, text=True, timeout=120).stdout
    lay = json.loads(re.search(r"<pre id=\"layout\">(.*?)</pre>", dom, flags=re.S).group(1)
                     .replace("&quot;", '"'))
    # a laid-out table (header and two rows), headings larger than the text, the contents
    assert lay["rows"] == 3 and lay["table"][2] > 300 and lay["table"][3] > 40
    assert lay["h1"][4] > lay["p"][4] and all(h[4] > lay["p"][4] for h in lay["h2"])
    assert lay["toc"][3] > 40 and lay["toc"][1] < lay["table"][1]
    shot = tmp_path / "shot.png"
    subprocess.run([*args, f"--screenshot={shot}", path.as_uri()], check=True,
                   capture_output=True, timeout=120)
    from PIL import Image

    with Image.open(shot) as im:
        a = np.asarray(im.convert("RGB"), dtype=int)
    # the table is drawn where it was laid out: its cell borders (#bbb) run across it ...
    x0, y0, w, h = (int(v) for v in lay["table"][:4])
    tab = a[y0:y0 + h, x0:x0 + w]
    border = (np.abs(tab - 187).max(axis=2) <= 12).mean(axis=1)
    assert (border > 0.8).sum() >= 3, "fewer than 3 horizontal cell borders"
    # ... with the reproduced verdict's green cell (#d9f2d9) ...
    gx, gy, gw, gh = (int(v) for v in lay["good"][:4])
    cell = a[gy + 2:gy + gh - 2, gx + 2:gx + gw - 2].reshape(-1, 3)
    assert (np.abs(cell - [217, 242, 217]).max(axis=1) <= 6).mean() > 0.5
    # ... and the h1 is dark text on white
    hx, hy, hw, hh = (int(v) for v in lay["h1"][:4])
    head = a[hy:hy + hh, hx:hx + hw].mean(axis=2)
    assert (head < 100).mean() > 0.02 and (head > 230).mean() > 0.5


def test_plane_legend_covers_no_data(tmp_path):
    """The (slope, c) figure's legend sits below the panels, not over the class map."""
    import types

    import pandas as pd

    from rimless.plotting.figures import plot_plane

    slopes, cs = np.linspace(0.05, 0.25, 11), np.linspace(1.0, 6.0, 6)
    classes = pd.DataFrame([(s, c, "period-1" if c > 2 else "period-2" if s > 0.1 else
                             "fell_back") for s in slopes for c in cs],
                           columns=["slope", "c", "class"])
    none = types.SimpleNamespace(points=[])
    panels = [{"rd": 0.045, "k": k, "classes": classes, "pd": none, "folds": []}
              for k in (500.0, 800.0)]
    fig = plot_plane(panels, tmp_path / "plane.png", c_table=5.0)
    fig.canvas.draw()
    r = fig.canvas.get_renderer()
    (leg,) = fig.legends
    box = leg.get_window_extent(r)
    assert all(box.y1 <= ax.get_window_extent(r).y0 for ax in fig.axes)
    assert not any(ax.get_legend() for ax in fig.axes)
    texts = [t.get_text() for t in leg.get_texts()]
    assert "period-1" in texts and "falls / fails" in texts and "Table I's c = 5 N s/m" in texts
