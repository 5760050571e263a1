"""``rimless paper``'s CPU time before and after the speed work, in one run (issue 27).

    nice -n 10 .venv/bin/python benchmarks/paper_cpu.py [--before 3896145] [--after HEAD]
        [--json paper_cpu.json]

Checks both commits out into temporary detached git worktrees (removed afterwards) and, in
each, runs ``rimless paper --quick`` once (it compiles every engine the full paper uses, so
the full run after it finds a warm engine cache; its CPU time is reported apart, compile
included where the cache was cold) and then the full ``rimless paper --out ...``, each in a
child process with ``PYTHONPATH`` at that worktree's ``src``. The children's CPU time (user
+ system, ``resource.getrusage(RUSAGE_CHILDREN)``, every thread) is taken per run; inside
the child this script's ``--child`` mode wraps the paper's stages (``run._stage``: the
process's CPU time, ``time.process_time``, at a stage's start and at its bar's close) and
counts the step maps the code evaluates (``StepMap.evaluate / iterate / linearize /
jacobian / jacobians / variational``, outermost calls only: the orbit's map steps, and the
trajectories integrated, rows x steps), per stage and, in the Lyapunov stage, apart for its
restart sweep (``run._restart_sweep``) and the scan after it. Nothing in the package is
changed: the wrappers are installed in the child before the CLI runs.

Both runs use the machine's cores (``NUMBA_NUM_THREADS`` unset) and the environment as
given: ``OMP_WAIT_POLICY`` is not set here, so the tree before the speed work spins as it
did and the tree after sets its passive policy itself.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve()
REPO = HERE.parent.parent


# ---- the child: one paper run, instrumented ---------------------------------------------
def child(out_dir: str, quick: bool, report: str) -> None:
    """Run ``rimless paper`` in this process with the stage clock and map counters."""
    import functools
    import threading

    from rimless.analysis import stepmap as sm
    from rimless.experiments.paper import run as pr

    stages: dict[str, dict] = {}
    current: list[str] = []  # the stage now running (the paper's stages do not nest)
    # the nesting depth per thread (the Lyapunov scan after the speed work runs its slopes
    # in threads: a shared depth counted only the calls made while no other thread was
    # inside one), and a lock on the sums
    local = threading.local()
    lock = threading.Lock()

    def counts() -> dict:
        return stages[current[-1]] if current else stages.setdefault(
            "(outside stages)", {"cpu_s": 0.0, "map_steps": 0, "trajectory_steps": 0})

    def counted(name: str, fn):
        @functools.wraps(fn)
        def wrapper(self, s, n=1, *a, **k):
            depth = getattr(local, "depth", 0)
            local.depth = depth + 1
            try:
                return fn(self, s, n, *a, **k)
            finally:
                local.depth = depth
                if depth == 0:  # a linearize that evaluates inside counts once
                    import numpy as np

                    rows = (len(np.atleast_2d(s)) if name in ("evaluate", "jacobians")
                            else 1)
                    with lock:
                        c = counts()
                        key = "sweep_" if c.get("_in_sweep") else ""
                        c[key + "map_steps"] = c.get(key + "map_steps", 0) + int(n)
                        c[key + "trajectory_steps"] = (c.get(key + "trajectory_steps", 0)
                                                       + rows * int(n))
        return wrapper

    for name in ("evaluate", "iterate", "linearize", "jacobian", "jacobians", "variational"):
        if name in vars(sm.StepMap):
            setattr(sm.StepMap, name, counted(name, vars(sm.StepMap)[name]))

    real_stage = pr._stage
    real_sweep = pr._restart_sweep

    class Bar:
        def __init__(self, name, progress):
            self._bar = real_stage(name, progress)
            self._name = name
            current.append(name)
            stages[name] = {"cpu_s": 0.0, "map_steps": 0, "trajectory_steps": 0}
            self._t0 = time.process_time()

        def __getattr__(self, a):
            return getattr(self._bar, a)

        def close(self):
            stages[self._name]["cpu_s"] = time.process_time() - self._t0
            stages[self._name].pop("_in_sweep", None)
            if current and current[-1] == self._name:
                current.pop()
            return self._bar.close()

    def sweep(*a, **k):
        c = counts()
        c["_in_sweep"] = True
        t0 = time.process_time()
        try:
            return real_sweep(*a, **k)
        finally:
            c["_in_sweep"] = False
            c["sweep_cpu_s"] = c.get("sweep_cpu_s", 0.0) + time.process_time() - t0

    pr._stage = Bar
    pr._restart_sweep = sweep
    from rimless.cli import main as cli_main

    t0 = time.process_time()
    argv = ["paper", "--out", out_dir] + (["--quick"] if quick else [])
    rc = 1
    try:
        rc = cli_main(argv)
    finally:
        for v in stages.values():
            v.pop("_in_sweep", None)
        with open(report, "w") as fh:
            json.dump({"process_cpu_s": time.process_time() - t0, "stages": stages,
                       "rc": rc}, fh, indent=1)
    sys.exit(rc)


# ---- the parent -------------------------------------------------------------------------
def _run(tree: Path, out: Path, quick: bool, log) -> dict:
    """One child run: its CPU time (RUSAGE_CHILDREN difference), wall time and report."""
    rep = out.with_suffix(".json")
    env = dict(os.environ, PYTHONPATH=str(tree / "src"))
    env.pop("NUMBA_NUM_THREADS", None)
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    w0 = time.perf_counter()
    p = subprocess.run([sys.executable, str(HERE), "--child", str(out), str(rep)]
                       + (["--quick"] if quick else []), env=env, cwd=str(tree),
                       stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
    wall = time.perf_counter() - w0
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)
    log.write(p.stdout)
    if p.returncode != 0:
        raise SystemExit(f"{tree}: rimless paper failed ({p.returncode}):\n{p.stdout[-3000:]}")
    data = json.loads(rep.read_text())
    data.update(children_cpu_s=cpu, wall_s=wall, load=os.getloadavg()[0])
    return data


def _key(stage: str) -> str:
    """A stage's name with its damping c_low left out: the tree after the speed work
    derives c_low from the continuation's period doubling (2.4272), the one before fixed
    it (2.5), so the same stage names two values."""
    import re

    return re.sub(r"c( =)? [0-9]+\.[0-9]+", "c_low", stage)


def _steps(st: dict) -> int:
    """A stage's map steps, inside its restart sweeps and after them."""
    return int(st.get("map_steps", 0) + st.get("sweep_map_steps", 0))


