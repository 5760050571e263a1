"""Exact step-map Jacobians: the tangent model of any model, on the generic compiled engine.

``tangent_spec(spec)`` returns a ModelSpec whose kernels are generated from the template
``_tangent.py`` around the model's own kernels: the state is the model's x followed by K
variational columns Phi = dx/ds (K = the section's dimension), integrated with x on the
same Runge-Kutta steps, with the saltation matrix at every reset and RESTART map (the
template's docstring has the equations). ``engine(tangent_spec(spec))`` compiles it like
any model. ``variational_run(spec, params, y0, V, S)`` runs the tangent engine from x0 = y0 with
Phi0 = V (the step map, ``rimless.analysis.stepmap``, takes V = d state_from_section / d s
and reads D P^n off the last y_plus).

The generated kernels module is written into the engine cache's folder, named by a hash of
the template, this file, the model's kernels and its sources (so a change of any of them
makes a new tangent model, and the engine built on it a new cache entry), and imported
under a top-level name (``_rimless_tangent_<model>_<key>``) by which the engine imports it.
"""

from __future__ import annotations

import dataclasses
import shutil
import sys
import tempfile
import threading
from pathlib import Path
from typing import Any

import numpy as np

from rimless.hybrid import _cache
from rimless.hybrid.params import ParameterError
from rimless.hybrid.spec import ModelSpec

__all__ = ["TANGENT_TEMPLATE", "FLOW_DERIVATIVES", "tangent_spec", "variational_run"]

_HERE = Path(__file__).resolve().parent
TANGENT_TEMPLATE = _HERE / "_tangent.py"
# how the variational flow A(x) Phi is formed: the model's analytic flow_jacobian, or a
# central difference of its compiled flow along each column. The stencils (the flow's, the
# events' and the maps') are second order (_tangent.py's _C, _W): measured by
# benchmarks/bench_jacobian.py, the fourth order cost 1.4x the time and agreed no better
# with converged differences of the map (8e-10 in the multipliers either way)
FLOW_DERIVATIVES = ("analytic", "differences")
_built: dict[tuple[int, str], tuple[ModelSpec, ModelSpec]] = {}
_LOCK = threading.Lock()


def _work_copy(spec: ModelSpec) -> str:
    """``work_copy(src, dst)`` for the model's work arrays (their number and ranks read off
    ``make_work``'s Python function: a tuple of float arrays, the contract)."""
    module = spec.kernel_module()
    make = getattr(module.make_work, "py_func", module.make_work)
    work = make()
    items = work if isinstance(work, tuple) else (work,)
    lines = []
    for j, a in enumerate(items):
        a = np.asarray(a)
        if a.ndim not in (1, 2, 3):
            raise ParameterError(f"{spec.name}: make_work: expected arrays of rank 1 to 3, "
                                 f"received rank {a.ndim} at position {j}")
        ref = f"[{j}]" if isinstance(work, tuple) else ""
        lines.append(f"    _copy{a.ndim}(src{ref}, dst{ref})")
    return "@kernel\ndef work_copy(src, dst):\n" + ("\n".join(lines) or "    pass") + "\n"


def _generated(spec: ModelSpec, analytic: bool) -> str:
    """The generated part of the tangent module after its first comment line (all of what
    it depends on besides the sources: the kernels' name, K, ANALYTIC, work_copy)."""
    return (f"import numpy as np\n\nimport {spec.kernels} as B\n"
            f"from rimless.hybrid.jit import kernel\n\n"
            f"K = {len(spec.section)}\nANALYTIC = {analytic}\n"
            f"NEEDS_FLOW = np.array({list(spec.event_table('needs_flow'))!r}, "
            f"dtype=np.bool_)\n\n"
            + _work_copy(spec) + "\n\n")


