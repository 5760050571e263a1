"""The compiled engine against the scipy reference path, and its batch function."""

import math

import numpy as np
import pytest

import rimless
from rimless import Params, SolverOptions, Status
from rimless.hybrid.batch import grid_points, simulate_batch
from rimless.models.compliant.model import initial_state

CASES = [dict(slope=0.18), dict(slope=0.13), dict(slope=0.13, k=800.0),
         dict(slope=0.20, rd=0.025), dict(slope=0.13, c=2.5),
         dict(slope=0.25, k=300.0, rd=0.035)]


@pytest.mark.parametrize("kw", CASES, ids=lambda kw: ",".join(f"{k}={v}" for k, v in kw.items()))
def test_fast_matches_scipy_over_30s(kw, request):
    """Default settings, 30 s: impact times within 1e-9 s, post-impact states within 1e-8.
    Both engines take the same steps (same controller), so the difference is rounding."""
    p = Params(**kw)
    ref = rimless.simulate(p, 30.0, engine="scipy")
    fast = rimless.simulate(p, 30.0, engine="fast")
    assert fast.engine == "fast" and ref.engine == "scipy"
    assert ref.status is fast.status is Status.OK
    assert ref.steps.n == fast.steps.n > 100
    assert ref.period == fast.period and ref.reason == fast.reason
    np.testing.assert_allclose(fast.steps.t, ref.steps.t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.steps.y_plus, ref.steps.y_plus, rtol=0, atol=1e-8)
    np.testing.assert_allclose(fast.steps.y_minus, ref.steps.y_minus, rtol=0, atol=1e-8)
    for name in ("t1", "t2", "t_pe_peak"):
        np.testing.assert_allclose(fast.steps[name], ref.steps[name], rtol=0, atol=1e-9)
    for name in ("r_min", "r_max", "normal_force_min", "impact_loss", "step_speed"):
        np.testing.assert_allclose(fast.steps[name], ref.steps[name], rtol=1e-8, atol=1e-10)
    np.testing.assert_array_equal(fast.steps.t2_boundary, ref.steps.t2_boundary)
    np.testing.assert_array_equal(fast.steps.off_linear, ref.steps.off_linear)


@pytest.mark.parametrize("max_step", [5e-4, 2e-3, 1e-2])
def test_fast_step_control_matches_scipy_where_the_cap_binds_or_not(max_step):
    """The compiled controller skips the power of a step-size factor when the next step is
    capped to max_step anyway (error norm < 0.5 at a step >= 0.97 max_step). At Table I,
    3 s take 6012, 1514 and 453 steps for these max_step (6000, 1500 and 300 if all were
    capped): the cap binds nearly always, then less and less. Either way the steps must be
    scipy's, which the impact times (1e-9 s) and the dense samples (1e-8) show."""
    p = Params(slope=0.18)
    s = SolverOptions(max_step=max_step)
    ref = rimless.simulate(p, 3.0, engine="scipy", solver=s, dense=5e-3)
    fast = rimless.simulate(p, 3.0, engine="fast", solver=s, dense=5e-3)
    assert ref.status is fast.status is Status.OK
    assert ref.steps.n == fast.steps.n > 10
    np.testing.assert_allclose(fast.steps.t, ref.steps.t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.trajectory.y, ref.trajectory.y, rtol=0, atol=1e-8)


OPTION_CASES = [
    dict(ankle="locked"), dict(impact_mass="post", impact_velocity="rigid"),
    dict(impact_velocity="rigid"), dict(wheel_inertia=0.003, foot_position=0.5,
                                        foot_inertia=1e-5),
    dict(stabilisation="baumgarte"), dict(c=0.5, k=100.0),
    dict(c=0.5, k=100.0, kink_events=False),  # ends with constraint_error on both
    dict(legs=6, slope=0.25), dict(legs=12, slope=0.1),
]


@pytest.mark.parametrize("kw", OPTION_CASES,
                         ids=lambda kw: ",".join(f"{k}={v}" for k, v in kw.items()))
