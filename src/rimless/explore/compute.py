"""What the page shows, computed without any user interface: one run analysed
(``analyse``) and the brute-force diagram as a cancellable background job (``DiagramJob``).

``analyse`` never raises: a parameter set the model refuses, a run that falls and an
analysis that fails are all results, with a status and a reason the page shows.
"""

from __future__ import annotations

import math
import threading
import time
import uuid
from collections import OrderedDict
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from rimless.hybrid.options import PeriodOptions
from rimless.hybrid.params import ParameterError

__all__ = ["Analysis", "analyse", "DiagramJob", "Jobs"]

FPS = 20           # frames per second of the walker's animation (played in real time)
SAMPLE = 0.005     # [the model's time unit] the time series' sampling
MAX_SAMPLES = 20_000  # at most this many samples of a time series are sent to the page


@dataclass
class Analysis:
    """One parameter set, analysed.

    ``status``/``reason``: the run's outcome (``bad_input`` for parameters the model
    refuses, ``error`` for an analysis that raised); ``klass``: the diagram's class
    (``period-p``, ``aperiodic``, ``not_converged``, ``too_short`` or the failure status);
    ``gait``: its description; ``multipliers``: the Floquet multipliers of the periodic
    orbit (empty without one) and ``orbit``: its p section points; ``orbit_note``: why
    there are none; ``feasible``/``feasibility``: the verdict (None/text where the model
    declares no checks); ``t``, ``y``: the time series (the state at ``t``); ``sections``:
    the post-impact sections, one row per step; ``frames``: the walker's drawing per
    animation frame (``{"t": time, "lines": {name: (n, 2)}}``) or None with
    ``frames_note``; ``timings``: seconds per stage.
    """

    params: dict[str, Any]
    status: str
    reason: str
    klass: str = ""
    gait: str = ""
    period: int | None = None
    multipliers: list[complex] = field(default_factory=list)
    orbit: np.ndarray | None = None
    orbit_note: str = ""
    feasible: bool | None = None
    feasibility: str = ""
    t: np.ndarray | None = None
    y: np.ndarray | None = None
    step_t: np.ndarray | None = None
    sections: np.ndarray | None = None
    frames: list[dict[str, Any]] | None = None
    frames_note: str = ""
    t_final: float = 0.0
    n_steps: int = 0
    timings: dict[str, float] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.status == "ok"

    def summary(self) -> dict[str, Any]:
        """The results as JSON-ready values (the export's)."""
        def num(v: float) -> float | None:
            return float(v) if math.isfinite(v) else None

        return {
            "status": self.status, "reason": self.reason, "class": self.klass,
            "gait": self.gait, "period": self.period,
            "multipliers": [[num(m.real), num(m.imag)] for m in self.multipliers],
            "multiplier_moduli": [num(abs(m)) for m in self.multipliers],
            "orbit": None if self.orbit is None else
            [[num(v) for v in row] for row in self.orbit],
            "orbit_note": self.orbit_note, "feasible": self.feasible,
            "feasibility": self.feasibility, "t_final": num(self.t_final),
            "steps": self.n_steps,
        }


def _failed(params: dict[str, Any], status: str, reason: str) -> Analysis:
    return Analysis(params=params, status=status, reason=reason, klass=status)


def _frames(spec: Any, params: Any, res: Any, seconds: float) -> list[dict[str, Any]]:
    """The drawing (``spec.geometry``) of the last ``seconds`` of the run, FPS frames per
    second, each frame the sample at or just before its time (after an impact, the
    post-impact state), ``walked`` the step lengths before it."""
    tr = res.trajectory
    t_last = float(tr.t[-1])
    start = max(float(tr.t[0]), t_last - seconds)
    times = start + np.arange(int(max(1, math.floor((t_last - start) * FPS)) + 1)) / FPS
    idx = np.searchsorted(tr.t, times, side="right") - 1
    idx = idx[idx >= 0]
    lengths = res.steps["step_length"] if "step_length" in res.steps else None
    walked = np.r_[0.0, np.cumsum(np.nan_to_num(np.asarray(lengths, float)))] \
        if lengths is not None else np.zeros(1)
    k = np.minimum(np.asarray(tr.step)[idx], walked.size - 1)
    out = []
    for i, j in zip(idx, k):
        drawing = spec.geometry(params, tr.y[i], float(walked[j]))
        out.append({"t": float(tr.t[i]),
                    "lines": {n: np.asarray(v, dtype=float).reshape(-1, 2)
                              for n, v in drawing.items()}})
    return out


