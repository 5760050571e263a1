"""Fuzz of every public entry point (issue 25): ``simulate`` on both engines, ``find_orbit``,
``continue_orbit``, ``continue_bifurcation``, ``basins``, ``design_gait``, the Lyapunov
exponent and spectrum, and ``run_sweep``, on every model, with hostile and legitimate
arguments in every option.

Each case runs in a worker subprocess (``fuzz_entries_worker.py``, the pool of
``test_fuzz.py``) under a CPU timeout. The verdicts must show 0 hangs, 0 crashes, 0
uncaught exceptions (a ParameterError is the right answer to bad input) and 0 wrong
results: an ``ok`` simulation that contradicts the worker's physics oracle (the rigid
wheel's closed-form energy and impact relations and every foot's height, the compliant
wheel's independent constraint and energy check, engine parity) or a converged orbit,
branch point or design solution that is not an orbit when the map is run again.

Cases come from a seeded ``random.Random`` (the same ones on every run; Hypothesis costs
milliseconds a case, more than most cases here). Most are hostile, one bad value in one
argument, and are refused by validation in microseconds; about one in twenty is a
legitimate, cheap call (short runs, few points) on which the oracles bite. That keeps the
CPU bounded: the figures measured are in the slow test's docstring.

Run as a script for the counts: ``PYTHONPATH=SRC python tests/test_fuzz_entries.py
--cases 3000 [--entries orbit,continue]`` (per entry point; prints the tally as JSON).

Measured (2 workers, loaded 2-core machine, 3,000 cases per entry, the pool with 10^5 in
place of 10^4 + 1): orbit 0 hangs / 0 uncaught / 0 wrong (286 results, 1.2 CPU s in the
workers), continue 0/0/0 (426, 3.8 s), design 0/0/0 (466, 3.1 s), lyapunov 0/0/0 (336,
53.7 s: 10^5-step averages), continue2 1 timeout / 0 / 0 (168, 7.6 s; the timeout a
period-10^4 continuation, within the documented bounds: hence 10^4 + 1 now),
simulate_fast 1 timeout / 0 / 0 (672 results, 537 of them ok and checked by the oracles;
61 CPU s; the timeout a 10^5-step run of t_end 1e19, two hostile values, legitimate). The
first
draft of this fuzz found 15 uncaught exceptions in 900 cases (fixed: see the commits).

The slow tier runs fewer cases of the three entries whose accepted calls cost 0.2-0.5 CPU s
(``SLOW_CASES``); CI's ``.ci/fuzz`` runs 3,000 of every entry. Measured at 3,000 of those
three (2 workers, load 3-7 on 2 cores, 16.5 min wall): sweep 0 hangs / 0 uncaught / 0 wrong
(440 results, 164.5 CPU s in the workers), basins 0/0/0 (296, 138.6 s), simulate_scipy
0/0/0 (544, 113.8 s). Their first run at 3,000 found 1 uncaught TypingError (an int
constraint_tol beyond int64), 1 wrong (the rigid oracle's tolerance not scaled to atol
10^4) and 5 timeouts of legitimate 20-55 s budgets: fixed or bounded, see the commit.
"""

from __future__ import annotations

import copy
import json
import random
import sys
import time
from collections import Counter
from pathlib import Path

import pytest

HERE = Path(__file__).parent
WORKER = HERE / "fuzz_entries_worker.py"
ENTRIES = ("simulate_fast", "simulate_scipy", "orbit", "continue", "continue2", "basins",
           "design", "lyapunov", "sweep")
MODELS = ("compliant", "rigid", "simplest", "compass")

_NAN, _INF = float("nan"), float("inf")
HOSTILE = [_NAN, _INF, -_INF, 0, 0.0, -1, -1.0, 5e-324, 1e-300, 1e300, -1e300, 10 ** 400,
           -(10 ** 400), 2 ** 63, 2 ** 64, 10 ** 19, "1", "", None, True, False, [1.0],
           [], {"a": 1}, {"$bytes": "0.01"}, 1e9, 10 ** 9, 10 ** 4 + 1]
# (10^4 + 1: just past the period and step bounds; not 10^4, 10^5 or 10^7, a period or a
# Lyapunov average the CLI and the API allow: legitimate computations of 30 s to 1 h)

