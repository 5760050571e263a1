"""Fuzz: hostile and degenerate input through ``simulate`` (both engines) and ``find_orbit``.

Cases are drawn by Hypothesis (derandomized: the same cases on every run) and each runs in
a worker subprocess (``fuzz_worker.py``) under a timeout; a worker that does not answer in
time is killed, the case counted as a hang, and a fresh worker takes the next case. The
verdicts must show 0 hangs, 0 uncaught exceptions (``ParameterError`` is the right answer
to bad input) and 0 ``ok`` runs whose constraint error or stance-energy growth, checked
independently by the worker at the recorded states, is above the stated tolerance.

Run as a script to count what any version of the code gets wrong:
``PYTHONPATH=SRC python tests/test_fuzz.py --cases 3000`` (prints the counts as JSON).
"""

from __future__ import annotations

import json
import os
import queue
import select
import shutil
import subprocess
import sys
import tempfile
import threading
import time
from collections import Counter
from pathlib import Path

import pytest
from hypothesis import HealthCheck, Phase, given, settings
from hypothesis import strategies as st

WORKER = Path(__file__).with_name("fuzz_worker.py")

# ---- the cases ---------------------------------------------------------------------------
_HUGE = [10 ** 400, 2 ** 63, 2 ** 63 - 1, -(10 ** 30), 10 ** 19]
_HOSTILE = st.sampled_from([float("nan"), float("inf"), -float("inf"), 0.0, -1.0, 5e-324,
                            1e-300, 1e300, -1e300, *_HUGE, "1", None, True, [1.0]])
_DEGENERATE = {  # accepted today (or at the edge), and hard for the integrator
    "m": [1e-300, 1e300, 1e-9, 1e9], "foot_mass": [0.0, 1e300, 1e-300, 100.0],
    "foot_inertia": [0.0, 1e300, 1e-300], "wheel_inertia": [1e300, 1e-300, 10.0],
    "c": [1e9, 1e12, 1e300, 0.0], "k": [1e300, 1e9, 0.0], "legs": [3, 4, 10 ** 6, 1000],
    "l": [1e-6 + 0.05, 1e6, 1e300], "g": [1e-300, 1e300, 1e-3], "slope": [1.5707, -1.5, 0.0],
    "rd": [0.049999999, 0.0010001], "baumgarte_rate": [1e300, 1e-300],
    "foot_position": [0.0, 1.0]}


def _physical():
    """Plausible parameters, biased towards kinks (rd near r1, soft springs, c = 0)."""
    return st.fixed_dictionaries({
        "slope": st.floats(0.02, 0.4), "rd": st.floats(0.02, 0.0499),
        "k": st.sampled_from([500.0, 100.0, 50.0, 2000.0]) | st.floats(10.0, 3000.0),
        "c": st.sampled_from([0.0, 5.0, 0.5]) | st.floats(0.0, 20.0),
    }, optional={
        "m": st.floats(0.5, 10.0), "legs": st.integers(4, 16),
        "foot_mass": st.floats(0.0, 1.0), "foot_inertia": st.floats(0.0, 1e-3),
        "wheel_inertia": st.floats(0.0, 0.01), "foot_position": st.floats(0.0, 1.0),
        "impact_mass": st.sampled_from(["pre", "post"]),
        "impact_velocity": st.sampled_from(["old", "rigid"]),
        "ankle": st.sampled_from(["compliant", "compliant", "locked"]),
        "contact": st.sampled_from(["bilateral", "unilateral"]),
        "kink_events": st.booleans(), "stabilisation": st.sampled_from(["none", "baumgarte"]),
    })


