"""The gait classifier: synthetic section sequences with known answers, the trailing-window
property (a longer run never loses a period), and the model's own gaits (issue 9)."""

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rimless
from rimless import GaitClass, ParameterError, Params, PeriodOptions, classify_gait
from rimless.analysis import CompliantStepMap, confirm_gait, find_orbit
from rimless.analysis.confirmed import simulate_batch
from rimless.cli import main
from rimless.hybrid.period import judge_chaos

OPTS = PeriodOptions(transient=0.0)        # synthetic sequences have no transient
CENTRE = np.array([0.2, 5.0, -3.0])        # a plausible section point (th1, th1d, th2d)
DIRECTION = np.array([0.01, 1.0, -0.5])


def _t(n):
    return 0.2 * np.arange(n)


def cycle(p, n, amp=0.1):
    """An exact period-p cycle (p distinct points)."""
    pts = CENTRE + amp * np.outer(np.cos(2 * np.pi * np.arange(p) / p + 0.3), DIRECTION) \
        + amp * np.outer(np.arange(p) == 0, [0.0, 0.05, 0.0])
    return pts[np.arange(n) % p]


def flip_decay(rho, n, amp=0.1):
    """s_k = s* + A (-rho)^k: a period-1 point with multiplier -rho (near a flip)."""
    return CENTRE + amp * np.outer((-rho) ** np.arange(n), DIRECTION)


def period2_decay(rho, n, amp=0.1):
    """A period-2 cycle approached with factor rho per step."""
    k = np.arange(n)
    return CENTRE + amp * np.outer((-1.0) ** k + 0.5 * rho ** k, DIRECTION)


def period4_decay(rho, n, amp=0.05):
    """A period-4 cycle approached with factor rho per step, each point of the orbit with
    its own amplitude (as the model's points do)."""
    k = np.arange(n)
    weight = np.array([1.0, 0.1, 3.0, 0.5])[k % 4]
    return cycle(4, n) + amp * np.outer(weight * rho ** k, DIRECTION)


GOLDEN = (math.sqrt(5) - 1) / 2  # the most irrational rotation number


def quasi(n, omega=GOLDEN):
    """An invariant circle, rotation number omega, seen through a nonlinear observable."""
    a = 2 * np.pi * omega * np.arange(n)
    return CENTRE + 0.05 * np.column_stack((np.cos(a), np.sin(a) + 0.3 * np.cos(2 * a),
                                            np.cos(3 * a)))


def logistic(n, r=3.9):
    x = np.empty(n)
    x[0] = 0.3
    for i in range(1, n):
        x[i] = r * x[i - 1] * (1 - x[i - 1])
    return CENTRE + np.outer(x, DIRECTION)


def classify(s, opts=OPTS):
    return classify_gait(_t(len(s)), s, opts)


# ---- known answers ------------------------------------------------------------------------
@pytest.mark.parametrize("p", range(1, 9))
def test_exact_cycle_is_its_period(p):
    g = classify(cycle(p, 60))
    assert (g.kind, g.period) == ("periodic", p)


def test_an_early_transient_does_not_matter():
    """Every-step tests fail here; the trailing window passes."""
    s = cycle(2, 200)
    s[:150] += np.outer(np.linspace(1, 0, 150) * 1e-2, DIRECTION)
    assert classify(s).period == 2


@pytest.mark.parametrize("rho", [0.6, 0.9, 0.97, 0.995])
def test_contraction_estimate_is_the_decay_factor(rho):
    """Far from the tolerance, a geometric tail is not_converged with contraction rho. The
    differences are scaled by 1 + |s_k|, which varies by ~amp / |s| ~ 1e-2 along the tail
    and bends log d_k slightly: 1e-3 relative."""
    n = int(math.log(0.1) / math.log(rho)) + 24   # the window starts near 0.1 amp
    g = classify(flip_decay(rho, n))
    assert g.kind == "not_converged" and g.candidate == 1
    assert g.contraction == pytest.approx(rho, rel=1e-3)


def test_slow_flip_alternation_is_not_period_two():
    """Near a flip the period-2 differences are (1 - rho^2) / (1 + rho) times the period-1
    ones: they pass tol first. The tail is still converging to period 1."""
    rho = 0.98
    s = flip_decay(rho, 2000)
    n = next(n for n in range(24, 2000) if classify(s[:n]).kind != "not_converged"
             or classify(s[:n]).reason.startswith("the period-2"))
    g = classify(s[:n])
    assert g.kind == "not_converged" and g.candidate == 1 and g.period is None
    assert "period-2 test passes" in g.reason
    assert g.contraction == pytest.approx(rho, rel=1e-3)  # as above
    later = classify(s)
    assert (later.kind, later.period) == ("periodic", 1)