# legitimate parameter values per model (varied one or two at a time)
PHYSICAL = {
    "compliant": {"slope": (0.12, 0.25), "c": [0.0, 2.5, 5.0], "k": (300.0, 900.0),
                  "rd": (0.03, 0.048), "legs": [6, 8, 10], "contact": ["bilateral",
                  "unilateral", "flight"], "impact_mass": ["pre", "post"],
                  "impact_velocity": ["old", "rigid"], "kink_events": [True, False],
                  "stabilisation": ["none", "baumgarte"], "ankle": ["compliant", "locked"],
                  "foot_position": (0.3, 1.0)},
    "rigid": {"slope": (0.05, 0.3), "legs": [4, 6, 8, 12], "rg": (0.0, 0.1), "m": (1.0, 5.0),
              "l": (0.1, 1.0)},
    "simplest": {"gamma": (0.004, 0.016)},
    "compass": {"gamma": (0.02, 0.07), "a": (0.3, 0.6), "mH": (5.0, 15.0)},
}
T_END = {"compliant": (0.2, 0.8), "rigid": (0.5, 3.0), "simplest": (3.0, 15.0),
         "compass": (0.5, 2.0)}
SOLVER = {"rtol": [1e-6, 1e-8, 1e-10], "atol": [1e-6, 1e-8, 1e-10], "max_step": [1e-3, 5e-3],
          "max_steps": [1000, 100_000], "max_substeps": [20_000, 3000]}
PERIOD = {"transient": [0.0, 0.5, 20.0], "p_max": [1, 4, 8], "tol": [1e-6, 1e-4],
          "max_extension": [0.0, 1.0], "confirm": [None, False, True]}


def _pick(rng, spec):
    return rng.uniform(*spec) if isinstance(spec, tuple) else rng.choice(spec)


def _params(rng, model, n_max=2):
    fields = PHYSICAL[model]
    out = {}
    for name in rng.sample(sorted(fields), rng.randint(0, min(n_max, len(fields)))):
        out[name] = _pick(rng, fields[name])
    if model == "compliant":
        if out.get("contact") == "flight":
            out.update(ankle="compliant", mu=rng.choice([_INF, 0.6, 0.3]))
        if out.get("ankle") == "locked":
            out.pop("contact", None)
    return out


def _options(rng, table):
    return {k: _pick(rng, table[k]) for k in rng.sample(sorted(table), rng.randint(0, 2))}


def _solver(rng, steps=2000):
    """Fuzzed solver options over a step budget: ``steps`` integration steps bound every
    run (the default 10^5 is a legitimate 100 s of the scipy engine, or of a sweep whose
    t_end a hostile value made 1e300)."""
    return {"max_steps": steps, **_options(rng, SOLVER)}


def _capped(solver, steps):
    """``solver`` with its step budget at most ``steps``: a sweep or a basin map runs every
    point to it, and 10^5 compass steps a point is a legitimate 20 s and more (the timeout
    called it a hang: measured in the 3,000-case run)."""
    solver["max_steps"] = min(solver["max_steps"], steps)
    return solver