@st.composite
def cases(draw):
    params = draw(_physical())
    mode = draw(st.sampled_from(["physical"] * 5 + ["degenerate"] * 3 + ["hostile"] * 2))
    if mode == "degenerate":
        for name in draw(st.lists(st.sampled_from(sorted(_DEGENERATE)), min_size=1,
                                  max_size=2, unique=True)):
            params[name] = draw(st.sampled_from(_DEGENERATE[name]))
    elif mode == "hostile":
        name = draw(st.sampled_from(sorted(_DEGENERATE) + ["r1", "r2", "impact_mass",
                                                           "kink_events", "ankle"]))
        params[name] = draw(_HOSTILE)
    op = draw(st.sampled_from(["fast"] * 5 + ["scipy"] * 2 + ["orbit"] * 2))
    solver = {}
    if draw(st.integers(0, 4)) == 0:
        # the value is drawn before the name, as in ``solver[draw(name)] = draw(value)``
        value = draw(_HOSTILE | st.sampled_from([1e-3, 0.1, 1e-12, 1, 2 ** 63 - 1, 2 ** 64]))
        solver[draw(st.sampled_from(["rtol", "atol", "max_step", "max_step_time",
                                     "max_steps", "max_substeps"]))] = value
    if op == "scipy" and "max_substeps" not in solver:
        solver["max_substeps"] = 3000  # a stiff case stalls in ~2 s on the scipy engine
    case = {"op": op, "params": params, "solver": solver}
    if op == "orbit":
        case["guess"] = [draw(st.floats(-0.5, 0.0)), draw(st.floats(0.5, 8.0)),
                         draw(st.floats(0.5, 8.0))]
        if draw(st.integers(0, 3)) == 0:
            case["guess"][draw(st.integers(0, 2))] = draw(_HOSTILE)
        case["period"] = draw(st.sampled_from([1, 1, 2]))
        # the analysis solver (1e-10) unless fuzzed: keep the orbit cases cheap
        solver.setdefault("rtol", 1e-8)
        solver.setdefault("atol", 1e-8)
        case["orbit"] = {"max_iter": draw(st.sampled_from([2, 3]))}
        return case
    t_end = draw(st.floats(0.05, 0.6 if op == "scipy" else 2.0))
    if draw(st.integers(0, 9)) == 0:  # bad or degenerate; never a long legitimate run
        t_end = draw(st.sampled_from([float("nan"), float("inf"), 0.0, -1.0, 5e-324, 1e-300,
                                      10 ** 400, "1", None, True]))
    case["t_end"] = t_end
    case["initial_rate"] = draw(st.sampled_from([5.0] * 6 + [0.5, 12.0, 1e6, 1e300, -5.0]))
    if draw(st.booleans()):
        case["dense"] = 2e-3
    return case


def draw_cases(n: int) -> list[dict]:
    """n cases, the same ones on every call (derandomized Hypothesis)."""
    out: list[dict] = []

    @settings(max_examples=n, derandomize=True, database=None, phases=[Phase.generate],
              suppress_health_check=list(HealthCheck), deadline=None)
    @given(cases())
    def collect(case):
        out.append(case)

    collect()
    return out


# ---- the pool of workers -----------------------------------------------------------------
class _Worker:
    def __init__(self, env, script=WORKER, cwd=None):
        # cwd: a private folder, so that a case whose hostile output path is relative ("1")
        # writes there and not into the checkout
        self.proc = subprocess.Popen([sys.executable, str(Path(script).resolve())],
                                     stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                     stderr=subprocess.DEVNULL, text=True, env=env, cwd=cwd)
        self._read(60.0)  # "ready" (loading the kernel from its cache)

    def _cpu(self):
        """CPU seconds the worker has used (so that a loaded machine does not turn a slow
        case into a hang)."""
        with open(f"/proc/{self.proc.pid}/stat") as f:
            fields = f.read().rsplit(")", 1)[1].split()
        return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")

    def _read(self, timeout):
        """The next line, or None after ``timeout`` CPU seconds of the worker (or 20 times
        that of wall time, should it stop using CPU without answering)."""
        cpu0, wall0 = self._cpu(), time.monotonic()
        while True:
            r, _, _ = select.select([self.proc.stdout], [], [], 0.25)
            if r:
                line = self.proc.stdout.readline()
                return line if line else "crash"
            if self.proc.poll() is not None:
                return "crash"
            if self._cpu() - cpu0 > timeout or time.monotonic() - wall0 > 20 * timeout:
                return None

    def ask(self, case, timeout):
        if self.proc.poll() is not None:
            return "exited"  # after answering the previous case: that case ended it
        try:
            self.proc.stdin.write(json.dumps(case) + "\n")
            self.proc.stdin.flush()
        except BrokenPipeError:
            return "exited"
        return self._read(timeout)

    def kill(self):
        self.proc.kill()
        self.proc.wait()
        self.proc.stdin.close()
        self.proc.stdout.close()


