"""Gait analysis: step maps, Newton shooting, Floquet multipliers, Lyapunov exponents,
continuation and brute-force diagrams."""

import dataclasses
import json
import math

import numba
import numpy as np
import pytest
from toy_maps import ToyMap, ToyParams

import rimless
from rimless import Params, RigidParams, SolverOptions
from rimless.analysis import (
    CompliantStepMap,
    MapFailure,
    MapResult,
    RigidStepMap,
    StepMap,
    bifurcation_diagram,
    continue_orbit,
    find_orbit,
    floquet,
    lyapunov_exponent,
    phase_analysis,
)
from rimless.cli import main
from rimless.hybrid.status import Status

# ---- the rigid rimless wheel: the one step map on the fast engine ------------------------
# At the analysis tolerances (1e-10) a stride is the closed form to ~1e-14 (measured: at
# most 1e-14 over these cases); the fourth-order differences of the multiplier divide that
# by the stencil step h (1 + w) ~ 4e-4: ~3e-11 at worst (measured: at most 5e-12).

@pytest.mark.parametrize("kw", [dict(slope=0.18, rg=0.1), dict(slope=0.3, rg=0.0, legs=6),
                                dict(slope=0.25, rg=0.15, legs=10)])
def test_rigid_wheel_fixed_point_and_multiplier_match_closed_form(kw):
    """Stride map w -> eta sqrt(w^2 + K) (see rimless.models.rigid.model): fixed point
    w* = sqrt(eta^2 K / (1 - eta^2)) and multiplier dP/dw = eta^2 at w*."""
    p = RigidParams(**kw)
    m = StepMap(p)
    assert m.spec.name == "rigid" and m.coords == ("thdot",)
    g, per = m.guess()
    assert per == 1
    o = find_orbit(m, g + 0.2, 1)
    assert o.converged and o.stable
    w_star = math.sqrt(p.eta ** 2 * p.K / (1 - p.eta ** 2))
    assert o.fixed_point[0] == pytest.approx(w_star, abs=1e-12)
    assert o.multipliers[0].real == pytest.approx(p.eta ** 2, abs=3e-11)
    assert abs(o.multipliers[0].imag) == 0


def test_rigid_step_map_is_the_closed_form():
    p = RigidParams(slope=0.2, rg=0.05)
    m = StepMap(p)
    ws = np.array([2.0, 3.0, 5.0])
    exact = p.eta * np.sqrt(ws * ws + p.K)
    for w, e in zip(ws, exact, strict=True):
        assert m(np.array([w]))[0] == pytest.approx(e, abs=1e-12)
    # the batch is the same map, row by row, to the last bit, on one thread (row by row) or
    # as a parallel batch
    rows = [m(np.array([w]))[0] for w in ws]
    np.testing.assert_array_equal(m.evaluate(ws[:, None])[:, 0], rows)
    threads = numba.get_num_threads()
    numba.set_num_threads(1)
    try:
        np.testing.assert_array_equal(m.evaluate(ws[:, None])[:, 0], rows)
    finally:
        numba.set_num_threads(threads)
    # two strides: the closed form composed
    assert m(np.array([3.0]), 2)[0] == pytest.approx(
        p.eta * math.sqrt(exact[1] ** 2 + p.K), abs=1e-12)


def test_rigid_alias_and_failures():
    """RigidStepMap is StepMap on the rigid wheel (CompliantStepMap on the compliant one);
    a start too slow to pass over the top rolls back: MapFailure with the engine's status,
    from a batch too."""
    m = RigidStepMap()
    assert isinstance(m, StepMap) and m.spec.name == "rigid" and m.params == RigidParams()
    with pytest.raises(MapFailure) as e:
        m(np.array([0.1]))
    assert e.value.status == "fell_back"
    with pytest.raises(MapFailure) as e:
        m.evaluate(np.array([[3.0], [0.1]]))
    assert e.value.status == "fell_back" and "rolls back" in e.value.reason
    with pytest.raises(rimless.ParameterError, match="expected Params for the compliant"):
        StepMap(RigidParams(), model="compliant")
    # the aliases keep their (params, solver) signature
    loose = SolverOptions(rtol=1e-8, atol=1e-8)
    assert CompliantStepMap(Params(slope=0.1), loose).solver is loose
    assert RigidStepMap(RigidParams(), loose).with_param("slope", 0.1).solver is loose


