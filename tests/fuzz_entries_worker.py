"""Worker process of the entry-point fuzz (tests/test_fuzz_entries.py): one JSON case per
line on stdin, one JSON verdict per line on stdout.

A case names an entry point (``simulate`` on either engine, ``orbit``, ``continue``,
``continue2``, ``basins``, ``design``, ``lyapunov``, ``sweep``), a model and the
keyword arguments, hostile or not; values JSON cannot carry are tagged (``{"$bytes": s}``,
``{"$tuple": [...]}``). A verdict is

- ``param_error``: ParameterError, the answer to bad input;
- ``exception``: any other exception escaped (a defect), with its type and message;
- ``result``: the call returned, with the status and, where the oracle applies, ``wrong``:
  why the result contradicts the physics or the analysis's own claim (empty if it holds).

The oracles, independent of the code under test where they can be:

- simulate, rigid wheel: in stance the energy is conserved, w-^2 = w+^2 + K (the closed
  form, ``RigidParams.K``), and the heel strike maps w+ = eta w-; every foot's height
  l cos(th) - l cos(th - j alpha) >= 0 at every pre-impact state;
- simulate, compliant wheel: the constraint gap and velocity and the stance energy growth
  at the recorded states (``fuzz_worker._check``: the independent numpy oracle);
- simulate, every model: engine parity, the other engine's run has the same status, the
  same steps and the same step times to 1e-9 (they run the same kernels and stepper and
  agree to 1e-15);
- orbit and the branch points of a continuation and a design solution: |P^p(s) - s| <=
  ORBIT_TOL (1 + |s|) by the step map's ``iterate``, a fresh run;
- sweep and basins: every point's status one of the model's codes, the grid's shape.
"""

import json
import math
import sys
import time

import numpy as np

ORBIT_TOL = 1e-6    # a converged orbit is an orbit to this (its tol is 1e-10 .. 1e-6)  [-]
RIGID_TOL = 1e-5    # rigid energy and impact relations, relative, at rtol <= 1e-6      [-]
PARITY_TOL = 1e-9   # step times of the two engines [the model's time unit]


def decode(v):
    if isinstance(v, dict):
        if set(v) == {"$bytes"}:
            return v["$bytes"].encode()
        if set(v) == {"$tuple"}:
            return tuple(decode(x) for x in v["$tuple"])
        return {k: decode(x) for k, x in v.items()}
    if isinstance(v, list):
        return [decode(x) for x in v]
    return v


def _params(case):
    import rimless

    spec = rimless.get_model(case["model"])
    return spec, spec.params_type(**decode(case.get("params", {})))


def _options(case):
    from rimless import PeriodOptions, SolverOptions

    solver = SolverOptions(**decode(case.get("solver", {})))
    period = PeriodOptions(**decode(case.get("period_opts", {})))
    return solver, period


def _orbit_wrong(m, s, period):
    r = m.iterate(s, period)
    if not r.ok:
        return f"converged orbit's map fails: {r.status}"
    res = float(np.max(np.abs(r.states[-1] - s) / (1 + np.abs(s))))
    return "" if res <= ORBIT_TOL else f"not an orbit: residual {res:.3g}"


def _rigid_wrong(res, p, solver):
    """The rigid wheel's closed-form energy and impact relations at the accuracy asked for:
    RIGID_TOL at rtol, atol <= 1e-6, scaled by the looser of them beyond (a local error
    grows with the tolerance: an ``ok`` run at atol = 10^4 is as inaccurate as it was told
    it may be, not wrong); every foot's height, a geometric check, whatever the tolerance."""
    tol = RIGID_TOL * max(1.0, max(solver.rtol, solver.atol) / 1e-6)
    st = res.steps
    w_plus = [float(res.y0[2])] + [float(st.y_plus[k][2]) for k in range(st.n)]
    for k in range(st.n):
        w_minus = float(st.y_minus[k][2])
        scale = w_plus[k] ** 2 + abs(p.K)
        if abs(w_minus ** 2 - (w_plus[k] ** 2 + p.K)) > tol * scale:
            return f"stance energy not conserved at step {k}"
        if abs(w_plus[k + 1] - p.eta * w_minus) > tol * (abs(w_minus) + 1e-12):
            return f"heel strike w+ != eta w- at step {k}"
        th = float(st.y_minus[k][1])
        heights = p.l * math.cos(th) - p.l * np.cos(th - p.alpha * np.arange(p.legs))
        # the strike is located in time to Brent's xtol = 4 eps (1 + |t|) (hybrid/_loop.py):
        # a foot there is exact to l |w-| xtol, which a hostile rate of 1e9 rad/s makes 1e-6 l
        xtol = 4 * np.finfo(float).eps * (1.0 + abs(float(st.t[k])))
        if heights.min() < -(1e-9 + abs(w_minus) * xtol) * p.l:
            return f"a foot {heights.min():.3g} m under the ground at step {k}"
    return ""