def test_fast_matches_scipy_for_every_option(kw):
    p = Params(**kw)
    ref = rimless.simulate(p, 4.0, engine="scipy", dense=5e-3)
    fast = rimless.simulate(p, 4.0, engine="fast", dense=5e-3)
    assert ref.status is fast.status and ref.reason == fast.reason
    assert ref.steps.n == fast.steps.n > 5
    np.testing.assert_allclose(fast.steps.t, ref.steps.t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.steps.y_plus, ref.steps.y_plus, rtol=0, atol=1e-8)
    # sampled dense output: same grid, same interpolant
    assert fast.trajectory.t.shape == ref.trajectory.t.shape
    np.testing.assert_allclose(fast.trajectory.t, ref.trajectory.t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.trajectory.y, ref.trajectory.y, rtol=0, atol=1e-8)
    np.testing.assert_array_equal(fast.trajectory.step, ref.trajectory.step)


def test_dense_samples_through_buffer_growth():
    """The fast engine reserves a solve's samples at its start (the buffers start at 1024
    and grow there, never inside the integration loop): 3 s at 1 ms is about 3000
    samples, so they grow at least twice, and every sample still matches scipy's (same
    grid, same interpolant: 1e-9 s, 1e-8 as in test_fast_matches_scipy_for_every_option)."""
    p = Params()
    ref = rimless.simulate(p, 3.0, engine="scipy", dense=1e-3)
    fast = rimless.simulate(p, 3.0, engine="fast", dense=1e-3)
    assert fast.trajectory.t.shape == ref.trajectory.t.shape
    assert fast.trajectory.t.size > 2 * 1024
    np.testing.assert_allclose(fast.trajectory.t, ref.trajectory.t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.trajectory.y, ref.trajectory.y, rtol=0, atol=1e-8)
    np.testing.assert_array_equal(fast.trajectory.step, ref.trajectory.step)


@pytest.mark.parametrize("kw", [dict(rd=0.0495, slope=0.15),
                                dict(rd=0.049, slope=0.15, k=300.0, c=0.0),
                                dict(rd=0.0495, slope=0.15, foot_position=0.3, foot_inertia=1e-5,
                                     wheel_inertia=0.003, foot_mass=0.5)])
def test_fast_matches_scipy_across_kinks(kw):
    """Kinks in most steps: both engines locate the same crossings and apply the same kink
    map, so they agree as without kinks (impact times 1e-9 s, states 1e-8), and so do
    the kink and constraint records."""
    p = Params(**kw)
    ref = rimless.simulate(p, 5.0, engine="scipy")
    fast = rimless.simulate(p, 5.0, engine="fast")
    assert ref.status is fast.status and ref.reason == fast.reason
    assert ref.steps.n == fast.steps.n > 3 and ref.steps.kinks.sum() >= 2
    np.testing.assert_array_equal(fast.steps.kinks, ref.steps.kinks)
    np.testing.assert_allclose(fast.steps.t, ref.steps.t, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fast.steps.y_plus, ref.steps.y_plus, rtol=0, atol=1e-8)
    np.testing.assert_allclose(fast.steps.y_minus, ref.steps.y_minus, rtol=0, atol=1e-8)
    for name in ("kink_loss", "stance_energy_change", "constraint_gap_max",
                 "constraint_velocity_max"):
        np.testing.assert_allclose(fast.steps[name], ref.steps[name], rtol=1e-6, atol=1e-12)


