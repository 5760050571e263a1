"""``engine="auto"`` (``rimless.hybrid.auto``) and the interpreted kernels it runs before the
fast engine is compiled (``rimless.hybrid.interpreted``): issue 26's cold start.

- On an empty engine cache the first ``simulate`` compiles nothing and costs at most 10 s of
  CPU (the issue's bound; a fresh process, its CPU time counted, never its wall time).
- The interpreted kernels are the compiled ones run by Python: the reference engine gives
  the same steps on either, bit for bit (measured: equal on every model's default run, so
  the test asks equality, not a tolerance).
- The rent-or-buy rule: scipy while what it has spent plus this run's estimate stays within
  the compile estimate, the fast engine once compiled.
"""

from __future__ import annotations

import dataclasses
import json
import os
import resource
import subprocess
import sys
import types

import numpy as np
import pytest

import rimless
from rimless.hybrid import auto, compiled, interpreted
from rimless.hybrid.reference import run_reference


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def test_the_first_simulate_on_an_empty_cache_compiles_nothing_within_10_cpu_seconds(
        tmp_path):
    """The issue's case, ``rimless simulate --slope 0.18 --t-end 5``, in a fresh process with
    an empty ``RIMLESS_CACHE_DIR``: the scipy engine on the interpreted kernels (the notice
    says so), no compile notice, the run counted for the rule, within 10 s of CPU."""
    env = dict(os.environ, RIMLESS_CACHE_DIR=str(tmp_path / "cache"))
    t0 = _children_cpu()
    done = subprocess.run([sys.executable, "-m", "rimless", "simulate", "--slope", "0.18",
                           "--t-end", "5", "--json"], env=env, capture_output=True,
                          text=True, check=True, cwd=tmp_path)
    cpu = _children_cpu() - t0
    out = json.loads(done.stdout)
    assert out["status"] == "ok" and out["engine"] == "scipy", out
    assert "running on the scipy engine" in done.stderr, done.stderr
    assert "compiling" not in done.stderr, done.stderr
    state = json.loads((tmp_path / "cache" / "auto-engine.json").read_text())
    assert 0 < state["compliant.spent"] < cpu
    assert cpu < 10.0, f"{cpu:.1f} s CPU"


@pytest.mark.parametrize("name", ["compliant", "rigid", "simplest", "compass"])
def test_interpreted_kernels_give_the_compiled_steps_bit_for_bit(name):
    spec = rimless.get_model(name)
    p = spec.params_type()
    y0 = spec.initial_state(p, spec.initial_rate)
    t_end = {"compliant": 2.0, "rigid": 3.0, "simplest": 20.0, "compass": 3.0}[name]
    a = run_reference(spec, p, y0, t_end, interpreted=True)
    b = run_reference(spec, p, y0, t_end)
    assert a.status == b.status and a.steps.n == b.steps.n > 1
    for field in ("t", "y_minus", "y_plus"):
        np.testing.assert_array_equal(getattr(a.steps, field), getattr(b.steps, field))


@pytest.mark.parametrize("kw", [dict(contact="flight", mu=0.3), dict(contact="unilateral"),
                                dict(ankle="locked", impact_mass="post")])
def test_interpreted_contact_modes_give_the_compiled_steps_bit_for_bit(kw):
    """The compliant wheel's other code paths (flight and sliding with touchdowns, a foot
    that may let go, the locked ankle): the same steps and records on either kernels."""
    p = rimless.Params(**kw)
    spec = rimless.get_model("compliant")
    y0 = spec.initial_state(p, spec.initial_rate)
    a = run_reference(spec, p, y0, 1.0, interpreted=True)
    b = run_reference(spec, p, y0, 1.0)
    assert a.status == b.status and a.steps.n == b.steps.n >= 1  # unilateral: a lift-off
    if kw.get("contact") == "flight":
        assert np.max(a.steps.flight_time) > 0 and np.max(a.steps.slip_distance) > 0
    for field in ("t", "y_minus", "y_plus"):
        np.testing.assert_array_equal(getattr(a.steps, field), getattr(b.steps, field))
    for name in spec.record_names:
        np.testing.assert_array_equal(getattr(a.steps, name), getattr(b.steps, name))


