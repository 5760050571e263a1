"""Two-parameter continuation of fold and period-doubling points (continuation2)."""

import dataclasses
import json
import math

import numpy as np
import pytest

import rimless
from rimless import Params
from rimless.analysis import MapResult, SectionMap, StepMap, continue_orbit
from rimless.analysis.continuation2 import continue_bifurcation
from rimless.cli import main
from rimless.hybrid.status import Status


@dataclasses.dataclass(frozen=True)
class _P:
    a: float = 2.5
    b: float = 0.0

    def replace(self, **kw):
        return dataclasses.replace(self, **kw)

    @classmethod
    def field_names(cls):
        return ("a", "b")


class _Map(SectionMap):
    def __init__(self, f, dim, params=_P()):
        self.f, self.dim, self.params = f, dim, params
        self.coords = tuple(f"s{i}" for i in range(dim))

    def with_params(self, params):
        return _Map(self.f, self.dim, params)

    def iterate(self, s, n=1):
        out = []
        s = np.asarray(s, float)
        for _ in range(n):
            s = self.f(s, self.params.a, self.params.b)
            out.append(s)
        return MapResult(np.array(out), Status.OK, "", np.ones(n))

    def guess(self, period=None):
        return np.full(self.dim, 0.5), 1


def _shifted_logistic(s, a, b):
    return a * s * (1 - s) + b


def test_pd_curve_of_the_shifted_logistic_map():
    """x -> a x (1 - x) + b: f'(x) = -1 at x = (a + 1) / (2a), so the PD curve is
    b = (a + 1)(3 - a) / (4a) (b = 0 at a = 3). The map is exact: the curve points lie on
    it to the differences' accuracy (~1e-8 in a 1e-4 stencil of a quadratic: exact up to
    round-off of 1e-16 / 1e-4; 1e-7 leaves margin)."""
    m = _Map(_shifted_logistic, 1, _P(2.5, 0.0))
    cv = continue_bifurcation(m, "period-doubling", "a", "b", (-0.1, 0.1), search=(2.5, 3.4),
                              max_points=30)
    assert cv.status == "ok" and len(cv.points) >= 10, cv.reason
    v = cv.values()
    np.testing.assert_allclose(v[:, 1], (v[:, 0] + 1) * (3 - v[:, 0]) / (4 * v[:, 0]),
                               atol=1e-7)
    assert v[:, 1].min() < -0.09 and v[:, 1].max() > 0.09  # both directions, to the box
    assert "left the parameter box" in cv.reason
    q = cv.at(0.05)
    a = q.values[0]
    assert (a + 1) * (3 - a) / (4 * a) == pytest.approx(0.05, abs=1e-9)
    assert cv.codim2 == []  # a 1-D map has no codim-2 points of these kinds


def _product(s, a, b):
    """(x, y) -> (a x (1 - x), b y (1 - y)): x doubles at a = 3 for every b, while y's
    fixed point 1 - 1/b has multiplier 2 - b: +1 at b = 1, -1 at b = 3."""
    return np.array([a * s[0] * (1 - s[0]), b * s[1] * (1 - s[1])])


def test_codim2_points_on_a_pd_curve():
    """Along the PD curve a = 3 of the product map, y's multiplier passes +1 at b = 1
    (fold-flip) and -1 at b = 3 (two multipliers at -1: 1:2 resonance). The 1:2 point is
    located on the curve (1e-8: the map is a polynomial, its differences exact to
    round-off). The fold-flip is y's transcritical crossing (y = 0 meets y = 1 - 1/b):
    there the curve's system is singular (the y row of P - s and its parameter derivatives
    all vanish), a trial point fails, and it stays flagged, interpolated between two curve
    points (steps ~0.1 in b: 1e-3 here) with NaN brackets."""
    m = _Map(_product, 2, _P(2.5, 2.0))
    cv = continue_bifurcation(m, "period-doubling", "a", "b", (0.5, 3.5), search=(2.5, 3.4),
                              max_points=60)
    np.testing.assert_allclose(cv.values()[:, 0], 3.0, atol=1e-8)
    kinds = {c.type: c for c in cv.codim2}
    assert set(kinds) == {"fold-flip", "1:2 resonance"}
    ff, r12 = kinds["fold-flip"], kinds["1:2 resonance"]
    assert ff.values[1] == pytest.approx(1.0, abs=1e-3)
    assert np.isnan(ff.bracket).all() and not ff.located and "not located" in ff.note
    assert r12.located and max(r12.bracket) < 1e-8
    np.testing.assert_allclose(r12.values, (3.0, 3.0), atol=1e-8)