@pytest.mark.parametrize("rho", [0.05, 0.3])
def test_fast_decay_into_the_floor_inside_the_window(rho):
    """A tail that reaches 1e-9 inside the window still counts as contracting (towards
    period 1), not as settled and aperiodic."""
    g = classify(flip_decay(rho, 24, amp=1e-3))
    assert g.kind == "not_converged" and g.candidate == 1
    assert classify(flip_decay(rho, 48, amp=1e-3)).period == 1


def test_converging_period_two():
    g = classify(period2_decay(0.8, 40))
    assert g.kind == "not_converged" and g.candidate == 2
    assert g.contraction == pytest.approx(0.8, rel=1e-3)  # scaling, as above
    assert classify(period2_decay(0.8, 200)).period == 2


@pytest.mark.parametrize("rho", [0.7, 0.95, 0.99])
def test_converging_period_four_with_uneven_phases(rho):
    """The phase-wise fit: one line through all d_k would carry the factor-30 spread of
    the four amplitudes in its residuals and miss the significance test."""
    n = 24 + int(math.log(0.3) / math.log(rho))
    g = classify(period4_decay(rho, n))
    assert g.kind == "not_converged" and g.candidate == 4
    assert g.contraction == pytest.approx(rho, rel=1e-3)   # scaling, as above
    assert classify(period4_decay(rho, n + int(math.log(1e-7) / math.log(rho)))).period == 4


@pytest.mark.parametrize("seq", [quasi(300), logistic(300)], ids=["quasi-periodic", "chaotic"])
def test_settled_without_period_is_only_a_candidate(seq):
    """The classifier alone never says aperiodic (issue 24): a settled tail without a
    period is not converged, flagged settled, until a chaos test judges it."""
    g = classify(seq)
    assert g.kind == "not_converged" and g.settled and g.candidate is None
    assert g.period is None and g.contraction is None


def test_judge_chaos_needs_an_exponent_above_zero_beyond_its_uncertainty():
    g = classify(logistic(300))
    chaotic = judge_chaos(g, 0.3, 0.09)                  # 3.3 standard errors above 0
    assert chaotic.kind == "aperiodic" and chaotic.lyapunov == 0.3
    assert "aperiodic (largest Lyapunov exponent 0.3" in chaotic.describe()
    for lam, se in ((0.3, 0.11), (0.0, 0.01), (-0.04, 0.008)):  # within 3 se, 0, negative
        h = judge_chaos(g, lam, se)
        assert h.kind == "not_converged" and h.lyapunov == lam
        assert "not above 0 beyond its uncertainty" in h.describe()
    failed = judge_chaos(g, math.nan, math.nan, "fell_back")
    assert failed.kind == "not_converged" and "fell_back" in failed.reason
    periodic = classify(cycle(2, 100))
    assert judge_chaos(periodic, 1.0, 0.0) is periodic   # only settled tails are judged


def test_the_chaos_tests_estimator_measures_known_exponents():
    """LYAPUNOV's estimator and settings on the logistic map at r = 4 (an exact exponent,
    log 2 per step: Ott, Chaos in Dynamical Systems, 2002, Sec. 2.3) and at r = 3.2 (a
    stable period-2 cycle, exponent log|r^2 (1 - 2x1)(1 - 2x2)| / 2 = log 0.16 / 2 < 0)."""
    from rimless.analysis import LYAPUNOV
    from rimless.analysis.stepmap import SectionMap

    class Logistic(SectionMap):  # a section map: its exact Jacobian is what the test asks
        dim, coords, params = 1, ("x",), None

        def __init__(self, r):
            self.r = r

        def linearize(self, s, p=1, h=0.0, order=2):
            x = float(np.asarray(s)[0])
            return np.array([self.r * x * (1 - x)]), np.array([[self.r * (1 - 2 * x)]])

        def iterate(self, s, n=1):  # not asked of it here
            raise NotImplementedError

        def with_params(self, params):
            raise NotImplementedError

        def guess(self, period=None):
            raise NotImplementedError

    from rimless.analysis.lyapunov import lyapunov_spectrum
    for r, exact in ((4.0, math.log(2.0)), (3.2, 0.5 * math.log(0.16))):
        sp = lyapunov_spectrum(Logistic(r), np.array([0.3]), LYAPUNOV.steps, LYAPUNOV.transient)
        assert abs(sp.largest - exact) < 4 * float(sp.stderr[0]) + 1e-9, (r, sp)
        g = judge_chaos(classify(logistic(300)), sp.largest, float(sp.stderr[0]))
        assert g.kind == ("aperiodic" if exact > 0 else "not_converged")


