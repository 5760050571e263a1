"""Segment terrain, the MFPT two ways and the gait sensitivity norm (issue 28).

The rigid wheel's walk on segment terrain is checked against its closed-form step map,
written here independently of the model's kernels: on the segment of slope g' after a
heel strike on the slope g, the stance leg turns about the vertical from g - alpha/2 to
g' + alpha/2 (energy: w-^2 = w+^2 + 2 (g/l) (cos(g - alpha/2) - cos(g' + alpha/2)), the
hub passing over the top psi = 0 only when w+^2 > 2 (g/l) (1 - cos(g - alpha/2))), then
the impact w+ = cos(alpha) w- (point mass at the hub, rg = 0).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from rimless import RigidParams, SimplestParams, StepMap
from rimless.analysis.terrain import (
    TERRAIN_SOLVER,
    SegmentTerrain,
    flat_gait,
    mfpt_markov,
    mfpt_montecarlo,
    walk,
)
from rimless.hybrid.params import ParameterError
from rimless.models.compass.params import CompassParams

G, L, LEGS = 9.81, 0.25, 8
ALPHA = 2 * math.pi / LEGS


def _closed_form_walk(terrain: SegmentTerrain, n: int, cap: int, slope_of=None):
    """(steps, failed, w per step, margin per step) of n rigid wheels (defaults) on the
    terrain, from the flat-slope fixed point w* = sqrt(eta^2 K / (1 - eta^2)).

    ``slope_of(k, i)``: walker i's gamma_k (default the terrain's own slopes)."""
    if slope_of is None:
        def slope_of(k, i):
            return float(terrain.slopes(k, np.array([i]))[0])
    w2, eta = G / L, math.cos(ALPHA)
    K = 4 * w2 * math.sin(terrain.slope) * math.sin(ALPHA / 2)
    w = np.full(n, math.sqrt(eta ** 2 * K / (1 - eta ** 2)))
    old = np.full(n, terrain.slope)
    steps = np.full(n, cap)
    failed = np.zeros(n, bool)
    ws = np.full((n, cap), np.nan)
    margin = np.full((n, cap), np.inf)
    for i in range(n):
        for k in range(1, cap + 1):
            new = slope_of(k, i)
            p0, p1 = old[i] - ALPHA / 2, new + ALPHA / 2
            need = 2 * w2 * (1 - math.cos(p0)) if p0 < 0 else 0.0
            margin[i, k - 1] = (w[i] ** 2 - need) / w[i] ** 2
            if w[i] ** 2 <= need:
                steps[i], failed[i] = k, True
                break
            w[i] = eta * math.sqrt(w[i] ** 2 + 2 * w2 * (math.cos(p0) - math.cos(p1)))
            ws[i, k - 1] = w[i]
            old[i] = new
    return steps, failed, ws, margin


def test_rigid_walk_matches_the_closed_form_step_map():
    terrain = SegmentTerrain(0.10, 0.03, seed=7)
    n, cap = 60, 50
    steps, failed, ws, margin = _closed_form_walk(terrain, n, cap)
    assert 0 < failed.sum() < n  # both failures and survivors to the cap
    w = walk(RigidParams(slope=0.10), terrain, n, cap, record=True)
    # a walker within 1e-5 of the failure boundary could go either way at rtol 1e-6
    near = np.any(np.abs(margin) < 1e-5, axis=1)
    assert near.sum() <= 1
    np.testing.assert_array_equal(w.steps[~near], steps[~near])
    np.testing.assert_array_equal(w.failed[~near], failed[~near])
    assert all(s == "fell_back" for s, f in zip(w.status, w.failed) if f)
    # the sections: the integrator's error (rtol = atol = 1e-6, accumulated over 50 steps
    # but contracted by eta^2 = 0.5 per step) stays below 1e-5 relative
    ok = np.isfinite(ws) & ~near[:, None]
    np.testing.assert_allclose(w.sections[..., 0][ok], ws[ok], rtol=1e-5)
    # Monte Carlo's estimate is the closed form's: steps walked over failures (censored)
    r = mfpt_montecarlo(RigidParams(slope=0.10), 0.03, n_walkers=n, max_steps=cap, seed=7)
    if not near.any():
        assert r.mfpt == pytest.approx(steps.sum() / failed.sum(), rel=1e-12)
        assert r.details["n_failed"] == failed.sum()


def test_terrain_is_reproducible_and_per_walker():
    t = SegmentTerrain(0.1, 0.02, seed=3)
    a = t.slopes(300, np.arange(5))
    b = t.slopes(300, np.arange(50))[:5]
    np.testing.assert_array_equal(a, b)  # a walker's terrain does not depend on n
    c = t.slopes(300, np.array([0, 1024, 2048, 1030]))  # across the draws' groups
    assert len(set(c.tolist())) == 4
    assert c[3] == t.slopes(300, np.arange(2000))[1030]
    assert not np.array_equal(a, SegmentTerrain(0.1, 0.02, seed=4).slopes(300, np.arange(5)))
    np.testing.assert_array_equal(SegmentTerrain(0.1, 0.0).slopes(7, np.arange(3)),
                                  np.full(3, 0.1))
    with pytest.raises(ParameterError, match="slope_sd"):
        SegmentTerrain(0.1, -0.01)


@pytest.mark.parametrize("params", [RigidParams(slope=0.1), SimplestParams(),
                                    CompassParams()], ids=["rigid", "simplest", "compass"])
def test_flat_terrain_is_the_step_map_bit_for_bit(params):
    """sd = 0: every segment has the model's slope, and the walk is its step map."""
    spec_slope = {"rigid": "slope"}.get(type(params).MODEL, "gamma")
    slope = getattr(params, spec_slope)
    s0 = flat_gait(params) * (1 + 1e-3)  # off the orbit, so that the steps differ
    w = walk(params, SegmentTerrain(slope, 0.0), 2, 6, start=s0, record=True)
    sm = StepMap(params, solver=TERRAIN_SOLVER)
    s = s0
    for k in range(6):
        r = sm.iterate(s, 1)
        assert r.ok
        s = r.states[-1]
        assert np.array_equal(w.sections[0, k], s), (k, w.sections[0, k], s)
        assert w.indicators["step_period"][1, k] == r.step_period[-1]
    assert not w.failed.any()