# closed-form codim-2 points of polynomial maps (``_Map``: params a, b), each located on
# its curve to 1e-8: the maps are polynomials of degree <= 3, so the fourth-order
# Jacobians and the normal-form stencils (exact to degree 5 and 6) are exact to round-off
def _cusp(s, a, b):
    """x -> x + a + b x - x^3 (y -> y / 2 + x^2 tilts the eigenvector): folds where
    b = 3 x^2, a = -2 x^3; the quadratic coefficient is -3 x (times a positive factor):
    the cusp is at x = 0, (a, b) = (0, 0)."""
    x, y = s
    return np.array([x + a + b * x - x ** 3, 0.5 * y + x ** 2])


def _bt(s, a, b):
    """(x, y) -> (x + y, y + a + b y + x^2 + x y): the fold curve is a = 0 (x = y = 0)
    with DP = [[1, 1], [0, 1 + b]]: 1:1 resonance (a Jordan block) at b = 0, fold-flip at
    b = -2. The quadratic coefficient is -1/b there: a pole at the 1:1 point, not a cusp."""
    x, y = s
    return np.array([x + y, y + a + b * y + x ** 2 + x * y])


def _gflip(s, a, b):
    """(x, y) -> (-(1 + a) x + y + b x^3, y / 2 + x^2): the origin doubles at a = 0 for
    every b. With q = (1, 0), p = (1, -2/3), B(q, q) = (0, 2), (I - A)^-1 B(q, q) = (2, 4),
    B(q, (2, 4)) = (0, 4), C(q, q, q) = (6 b, 0): c = b - 4/3 (Kuznetsov's formula)."""
    x, y = s
    return np.array([-(1 + a) * x + y + b * x ** 3, 0.5 * y + x ** 2])


def _gflip1(s, a, b):
    """x -> -(1 + a) x + x^2 + b x^3 (second coordinate inert): f(f(x)) = x - 2 (1 + b)
    x^3 + O(x^4) at a = 0 (by hand), so the flip turns subcritical at b = -1."""
    x, y = s
    return np.array([-(1 + a) * x + x ** 2 + b * x ** 3, 0.25 * y])


def _jordan12(s, a, b):
    """The origin with DP = [[-1 + b, 1], [a, -1]]: the PD curve is a = 0, the other
    multiplier -1 + b: 1:2 resonance (a Jordan block) at b = 0, where the cubic
    coefficient has its pole."""
    x, y = s
    return np.array([(-1 + b) * x + y + x ** 2, a * x - y + x * y])


def _foldflip(s, a, b):
    """(x, y) -> (x + b - x^2, -(1 + a) y + y^2 + x y): y = 0, x = +-sqrt(b), y's
    multiplier -(1 + a) + x: the PD curve is a = x, b = x^2, through x's fold at
    (a, b) = (0, 0): a fold-flip point, where the curve turns back in b."""
    x, y = s
    return np.array([x + b - x ** 2, -(1 + a) * y + y ** 2 + x * y])


def _curve(f, p, kind, bounds2, search, guess, n=60):
    m = _Map(f, 2, p)
    br = continue_orbit(m, "a", *search, guess=np.array(guess, float), switch=False,
                        until=kind)
    start = [b for b in br.bifurcations if b.type == kind][0]
    return continue_bifurcation(m, kind, "a", "b", bounds2, start=start, bounds=(-1.5, 1.5),
                                max_points=n)