# ---- Table I, slope 0.13 ------------------------------------------------------------------
@pytest.fixture(scope="module")
def map013():
    return CompliantStepMap(Params(slope=0.13))


@pytest.fixture(scope="module")
def orbit013(map013):
    g, per = map013.guess()
    assert per == 1
    return find_orbit(map013, g, 1)


def test_period_one_orbit_at_013(orbit013, run_013):
    o = orbit013
    assert o.converged and o.stable
    # the orbit is the gait the 30 s simulation settles on (paper tolerances: 1e-6)
    np.testing.assert_allclose(o.fixed_point, run_013.steps.section[-1], atol=2e-6)
    assert o.fixed_point[1] == pytest.approx(4.420549, abs=2e-6)
    # three real multipliers, the largest 0.5523 (recorded in the closing note)
    np.testing.assert_allclose(o.multipliers.real, [0.552306, -0.294086, -0.141142], atol=5e-6)
    np.testing.assert_allclose(o.multipliers.imag, 0.0, atol=1e-12)


def test_newton_converges_quadratically(map013, orbit013):
    o = find_orbit(map013, orbit013.fixed_point + np.array([0.01, 0.05, 0.3]), 1)
    r = np.array(o.residuals)
    assert o.converged and len(r) >= 4
    above = r[r > 1e-8]  # above the integration floor (tolerance 1e-10)
    assert len(above) >= 3
    for a, b in zip(above[:-1], above[1:], strict=True):
        assert b <= 5.0 * a * a
    # the order: log r_{k+1} / log r_k approaches 2
    assert math.log(above[-1]) / math.log(above[-2]) > 1.7
    np.testing.assert_allclose(o.fixed_point, orbit013.fixed_point, atol=1e-9)


def test_multipliers_do_not_depend_on_the_difference_step(map013, orbit013):
    a, _ = floquet(map013, orbit013.fixed_point, 1, h=1e-4)
    b, _ = floquet(map013, orbit013.fixed_point, 1, h=3e-5)
    np.testing.assert_allclose(a, b, atol=1e-6)


def test_dominant_multiplier_is_the_convergence_rate_of_a_simulation(map013, orbit013):
    """Independent of finite differences: a direct simulation (the fast engine at the
    analysis tolerance) approaches the orbit with ratio |mu_1| per step."""
    res = rimless.simulate(Params(slope=0.13), 12.0, solver=SolverOptions(rtol=1e-10, atol=1e-10))
    d = np.max(np.abs(res.steps.section - orbit013.fixed_point), axis=1)
    # steps 14-24: the second multiplier (0.29) has died out by (0.29/0.55)^14 ~ 1e-4, and
    # the distance (1e-4 .. 1e-6) is still far above the integration error (~1e-10)
    ratios = d[15:25] / d[14:24]
    assert np.all(d[14:25] > 1e-7)
    np.testing.assert_allclose(ratios, abs(orbit013.multipliers[0]), atol=1e-3)


def test_lyapunov_exponent_of_stable_orbit(map013, orbit013):
    lam = lyapunov_exponent(map013, orbit013.fixed_point + 1e-3, n=300, transient=50)
    assert lam == pytest.approx(math.log(orbit013.spectral_radius), abs=1e-3)


def test_lyapunov_exponent_positive_in_chaotic_window():
    m = CompliantStepMap(Params(rd=0.045, k=800.0, c=2.5, slope=0.075))
    g, per = m.guess()
    assert per is None
    lam = lyapunov_exponent(m, g, n=800, transient=50)
    assert lam > 0.1


# ---- continuation ---------------------------------------------------------------------------
@pytest.fixture(scope="module")
def branch_c(map013):
    return continue_orbit(map013, "c", 5.0, 1.0)


def test_continuation_in_c_locates_period_doubling(branch_c):
    pds = [b for b in branch_c.bifurcations if b.type == "period-doubling"]
    assert len(pds) == 1
    pd = pds[0]
    assert 2.6 < pd.value < 2.8
    assert np.min(np.abs(pd.multipliers + 1)) < 1e-6  # a multiplier at -1 to the FD accuracy
    # stable above, unstable below
    above = [p for p in branch_c.points if p.period == 1 and p.value > pd.value + 0.05]
    below = [p for p in branch_c.points if p.period == 1 and p.value < pd.value - 0.05]
    assert above and below and all(p.stable for p in above) and not any(p.stable for p in below)
    assert branch_c.points[0].value == 5.0 and branch_c.points[-1].value == 1.0