def test_markov_chain_agrees_with_monte_carlo_rigid():
    """Both methods at slope 0.10, sd 0.03 (MFPT ~ 37: the closed form's Monte Carlo over
    5000 walkers gives 36.9 +- 0.5): they agree within their combined uncertainty."""
    p = RigidParams(slope=0.10)
    mc = mfpt_montecarlo(p, 0.03, n_walkers=300, max_steps=2000, seed=1)
    mk = mfpt_markov(p, 0.03, mesh=81, samples=21, levels=2)
    assert mk.details["mesh"] == [81, 21]
    assert 0.9 < mk.details["lambda_2"] < 1
    qsd = mk.details["_qsd"]
    assert qsd.shape == (81, 21) and qsd.sum() == pytest.approx(1.0)
    err = math.hypot(mc.stderr, mk.stderr)
    assert abs(mc.mfpt - mk.mfpt) < 3 * err, (mc.describe(), mk.describe())


def test_mfpt_refuses_bad_input():
    with pytest.raises(ParameterError, match="slope_sd"):
        mfpt_montecarlo(RigidParams(), -1.0)
    with pytest.raises(ParameterError, match="Markov"):
        mfpt_markov(RigidParams(), 0.0)
    with pytest.raises(ParameterError, match="n_walkers"):
        mfpt_montecarlo(RigidParams(slope=0.1), 0.01, n_walkers=0)


@pytest.mark.parametrize("params,sd", [(RigidParams(slope=0.10), 1e-3), (CompassParams(), 1e-3),
                                       (SimplestParams(), 5e-5)],
                         ids=["rigid", "compass", "simplest"])
def test_gsn_is_the_linear_response_variance(params, sd):
    """Walkers on terrain of small sd: the mean square deviation of each indicator from
    its flat-slope value is sd^2 norm^2 within 3 standard errors of the mean over the
    independent walkers (the response's nonlinear part is O(sd x the indicator's
    curvature) relative, far below the ~3 % sampling error at these sd; the simplest
    walker, 100 times as sensitive as the compass gait per rad, needs the smaller sd:
    at 2e-4 its period's variance is already 12 % above the linear one)."""
    from rimless.analysis.terrain import INDICATORS, gsn

    g = gsn(params)
    assert g.spectral_radius < 1
    assert g.gsn == pytest.approx(math.hypot(*g.norms.values()))
    w = walk(params, SegmentTerrain(g.slope, sd, seed=5), 40, 150, record=True)
    assert not w.failed.any()
    for k in INDICATORS:
        x = w.indicators[k][:, 30:] - g.nominal[k]  # past the start's transient
        ms = np.mean(x ** 2, axis=1)                # one estimate per walker
        se = ms.std(ddof=1) / math.sqrt(len(ms))
        assert abs(ms.mean() - g.variance(sd)[k]) < 3 * se, (k, ms.mean(), se,
                                                             g.variance(sd)[k])
    # the rigid wheel's step map contracts by eta^2 = cos(alpha)^2 = 0.5 (exact Jacobian)
    if isinstance(params, RigidParams):
        assert g.A[0, 0] == pytest.approx(0.5, rel=1e-8)