def run_pool(case_list, timeout: float, workers: int = 2, env=None, progress=False,
             script=WORKER):
    """Run every case; returns [(case, verdict dict)] in the order of the cases
    (``script``: the worker, ``fuzz_worker.py`` or another speaking its protocol)."""
    env = dict(os.environ if env is None else env)
    todo: queue.Queue = queue.Queue()
    for i, c in enumerate(case_list):
        todo.put((i, c))
    results: list = [None] * len(case_list)

    cwd = tempfile.mkdtemp(prefix="rimless-fuzz-")

    def serve():
        w = _Worker(env, script, cwd)
        last = -1
        while True:
            try:
                i, c = todo.get_nowait()
            except queue.Empty:
                break
            t0 = time.monotonic()
            line = w.ask(c, timeout)
            if line == "exited":  # the previous case ended the worker after its answer
                prev = results[last]
                prev[1]["verdict"] = "crash"
                prev[1]["after_answer"] = True
                w.kill()
                w = _Worker(env, script, cwd)
                line = w.ask(c, timeout)
            last = i
            if line is None or line == "crash":
                verdict = {"verdict": "hang" if line is None else "crash"}
                w.kill()
                w = _Worker(env, script, cwd)
            else:
                verdict = json.loads(line)
            verdict["seconds"] = time.monotonic() - t0
            results[i] = (c, verdict)
            if progress and i % 100 == 0:
                print(f"case {i}: {verdict['verdict']}", file=sys.stderr, flush=True)
        if last >= 0 and w.proc.poll() is not None:  # the last case ended it after answering
            results[last][1].update(verdict="crash", after_answer=True)
        w.kill()

    threads = [threading.Thread(target=serve) for _ in range(workers)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    shutil.rmtree(cwd, ignore_errors=True)
    return results


def wrong_ok(verdict) -> bool:
    """An ok run whose independent check exceeds a stated tolerance (fuzz_worker)."""
    from fuzz_worker import ENERGY_TOL, GAP_TOL, VEL_TOL
    if verdict.get("verdict") != "result" or verdict.get("status") != "ok" or "gap" not in verdict:
        return False
    return (verdict["gap"] > GAP_TOL or verdict["vel"] > VEL_TOL
            or verdict["growth"] > ENERGY_TOL)


def tally(results) -> dict:
    count = Counter()
    for _, v in results:
        count[v["verdict"]] += 1
        count["wrong_ok"] += wrong_ok(v)
        if v["verdict"] == "result":
            count["status_" + str(v["status"])] += 1
    return dict(count)


def _assert_clean(results):
    bad = [(c, v) for c, v in results
           if v["verdict"] in ("hang", "crash", "exception") or wrong_ok(v)]
    assert not bad, f"{len(bad)} bad cases, first: {bad[:3]}"


def _warm_kernel():
    """Compile (or load) every kernel entry point the workers call, here and once, so that
    a worker only loads the cache: compiling (~60 CPU s) would count as a hang."""
    import rimless
    from rimless.models.compliant.model import initial_state

    rimless.simulate(rimless.Params(), 0.3)
    y0 = initial_state(rimless.Params())
    y0[2] += 0.8  # a bad start: the guard evaluated from Python
    rimless.simulate(rimless.Params(), 0.3, y0=y0)


def test_fuzz_200():
    """200 cases, 2 workers; a case that uses 20 CPU seconds is a hang (the slowest
    legitimate case, a stiff one stalling on the scipy engine, takes ~3 s)."""
    _warm_kernel()
    _assert_clean(run_pool(draw_cases(200), timeout=20.0))


@pytest.mark.slow
def test_fuzz_2000():
    _warm_kernel()
    _assert_clean(run_pool(draw_cases(2000), timeout=20.0))


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser()
    ap.add_argument("--cases", type=int, default=3000)
    ap.add_argument("--timeout", type=float, default=20.0, help="CPU seconds per case")
    ap.add_argument("--workers", type=int, default=1)
    ap.add_argument("--out", default=None, help="write every verdict here (JSON lines)")
    a = ap.parse_args()
    sys.path.insert(0, str(Path(__file__).parent))
    _warm_kernel()
    t0 = time.monotonic()
    res = run_pool(draw_cases(a.cases), a.timeout, a.workers, progress=True)
    summary = tally(res)
    summary["wall_seconds"] = round(time.monotonic() - t0, 1)
    if a.out:
        with open(a.out, "w") as f:
            for c, v in res:
                f.write(json.dumps({"case": c, "verdict": v}, default=repr) + "\n")
    print(json.dumps(summary, indent=1, sort_keys=True))