def test_chaotic_tails_are_not_called_contracting():
    """The significance test: over many windows of a chaotic sequence, almost none is
    taken for a contracting tail (which would send it to an extension)."""
    s = logistic(3000)
    gs = [classify(s[:n]) for n in range(100, 3000, 10)]
    assert sum(g.settled for g in gs) >= 0.95 * len(gs)


def test_too_short_counts_steps_after_the_transient():
    s = cycle(1, 40)
    t = _t(40)
    g = classify_gait(t, s, PeriodOptions(transient=t[20]))
    assert g.kind == "too_short" and "20 steps after" in g.reason
    assert classify_gait(t, s, PeriodOptions(transient=t[16])).kind == "periodic"


def test_noise_above_tolerance_is_not_periodic():
    rng = np.random.default_rng(1)
    s = cycle(2, 100) + 1e-4 * rng.standard_normal((100, 3))
    assert classify(s).settled
    s = cycle(2, 100) + 1e-8 * rng.standard_normal((100, 3))
    assert classify(s).period == 2


def test_period_options_validate():
    for kw, msg in [(dict(min_steps=9), "min_steps"), (dict(max_extension=-1.0), "max_extension"),
                    (dict(confirm="yes"), "confirm"), (dict(p_max=0), "p_max")]:
        with pytest.raises(ParameterError, match=msg):
            PeriodOptions(**kw)


# ---- a longer run never loses a period -----------------------------------------------------
FAMILIES = st.one_of(
    st.tuples(st.just("cycle"), st.integers(1, 8)),
    st.tuples(st.just("flip"), st.floats(0.3, 0.99)),
    st.tuples(st.just("p2"), st.floats(0.3, 0.99)),
    st.tuples(st.just("p4"), st.floats(0.3, 0.99)),
    st.tuples(st.just("quasi"), st.floats(0.1, 0.45)))


def _family(fam, n):
    kind, a = fam
    if kind == "cycle":
        return cycle(a, n)
    if kind == "flip":
        return flip_decay(a, n)
    if kind == "p2":
        return period2_decay(a, n)
    if kind == "p4":
        return period4_decay(a, n)
    return quasi(n, a * math.sqrt(2))


@settings(max_examples=150, deadline=None)
@given(FAMILIES, st.integers(24, 800), st.integers(1, 800))
def test_a_longer_run_never_loses_a_period(fam, n1, extra):
    s = _family(fam, n1 + extra)
    short, long = classify(s[:n1]), classify(s)
    if short.kind == "periodic":
        assert (long.kind, long.period) == ("periodic", short.period), (short, long)


# ---- the model (issue 9) -------------------------------------------------------------------
@pytest.mark.parametrize("t_end", [40.0, 80.0])
def test_period_two_at_slope_013_c_25(t_end):
    """A stable period-2 gait that the every-step test called aperiodic at 40 and 80 s."""
    r = rimless.simulate(Params(slope=0.13, c=2.5), t_end, period=PeriodOptions(confirm=False))
    assert r.gait.kind == "periodic" and r.period == 2 and r.t_final == t_end
    # the summary means are over the two steps of the period
    assert r.last_period_mean("step_period") == pytest.approx(np.mean(r.steps.step_period[-2:]))


def test_near_flip_is_period_one_with_its_slow_multiplier():
    """slope 0.13, c = 3.0: 60 s every-step detection said period 2 (a slowly decaying
    alternation). The window says period 1, and shooting shows the multiplier near -1."""
    r = rimless.simulate(Params(slope=0.13, c=3.0), 60.0)
    g = r.gait
    assert g.period == 1 and g.confirmed is True
    assert g.multiplier.real < -0.8 and abs(g.multiplier.imag) < 1e-9 and abs(g.multiplier) < 1
    assert "slowest multiplier -0.8" in g.describe()