def test_continuation_switches_onto_the_period_two_branch(branch_c, map013):
    assert len(branch_c.children) == 1
    ch = branch_c.children[0]
    assert ch.period == 2 and len(ch.points) > 10
    pd = [b for b in branch_c.bifurcations if b.type == "period-doubling"][0]
    assert ch.points[0].value == pytest.approx(pd.value, abs=1e-2)
    for pt in ch.points[3:]:
        m = map013.with_param("c", pt.value)
        s = pt.state
        assert np.max(np.abs(m(s, 2) - s)) < 1e-8          # a period-2 orbit ...
        assert np.max(np.abs(m(s, 1) - s)) > 1e-4          # ... that is not period 1
    # just below the period doubling the doubled branch is the stable one
    near = [p for p in ch.points if pd.value - 0.2 < p.value < pd.value - 0.02]
    assert near and all(p.stable for p in near)


def _polish(m, branch_points, value, period):
    """The branch's orbit at exactly ``value``: Newton from the nearest branch point."""
    near = min(branch_points, key=lambda p: abs(p.value - value))
    return find_orbit(m.with_param("c", value), near.state, period)


def test_brute_force_agrees_with_continuation(branch_c, map013):
    """Where both apply: restart-mode brute force on the period-1 branch, and carry-mode
    brute force (which follows the branch down from c = 5) on the period-2 branch. From
    the paper's start, c = 2.0 lands on a different, coexisting stable period-2 gait."""
    vals = [4.5, 3.5]
    res = bifurcation_diagram("c", vals, base=Params(slope=0.13), n_last=4)
    rate = res.field("th1dot_plus")
    for i, v in enumerate(vals):
        o = _polish(map013, [p for p in branch_c.points if p.period == 1], v, 1)
        assert res.summary.c[i] == v and res.summary["class"][i] == "period-1"
        assert rate[i, 3] == pytest.approx(o.fixed_point[1], abs=1e-5)
    carry = bifurcation_diagram("c", np.round(np.arange(5.0, 1.95, -0.1), 3),
                                base=Params(slope=0.13), n_last=4, mode="carry")
    last = carry.summary.iloc[-1]
    last_rate = carry.field("th1dot_plus")[-1]
    assert last.c == 2.0 and last["class"] == "period-2"
    o = _polish(map013, branch_c.children[0].points, 2.0, 2)
    assert o.converged and o.stable
    np.testing.assert_allclose(sorted(last_rate[2:]), sorted(o.orbit[:, 1]), atol=1e-5)
    restart = bifurcation_diagram("c", [2.0], base=Params(slope=0.13), n_last=4)
    assert restart.summary["class"][0] == "period-2"
    assert abs(restart.field("th1dot_plus")[0, 3] - last_rate[3]) > 0.05  # coexisting gaits


# ---- continuation on maps with known answers --------------------------------------------------
@dataclasses.dataclass(frozen=True)
class _P(ToyParams):
    lam: float = 0.0


def test_logistic_map_period_doubling_and_switch():
    """x -> lam x (1 - x): the fixed point 1 - 1/lam has multiplier 2 - lam, so it doubles
    at lam = 3; the 2-cycle is x = ((lam+1) +- sqrt((lam+1)(lam-3))) / (2 lam)."""
    toy = ToyMap(lambda s, lam: lam * s * (1 - s), 1, _P(2.5))
    br = continue_orbit(toy, "lam", 2.5, 3.3, guess=np.array([0.6]))
    pd = [b for b in br.bifurcations if b.type == "period-doubling"]
    assert len(pd) == 1 and pd[0].value == pytest.approx(3.0, abs=1e-6)
    assert not [b for b in br.bifurcations if b.type == "fold"]
    ch = br.children[0]
    assert ch.period == 2
    for pt in ch.points[2:]:
        lam = pt.value
        root = math.sqrt((lam + 1) * (lam - 3))
        expected = sorted([(lam + 1 - root) / (2 * lam), (lam + 1 + root) / (2 * lam)])
        np.testing.assert_allclose(sorted(pt.orbit[:, 0]), expected, atol=1e-7)