@pytest.mark.parametrize("make", [
    lambda: (Params(slope=0.02), None, SolverOptions(), 0.8),            # fell back
    lambda: (Params(contact="unilateral"), None, SolverOptions(), 5.0),  # lift-off
    lambda: (Params(), None, SolverOptions(max_step_time=0.05), 5.0),    # no impact
    lambda: (Params(), None, SolverOptions(max_steps=5), 5.0),           # budget
    lambda: (Params(c=0.0), None, SolverOptions(), 5.0),                 # scuffing
    lambda: (Params(c=1e12), None, SolverOptions(max_substeps=3000), 5.0),  # stalled
    lambda: (Params(), None, SolverOptions(constraint_tol=1e-14), 5.0),  # constraint error
])
def test_fast_statuses_match_scipy(make):
    p, y0, solver, rate = make()
    a = rimless.simulate(p, 30.0, engine="scipy", solver=solver, initial_rate=rate)
    b = rimless.simulate(p, 30.0, engine="fast", solver=solver, initial_rate=rate)
    assert a.status is b.status and a.reason == b.reason
    assert a.steps.n == b.steps.n
    assert a.t_final == pytest.approx(b.t_final, abs=1e-9)


def test_fast_bad_start_and_nonfinite():
    y0 = initial_state(Params())
    y0[2] += 0.8
    for engine in ("scipy", "fast"):
        r = rimless.simulate(Params(), 5.0, y0=y0, engine=engine)
        assert r.status is Status.BAD_START and "guard not positive at the start" in r.reason
    y0 = initial_state(Params())
    y0[4] = math.nan
    a = rimless.simulate(Params(), 5.0, y0=y0, engine="scipy")
    b = rimless.simulate(Params(), 5.0, y0=y0, engine="fast")
    assert a.status is b.status is Status.NON_FINITE and a.reason == b.reason


def test_fast_tight_tolerance_agrees():
    p = Params(slope=0.13)
    s = SolverOptions(rtol=1e-10, atol=1e-10)
    a = rimless.simulate(p, 3.0, engine="scipy", solver=s)
    b = rimless.simulate(p, 3.0, engine="fast", solver=s)
    np.testing.assert_allclose(b.steps.y_plus, a.steps.y_plus, rtol=0, atol=1e-10)


# ---- batch ----------------------------------------------------------------------------------
def test_batch_rows_equal_single_runs():
    pts = [Params(slope=0.18), Params(slope=0.13, c=2.5), Params(slope=0.02),
           Params(slope=0.2, k=800.0)]
    res = simulate_batch(pts, 30.0, n_last=4)
    df = res.summary
    assert len(df) == 4 and list(df.slope) == [0.18, 0.13, 0.02, 0.2]
    for i, p in enumerate(pts):
        r = rimless.simulate(p, 30.0)
        assert df.status[i] == r.status.value and df.reason[i] == r.reason
        assert (None if df.period.isna()[i] else int(df.period[i])) == r.period
        assert df.n_steps[i] == r.steps.n
        if r.steps.n >= 4:
            np.testing.assert_array_equal(res.field("th1dot_plus")[i],
                                          r.steps.th1dot_plus[-4:])
            np.testing.assert_array_equal(res.field("step_period")[i],
                                          r.steps.step_period[-4:])
            assert df.normal_force_min[i] == r.steps.normal_force_min[-4:].min()
            assert df.step_speed_mean[i] == pytest.approx(r.last_period_mean("step_speed"))
    assert df.status[2] == "fell_back"
    assert df.wall_time.gt(0).all()


def test_batch_grid_and_threads_agree():
    grid = {"slope": [0.12, 0.18], "k": [300.0, 800.0]}
    one = simulate_batch(grid, 25.0, workers=1)
    two = simulate_batch(grid, 25.0, workers=2)
    assert len(one) == 4
    assert list(zip(one.summary.slope, one.summary.k)) == [(0.12, 300.0), (0.12, 800.0),
                                                           (0.18, 300.0), (0.18, 800.0)]
    cols = [c for c in one.summary.columns if c != "wall_time"]
    assert one.summary[cols].equals(two.summary[cols])
    np.testing.assert_array_equal(one.last, two.last)


