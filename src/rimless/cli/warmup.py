"""``rimless warmup``: compile a model's fast engines ahead of their first use.

The first command that needs an engine compiles it (once per machine: the compiled code is
cached, keyed on its sources). ``warmup`` pays that once, up front, for the engines the
commands use: the walk and the batch loop (``simulate``, ``simulate_batch``, sweeps: RK45),
and the step map's run and batch loops and its exact Jacobians, for the analysis solver
(DOP853) and for the shooting that confirms a simulated gait (RK45).
Every engine holds all of a model's code, whatever the parameters given.
"""

from __future__ import annotations

import json
import time
from typing import Any

import click
import numpy as np

from rimless.cli._common import json_option
from rimless.cli._models import model_command, params_from


@model_command()
@click.option("--analysis/--no-analysis", default=True, show_default=True,
              help="also the step map's engines (orbit, continue, basins, the shooting "
                   "that confirms a simulated gait); --no-analysis: the walk's only")
@json_option
def warmup(**kw: Any) -> None:
    """Compile (or load) the fast engines of --model, with one line per engine compiled.

    A warm cache compiles nothing and prints only the summary. The time of each cold
    compile is kept for the next estimate (`compile-seconds.json` in the cache)."""
    import rimless
    from rimless.hybrid import _cache

    spec, params = params_from(kw)
    analysis = kw["analysis"]
    done: dict[str, float] = {}
    t0 = time.process_time()
    # the walk: a short simulation compiles the run loop (a tenth of the model's transient:
    # a few steps, for a section to start the step map from)
    res = rimless.simulate(params, 0.1 * float(spec.transient), model=spec, engine="fast",
                           period=rimless.PeriodOptions(confirm=False))
    done["simulate"] = time.process_time() - t0
    t1 = time.process_time()
    # the batch loop (simulate_batch, sweeps): compiled for two rows as for two thousand
    rimless.simulate_batch([params, params], 0.1 * float(spec.transient), model=spec,
                           period=rimless.PeriodOptions(confirm=False), workers=1)
    done["batch"] = time.process_time() - t1
    if analysis and res.steps.n:
        from rimless.analysis.stepmap import ANALYSIS_SOLVER, CONFIRM_SOLVER

        t1 = time.process_time()
        s = res.steps.section[-1]
        # the analyses' solver (DOP853), and the shooting's that confirms a simulated or
        # swept gait (RK45): each its run and batch loops and its tangent engine
        for solver in (ANALYSIS_SOLVER, CONFIRM_SOLVER):
            m = rimless.StepMap(params, model=spec, solver=solver)
            m.evaluate(s[None, :])  # one start: the run loop
            m.evaluate(np.stack([s, s]))  # several: the batch loop
            if m.exact(order=4):  # where the accurate Jacobian is asked for (Floquet
                # multipliers, continuations, Lyapunov exponents): the tangent engine
                m.jacobian(s, order=4)
        done["step map"] = time.process_time() - t1
    elif analysis:
        click.echo(f"the step map's engines not compiled: the walk {res.status.value} "
                   f"before its first step ({res.reason})", err=True)
    root = _cache.cache_root()
    if kw["as_json"]:
        click.echo(json.dumps({"model": spec.name, "cpu_seconds": done,
                               "cache": str(root)}))
        return
    parts = ", ".join(f"{k} {v:.1f} s" for k, v in done.items())
    click.echo(f"{spec.name}: engines ready in {root} (CPU: {parts})")