def test_loading_the_interpreted_kernels_leaves_the_compiled_ones_in_place():
    import numba

    from rimless.models.compliant import _generated, kernels, trailing

    spec = rimless.get_model("compliant")
    plain = interpreted.kernels(spec)
    assert plain is not kernels and plain is interpreted.kernels(spec)  # memoized
    assert not isinstance(plain.flow, numba.core.registry.CPUDispatcher)
    assert isinstance(kernels.flow, numba.core.registry.CPUDispatcher)
    for m in (kernels, trailing, _generated):
        assert sys.modules[m.__name__] is m
        assert getattr(rimless.models.compliant, m.__name__.rsplit(".", 1)[1]) is m


def test_an_arithmetic_error_in_plain_python_is_retried_on_the_compiled_kernel(
        monkeypatch):
    """Plain Python raises where numba's numpy error model gives NaN: that call is made
    again on the compiled entry point, with an accumulating kernel's arrays as before."""
    acc = np.zeros(2)

    def note_point(mode, t, y, aux, p, work, acc, projected):
        acc[0] += 1.0  # a partial update, then the error
        raise ValueError("math domain error")

    calls = []

    def compiled_note(mode, t, y, aux, p, work, acc, projected):
        calls.append(acc.copy())
        acc[1] += 1.0

    spec = rimless.get_model("rigid")
    fake = types.SimpleNamespace(**{n: (lambda *a: None) for n in interpreted.ENTRY_POINTS})
    fake.note_point = note_point
    monkeypatch.setattr(compiled, "engine",
                        lambda s, method="RK45": types.SimpleNamespace(note_point=compiled_note))
    e = interpreted.Entry(spec, fake)
    e.note_point(0, 0.0, np.zeros(2), np.zeros(0), np.zeros(1), (np.zeros(1),), acc, False)
    np.testing.assert_array_equal(calls[0], [0.0, 0.0])  # restored before the retry
    np.testing.assert_array_equal(acc, [0.0, 1.0])


def test_the_rule_rents_scipy_until_it_would_cost_the_compile(monkeypatch, tmp_path):
    """On an empty cache: scipy while spent + rate * t stays within the compile estimate,
    then the fast engine; the record adds up what the scipy runs cost."""
    monkeypatch.setenv("RIMLESS_CACHE_DIR", str(tmp_path))
    # a new spec object: not the one this process may have compiled (compiled.ready's memo)
    spec = dataclasses.replace(rimless.get_model("rigid"))
    assert not compiled.ready(spec)
    compile_s = auto._cache.estimate(tmp_path, "rigid.run")[0]
    rate = auto._RATE["rigid"]
    assert auto.choose(spec, "RK45", 0.5 * compile_s / rate) == "scipy"
    # a run whose gait the shooting will confirm: the shooting compiles the engine anyway
    assert auto.choose(spec, "RK45", 0.5 * compile_s / rate, compiles_anyway=True) == "fast"
    assert auto.choose(spec, "RK45", 2.0 * compile_s / rate) == "fast"
    auto.record(spec, 0.75 * compile_s, 100.0)  # 3/4 of the compile spent, over 100 s
    measured = 0.75 * compile_s / 100.0
    assert auto.choose(spec, "RK45", 0.2 * compile_s / measured) == "scipy"
    assert auto.choose(spec, "RK45", 0.3 * compile_s / measured) == "fast"


def test_auto_takes_the_fast_engine_once_it_is_compiled():
    spec = rimless.get_model("rigid")
    rimless.simulate(spec.params_type(), 1.0, model=spec, engine="fast")
    assert compiled.ready(spec)
    res = rimless.simulate(spec.params_type(), 1.0, model=spec)
    assert res.engine == "fast"


def test_code_only_numba_runs_moves_every_later_call_to_the_compiled_kernels(monkeypatch):
    """A non-arithmetic error (a construct plain Python cannot run) retries the call
    compiled and sends every later call there too; kernels that fail to import as plain
    Python leave the model on the fast engine."""
    plain_calls, compiled_calls = [], []

    def flow(*a):
        plain_calls.append(1)
        raise TypeError("a numba-only construct")

    spec = rimless.get_model("rigid")
    fake = types.SimpleNamespace(**{n: (lambda *a: None) for n in interpreted.ENTRY_POINTS})
    fake.flow = flow
    monkeypatch.setattr(compiled, "engine", lambda s, method="RK45": types.SimpleNamespace(
        flow=lambda *a: compiled_calls.append(1)))
    e = interpreted.Entry(spec, fake)
    e.flow(0)
    e.flow(0)
    assert plain_calls == [1] and compiled_calls == [1, 1]
    monkeypatch.setattr(interpreted, "kernels", lambda s: None)
    monkeypatch.setattr(compiled, "ready", lambda s, m="RK45": False)
    assert auto.choose(spec, "RK45", 1.0) == "fast"