def _legit(rng, entry):
    """A legitimate, cheap call of ``entry``."""
    model = rng.choice(MODELS)
    case: dict = {"model": model, "params": _params(rng, model)}
    if entry.startswith("simulate"):
        scipy = entry == "simulate_scipy"
        case.update(op="simulate", engine=entry.split("_")[1],
                    solver=_solver(rng, 30 if scipy else 2000),
                    period_opts=_options(rng, PERIOD), parity=rng.random() < 0.25,
                    kw={"t_end": rng.uniform(*T_END[model])})
        if entry == "simulate_scipy":
            case["solver"].setdefault("max_substeps", 3000)
            # a fuzzed budget of 10^5 steps is a legitimate 30-100 s of the scipy engine,
            # and 10^3 compass steps at rtol 1e-8 55 s (measured: the timeout called them
            # hangs); the fast engine fuzzes that budget
            case["solver"]["max_steps"] = min(case["solver"]["max_steps"], 100)
            case["kw"]["t_end"] = min(case["kw"]["t_end"], T_END[model][0])
        if rng.random() < 0.3:
            case["kw"]["dense"] = rng.choice([2e-3, 0.05])
        return case
    # the analyses: the rigid wheel (one section coordinate, closed form) mostly, and the
    # simplest walker (two); guesses near their gaits, few points
    model = "rigid" if rng.random() < 0.8 else "simplest"
    case = {"model": model, "params": _params(rng, model, 1),
            "jacobian": rng.choice(["auto", "variational", "differences"])}
    guess = [rng.uniform(0.8, 2.5)] if model == "rigid" else [rng.uniform(0.15, 0.25),
                                                                rng.uniform(-0.25, -0.15)]
    param = "slope" if model == "rigid" else "gamma"
    v0 = case["params"].get(param, 0.18 if model == "rigid" else 0.009)
    if entry == "orbit":
        case.update(op="orbit", args=[guess, rng.choice([1, 1, 2])],
                    kw={"tol": rng.choice([1e-10, 1e-9, 1e-8]), "max_iter": rng.randint(1, 6),
                        "multipliers": rng.random() < 0.7})
    elif entry == "continue":
        stop = v0 * rng.choice([0.9, 1.1])
        case.update(op="continue", args=[param, v0, stop],
                    kw={"guess": guess, "max_points": rng.randint(2, 4),
                        "switch": rng.random() < 0.5, "depth": rng.randint(0, 1),
                        "ds": rng.choice([None, 0.02, 0.1]), "tol": rng.choice([1e-9, 1e-8]),
                        "until": rng.choice([None, "fold", "period-doubling"])})
    elif entry == "continue2":
        other = "legs" if model == "rigid" else param
        case.update(op="continue2",
                    args=[rng.choice(["fold", "period-doubling"]), param,
                          "rg" if model == "rigid" else other, {"$tuple": [0.0, 0.05]}],
                    kw={"search": {"$tuple": [v0, v0 * 1.05]}, "max_points": rng.randint(2, 3)})
        if model == "simplest":  # no second parameter: a ParameterError, also fine
            case["args"][2] = "gamma"
    elif entry == "design":
        case.update(op="design", args=[rng.choice(["speed", "step_period", "step_length"]),
                                       rng.uniform(0.2, 1.5), param, v0 * 0.8, v0 * 1.2],
                    kw={"max_points": rng.randint(2, 4), "guess": guess})
    elif entry == "lyapunov":
        spectrum = rng.random() < 0.5
        case.update(op="lyapunov", spectrum=spectrum, args=[guess],
                    kw={"n": rng.randint(2, 12), "transient": rng.randint(0, 3)})
    elif entry == "basins":
        model = "rigid"
        case = {"model": model, "params": _params(rng, model, 1), "op": "basins",
                "grid": {"thdot": sorted(rng.sample([0.5, 0.8, 1.0, 1.3, 1.6, 2.0, 3.0],
                                                    rng.randint(2, 3)))},
                "solver": _capped(_solver(rng, 300), 2000),
                "kw": {"t_end": rng.uniform(2.0, 5.0), "confirm": rng.random() < 0.5,
                       "n_last": rng.randint(4, 16), "chunk_points": rng.randint(1, 4),
                       "workers": rng.choice([None, 1])}}
    elif entry == "sweep":
        model = rng.choice(["rigid", "compass"])
        name = "slope" if model == "rigid" else "gamma"
        vals = [0.1, 0.2] if model == "rigid" else [0.03, 0.05]
        case = {"model": model, "params": {}, "op": "sweep", "grid": {name: vals},
                "solver": _capped(_solver(rng, 300), 2000),
                "period_opts": _options(rng, PERIOD),
                "kw": {"t_end": rng.uniform(*T_END[model]), "n_last": rng.randint(1, 8),
                       "chunk_points": rng.randint(1, 3), "workers": rng.choice([None, 1])}}
    return case


def _slots(case):
    """(container, key) of every argument a hostile value can replace."""
    out = [(case, "model")]
    for k in ("params", "solver", "period_opts", "kw", "grid"):
        if isinstance(case.get(k), dict):
            out += [(case[k], key) for key in case[k]]
            if k in ("params", "solver", "period_opts", "kw"):
                out.append((case[k], "$new"))  # a field left at its default, fuzzed
    if isinstance(case.get("args"), list):
        out += [(case["args"], i) for i in range(len(case["args"]))]
    if case.get("engine"):
        out.append((case, "engine"))
    return out


