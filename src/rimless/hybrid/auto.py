"""``engine="auto"`` (``simulate``'s default): which engine a run takes.

The fast engine's first compilation costs a model 12-97 s of CPU (``_cache._MEASURED``),
once per machine; the scipy reference engine on the kernels run as plain Python
(``rimless.hybrid.interpreted``) compiles nothing and gives the same result (the parity
tests: the same status and steps, the step times to ~1e-9 s), at about 0.45 s of CPU per
second simulated for the compliant wheel (``_RATE``). ``auto`` is the rent-or-buy rule
(ski rental): the fast engine once it is compiled on this machine (its numba cache holds
the loop) or compiled in this process, or when the kernels cannot run as plain Python (a
model made at run time, numba-only code); before that, the scipy engine as long as the
scipy CPU that ``auto`` has spent on the model, this run's estimate included, stays within
the fast engine's compile estimate; then the fast engine, compiled. No sequence of runs so
costs more than about twice the cheaper of "compile first" and "never compile".

What ``auto`` spent and the measured scipy cost per simulated second are kept per model in
``auto-engine.json`` in the engine cache's root (written atomically; lost, they only reset
the rule). Name the engine (``"fast"`` or ``"scipy"``) for a run that must not depend on
what this machine has compiled.
"""

from __future__ import annotations

import sys
from pathlib import Path

from rimless.hybrid import _cache
from rimless.hybrid.spec import ModelSpec

__all__ = ["choose", "record"]

_STATE = "auto-engine.json"
# The scipy engine's CPU seconds per unit of simulated time on the interpreted kernels, until
# a model has measured its own (each auto run records its rate): each model's default
# parameters and start, ``run_reference(..., interpreted=True)`` over 5 (compliant) or 10
# time units, the process's CPU time, on the 2-core development machine at load 2-3 (the
# compiled kernels' entry points run the compliant wheel at about 0.12). Another model: the
# first guess.
_RATE = {"compliant": 0.45, "rigid": 0.095, "simplest": 0.027, "compass": 0.1}
_DEFAULT_RATE = 0.2
_told: set[str] = set()


def _path() -> Path:
    return _cache.cache_root() / _STATE


def _read() -> dict[str, float]:
    return {k: v for k, v in _cache.read_figures(_path()).items() if v >= 0}


def _write(state: dict[str, float]) -> None:
    try:
        _cache.write_figures(_path(), state)
    except OSError:
        pass  # the rule restarts from nothing spent: it only compiles later


def choose(spec: ModelSpec, method: str, t_total: float, compiles_anyway: bool = False) -> str:
    """``"fast"`` or ``"scipy"`` for a run of ``spec`` with the Runge-Kutta ``method`` over
    at most ``t_total`` (the model's time unit): the rule in the module docstring.
    ``compiles_anyway``: what follows the run compiles this engine regardless (the shooting
    that confirms a gait), so the run takes it. Says once per process and model, on stderr,
    when it takes the scipy engine."""
    from rimless.hybrid import compiled, interpreted

    if compiles_anyway or compiled.ready(spec, method) or interpreted.kernels(spec) is None:
        return "fast"  # compiled; or kernels that only compile (made at run time, numba-only)
    label = compiled.engine_name(spec, method)
    compile_s, _ = _cache.estimate(_cache.cache_root(), f"{label}.run")
    state = _read()
    rate = state.get(f"{spec.name}.rate", _RATE.get(spec.name, _DEFAULT_RATE))
    spent = state.get(f"{spec.name}.spent", 0.0)
    cost = rate * t_total
    if spent + cost > compile_s:
        return "fast"
    if spec.name not in _told:
        _told.add(spec.name)
        print(f"rimless: the fast engine {label} is not compiled on this machine yet: "
              f"running on the scipy engine (about {max(cost, 0.1):.1g} s of CPU here); the "
              f"fast one compiles (about {compile_s} s, once) when the scipy runs would cost "
              f"more, or now with `rimless warmup --model {spec.name}`; engine='fast' or "
              f"'scipy' to choose", file=sys.stderr, flush=True)
    return "scipy"


def record(spec: ModelSpec, cpu: float, t_simulated: float) -> None:
    """Count ``cpu`` seconds of an auto scipy run of ``spec`` that simulated
    ``t_simulated`` time units (the spent total and the measured rate)."""
    state = _read()
    state[f"{spec.name}.spent"] = state.get(f"{spec.name}.spent", 0.0) + max(cpu, 0.0)
    if t_simulated > 0:
        state[f"{spec.name}.rate"] = max(cpu, 0.0) / t_simulated
    _write(state)