SLOW = Params(slope=0.1085, rd=0.045, k=800.0, c=2.5)   # period 1, multiplier ~ -0.993


def test_slow_tail_is_extended_and_reported_not_converged():
    r = rimless.simulate(SLOW, 30.0, period=PeriodOptions(confirm=False))
    assert r.t_final == 60.0 and "past t_end" in r.reason
    assert r.gait.kind == "not_converged" and r.gait.candidate == 1 and r.period is None
    assert "not converged (contraction 0.99" in r.gait.describe(r.t_final)
    # without the extension the same tail is judged at t_end
    r0 = rimless.simulate(SLOW, 30.0, period=PeriodOptions(confirm=False, max_extension=0.0))
    assert r0.t_final == 30.0 and r0.gait.kind == "not_converged"


def test_brute_force_contraction_matches_the_shooting_multiplier():
    """Two independent estimates of the slowest mode: the log-linear fit of the tail's
    differences (rtol 1e-6 brute force) and the Floquet multiplier of the orbit found by
    Newton at 1e-10. They agree to the fit's accuracy (1e-3 relative)."""
    r = rimless.simulate(SLOW, 30.0)
    assert r.gait.kind == "periodic" and r.period == 1 and r.gait.confirmed
    assert "converging slowly" in r.gait.describe()
    assert abs(r.gait.multiplier) == pytest.approx(r.gait.contraction, rel=1e-3)


def test_confirmation_finds_the_minimal_period():
    """Newton on P^2 from a period-1 tail lands on the period-1 fixed point: the gait is
    period 1, never a confirmed period 2."""
    m = CompliantStepMap(SLOW)
    r = rimless.simulate(SLOW, 30.0, period=PeriodOptions(confirm=False))
    fake = GaitClass("periodic", 2, None, "period 2 (planted)", candidate=2)
    g = confirm_gait(m, fake, r.steps.section)
    assert g.period == 1 and g.confirmed is True and g.multiplier.real < -0.99


def test_unconfirmed_when_newton_fails():
    m = CompliantStepMap(Params(slope=0.13, c=2.5))
    r = rimless.simulate(Params(slope=0.13, c=2.5), 40.0, period=PeriodOptions(confirm=False))
    g = confirm_gait(m, r.gait.with_(candidate=3, kind="not_converged", period=None),
                     r.steps.section[-1:] + np.array([0.0, 2.0, 0.0]), max_iter=2)
    assert g.confirmed is False and g.kind == "not_converged" and "shooting" in g.reason


def test_find_orbit_refuses_bad_newton_settings():
    m = CompliantStepMap(Params())
    for kw, msg in [(dict(max_iter=0), "max_iter"), (dict(tol=0.0), "tol"),
                    (dict(tol=float("nan")), "tol"), (dict(tol=True), "tol")]:
        with pytest.raises(ParameterError, match=msg):
            find_orbit(m, np.array([0.2, 5.0, -3.0]), **kw)


# ---- batches and the bifurcation diagram ---------------------------------------------------
def test_batch_classes_extension_and_single_runs_agree():
    pts = [Params(slope=0.13, c=2.5), SLOW, SLOW.replace(slope=0.075), Params(slope=0.02)]
    opts = PeriodOptions(confirm=False)
    res = simulate_batch(pts, 30.0, period=opts, n_last=4)
    df = res.summary
    assert list(df.gait_class) == ["periodic", "not_converged", "aperiodic", "failed"]
    assert df.period[0] == 2 and df.period.isna()[1:].all()
    assert df.t_final[1] == 60.0 and df.t_final[0] == 30.0   # only the point that needs it
    assert df.contraction[1] == pytest.approx(0.9933, abs=1e-3) and np.isnan(df.contraction[2])
    for i in (0, 1):
        r = rimless.simulate(pts[i], 30.0, period=opts)
        assert df.reason[i] == r.reason and df.t_final[i] == r.t_final
        assert df.gait_class[i] == r.gait.kind and df.n_steps[i] == r.steps.n
        assert df.contraction[i] == pytest.approx(r.gait.contraction or np.nan, nan_ok=True)
        np.testing.assert_array_equal(res.field("th1dot_plus")[i],
                                      r.steps.th1dot_plus[-4:])
        assert df.step_speed_mean[i] == pytest.approx(r.last_period_mean("step_speed"))
    assert "confirmed" not in df


