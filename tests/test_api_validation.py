"""One validation layer at every public entry (issue 25, item 5): the CLI's bounds hold in
the API, and every bad value is a ParameterError that says what was expected and what was
received, before any work (each case below hung or raised a raw error before)."""

from __future__ import annotations

import time

import numpy as np
import pytest

import rimless
from rimless import ParameterError, Params, StepMap, continue_orbit, find_orbit
from rimless.models.rigid.params import RigidParams


@pytest.fixture(scope="module")
def rigid_map():
    return StepMap(RigidParams())


@pytest.mark.parametrize("make, msg", [
    # repr of an int beyond 4300 digits raised ValueError
    (lambda: Params(slope=10 ** 5000), "slope: expected a finite number"),
    (lambda: Params(contact="flight", mu=10 ** 400), "mu: expected a number > 0"),  # Overflow
    (lambda: RigidParams(l=1.7e308), "derived quantities"),   # l**2: OverflowError
    (lambda: RigidParams(l=5e-324), "derived quantities"),    # l**2 = 0: ZeroDivisionError
    (lambda: rimless.models.get("compass").params_type(b=1e200, m=1e200),
     "derived quantities"),
])
def test_params_refused_with_their_fields(make, msg):
    with pytest.raises(ParameterError, match="received") as exc:
        make()
    assert msg in str(exc.value) and len(str(exc.value)) < 400


def test_legitimate_extremes_still_accepted():
    Params(contact="flight", mu=0.5)
    Params(contact="flight", mu=float("inf"))
    RigidParams(l=1e-3)
    RigidParams(l=1e100)


@pytest.mark.parametrize("call, msg", [
    (lambda m: find_orbit(Params(), [0.0, 1.0, 1.0]), "stepmap: expected a StepMap"),
    (lambda m: find_orbit(m, [0.1], 10 ** 7), "period: expected an integer in [1, 10000]"),
    (lambda m: find_orbit(m, [0.1], tol=b"0.01"), "tol: expected"),
    (lambda m: find_orbit(m, [0.1], multipliers="no"), "multipliers: expected True or False"),
    (lambda m: m.iterate([0.1], 10 ** 9), "n: expected an integer in [1, 10000]"),
    (lambda m: m.iterate([0.1, 0.2], 1), "s: expected 1 section coordinates"),
    (lambda m: m.evaluate(np.zeros((2, 1)), 10 ** 5), "n: expected an integer in [1, 10000]"),
    (lambda m: continue_orbit(m, "slope", 0.18, 0.2, ds=float("nan")), "ds: expected"),
    (lambda m: continue_orbit(m, "slope", 0.18, 0.2, ds_min=0.1, ds_max=0.01), "ds_min"),
    (lambda m: continue_orbit(m, "slope", 0.18, 0.2, progress="yes"), "progress: expected"),
    (lambda m: continue_orbit(m, "slope", 0.18, 0.2, tol=b"0.01"), "tol: expected"),
    (lambda m: continue_orbit(m, "slope", 0.18, 0.2, max_points=2 ** 63), "max_points"),
    (lambda m: continue_orbit(m, "slope", 0.18, 10 ** 400), "stop: expected"),
    (lambda m: continue_orbit(m, "slope", 0.18, 0.2, depth=-1), "depth: expected"),
    (lambda m: rimless.continue_bifurcation(m, "fold", "slope", "l", (0.1,)), "bounds2"),
    (lambda m: rimless.continue_bifurcation(m, "fold", "slope", "l", (0.1, 0.3), ds=-1),
     "ds: expected"),
    (lambda m: rimless.design_gait(m, "speed", 1.0, "slope", 0.1, 0.2, tol="x"), "tol"),
    (lambda m: rimless.design_gait(Params(), "speed", 1.0, "slope", 0.1, 0.2), "stepmap"),
    (lambda m: rimless.lyapunov_exponent(m, [0.1], n=10 ** 9), "n: expected an integer"),
    (lambda m: rimless.lyapunov_spectrum(m, [0.1], h=float("nan")), "h: expected"),
    (lambda m: rimless.floquet(m, [0.1], 10 ** 6), "period: expected"),
])
def test_analysis_entries_refuse_before_work(rigid_map, call, msg):
    t0 = time.process_time()
    with pytest.raises(ParameterError, match="received") as exc:
        call(rigid_map)
    assert msg in str(exc.value)
    # refused by the checks, not after a computation (a map step alone is ~0.1 ms)
    assert time.process_time() - t0 < 0.5


@pytest.mark.parametrize("kw, msg", [
    ({"n_last": 10 ** 6}, "n_last: expected an integer in [1, 10000]"),
    ({"n_last": 2 ** 63}, "n_last: expected"),          # "Maximum allowed dimension exceeded"
    ({"backend": "dask", "scheduler": ""}, "scheduler: expected an address"),  # ValueError
    ({"chunk_points": 10 ** 12}, "chunk_points: expected"),
    ({"t_end": 10 ** 400}, "t_end: expected"),
    ({"progress": "yes"}, "progress: expected True or False"),
    ({"scheduler": "tcp://127.0.0.1:1"}, "backend: expected 'dask'"),
])
def test_sweep_entry_refuses_before_work(tmp_path, kw, msg):
    with pytest.raises(ParameterError, match="received") as exc:
        rimless.run_sweep({"slope": [0.1, 0.2]}, base=RigidParams(),
                          store=str(tmp_path / "s.zarr"), **kw)
    assert msg in str(exc.value)
    assert not list(tmp_path.iterdir())  # nothing created


def test_basins_grid_value_beyond_float():
    with pytest.raises(ParameterError, match="received"):
        rimless.basins(RigidParams(), {"thdot": [10 ** 400, 1.0]})


@pytest.mark.parametrize("engine", ["fast", "scipy"])
def test_an_int_beyond_int64_is_kept_as_the_float_it_was_checked_as(engine):
    """``constraint_tol=2**64`` is a valid number (> 0, finite as a float); kept as the int,
    it reached the compiled engine as a Python object (a numba TypingError, found by the
    3,000-case fuzz of the scipy entry). Every option is kept as its validated value."""
    s = rimless.SolverOptions(constraint_tol=2 ** 64, max_steps=30)
    assert type(s.constraint_tol) is float and s.constraint_tol == 2.0 ** 64
    per = rimless.PeriodOptions(tol=2 ** 64, transient=0.5)
    assert type(per.tol) is float and type(per.transient) is float
    spec = rimless.get_model("compass")
    r = rimless.simulate(spec.params_type(), 0.5, model=spec, engine=engine, solver=s,
                         period=per)
    assert r.status.value == "ok", r.reason