def tangent_spec(spec: ModelSpec, flow_derivative: str | None = None) -> ModelSpec:
    """The tangent model of ``spec`` (memoized). ``flow_derivative``: "analytic" (the
    model's ``flow_jacobian``; refused when it has none) or "differences"; None: analytic
    when the model declares it.

    A model whose kernels are not importable from a file (``__main__``, a module made at
    run time) gets a tangent module that is not cached either: named per process and spec,
    imported from a temporary file that is removed at once, so that its engine is compiled
    afresh in every process (as the model's own engine is)."""
    from rimless.hybrid.compiled import _import, _kernels_file, _write, engine_sources

    module = spec.kernel_module()
    has = hasattr(module, "flow_jacobian")
    if flow_derivative is None:
        flow_derivative = "analytic" if has else "differences"
    if flow_derivative not in FLOW_DERIVATIVES:
        raise ParameterError(f"flow_derivative: expected one of {', '.join(FLOW_DERIVATIVES)}"
                             f", received {flow_derivative!r}")
    if flow_derivative == "analytic" and not has:
        raise ParameterError(f"flow_derivative: expected 'differences' for the {spec.name} "
                             f"model (it declares no flow_jacobian), received 'analytic'")
    memo = (id(spec), flow_derivative)
    got = _built.get(memo)
    if got is not None and got[0] is spec:
        return got[1]
    with _LOCK:
        got = _built.get(memo)
        if got is not None and got[0] is spec:
            return got[1]
        kfile = _kernels_file(spec)
        analytic = flow_derivative == "analytic"
        body = _generated(spec, analytic)
        tag = "a" if analytic else "d"
        if kfile is not None:
            sources = engine_sources(spec, kfile) + (TANGENT_TEMPLATE, Path(__file__).resolve())
            key = _cache.source_key(sources, body)
            name = f"_rimless_tangent_{spec.name}_{tag}_{key}"
            d = _cache.cache_dir(key)
        else:
            key, name, d = "uncached", f"_rimless_tangent_{spec.name}_{tag}_{id(spec):x}", None
        text = (f"# GENERATED by rimless.hybrid.tangent: the tangent model of {spec.name!r} "
                f"(key {key}),\n# the header, then rimless/hybrid/_tangent.py. Do not edit.\n"
                + body + TANGENT_TEMPLATE.read_text())
        if name not in sys.modules:
            if d is not None:
                path = d / f"tangent_{spec.name}.py"
                _write(path, text)
                _import(path, name)
            else:
                folder = Path(tempfile.mkdtemp(prefix="rimless-tangent-"))
                try:
                    path = folder / f"tangent_{spec.name}.py"
                    path.write_text(text)
                    _import(path, name)
                finally:
                    shutil.rmtree(folder, ignore_errors=True)  # compiled from code objects
        n = len(spec.state_names)
        names = spec.state_names + tuple(f"d{x}/d{c}" for c in spec.section_names
                                         for x in spec.state_names)
        tspec = dataclasses.replace(spec, name=f"{spec.name}_tangent_{flow_derivative}",
                                    kernels=name, state_names=names, sources=(),
                                    tangent_limit=None, parameters=(), accumulators=())
        assert len(tspec.state_names) == n * (1 + len(spec.section))
        _built[memo] = (spec, tspec)
        return tspec


def variational_run(spec: ModelSpec, params: Any, y0: np.ndarray, V: np.ndarray,
                    S: np.ndarray, flow_derivative: str | None = None, mode0: int = 0,
                    method: str = "RK45"):
    """(the tangent engine, its ``run``'s tuple) from x0 = y0 with Phi0 = V (N x K); the
    y_plus records of the tuple hold [x+, Phi+] (column k at N (1 + k))."""
    from rimless.hybrid.compiled import engine

    tspec = tangent_spec(spec, flow_derivative)
    eng = engine(tspec, method)  # the base run's method: its trajectory, bit for bit
    z0 = np.concatenate((np.asarray(y0, dtype=float), np.asarray(V, dtype=float).T.ravel()))
    return eng, eng.run(params.vector(), S, np.ascontiguousarray(z0), mode0)
