"""Worker process of the fuzz test (tests/test_fuzz.py): reads one JSON case per line on
stdin, runs it, writes one JSON verdict per line on stdout.

It uses only the public API and the model's own geometry functions, so the same worker
judges any version of rimless on PYTHONPATH (the fuzz is also run on older commits to
count what they got wrong). A verdict is one of

- ``param_error``: ParameterError (bad input refused: fine);
- ``exception``: any other exception escaped (a defect), with its type and message;
- ``result``: the call returned; for a simulation its status, and for an ``ok`` run the
  largest constraint error and energy growth found independently at the recorded states.
"""

import json
import math
import sys

import numpy as np

# The independent check of an ``ok`` run (the same bounds the simulator states, written
# out here again so that the check does not rely on the code it checks):
# The states checked are interpolated (the located impacts, the dense samples): their
# velocity is the quartic interpolant's, good to ~1e-6 of the speed at rtol 1e-6, so the
# velocity bound is 10 times the simulator's (which checks the integration steps' points).
GAP_TOL = 1e-5         # |gap| <= GAP_TOL * l (-gap, a run that flew)           [-]
VEL_TOL = 1e-4         # |J qd| <= VEL_TOL * (l |th1dot| + sqrt(g l))          [-]
ENERGY_TOL = 1e-4      # stance energy growth <= ENERGY_TOL * E_ref             [-]


def _check(res, params):
    """Largest relative constraint error and stance-energy growth of an ok run, at the
    recorded pre-impact states (where a step's drift has accumulated) and the samples."""
    from compliant_oracle import CompliantWheel

    from rimless.models.compliant import _generated as gen
    from rimless.models.compliant.kernels import radius

    model = CompliantWheel(params)
    p = params
    J = np.zeros((2, 4))
    v_ref0 = math.sqrt(p.g * p.l)

    # A run that left the ground (flight, touchdowns) or slid holds only part of the
    # constraint: the foot may rise (gap > 0, the normal rate free) or slip (the tangential
    # rate free), never sink. The steps' own flight and slip records say which; the samples
    # carry no mode, so the freed parts go unchecked over the whole run, the rest still is.
    def _any(name):
        v = getattr(res.steps, name, None)
        return v is not None and bool(np.any(np.asarray(v, dtype=float) > 0))

    flew = _any("flight_time") or _any("touchdowns")
    slid = _any("slip_distance")
    rows = [i for i, free in ((0, slid), (1, flew)) if not free]  # J rows: tangential, normal

    def constraint(y):
        th = y[2] - y[3] - math.pi / 2
        r, b = radius(th, p.r1, p.r2)
        gap = y[1] - p.l * math.cos(y[2]) - r * math.cos(y[3]) - r
        gen.contact_jacobian(y[:4], r, b, model.pvec, J)
        vel = float(np.abs(J[rows] @ y[4:]).max()) if rows else 0.0
        return (max(-gap, 0.0) if flew else abs(gap)) / p.l, vel / (p.l * abs(y[6]) + v_ref0)

    states = [res.steps.y_minus[k] for k in range(res.steps.n)]
    if res.trajectory is not None:
        states.extend(res.trajectory.y)
    gap = vel = 0.0
    with np.errstate(all="ignore"):
        for y in states:
            if np.all(np.isfinite(y)):
                a, b = constraint(y)
                gap, vel = max(gap, a), max(vel, b)
        growth = 0.0
        starts = [res.y0] + [res.steps.y_plus[k] for k in range(res.steps.n)]
        for k in range(res.steps.n):
            e0, e1 = sum(model.energy(starts[k])), sum(model.energy(res.steps.y_minus[k]))
            e_ref = model.energy(starts[k])[0] + (p.m + p.mf) * p.g * p.l
            growth = max(growth, (e1 - e0) / e_ref)
    return {"gap": gap, "vel": vel, "growth": growth}


def run_case(case):
    import rimless
    from rimless import CompliantStepMap, Params, PeriodOptions, SolverOptions

    params = Params(**case["params"])
    # an option this version of the code does not have is left out (older versions)
    known = SolverOptions.__dataclass_fields__
    solver = SolverOptions(**{k: v for k, v in case["solver"].items() if k in known})
    if case["op"] == "orbit":
        sm = CompliantStepMap(params, solver)
        orb = rimless.find_orbit(sm, case["guess"], case.get("period", 1),
                                 **case.get("orbit", {}))
        return {"verdict": "result", "status": orb.status}
    period = PeriodOptions(**case.get("period_opts", {}))
    res = rimless.simulate(params, case["t_end"], engine=case["op"], solver=solver,
                           period=period, initial_rate=case["initial_rate"],
                           dense=case.get("dense"))
    out = {"verdict": "result", "status": res.status.value, "n": int(res.steps.n)}
    if res.status.value == "ok":
        out.update(_check(res, params))
        out["c0"] = params.c == 0.0
    return out


def main():
    import rimless
    from rimless.hybrid.compiled import engine
    from rimless.models import get

    engine(get("compliant"))  # build the engine before the first case (not its time)
    sys.stdout.write("ready\n")
    sys.stdout.flush()
    for line in sys.stdin:
        case = json.loads(line)
        try:
            out = run_case(case)
        except rimless.ParameterError as exc:
            out = {"verdict": "param_error", "message": str(exc)}
        except Exception as exc:  # noqa: BLE001 - counting escapes is the point
            out = {"verdict": "exception", "type": type(exc).__name__,
                   "message": str(exc)[:300]}
        sys.stdout.write(json.dumps(out) + "\n")
        sys.stdout.flush()


if __name__ == "__main__":
    main()