def test_batch_confirmation_columns():
    df = simulate_batch([Params(slope=0.13, c=2.5), SLOW, SLOW.replace(slope=0.075)], 30.0,
                        period=PeriodOptions(confirm=True)).summary
    assert list(df["class" if "class" in df else "gait_class"]) == ["periodic", "periodic",
                                                                    "aperiodic"]
    assert list(df.period[:2]) == [2, 1]
    assert df.confirmed[0] and df.confirmed[1] and df.confirmed.isna()[2]
    assert df.multiplier_abs[1] == pytest.approx(0.9933, abs=1e-3)
    assert df.multiplier_re[1] < 0 and np.isnan(df.multiplier_abs[2])
    np.testing.assert_allclose(df.multiplier_abs, np.hypot(df.multiplier_re, df.multiplier_im))


def test_bifurcation_classes():
    df = rimless.bifurcation_diagram("slope", [0.075, 0.09, 0.1085, 0.13], t_end=30.0,
                                     base=Params(rd=0.045, k=800.0, c=2.5))
    assert list(df.summary["class"]) == ["aperiodic", "period-4", "not_converged", "period-2"]


# ---- command line --------------------------------------------------------------------------
@pytest.mark.parametrize("t_end", ["40", "80"])
def test_cli_simulate_period_two(t_end, capsys):
    assert main(["simulate", "--slope", "0.13", "--c", "2.5", "--t-end", t_end]) == 0
    out = capsys.readouterr().out
    assert "gait             period 2 (confirmed; slowest multiplier 0.78" in out
    assert "(mean over the period, 2 steps)" in out