COMPLIANT_POINT_FOOT = dict(ankle="locked", r1=1e-6, r2=1e-8, rd=5e-7, foot_mass=0.0,
                            wheel_inertia=0.0)


def test_compliant_wheel_flat_terrain_is_its_step_map_bit_for_bit():
    from rimless import Params

    p = Params(slope=0.18)
    s0 = flat_gait(p) * (1 + 1e-3)
    w = walk(p, SegmentTerrain(0.18, 0.0), 1, 5, start=s0, record=True)
    sm = StepMap(p, solver=TERRAIN_SOLVER)
    s = s0
    for k in range(5):
        r = sm.iterate(s, 1)
        s = r.states[-1]
        assert np.array_equal(w.sections[0, k], s)


def test_compliant_wheel_in_its_rigid_limit_walks_as_the_rigid_wheel():
    """Locked ankle, feet of 5e-7 m, no foot mass or wheel inertia (test_limits' point-foot
    limit): on the same terrains every walker fails at the same step as the rigid wheel,
    so the MFPTs agree to the last step (the sections differ by O(rd / l) = 2e-6)."""
    from rimless import Params

    t = SegmentTerrain(0.10, 0.03, seed=7)
    wc = walk(Params(slope=0.10, **COMPLIANT_POINT_FOOT), t, 40, 50)
    wr = walk(RigidParams(slope=0.10), t, 40, 50)
    assert 0 < wr.failed.sum()
    np.testing.assert_array_equal(wc.steps, wr.steps)
    assert all(s == "fell_back" for s, f in zip(wc.status, wc.failed) if f)


def test_compliant_wheel_mfpt_grows_without_bound_as_sd_goes_to_zero():
    """Table I at slope 0.18 (a stable period-1 gait): the MFPT rises as sd falls and at
    sd = 0.01 no walker of 30 fails within the cap of 150 steps (MFPT infinite, reported
    with its lower bound)."""
    from rimless import Params

    p = Params(slope=0.18)
    hi = mfpt_montecarlo(p, 0.1, n_walkers=30, max_steps=150, seed=2)
    lo = mfpt_montecarlo(p, 0.01, n_walkers=30, max_steps=150, seed=2)
    assert math.isfinite(hi.mfpt) and hi.details["n_failed"] > 10
    assert not math.isfinite(lo.mfpt) and lo.details["n_failed"] == 0
    assert lo.details["lower_bound"] == pytest.approx(30 * 150 / 3)
    assert lo.to_dict()["reached_cap"] and lo.to_dict()["mfpt"] is None


def test_mfpt_store_resumes_and_detects_damage(tmp_path):
    from rimless.sweeps.mfpt import MfptStoreWarning, load_mfpt_map, run_mfpt_map

    store = tmp_path / "map"
    kw = dict(n_walkers=20, max_steps=100, seed=3)
    grid = {"slope": [0.10, 0.12]}
    df = run_mfpt_map(grid, RigidParams(), 0.05, store, **kw)
    assert list(df.slope) == [0.10, 0.12] and df.mfpt.notna().all()
    # a point's result is the one computed alone (its terrain depends on the seed only)
    alone = mfpt_montecarlo(RigidParams(slope=0.12), 0.05, **kw)
    assert df.mfpt[1] == alone.mfpt
    files = sorted((store / "points").glob("*.json"))
    files[0].unlink()
    files[1].write_text(files[1].read_text().replace('"mfpt": ', '"mfpt": 1'))
    with pytest.warns(MfptStoreWarning, match="damaged"):
        assert len(load_mfpt_map(store)) == 0
    with pytest.warns(MfptStoreWarning):
        again = run_mfpt_map(grid, RigidParams(), 0.05, store, **kw)
    np.testing.assert_array_equal(again.mfpt, df.mfpt)
    with pytest.raises(ParameterError, match="another MFPT map"):
        run_mfpt_map(grid, RigidParams(), 0.04, store, **kw)