def _resolve(commit: str) -> str:
    return subprocess.run(["git", "-C", str(REPO), "rev-parse", commit], check=True,
                          capture_output=True, text=True).stdout.strip()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--before", default="3896145")
    ap.add_argument("--after", default="HEAD")
    ap.add_argument("--json", default=None, help="write every figure here")
    ap.add_argument("--trees", default="before,after", help="which of the two to run")
    ap.add_argument("--no-warm", action="store_true",
                    help="skip the --quick run that warms the engine cache")
    args = ap.parse_args()
    tmp = Path(tempfile.mkdtemp(prefix="paper_cpu_"))
    results: dict[str, dict] = {}
    trees = []
    try:
        with open(tmp / "log.txt", "w") as log:
            for label, commit in (("before", args.before), ("after", args.after)):
                if label not in args.trees.split(","):
                    continue
                sha = _resolve(commit)
                tree = tmp / label
                subprocess.run(["git", "-C", str(REPO), "worktree", "add", "--detach",
                                str(tree), sha], check=True, capture_output=True)
                trees.append(tree)
                print(f"{label}: {sha[:10]} in {tree}", flush=True)
                quick = None
                if not args.no_warm:
                    quick = _run(tree, tmp / f"{label}_quick", True, log)
                    print(f"  rimless paper --quick (warms the engine cache): "
                          f"{quick['children_cpu_s']:.1f} s CPU, {quick['wall_s']:.0f} s "
                          "wall", flush=True)
                full = _run(tree, tmp / f"{label}_full", False, log)
                print(f"  rimless paper: {full['children_cpu_s']:.1f} s CPU, "
                      f"{full['wall_s']:.0f} s wall, load {full['load']:.1f}", flush=True)
                results[label] = {"commit": sha, "quick": quick, "full": full}
    finally:
        for tree in trees:
            subprocess.run(["git", "-C", str(REPO), "worktree", "remove", "--force",
                            str(tree)], capture_output=True)
        shutil.rmtree(tmp, ignore_errors=True)
    if args.json:
        Path(args.json).write_text(json.dumps(results, indent=1))
    for label, r in results.items():
        for s, st in r["full"]["stages"].items():
            print(f"{label}: {s}: {st['cpu_s']:.1f} s CPU, {_steps(st)} map steps "
                  f"({st.get('sweep_map_steps', 0)} in its restart sweeps, "
                  f"{st.get('sweep_cpu_s', 0):.1f} s CPU)")
    if len(results) < 2:
        return
    b, a = results["before"]["full"], results["after"]["full"]
    b["stages"] = {_key(s): v for s, v in b["stages"].items()}
    a["stages"] = {_key(s): v for s, v in a["stages"].items()}
    common = [s for s in b["stages"] if s in a["stages"]]
    print("\n| stage | before CPU [s] | after CPU [s] | before/after | map steps before | "
          "after |")
    print("| --- | --- | --- | --- | --- | --- |")
    for s in common:
        sb, sa = b["stages"][s], a["stages"][s]
        r = sb["cpu_s"] / sa["cpu_s"] if sa["cpu_s"] > 0 else float("nan")
        print(f"| {s} | {sb['cpu_s']:.1f} | {sa['cpu_s']:.1f} | {r:.2f} | "
              f"{_steps(sb)} | {_steps(sa)} |")
    only = [s for s in a["stages"] if s not in b["stages"]]
    cb = sum(b["stages"][s]["cpu_s"] for s in common)
    ca = sum(a["stages"][s]["cpu_s"] for s in common)
    print(f"| the {len(common)} stages both have | {cb:.1f} | {ca:.1f} | {cb / ca:.2f} | | |")
    print(f"| stages only after ({len(only)}) | | "
          f"{sum(a['stages'][s]['cpu_s'] for s in only):.1f} | | | |")
    print(f"| whole run (children's CPU) | {b['children_cpu_s']:.1f} | "
          f"{a['children_cpu_s']:.1f} | {b['children_cpu_s'] / a['children_cpu_s']:.2f} "
          f"| | |")
    for s in common:
        if s.startswith("Lyapunov"):
            for label, d in (("before", b), ("after", a)):
                st = d["stages"][s]
                print(f"{label}: {s}: {st['cpu_s']:.1f} s CPU (its restart sweep "
                      f"{st.get('sweep_cpu_s', 0):.1f} s, "
                      f"{st.get('sweep_map_steps', 0)} map steps inside it); the scan "
                      f"{st['map_steps']} map steps, {st['trajectory_steps']} trajectory "
                      f"steps (rows x steps)")
    if only:
        print("stages only after: " + "; ".join(only))


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--child":
        child(sys.argv[2], "--quick" in sys.argv[4:], sys.argv[3])
    else:
        main()