def test_batch_rejects_bad_input():
    with pytest.raises(rimless.ParameterError, match="expected parameter names"):
        grid_points({"slop": [0.1]})
    with pytest.raises(rimless.ParameterError, match="at least one value"):
        grid_points({"slope": []})
    with pytest.raises(rimless.ParameterError, match="rd: expected"):
        grid_points({"rd": [0.2]})
    with pytest.raises(rimless.ParameterError, match="n_last"):
        simulate_batch([Params()], 5.0, n_last=0)


@pytest.mark.slow
def test_changed_callee_source_recompiles(tmp_path):
    """End to end, in fresh processes: edit a module the kernels only call into (a file of
    the spec's ``sources``, which numba's own cache would not notice) in a copy of a model
    outside the package; the fast engine must pick the edit up (a new cache key, the edited
    answer), not load the stale compiled code. The model is test_tiny_model's ball (two
    cold compiles of a small engine, not of the compliant wheel's); the edit doubles the
    apex that its callee ``toy_kernels.apex_marker`` records, so the new apex is exactly
    twice the old (a product by 2 is exact). That the compliant wheel's ``sources`` list
    every module its kernels call into is test_cache.test_source_list_is_complete."""
    import os
    import shutil
    import subprocess
    import sys
    from pathlib import Path

    tests = Path(__file__).parent
    site = tmp_path / "site"
    site.mkdir()
    for name in ("test_tiny_model.py", "toy_kernels.py"):
        shutil.copy(tests / name, site / name)
    code = ("import pathlib, rimless, test_tiny_model as m; "
            "from rimless.hybrid.compiled import engine; "
            "r = rimless.simulate(m.BallParams(e=0.9), 6.0, model=m.SPEC, engine=\"fast\"); "
            "key = pathlib.Path(engine(m.SPEC).__file__).parent.name; "
            "print(key, r.engine, r.steps.n, repr(float(r.steps.apex[-1])))")
    package_root = Path(rimless.__file__).resolve().parents[1]
    env = {"PYTHONPATH": f"{site}{os.pathsep}{package_root}",
           "RIMLESS_CACHE_DIR": str(tmp_path / "cache"), "PATH": "/usr/bin:/bin",
           "HOME": str(tmp_path)}

    def run():
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                             text=True, check=True, cwd=tmp_path).stdout.split()
        assert out[1] == "fast" and out[2] == "11"
        return out[0], float(out[3])

    key1, apex1 = run()
    callee = site / "toy_kernels.py"
    text = callee.read_text()
    assert text.count("    acc[0] = y[0]\n") == 1
    callee.write_text(text.replace("    acc[0] = y[0]\n", "    acc[0] = 2.0 * y[0]\n"))
    key2, apex2 = run()
    assert key2 != key1
    assert apex1 > 0.0 and apex2 == 2.0 * apex1


@pytest.mark.slow
def test_constraint_checks_do_not_fire_on_the_papers_gaits():
    """The tolerances must not fire on the paper's gaits: Table I at slopes 0.09 .. 0.35 and
    a seeded random draw of 40 points around it (slope, k, c, rd), 30 s each at the paper's
    settings. The largest drift found (1.3e-7 l, rd ~ 0.03 and c ~ 9) is 75 times below
    constraint_tol = 1e-5; require a margin of 10 at least."""
    rng = np.random.default_rng(2024)
    pts = [Params(slope=float(s)) for s in np.round(np.arange(0.09, 0.351, 0.02), 3)]
    pts += [Params(slope=rng.uniform(0.09, 0.35), k=rng.uniform(200, 1000),
                   c=rng.uniform(1, 10), rd=rng.uniform(0.03, 0.049)) for _ in range(40)]
    df = simulate_batch(pts, 30.0).summary
    assert "constraint_error" not in set(df.status)
    assert (df.status == "ok").sum() >= 45
    tol = SolverOptions().constraint_tol
    assert (df.constraint_gap_max / 0.25).max() < 0.1 * tol
    assert (df.constraint_velocity_max / math.sqrt(9.81 * 0.25)).max() < 0.1 * tol