def test_cli_mfpt_and_gsn(capsys):
    import json

    from rimless.cli import main

    assert main(["mfpt", "--model", "rigid", "--slope", "0.10", "--slope-sd", "0.05",
                 "--walkers", "40", "--max-steps", "300", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "montecarlo" and out["unit"] == "steps"
    assert out["mfpt"] > 1 and out["stderr"] > 0 and out["n_walkers"] == 40
    assert main(["mfpt", "--model", "rigid", "--slope", "0.10", "--slope-sd", "0.05",
                 "--method", "markov", "--mesh", "11", "--samples", "11", "--levels", "2",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["method"] == "markov" and out["mesh"] == [11, 11]
    assert len(out["convergence"]) == 2 and "_qsd" not in out
    assert main(["gsn", "--model", "rigid", "--slope", "0.10", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["spectral_radius"] == pytest.approx(0.5, rel=1e-6)  # eta^2
    assert main(["mfpt", "--model", "rigid", "--slope-sd", "-1"]) == 2
    assert main(["mfpt", "--model", "simplest", "--gamma", "0.009", "--slope-sd", "0.001",
                 "--walkers", "4", "--max-steps", "5"]) == 0
    assert "MFPT" in capsys.readouterr().out


def test_the_reports_rough_terrain_section(tmp_path):
    """The quick section: its files, table and computed answer with its criterion."""
    import pandas as pd

    from rimless.experiments.paper.terrain import STEM_MAP, STEM_SD, terrain_section

    md, files = terrain_section(tmp_path, quick=True)
    for f in files:
        assert (tmp_path / f).stat().st_size > 0
    assert (tmp_path / f"{STEM_MAP}.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    df = pd.read_csv(tmp_path / f"{STEM_SD}.csv")
    assert set(df.wheel) == {"rigid", "compliant"} and (df.mfpt > 0).all()
    kc = pd.read_csv(tmp_path / f"{STEM_MAP}.csv")
    assert len(kc) == 4 and {"k", "c", "mfpt", "stderr", "no_gait"} <= set(kc.columns)
    assert md.startswith("### Rough terrain")
    assert "Criterion: compliant feet make the wheel walk longer" in md
    assert "Markov chain check" in md and "Gait sensitivity norm" in md
    assert (any(f"walk **{w}**" in md for w in ("longer", "shorter"))
            or "walk longer is **undecided**" in md)
    # the answer's numbers: both wheels' MFPT +- stderr at the map's sd, as in the CSV,
    # in the sentence that follows the criterion, with their difference when both failed
    from rimless.experiments.paper.terrain import _cell, settings

    sd0 = settings(True)["map_sd"]
    answer = md.split("Criterion: ", 1)[1].split("\n", 1)[0]
    for wheel in ("compliant", "rigid"):
        row = df[(df.wheel == wheel) & (df.slope_sd == sd0)].iloc[0]
        assert f"the {wheel} wheel{' at Table I walks' if wheel == 'compliant' else ''} " \
            f"{_cell(row.mfpt, row.stderr)}" in answer, (wheel, answer)
    if np.isfinite(df[df.slope_sd == sd0].mfpt).all():
        assert "(difference " in answer


# -- foothold heights (docs/model.md, "Foothold heights") ---------------------------------

CHORD = 2 * L * math.sin(ALPHA / 2)  # the rigid wheel's footholds' spacing on a flat slope


def _height(seed: int, k: int, i: int, sd: float) -> float:
    """Walker i's foothold height h_k as docs/model.md defines it: entry i % 1024 of the
    normals of default_rng([seed, k, i // 1024, 1]) times sd; h_0 = 0."""
    if k == 0:
        return 0.0
    return sd * np.random.default_rng([seed, k, i // 1024, 1]).standard_normal(1024)[i % 1024]


def test_rigid_walk_on_foothold_heights_matches_the_closed_form():
    """The terrain's slopes from two heights and the spacing, gamma_k = slope +
    atan((h_{k-1} - h_k) / d), computed here from the definition; the walk on them against
    the closed-form step map, walker for walker (as the slope terrain's test)."""
    hsd = 0.005
    r = mfpt_montecarlo(RigidParams(slope=0.10), 0.0, n_walkers=60, max_steps=50, seed=7,
                        height_sd=hsd)
    # the default spacing: the flat gait's step length, the chord between two feet
    assert r.details["spacing"] == pytest.approx(CHORD, rel=1e-9)
    terrain = SegmentTerrain(0.10, 0.0, 7, hsd, CHORD)

    def slope_of(k, i):
        return 0.10 + math.atan((_height(7, k - 1, i, hsd) - _height(7, k, i, hsd)) / CHORD)

    assert terrain.slopes(3, np.array([5]))[0] == pytest.approx(slope_of(3, 5), abs=1e-15)
    steps, failed, ws, margin = _closed_form_walk(terrain, 60, 50, slope_of)
    assert 0 < failed.sum() < 60
    w = walk(RigidParams(slope=0.10), terrain, 60, 50, record=True)
    near = np.any(np.abs(margin) < 1e-5, axis=1)  # as in the slope terrain's test
    assert near.sum() <= 1
    np.testing.assert_array_equal(w.steps[~near], steps[~near])
    np.testing.assert_array_equal(r.details["_steps"][~near], steps[~near])
    ok = np.isfinite(ws) & ~near[:, None]
    np.testing.assert_allclose(w.sections[..., 0][ok], ws[ok], rtol=1e-5)


@pytest.mark.parametrize("sd", [0.0, 0.03])
def test_heights_to_zero_are_the_terrain_without_them_bit_for_bit(sd):
    """height_sd 1e-200 (the heights drawn, the atan term added, and rounded away) gives
    the walk without heights bit for bit: the flat slope's (sd 0: the step map, by
    test_flat_terrain_is_the_step_map_bit_for_bit) and the segment terrain's."""
    t0 = SegmentTerrain(0.10, sd, seed=4)
    th = SegmentTerrain(0.10, sd, seed=4, height_sd=1e-200, spacing=CHORD)
    assert th.heights(2, np.arange(3)).min() != 0  # the heights are there
    np.testing.assert_array_equal(th.slopes(2, np.arange(30)), t0.slopes(2, np.arange(30)))
    s0 = flat_gait(RigidParams(slope=0.10)) * (1 + 1e-3)
    a = walk(RigidParams(slope=0.10), t0, 30, 40, start=s0, record=True)
    b = walk(RigidParams(slope=0.10), th, 30, 40, start=s0, record=True)
    np.testing.assert_array_equal(a.sections, b.sections)
    np.testing.assert_array_equal(a.steps, b.steps)
    assert (a.failed.any() if sd else not a.failed.any())


def test_compliant_wheel_heights_to_zero_are_its_step_map_bit_for_bit():
    from rimless import Params

    p = Params(slope=0.18)
    s0 = flat_gait(p) * (1 + 1e-3)
    w = walk(p, SegmentTerrain(0.18, 0.0, height_sd=1e-200, spacing=0.3), 1, 3, start=s0,
             record=True)
    sm = StepMap(p, solver=TERRAIN_SOLVER)
    s = s0
    for k in range(3):
        s = sm.iterate(s, 1).states[-1]
        assert np.array_equal(w.sections[0, k], s)


def test_gsn_to_heights_is_the_linear_response_variance():
    """Rigid wheel, heights of sd 1e-4 (slopes of sd ~ 7e-4 rad): the indicators' mean
    square deviation is H^2 norm^2 within 3 standard errors over the walkers (as the
    slopes' GSN test); the state matrix keeps the step map's eta^2 = 0.5 and adds nilpotent
    blocks (the spectral radius unchanged)."""
    from rimless.analysis.terrain import INDICATORS, gsn

    p = RigidParams(slope=0.10)
    g = gsn(p, disturbance="height")
    assert g.disturbance == "height" and g.spacing == pytest.approx(CHORD, rel=1e-9)
    assert g.A.shape == (3, 3) and g.spectral_radius == pytest.approx(0.5, rel=1e-8)
    hsd = 1e-4
    w = walk(p, SegmentTerrain(0.10, 0.0, 5, hsd, g.spacing), 40, 150, record=True)
    assert not w.failed.any()
    for k in INDICATORS:
        x = w.indicators[k][:, 30:] - g.nominal[k]
        ms = np.mean(x ** 2, axis=1)
        se = ms.std(ddof=1) / math.sqrt(len(ms))
        assert abs(ms.mean() - g.variance(hsd)[k]) < 3 * se, (k, ms.mean(), se,
                                                              g.variance(hsd)[k])
    with pytest.raises(ParameterError, match="disturbance"):
        gsn(p, disturbance="bumps")


def test_heights_refused_where_undefined():
    with pytest.raises(ParameterError, match="spacing"):
        SegmentTerrain(0.1, 0.0, height_sd=0.01)
    with pytest.raises(ParameterError, match="height_sd"):
        SegmentTerrain(0.1, 0.0, height_sd=-0.01, spacing=0.2)
    with pytest.raises(ParameterError, match="height_sd.*Markov"):
        mfpt_markov(RigidParams(slope=0.1), 0.01, height_sd=0.01)