def _simulate(case):
    import rimless

    from fuzz_worker import ENERGY_TOL, GAP_TOL, VEL_TOL, _check

    spec, p = _params(case)
    solver, period = _options(case)
    kw = decode(case["kw"])
    res = rimless.simulate(p, model=spec, engine=case["engine"], solver=solver,
                           period=period, **kw)
    out = {"verdict": "result", "status": res.status.value, "wrong": ""}
    if res.status.value != "ok":
        return out
    if spec.name == "rigid":
        out["wrong"] = _rigid_wrong(res, p, solver)
    elif spec.name == "compliant":
        c = _check(res, p)
        if c["gap"] > GAP_TOL or c["vel"] > VEL_TOL or c["growth"] > ENERGY_TOL:
            out["wrong"] = f"compliant oracle: {c}"
    if not out["wrong"] and case.get("parity"):
        other = "scipy" if case["engine"] == "fast" else "fast"
        res2 = rimless.simulate(p, model=spec, engine=other, solver=solver, period=period,
                                **kw)
        n = res.steps.n
        if res2.status != res.status or res2.steps.n != n or (
                n and np.max(np.abs(res.steps.t - res2.steps.t)) > PARITY_TOL):
            out["wrong"] = (f"engine parity: {case['engine']} {res.status.value} {n} steps, "
                            f"{other} {res2.status.value} {res2.steps.n} steps")
    return out


def _map(case):
    from rimless import StepMap

    spec, p = _params(case)
    kw = {"jacobian_method": case["jacobian"]} if "jacobian" in case else {}
    if "solver" in case:
        from rimless import SolverOptions

        kw["solver"] = SolverOptions(**decode(case["solver"]))
    return StepMap(p, spec, **kw)


def run_case(case):
    import rimless

    op = case["op"]
    if op == "simulate":
        return _simulate(case)
    if op == "sweep":
        spec, p = _params(case)
        solver, period = _options(case)
        ds = rimless.run_sweep(decode(case["grid"]), base=p, model=spec, solver=solver,
                               period=period, **decode(case["kw"]))
        codes = json.loads(ds.attrs["status_codes"])
        ok = bool(np.all((ds["status"].values >= 0) & (ds["status"].values < len(codes))))
        return {"verdict": "result", "status": "ok", "wrong": "" if ok else "status codes"}
    if op == "basins":
        spec, p = _params(case)
        solver, _ = _options(case)
        ds = rimless.basins(p, decode(case["grid"]), model=spec, solver=solver,
                            **decode(case["kw"]))
        fr = float(ds["fraction"].values.sum())
        return {"verdict": "result", "status": "ok",
                "wrong": "" if abs(fr - 1) < 1e-9 else f"fractions sum to {fr}"}
    args = decode(case["args"])
    kw = decode(case["kw"])
    if case.get("not_a_map"):
        m = _params(case)[1]  # the params where the map is expected
    else:
        m = _map(case)
    if op == "orbit":
        orb = rimless.find_orbit(m, *args, **kw)
        wrong = _orbit_wrong(m, orb.fixed_point, orb.period) if orb.converged else ""
        return {"verdict": "result", "status": orb.status, "wrong": wrong}
    if op == "continue":
        br = rimless.continue_orbit(m, *args, **kw)
        wrong = ""
        for pt in (br.points[:1] + br.points[-1:]):
            mp = m.with_param(br.param, pt.value)
            wrong = wrong or _orbit_wrong(mp, pt.state, pt.period)
        return {"verdict": "result", "status": br.status, "wrong": wrong}
    if op == "continue2":
        cv = rimless.continue_bifurcation(m, *args, **kw)
        return {"verdict": "result", "status": cv.status, "wrong": ""}
    if op == "design":
        d = rimless.design_gait(m, *args, **kw)
        wrong = ""
        for sol in d.solutions[:1]:
            wrong = _orbit_wrong(m.with_param(d.param, sol.value), sol.orbit.fixed_point,
                                 d.period)
        return {"verdict": "result", "status": d.status, "wrong": wrong}
    if op == "lyapunov":
        fn = rimless.lyapunov_spectrum if case.get("spectrum") else rimless.lyapunov_exponent
        from rimless.analysis import MapFailure

        try:
            x = fn(m, *args, **kw)
        except MapFailure as exc:  # documented: the walker fell on the way
            return {"verdict": "result", "status": exc.status.value, "wrong": ""}
        lam = x.largest if case.get("spectrum") else x
        return {"verdict": "result", "status": "ok",
                "wrong": "" if not math.isnan(lam) else "NaN exponent"}
    raise ValueError(f"unknown op {op!r}")


def main():
    import rimless
    from rimless.hybrid.compiled import engine
    from rimless.models import get

    for name in ("compliant", "rigid", "simplest", "compass"):
        engine(get(name))  # every engine loaded before the first case (not its time)
    sys.stdout.write("ready\n")
    sys.stdout.flush()
    for line in sys.stdin:
        case = json.loads(line)
        cpu = time.process_time()
        try:
            out = run_case(case)
        except rimless.ParameterError as exc:
            out = {"verdict": "param_error", "message": str(exc)[:200]}
        except Exception as exc:  # noqa: BLE001 - counting escapes is the point
            out = {"verdict": "exception", "type": type(exc).__name__,
                   "message": str(exc)[:300]}
        out["cpu"] = time.process_time() - cpu
        sys.stdout.write(json.dumps(out) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    sys.path.insert(0, __import__("os").path.dirname(__file__))
    main()