_DEFAULTS = {  # a field left at its default that a hostile value can replace
    "params": {"compliant": ["m", "l", "r1", "r2", "g", "wheel_inertia", "foot_mass",
                             "foot_inertia", "baumgarte_rate", "mu", "trailing"],
               "rigid": ["m", "l", "g", "legs", "rg"], "simplest": ["gamma"],
               "compass": ["a", "b", "m", "mH", "g", "gamma"]},
    "solver": sorted(SOLVER) + ["max_step_time", "constraint_tol", "energy_tol"],
    "period_opts": sorted(PERIOD) + ["min_steps"],
    "kw": {"simulate": ["t_end", "initial_rate", "dense", "y0"],
           "orbit": ["h", "tol", "max_iter", "multipliers"],
           "continue": ["ds_min", "ds_max", "h", "progress", "period", "guess"],
           "continue2": ["bounds", "period", "ds", "ds_min", "ds_max", "tol", "h",
                         "progress"],
           "design": ["tol", "period"], "lyapunov": ["n", "transient"],
           "basins": ["match_tol", "backend", "scheduler", "dask_workers", "progress",
                      "store"],
           "sweep": ["backend", "scheduler", "dask_workers", "progress", "store", "fixed",
                     "initial"]},
}


def _hostile(rng, case):
    """Replace one argument (or a field at its default) of ``case`` by a hostile value."""
    case = copy.deepcopy(case)
    case["parity"] = False  # the other engine on legitimate runs only (a hostile t_end
    # runs the whole step budget: 10 s on the scipy engine)
    if rng.random() < 0.04 and case["op"] not in ("simulate", "sweep", "basins"):
        case["not_a_map"] = True  # the params where the map is expected
        return case
    box, key = rng.choice(_slots(case))
    if key == "$new":
        name = next(k for k, v in case.items() if v is box)
        pool = _DEFAULTS[name]
        if isinstance(pool, dict):
            key_ = case["model"] if name == "params" else case["op"]
            pool = pool.get(key_, []) if isinstance(key_, str) else []
        if not pool:
            return case
        key = rng.choice(pool)
    value = rng.choice(HOSTILE)
    if isinstance(box, dict) and key in ("grid",) or (box is case.get("grid")):
        value = rng.choice([[value, 1.0], value, [1.0, 1.0], []])
    box[key] = value
    return case


# The share of legitimate cases per entry: fewer where one costs 0.1-0.3 CPU s (a sweep and
# a basin map make and read a store; the scipy engine steps in Python).
LEGIT_SHARE = {"simulate_fast": 0.05, "simulate_scipy": 0.01, "sweep": 0.01, "basins": 0.01}


def draw_cases(n_per_entry, seed: int = 25) -> list[dict]:
    """``n_per_entry`` cases of every entry (an int, or {entry: n})."""
    rng = random.Random(seed)
    out = []
    for entry in ENTRIES:
        n = n_per_entry if isinstance(n_per_entry, int) else n_per_entry.get(entry, 0)
        for _ in range(n):
            case = _legit(rng, entry)
            if rng.random() >= LEGIT_SHARE.get(entry, 0.04):
                case = _hostile(rng, case)
                if rng.random() < 0.1:
                    case = _hostile(rng, case)  # two bad values
            case["entry"] = entry
            out.append(case)
    return out


def wrong(verdict) -> bool:
    return verdict.get("verdict") == "result" and bool(verdict.get("wrong"))


def tally(results) -> dict:
    per: dict = {}
    for case, v in results:
        c = per.setdefault(case["entry"], Counter())
        c[v["verdict"]] += 1
        c["wrong"] += wrong(v)
        c["seconds"] += v.get("seconds", 0.0)
        c["cpu"] += v.get("cpu", 0.0)
    return {e: dict(c, seconds=round(c["seconds"], 1), cpu=round(c["cpu"], 1))
            for e, c in per.items()}


def _assert_clean(results):
    bad = [(c, v) for c, v in results
           if v["verdict"] in ("hang", "crash", "exception") or wrong(v)]
    assert not bad, f"{len(bad)} bad cases, first: {bad[:3]}"