def analyse(spec: Any, values: dict[str, Any], t_end: float, transient: float) -> Analysis:
    """Simulate ``spec`` at ``values`` (its params' fields) for ``t_end``, classify the
    gait (confirmed by shooting), find its periodic orbit and multipliers, and draw the
    last ``spec.animation`` of the run; never raises (the module docstring)."""
    from rimless.analysis import StepMap, classify, find_orbit, simulate

    tick = time.perf_counter()
    try:
        params = spec.params_type(**values)
    except (ParameterError, TypeError, ValueError) as exc:
        return _failed(values, "bad_input", " ".join(str(exc).split()))
    try:
        res = simulate(params, t_end, model=spec, dense=SAMPLE, engine="fast",
                       period=PeriodOptions(transient=transient,
                                            max_extension=spec.max_extension))
    except ParameterError as exc:
        return _failed(values, "bad_input", " ".join(str(exc).split()))
    except Exception as exc:  # noqa: BLE001 - any failure is shown with its reason
        return _failed(values, "error", f"the simulation raised {type(exc).__name__}: "
                                        f"{' '.join(str(exc).split())}")
    timings = {"simulate": time.perf_counter() - tick}
    status = str(res.status)
    kind = res.gait.kind if res.gait is not None else None
    out = Analysis(params=values, status=status, reason=res.reason,
                   klass=classify(status, res.period, kind), period=res.period,
                   gait=res.gait.describe(res.t_final) if res.gait is not None
                   else f"none (the run ended {status})",
                   t_final=float(res.t_final), n_steps=int(res.steps.n))
    tr = res.trajectory
    if tr is not None and tr.t.size:
        every = max(1, tr.t.size // MAX_SAMPLES)
        out.t, out.y = tr.t[::every], tr.y[::every]
    out.step_t = np.asarray(res.steps.t, dtype=float)
    out.sections = np.asarray(res.steps.section, dtype=float).reshape(res.steps.n, -1)
    if res.feasibility is not None:
        out.feasible = bool(res.feasibility.feasible)
        out.feasibility = res.feasibility.describe()
    elif spec.feasibility:
        out.feasibility = "no verdict (no completed step)"
    else:
        out.feasibility = f"the {spec.name} model declares no feasibility checks"
    # the periodic orbit of the gait (or of the period a not-converged tail tends to)
    p = res.period or (res.gait.candidate if res.gait is not None else None)
    tick = time.perf_counter()
    if status != "ok":
        out.orbit_note = f"no orbit: the run ended {status}"
    elif not p or out.sections.shape[0] == 0:
        out.orbit_note = f"no orbit: the gait is {out.klass.replace('_', ' ')}"
    else:
        try:
            orb = find_orbit(StepMap(params, spec), out.sections[-1], int(p))
            if orb.converged and orb.orbit is not None:
                out.orbit = np.asarray(orb.orbit, dtype=float)
                out.multipliers = [complex(m) for m in orb.multipliers]
            else:
                out.orbit_note = f"no orbit: shooting for period {p}: {orb.reason}"
        except Exception as exc:  # noqa: BLE001 - shown with its reason
            out.orbit_note = (f"no orbit: shooting for period {p} raised "
                              f"{type(exc).__name__}: {' '.join(str(exc).split())}")
    timings["orbit"] = time.perf_counter() - tick
    tick = time.perf_counter()
    if spec.geometry is None:
        out.frames_note = (f"the {spec.name} model declares no drawing (ModelSpec.geometry)")
    elif tr is None or tr.t.size == 0:
        out.frames_note = "nothing to draw: the run has no samples"
    else:
        try:
            out.frames = _frames(spec, params, res, float(spec.animation))
        except Exception as exc:  # noqa: BLE001 - shown with its reason
            out.frames_note = (f"the model's drawing raised {type(exc).__name__}: "
                               f"{' '.join(str(exc).split())}")
    timings["frames"] = time.perf_counter() - tick
    out.timings = timings
    return out


class Cache:
    """The last few analyses by their inputs (the export and a page reloaded reuse them)."""

    def __init__(self, size: int = 16):
        self.size, self.items = size, OrderedDict()  # type: ignore[var-annotated]
        self.lock = threading.Lock()

    def get(self, spec: Any, values: dict[str, Any], t_end: float,
            transient: float) -> Analysis:
        key = (repr(sorted(values.items())), float(t_end), float(transient))
        with self.lock:
            if key in self.items:
                self.items.move_to_end(key)
                return self.items[key]
        res = analyse(spec, values, t_end, transient)
        with self.lock:
            self.items[key] = res
            while len(self.items) > self.size:
                self.items.popitem(last=False)
        return res


class DiagramJob:
    """A brute-force diagram of ``param`` over ``values``, run in a background thread in
    chunks of ``chunk`` values (``rimless.analysis.bifurcation_diagram``, restart mode:
    every value from the model's start, as ``rimless bifurcation`` does), so that its
    progress shows and ``cancel()`` stops it after the chunk under way. ``points``: per
    value done, (value, class, the last ``n_last`` values of section coordinate
    ``coord``)."""

    def __init__(self, spec: Any, values: dict[str, Any], param: str, grid: list[float],
                 coord: str, t_end: float, transient: float, n_last: int = 16,
                 chunk: int = 4):
        self.id = uuid.uuid4().hex
        self.spec, self.values, self.param, self.grid = spec, dict(values), param, grid
        self.coord, self.t_end, self.transient = coord, t_end, transient
        self.n_last, self.chunk = n_last, chunk
        self.points: list[tuple[float, str, list[float]]] = []
        self.state = "running"   # running | done | cancelled | failed
        self.reason = ""
        self.started = time.perf_counter()
        self.elapsed = 0.0
        self._cancel = threading.Event()
        self._lock = threading.Lock()
        self.thread = threading.Thread(target=self._run, name=f"diagram-{self.id[:8]}",
                                       daemon=True)

    def start(self) -> DiagramJob:
        self.thread.start()
        return self

    def cancel(self) -> None:
        self._cancel.set()

    @property
    def done(self) -> int:
        return len(self.points)

    def snapshot(self) -> dict[str, Any]:
        """The job as the page polls it."""
        with self._lock:
            return {"id": self.id, "state": self.state, "reason": self.reason,
                    "param": self.param, "coord": self.coord, "done": len(self.points),
                    "total": len(self.grid), "elapsed": self.elapsed,
                    "points": list(self.points)}

    def _run(self) -> None:
        from rimless.analysis import bifurcation_diagram

        try:
            base = self.spec.params_type(**self.values)
            field = f"{self.coord}_plus"
            for i in range(0, len(self.grid), self.chunk):
                if self._cancel.is_set():
                    with self._lock:
                        self.state = "cancelled"
                        self.reason = f"cancelled after {len(self.points)} of " \
                                      f"{len(self.grid)} values"
                    return
                part = self.grid[i:i + self.chunk]
                res = bifurcation_diagram(
                    self.param, part, base=base, model=self.spec, t_end=self.t_end,
                    n_last=self.n_last, workers=1,
                    period=PeriodOptions(transient=self.transient,
                                         max_extension=self.spec.max_extension))
                last = res.fields_of([field])[:, :, 0]
                with self._lock:
                    for j, v in enumerate(part):
                        self.points.append((float(v), str(res.summary["class"].iloc[j]),
                                            [float(x) for x in last[j]]))
                    self.elapsed = time.perf_counter() - self.started
            with self._lock:
                self.state = "done"
                self.elapsed = time.perf_counter() - self.started
        except Exception as exc:  # noqa: BLE001 - shown in the page with its reason
            with self._lock:
                self.state = "failed"
                self.reason = f"{type(exc).__name__}: {' '.join(str(exc).split())}"


class Jobs:
    """The server's diagram jobs: one runs at a time (a new one cancels the one under
    way: the machine's cores are the run's), the finished ones kept for the page."""

    def __init__(self, keep: int = 8):
        self.keep, self.jobs = keep, OrderedDict()  # type: ignore[var-annotated]
        self.lock = threading.Lock()

    def start(self, job: DiagramJob) -> DiagramJob:
        with self.lock:
            for other in self.jobs.values():
                other.cancel()
            self.jobs[job.id] = job
            while len(self.jobs) > self.keep:
                self.jobs.popitem(last=False)
        return job.start()

    def get(self, job_id: str | None) -> DiagramJob | None:
        with self.lock:
            return self.jobs.get(job_id) if job_id else None

    def cancel_all(self, wait: float = 5.0) -> None:
        with self.lock:
            jobs = list(self.jobs.values())
        for j in jobs:
            j.cancel()
        for j in jobs:
            if j.thread.is_alive():
                j.thread.join(wait)