def test_cli_simulate_json_has_sections_and_gait(capsys):
    assert main(["simulate", "--slope", "0.13", "--c", "3.0", "--t-end", "60", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["period"] == 1 and d["gait"]["kind"] == "periodic" and d["gait"]["confirmed"]
    re, im = d["gait"]["multiplier"]
    assert -1 < re < -0.8 and im == 0.0
    res = rimless.simulate(Params(slope=0.13, c=3.0), 60.0)
    for i in (0, -1):
        step = d["steps"][i]
        for j, name in enumerate(("th1_plus", "th1dot_plus", "th2dot_plus")):
            assert step[name] == res.steps.section[i, j]


def test_cli_options_reach_the_classifier(capsys):
    args = ["simulate", "--slope", "0.1085", "--rd", "0.045", "--k", "800", "--c", "2.5",
            "--no-confirm", "--json"]
    assert main(args + ["--max-extension", "0"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["t_final"] == 30.0 and d["gait"]["kind"] == "not_converged"
    assert d["gait"]["confirmed"] is None
    assert main(args + ["--period-tol", "1e-3", "--p-max", "4", "--transient", "10"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["t_final"] == 30.0 and d["period"] == 1


def test_cli_orbit_takes_the_brute_force_period(capsys):
    """No --period: the period-2 gait the run settles on, never a silent period 1."""
    assert main(["orbit", "--slope", "0.13", "--c", "2.5", "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert d["status"] == "converged" and d["period"] == 2 and d["minimal_period"] == 2
    assert d["stable"] is True and len(d["orbit"]) == 2
    assert d["brute_force"].startswith("ok: period 2")


@pytest.mark.parametrize("args", [["--slope", "0.05"], ["--slope", "0.05", "--period", "1"],
                                  ["--slope", "0.075", "--rd", "0.045", "--k", "800",
                                   "--c", "2.5"]], ids=["falls", "falls-p1", "aperiodic"])
def test_cli_orbit_failure_exits_1_without_a_fixed_point(args, capsys):
    assert main(["orbit"] + args) == 1
    out, err = capsys.readouterr()
    assert out.count("\n") == 1 and out.startswith("status") and "fixed point" not in out
    assert err.startswith("error: no periodic orbit") and err.count("\n") == 1
    assert main(["orbit", "--json"] + args) == 1
    d = json.loads(capsys.readouterr().out)
    assert d["fixed_point"] is None and d["status"] != "converged"


def test_cli_bifurcation_classes_and_confirm(capsys):
    assert main(["bifurcation", "--param", "slope", "--from", "0.075", "--to", "0.09",
                 "--num", "2", "--rd", "0.045", "--k", "800", "--c", "2.5", "--json",
                 "--confirm", "--t-end", "30"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert [v["class"] for v in d["values"]] == ["aperiodic", "period-4"]


def _longer_run_keeps_the_period(slopes):
    base = Params(rd=0.045, k=800.0, c=2.5)
    pts = [base.replace(slope=float(s)) for s in slopes]
    opts = PeriodOptions(confirm=False, max_extension=0.0)
    short = simulate_batch(pts, 30.0, period=opts).summary
    long = simulate_batch(pts, 60.0, period=opts).summary
    found = 0
    for i in range(len(pts)):
        if short.gait_class[i] == "periodic":
            found += 1
            assert long.gait_class[i] == "periodic" and long.period[i] == short.period[i], \
                pts[i].slope
    return found


def test_a_longer_t_end_keeps_every_period_found():
    """The model itself: every period found at 30 s is found again at 60 s."""
    assert _longer_run_keeps_the_period([0.0768, 0.09, 0.1, 0.1103, 0.13, 0.16]) == 6


@pytest.mark.slow
def test_a_longer_t_end_keeps_every_period_of_the_diagram():
    """The 60 slopes of issue 9's diagram (rd 0.045, k 800, c 2.5)."""
    assert _longer_run_keeps_the_period(np.linspace(0.06, 0.17, 60)) > 30


@pytest.mark.slow
def test_reference_engine_extends_like_the_fast_one():
    """The scipy engine takes the same decision and the same extension (the engines agree
    to ~1e-12, far inside the classifier's margins here)."""
    opts = PeriodOptions(confirm=False)
    ref = rimless.simulate(SLOW, 30.0, engine="scipy", period=opts)
    fast = rimless.simulate(SLOW, 30.0, period=opts)
    assert ref.t_final == fast.t_final == 60.0 and ref.reason == fast.reason
    assert ref.gait.kind == fast.gait.kind == "not_converged"
    assert ref.gait.contraction == pytest.approx(fast.gait.contraction, rel=1e-6)
    assert ref.steps.n == fast.steps.n


# ---- "aperiodic" is a claim (issue 24) -----------------------------------------------------
# A slowly converging period-2 gait (issue 24) and a period-4 gait behind a chaotic
# transient: at rd 0.045, k 800, c 2.5, slope 0.0826 the period-4 differences stay above
# 1e-3 until t = 32.4 s and above the classifier's 1e-6 until 38.7 s (a 200 s run of this
# tree); both were reported aperiodic from their 30 s tails before.
SLOW_P2 = Params(slope=0.167, rd=0.046, k=835.0, c=1.95)
LATE_P4 = Params(rd=0.045, k=800.0, c=2.5, slope=0.0826)


def test_slow_gaits_are_never_called_aperiodic():
    from rimless.hybrid.simulate import simulate as engine_simulate

    pts = [SLOW_P2, LATE_P4]
    df = simulate_batch(pts, 30.0).summary
    for i, p in enumerate(pts):
        r = rimless.simulate(p, 30.0)
        assert r.gait.kind in ("periodic", "not_converged"), r.gait.reason
        assert r.t_final == 60.0                      # extended before any verdict
        assert df.gait_class[i] == r.gait.kind and df.t_final[i] == r.t_final
        bare = engine_simulate(p, 30.0)               # the engine with no chaos test
        assert bare.gait.kind in ("periodic", "not_converged")
    slow = rimless.simulate(SLOW_P2, 30.0).gait
    assert slow.kind == "not_converged" and slow.settled
    assert slow.lyapunov is not None and slow.lyapunov_stderr is not None
    assert slow.lyapunov <= 3.0 * slow.lyapunov_stderr
    late = rimless.simulate(LATE_P4, 30.0).gait
    assert late.kind == "periodic" and late.period == 4 and late.confirmed


def test_a_chaotic_tail_is_aperiodic_everywhere():
    """The chaotic window (Fig. 10's exponent about 0.3 per step at slope 0.075): the
    same verdict in simulate, the batch and the diagram, with the exponent that made it."""
    p = SLOW.replace(slope=0.075)
    r = rimless.simulate(p, 30.0)
    assert r.gait.kind == "aperiodic" and r.gait.lyapunov > 3.0 * r.gait.lyapunov_stderr
    df = simulate_batch([p], 30.0).summary
    assert df.gait_class[0] == "aperiodic"
    from rimless.hybrid.simulate import simulate as engine_simulate
    assert engine_simulate(p, 30.0).gait.kind == "not_converged"   # no test, no claim