def test_fold_is_located_and_followed_around():
    """x -> x + lam - x^2: fixed points x = +-sqrt(lam), multiplier 1 - 2x: +1 at the fold
    lam = 0, where the branch turns back."""
    toy = ToyMap(lambda s, lam: s + lam - s * s, 1, _P(0.25))
    # heading for lam = -0.5, the branch meets the fold at 0 and comes back up to 0.25
    br = continue_orbit(toy, "lam", 0.25, -0.5, guess=np.array([0.5]))
    folds = [b for b in br.bifurcations if b.type == "fold"]
    assert len(folds) == 1 and folds[0].value == pytest.approx(0.0, abs=1e-7)
    xs = [p.state[0] for p in br.points]
    assert min(xs) < -0.3  # it came back on the other side of the fold


def test_a_sign_change_the_fine_multipliers_do_not_confirm_is_left_unlocated():
    """x -> -(1 + lam) x + a x^3, a = 1e4: the fixed point 0 has multiplier -(1 + lam),
    through -1 at lam = 0. Central differences with step h = 1e-4 see a h^2 = 1e-4 of the
    cubic, so the second-order test function flips at lam = 1e-4, inside the first step
    from lam = 5e-5; the fourth-order multipliers (exact for a cubic) put the PD at 0,
    outside the range, and have one sign over that step. The sign change must not be
    "located" at the start (as it was, with a 3.7e-11 bracket): it is kept unlocated,
    with a NaN bracket, no branch point and no switch."""
    a = 1e4
    toy = ToyMap(lambda s, lam: np.array([-(1 + lam) * s[0] + a * s[0] ** 3]), 1, _P(5e-5))
    br = continue_orbit(toy, "lam", 5e-5, 0.5, guess=np.zeros(1))
    pds = [b for b in br.bifurcations if b.type == "period-doubling"]
    assert pds and all(math.isnan(b.bracket) for b in pds)
    assert all(b.value > 1e-4 for b in pds) and br.children == []


def test_until_must_be_a_bifurcation_type():
    toy = ToyMap(lambda s, lam: lam * s * (1 - s), 1, _P(2.5))
    with pytest.raises(rimless.ParameterError, match="until: expected one of fold"):
        continue_orbit(toy, "lam", 2.5, 3.3, guess=np.array([0.6]), until="perioddoubling")


def test_complex_pair_turning_real_is_not_a_bifurcation():
    """s -> A(lam) s with eigenvalues 0.3 +- sqrt(lam): a complex pair for lam < 0 turns
    into two real multipliers at lam = 0, all inside the unit circle."""
    toy = ToyMap(lambda s, lam: np.array([0.3 * s[0] + s[1], lam * s[0] + 0.3 * s[1]]), 2,
               _P(-0.2))
    br = continue_orbit(toy, "lam", -0.2, 0.2, guess=np.array([0.01, 0.0]))
    assert br.points[-1].value == pytest.approx(0.2)
    assert np.iscomplex(br.points[0].multipliers).any()
    assert not np.iscomplex(br.points[-1].multipliers).any()
    assert br.bifurcations == []


# ---- phase analysis and the CLI ---------------------------------------------------------------
def test_phase_analysis_along_a_sweep():
    df = bifurcation_diagram("slope", [0.13, 0.18], n_last=4)
    ph = phase_analysis(df, "slope")
    assert len(ph) == 8 and {"t1_minus_t2", "tpe_minus_t2", "t2_boundary"} <= set(ph.columns)
    one = ph[ph.slope == 0.18]
    ref = rimless.simulate(Params(slope=0.18), 30.0)
    np.testing.assert_allclose(one.t1_minus_t2, (ref.steps.t1 - ref.steps.t2)[-4:], atol=1e-12)