def _run(n_per_entry, timeout=20.0, workers=2):
    sys.path.insert(0, str(HERE))
    from test_fuzz import _warm_kernel, run_pool

    _warm_kernel()
    import rimless

    for name in MODELS[1:]:  # the other engines compiled (or loaded) here, once
        spec = rimless.get_model(name)
        rimless.simulate(spec.params_type(), 1.0, model=spec)
    m = rimless.StepMap(rimless.RigidParams(), jacobian_method="variational")
    rimless.find_orbit(m, [1.0])  # the tangent engine too
    return run_pool(draw_cases(n_per_entry), timeout, workers, script=WORKER)


def test_fuzz_entries_fast():
    """40 cases per entry point (360 in all), 2 workers."""
    _assert_clean(_run(40))


def test_the_compliant_oracle_frees_only_what_the_run_records_as_free():
    """The oracle of an ``ok`` compliant run: a run that flew and slid (the case CI's
    3,000-case fuzz flagged: flight contact, mu 0.3, 30 steps) holds a one-sided gap and
    no velocity constraint, so it passes; the same run with one sample sunk 1e-3 l into the
    ground fails, and a stick-contact run with one sample lifted 1e-3 l fails too."""
    sys.path.insert(0, str(HERE))
    import numpy as np

    import rimless

    from fuzz_worker import GAP_TOL, _check

    def sampled(p):
        res = rimless.simulate(p, 2.0, solver=rimless.SolverOptions(max_steps=10),
                               dense=0.002)
        assert res.status.value == "ok"
        return res

    p = rimless.Params(ankle="compliant", contact="flight", mu=0.3)
    res = sampled(p)
    assert np.max(res.steps.flight_time) > 0 and np.max(res.steps.slip_distance) > 0
    assert _check(res, p)["gap"] <= GAP_TOL
    res.trajectory.y[50, 1] -= 1e-3 * p.l
    assert _check(res, p)["gap"] > 50 * GAP_TOL
    p = rimless.Params()
    res = sampled(p)
    assert _check(res, p)["gap"] <= GAP_TOL
    res.trajectory.y[50, 1] += 1e-3 * p.l
    assert _check(res, p)["gap"] > 50 * GAP_TOL


# The slow tier's cases: 1,000 per entry where a case costs microseconds to milliseconds,
# fewer where an accepted call costs 0.2-0.5 CPU s (a sweep or a basin map makes, checks and
# reads a Zarr store; the scipy engine steps in Python): a regression sample that keeps the
# README's test command within its 10 minutes (this test was its largest CPU cost: 21,000
# cases, about 400 CPU s). The full size, 3,000 of every entry (27,000), is CI's .ci/fuzz:
# ``python tests/test_fuzz_entries.py --cases 3000``.
SLOW_CASES = dict.fromkeys(ENTRIES, 1000) | {"simulate_scipy": 500, "sweep": 300,
                                            "basins": 300}


@pytest.mark.slow
def test_fuzz_entries_slow():
    """``SLOW_CASES`` (7,100 in all), 2 workers."""
    t0 = time.process_time()
    res = _run(SLOW_CASES)
    _assert_clean(res)
    assert time.process_time() - t0 < 60  # the parent's share (the workers' CPU counted
    # per case against the hang timeout)


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=3000, help="per entry point")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--out", default=None, help="write every verdict here (JSON lines)")
    ap.add_argument("--entries", default=",".join(ENTRIES), help="comma-separated")
    a = ap.parse_args()
    t0 = time.monotonic()
    res = _run({e: a.cases for e in a.entries.split(",")}, workers=a.workers)
    summary = tally(res)
    summary["wall_seconds"] = round(time.monotonic() - t0, 1)
    if a.out:
        with open(a.out, "w") as f:
            for c, v in res:
                f.write(json.dumps({"case": c, "verdict": v}, default=repr) + "\n")
    bad = [(c, v) for c, v in res if v["verdict"] in ("hang", "crash", "exception")
           or wrong(v)]
    summary["bad_examples"] = [{"case": c, "verdict": v} for c, v in bad[:5]]
    print(json.dumps(summary, indent=1, sort_keys=True, default=repr))
    sys.exit(1 if bad else 0)  # (CI's fuzz step: .ci/fuzz)