@pytest.mark.parametrize("f, p, kind, bounds2, search, guess, expected", [
    (_cusp, _P(-0.4, 1.0), "fold", (-0.5, 1.5), (-0.2, -0.6), (0.6, 0.7),
     {"cusp": (0.0, 0.0)}),
    (_bt, _P(-0.5, 1.0), "fold", (-3.0, 1.5), (-0.5, 0.5), (0.7, 0.0),
     {"1:1 resonance": (0.0, 0.0), "fold-flip": (0.0, -2.0)}),
    (_gflip, _P(-0.5, 2.0), "period-doubling", (0.0, 3.0), (-0.5, 0.5), (0.0, 0.0),
     {"generalized flip": (0.0, 4 / 3)}),
    (_gflip1, _P(-0.5, 0.0), "period-doubling", (-2.0, 1.0), (-0.5, 0.5), (0.0, 0.0),
     {"generalized flip": (0.0, -1.0)}),
    (_jordan12, _P(-0.5, 1.0), "period-doubling", (-1.0, 1.5), (-0.5, 0.5), (0.0, 0.0),
     {"1:2 resonance": (0.0, 0.0)}),
    (_foldflip, _P(0.3, 0.5), "period-doubling", (-1.0, 1.0), (0.3, 1.0), (0.7, 0.0),
     {"fold-flip": (0.0, 0.0)}),
], ids=["cusp", "1:1-and-fold-flip", "generalized-flip", "generalized-flip-1d",
        "1:2-resonance", "fold-flip-on-pd"])
def test_codim2_points_located_in_closed_form(f, p, kind, bounds2, search, guess, expected):
    """Exactly the expected codim-2 points (none at the normal-form coefficients' poles:
    1:1 for the cusp test, 1:2 and fold-flip for the generalized flip's), each located on
    the curve to 1e-8 with a final bracket below 1e-8."""
    cv = _curve(f, p, kind, bounds2, search, guess)
    assert cv.status == "ok", cv.reason
    found = {c.type: c for c in cv.codim2}
    assert sorted(c.type for c in cv.codim2) == sorted(expected), cv.codim2
    for name, where in expected.items():
        c = found[name]
        assert c.located and max(c.bracket) < 1e-8, (name, c.bracket)
        np.testing.assert_allclose(c.values, where, atol=1e-8)


def test_bad_input():
    m = _Map(_shifted_logistic, 1)
    with pytest.raises(rimless.ParameterError, match="kind: expected one of"):
        continue_bifurcation(m, "flip", "a", "b", (-1, 1), search=(2.5, 3.4))
    with pytest.raises(rimless.ParameterError, match="param2: expected a parameter other"):
        continue_bifurcation(m, "fold", "a", "a", (-1, 1), search=(2.5, 3.4))
    with pytest.raises(rimless.ParameterError, match="param2: expected one of a, b, "
                                                     "received 'bb'"):
        continue_bifurcation(m, "fold", "a", "bb", (-1, 1), search=(2.5, 3.4))
    with pytest.raises(rimless.ParameterError, match="holding the start's b = 0"):
        continue_bifurcation(m, "fold", "a", "b", (1, 2), search=(2.5, 3.4))
    cv = continue_bifurcation(m, "fold", "a", "b", (-1, 1), search=(2.5, 2.9))
    assert cv.status == "no_start" and "no fold point" in cv.reason


# ---- the compliant wheel: the PD curve in (c, slope) through Table I's slope 0.13 -----------
@pytest.fixture(scope="module")
def pd_curve():
    m = StepMap(Params(slope=0.13))
    return continue_bifurcation(m, "period-doubling", "c", "slope", (0.115, 0.14),
                                search=(3.2, 2.2), max_points=9)


def test_compliant_pd_curve_agrees_with_one_parameter_continuation(pd_curve):
    """Independent of the augmented system: at slope 0.128 the one-parameter continuation
    in c locates its PD on the multipliers alone. Both solve the same map to ~1e-9; the
    curve's psi comes from fourth-order differences like the location's: 1e-7 in c."""
    assert len(pd_curve.points) == 9 and pd_curve.codim2 == []
    for p in pd_curve.points:
        assert np.min(np.abs(p.multipliers + 1)) < 1e-6
    br = continue_orbit(StepMap(Params(slope=0.128)), "c", 3.0, 2.5, switch=False)
    pd = [b for b in br.bifurcations if b.type == "period-doubling"]
    assert len(pd) == 1
    assert pd_curve.at(0.128).values[0] == pytest.approx(pd[0].value, abs=1e-7)