def test_cli_orbit_json(capsys):
    assert main(["orbit", "--slope", "0.13", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert {"period", "fixed_point", "multipliers", "stable", "status"} <= set(d)
    assert d["status"] == "converged" and d["period"] == 1 and d["stable"] is True
    assert len(d["multipliers"]) == 3 and all(len(m) == 2 for m in d["multipliers"])


def test_cli_continue_json_and_plot(tmp_path, capsys):
    plot = tmp_path / "branch.png"
    assert main(["continue", "--slope", "0.13", "--param", "c", "--from", "3.2", "--to", "2.2",
                 "--json", "--plot", str(plot)]) == 0
    d = json.loads(capsys.readouterr().out)
    assert {"points", "bifurcations"} <= set(d)
    assert all({"value", "state", "multipliers", "stable"} <= set(p) for p in d["points"])
    assert [b["type"] for b in d["bifurcations"]][:1] == ["period-doubling"]
    assert plot.stat().st_size > 10_000


def test_cli_bifurcation_json(capsys, tmp_path):
    assert main(["bifurcation", "--slope", "0.13", "--param", "c", "--from", "2", "--to", "4",
                 "--num", "3", "--json", "--plot", str(tmp_path / "b.png")]) == 0
    d = json.loads(capsys.readouterr().out)
    assert [v["value"] for v in d["values"]] == [2.0, 3.0, 4.0]
    assert all(len(v["th1dot_plus"]) == 16 and len(v["step_period"]) == 16 for v in d["values"])
    assert d["values"][2]["class"] == "period-1" and d["values"][2]["period"] == 1
    assert (tmp_path / "b.png").stat().st_size > 10_000


@pytest.mark.parametrize("args,msg", [
    (["continue", "--param", "bogus", "--from", "1", "--to", "2"], "param: expected one of"),
    (["continue", "--param", "c", "--from", "1", "--to", "-2"], "c: expected c >= 0"),
    (["bifurcation", "--param", "rd", "--from", "0.01", "--to", "0.2"], "rd: expected"),
    (["orbit", "--k", "-5"], "k: expected k >= 0"),
    (["orbit", "--period", "0"], "period: expected an integer >= 1"),
    (["continue", "--param", "c", "--from", "5", "--to", "4", "--max-points", "0"],
     "max_points: expected an integer in [2, "),
    (["bifurcation", "--param", "c", "--from", "2", "--to", "2", "--num", "3"],
     "expected two different values"),
])
def test_cli_gait_bad_input(args, msg, capsys):
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and msg in err and err.count("\n") == 1


def test_branch_table_has_every_point_of_the_orbit(branch_c):
    df = branch_c.to_pandas()
    two = df[df.period == 2]
    assert len(two) > 10 and two[["th1dot_plus_0", "th1dot_plus_1"]].notna().all().all()
    assert df[df.period == 1]["th1dot_plus_1"].isna().all()
    # the two points of a period-2 row are the two points of the orbit, distinct
    assert (np.abs(two.th1dot_plus_0 - two.th1dot_plus_1) > 1e-6).sum() > 5
    pt = [p for b in branch_c.all_branches() for p in b.points if p.period == 2][3]
    row = df[(df.period == 2) & (df.c == pt.value)].iloc[0]
    np.testing.assert_array_equal([row["th1_plus_1"], row["th1dot_plus_1"], row["th2dot_plus_1"]],
                                  pt.orbit[1])


def test_progress_bars(capsys):
    m = CompliantStepMap(Params(slope=0.13))
    continue_orbit(m, "c", 5.0, 4.8, max_points=4, progress=True)
    assert "continuing in c" in capsys.readouterr().err
    bifurcation_diagram("slope", [0.13, 0.14], mode="carry", progress=True, t_end=22.0)
    assert "carrying slope" in capsys.readouterr().err


# ---- bifurcations on a branch: Neimark-Sacker, non-smooth points, location ------------------
def _hopf(s, lam):
    """The discrete Hopf normal form: (1 + lam - |s|^2) R(0.7) s. The fixed point 0 has
    multipliers (1 + lam) e^(+-0.7 i): a complex pair leaves the unit circle at lam = 0."""
    c, sn = math.cos(0.7), math.sin(0.7)
    x, y = s
    return (1 + lam - x * x - y * y) * np.array([c * x - sn * y, sn * x + c * y])


def test_neimark_sacker_is_located():
    br = continue_orbit(ToyMap(_hopf, 2, _P(-0.2)), "lam", -0.2, 0.2, guess=np.zeros(2))
    assert [b.type for b in br.bifurcations] == ["neimark-sacker"]
    ns = br.bifurcations[0]
    # the map is exact here: the location is limited by the bracket (1e-10), not by noise
    assert ns.value == pytest.approx(0.0, abs=1e-8) and ns.bracket < 1e-8
    np.testing.assert_allclose(np.abs(ns.multipliers), 1.0, atol=1e-8)


def test_neutral_saddle_is_not_a_neimark_sacker_point():
    """Real multipliers 2 + lam and 0.5: their product passes 1 at lam = 0 (psi_ns changes
    sign), but no complex pair leaves the circle."""
    toy = ToyMap(lambda s, lam: np.array([(2 + lam) * s[0], 0.5 * s[1]]), 2, _P(-0.2))
    br = continue_orbit(toy, "lam", -0.2, 0.2, guess=np.zeros(2))
    assert br.reason == "reached lam = 0.2" and br.bifurcations == []


class _Kinked(ToyMap):
    """A piecewise-linear map continuous at x = 1, with the slope m1 below and m2 above,
    recording the piece it used as ``kinks`` (as the wheel records its kink crossings),
    which it declares a discrete record."""

    discrete_records = ("kinks",)

    def __init__(self, m1, m2, params=_P(0.0)):
        self.m1, self.m2 = m1, m2
        super().__init__(None, 1, params)

    def with_params(self, params):
        return _Kinked(self.m1, self.m2, params)

    def iterate(self, s, n=1):
        out, kinks = [], []
        s = np.asarray(s, float)
        for _ in range(n):
            m = self.m1 if s[0] < 1 else self.m2
            kinks.append(float(s[0] >= 1))
            s = m * (s - 1) + 1 + (self.params.lam - 0.5)
            out.append(s)
        return MapResult(np.array(out), Status.OK, "", np.ones(n), {"kinks": np.array(kinks)})


@pytest.mark.parametrize("m1,m2,jump,end", [(0.5, 0.8, None, 1), (-0.5, -1.5, "period-doubling", 1),
                                            (0.5, 1.5, "fold", 0)])
def test_nonsmooth_point_is_reported_instead_of_a_bifurcation(m1, m2, jump, end):
    """Fixed point x = 1 + (lam - 0.5) / (1 - m): on x = 1 at lam = 0.5, where the
    multiplier jumps from m1 to m2. From -0.5 to -1.5 the PD test function changes sign
    there (a border collision, not a smooth period doubling); from 0.5 to 1.5 the fold's
    (both pieces' fixed points exist for lam < 0.5 only: the branch turns back at the
    border, a border-collision fold, and runs back to lam = 0 on the other piece). Each is
    reported as nonsmooth with that jump in its note, no PD (and no switch), no fold."""
    br = continue_orbit(_Kinked(m1, m2), "lam", 0.0, 1.0, guess=np.array([0.5]))
    assert br.reason == f"reached lam = {end}"
    assert [b.type for b in br.bifurcations] == ["nonsmooth"] and br.children == []
    ns = br.bifurcations[0]
    assert ns.value == pytest.approx(0.5, abs=1e-8)
    assert "kinks (0,) -> (1,)" in ns.note
    assert (jump in ns.note) if jump else ("jump" not in ns.note)


def test_simplest_walker_bifurcations_located_to_1e8():
    """Garcia's walker from gamma 0.009 to 0.018: the stable complex pair becomes real
    between 0.0135 and 0.014 (issue 12), inside the unit circle, and is not flagged; the
    first PD (0.015088437933, converged to 1e-9 by the slow test of test_simplest) and the
    second, on the period-2 branch (0.0176693749), are located to 1e-8: exact multipliers
    of a map integrated to 1e-10 (measured 1.6e-11 and 4.0e-11 off; 6.5e-10 and 5.6e-9
    with fourth-order differences)."""
    from rimless.models.simplest.params import SimplestParams

    m = StepMap(SimplestParams(gamma=0.009))
    br = continue_orbit(m, "gamma", 0.009, 0.018, guess=np.array([0.2003109005, -0.1998324730]))
    assert [b.type for b in br.bifurcations] == ["period-doubling"]
    assert br.bifurcations[0].value == pytest.approx(0.015088437933, abs=1e-8)
    pd2 = br.children[0].bifurcations
    assert [b.type for b in pd2] == ["period-doubling"]
    assert pd2[0].value == pytest.approx(0.0176693749, abs=1e-8)
    pts = [p for p in br.points if p.value < br.bifurcations[0].value]
    before = [p for p in pts if p.value < 0.0135]
    after = [p for p in pts if 0.014 < p.value]
    assert before and after and all(p.stable for p in pts)
    assert all(abs(p.multipliers[0].imag) > 1e-3 for p in before)
    assert all(np.all(p.multipliers.imag == 0) for p in after)