@pytest.mark.slow
def test_compliant_1to2_point_is_the_same_from_two_curves():
    """The compliant wheel's period-1 PD curve meets a 1:2 resonance near c 0.906,
    slope 0.161 (Table I's rd, k). Two different curves reach it: the report's, continued
    in (c, slope) from slope 0.13, and the one continued in (slope, c) from c 2.5. Each
    locates the point by its own sequence of trial points on its own parametrisation; they
    agree to 1e-7 (measured ~1e-9 apart: the test function's noise through the difference
    Jacobians; 1e-7 leaves a factor 100). At the point two multipliers are -1: within
    1e-4 (a Jordan block splits them by the square root of the Jacobian's ~1e-9 noise)."""
    a = continue_bifurcation(StepMap(Params(slope=0.13)), "period-doubling", "c", "slope",
                             (0.05, 0.25), search=(5.0, 0.5), bounds=(0.5, 6.0),
                             max_points=40, ds=1 / 20, ds_max=1 / 8)
    b = continue_bifurcation(StepMap(Params(c=2.5)), "period-doubling", "slope", "c",
                             (0.5, 2.8), search=(0.10, 0.20), max_points=100)
    pa = [c for c in a.codim2 if c.type == "1:2 resonance" and c.values[1] > 0.15]
    pb = [c for c in b.codim2 if c.type == "1:2 resonance" and c.values[0] > 0.15]
    assert len(pa) == 1 and len(pb) == 1, (a.codim2, b.codim2)
    (pa,), (pb,) = pa, pb
    assert pa.located and pb.located
    assert pa.values[0] == pytest.approx(pb.values[1], abs=1e-7)  # c
    assert pa.values[1] == pytest.approx(pb.values[0], abs=1e-7)  # slope
    for c in (pa, pb):
        assert np.sort(np.abs(c.multipliers + 1))[1] < 1e-4


def test_cli_continue2(tmp_path, capsys):
    csv, plot = tmp_path / "pd.csv", tmp_path / "pd.png"
    assert main(["continue2", "--slope", "0.13", "--param", "c", "--from", "3.2", "--to", "2.2",
                 "--param2", "slope", "--from2", "0.125", "--to2", "0.135",
                 "--max-points", "5", "--json", "--csv", str(csv), "--plot", str(plot)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["kind"] == "period-doubling" and len(d["points"]) == 5
    assert all({"c", "slope", "state", "multipliers"} <= set(p) for p in d["points"])
    import pandas as pd

    df = pd.read_csv(csv)
    assert len(df) == 5 and {"c", "slope", "th1dot_plus", "mu1_abs",
                                "spectral_radius"} <= set(df.columns)
    assert plot.stat().st_size > 10_000
    assert math.isclose(df.slope.min(), min(p["slope"] for p in d["points"]))


def test_cli_continue2_lists_located_codim2_points(tmp_path, capsys, monkeypatch):
    """The command's codim-2 output (JSON, CSV rows, text): the curve replaced by the
    product map's (one located 1:2 point, one unlocated fold-flip), as any model's
    curve would come back; the bracket is reported per parameter, null where unlocated."""
    import rimless.analysis.continuation2 as c2

    cv = continue_bifurcation(_Map(_product3, 3, _P(2.5, 2.0)), "period-doubling", "a", "b",
                              (0.5, 3.5), search=(2.5, 3.4), max_points=60)
    cv.param, cv.param2 = "c", "slope"  # named as the command's
    monkeypatch.setattr(c2, "continue_bifurcation", lambda *a, **k: cv)
    csv = tmp_path / "cv.csv"
    args = ["continue2", "--param", "c", "--from", "3.2", "--to", "2.2", "--param2", "slope",
            "--from2", "0.1", "--to2", "0.2"]
    assert main(args + ["--json", "--csv", str(csv)]) == 0
    d = json.loads(capsys.readouterr().out)
    got = {c["type"]: c for c in d["codim2"]}
    assert set(got) == {"fold-flip", "1:2 resonance"}
    r12, ff = got["1:2 resonance"], got["fold-flip"]
    assert r12["located"] and r12["c"] == pytest.approx(3.0, abs=1e-8)
    assert r12["slope"] == pytest.approx(3.0, abs=1e-8)
    assert 0 <= r12["bracket"]["c"] < 1e-8 and 0 <= r12["bracket"]["slope"] < 1e-8
    assert not ff["located"] and ff["bracket"] == {"c": None, "slope": None}
    assert {"th1_plus", "th1dot_plus", "th2dot_plus", "state"} <= set(r12)
    import pandas as pd

    df = pd.read_csv(csv)
    rows = df[df.codim2.notna()]
    assert sorted(rows.codim2) == ["1:2 resonance", "fold-flip"]
    assert len(df) == len(cv.points) + 2 and rows["index"].isna().all()
    assert rows.set_index("codim2").loc["1:2 resonance", "bracket_slope"] < 1e-8
    assert main(args) == 0
    text = capsys.readouterr().out
    assert "1:2 resonance at c = 3" in text and "fold-flip at c = 3" in text
    assert "not located" in text


def _product3(s, a, b):
    """The product map with a third, inert coordinate (the compliant wheel's section has
    three)."""
    return np.concatenate((_product(s[:2], a, b), [0.5 * s[2]]))


def test_plane_class_map_is_compared_per_slope_on_the_measured_side():
    """The report's comparison of the class map with a PD curve that turns in slope
    (slope = 0.13 - (c - 3)^2 / 100: two crossings at slope 0.12, c = 2 and 4; none at
    0.14): with one crossing a cell agrees when it is period-1 iff on the stable side;
    slopes with 0 or 2 crossings are skipped, not interpolated (interpolating the curve
    sorted by slope called the period-2 cell at c 1.5 'above' it); the measured side
    decides (a subcritical 'below' flips the verdicts)."""
    import pandas as pd

    from rimless.experiments.paper.plane import _map_agreement

    cls = pd.DataFrame({"slope": [0.12, 0.12, 0.12, 0.10, 0.10, 0.14],
                        "c": [1.5, 3.0, 4.5, 2.0, 4.5, 3.0],
                        "class": ["period-2", "period-1", "period-1", "period-2",
                                  "period-1", "period-1"]})
    at = {0.12: [2.0, 4.0], 0.10: [3.0], 0.14: []}
    assert _map_agreement(cls, at, "above") == (2, 2, 4)
    assert _map_agreement(cls, at, "below") == (0, 2, 4)


@pytest.mark.slow
def test_plane_section_quick(tmp_path):
    """The report's (slope, c) section on its quick grids: figures and data written and
    listed. The Table I PD curve's c printed at slope 0.10 (away from the curve's start at
    0.13, so not the start's own number) is the one-parameter location there: the
    period-1 orbit continued in c at slope 0.10 from 0.2 N s/m above, its PD located by
    regula falsi on that branch (Newton's guess: the curve point nearest slope 0.10 from
    plane_curves.csv; at c = 5 the paper's start walks on another, coexisting period-1
    gait there, whose PD lies elsewhere). Agreement to 1e-5 relative: the statement prints
    6 digits; both locations are converged to ~1e-8 (the agreement test above)."""
    import re

    import pandas as pd_

    from rimless.experiments.paper.plane import plane_section

    md, files = plane_section(tmp_path, quick=True)
    for name in ("plane_slope_c.png", "plane_slope_c.pdf", "plane_slope_c.csv",
                 "plane_curves.csv", "plane_lyapunov.png", "plane_lyapunov.csv"):
        assert (tmp_path / name).stat().st_size > 100, name
        assert name in files
    m = re.search(r"Table I \(rd 0.045, k 500\): the PD curve's c at slopes 0.1: ([0-9.]+) "
                  r"N s/m", md)
    assert m, md
    c_pd = float(m.group(1))
    cur = pd_.read_csv(tmp_path / "plane_curves.csv")
    cur = cur[(cur.k == 500.0) & (cur.kind == "period-doubling")]
    row = cur.iloc[int(np.argmin(np.abs(cur.slope - 0.10)))]
    guess = np.array([row.th1_plus, row.th1dot_plus, row.th2dot_plus])
    br = continue_orbit(StepMap(Params(slope=0.10)), "c", c_pd + 0.2, c_pd - 0.2, guess=guess,
                        switch=False, until="period-doubling")
    pd = [b.value for b in br.bifurcations if b.type == "period-doubling"]
    assert pd and c_pd == pytest.approx(pd[0], rel=1e-5)
    assert "the period-1 orbit is stable above the curve" in md
    assert md.count("Codim-2 points on it:") >= 2  # each panel's PD curve lists them
    classes = pd_.read_csv(tmp_path / "plane_slope_c.csv")
    assert set(classes.k) == {500.0, 800.0} and "period-1" in set(classes["class"])
