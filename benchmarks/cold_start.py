"""The cold start: a first command on a fresh machine, with an empty engine cache.

Each command runs in a fresh process with ``RIMLESS_CACHE_DIR`` an empty temporary folder,
then once more with that folder warm. Printed per command: its CPU time (user + system, the
child's own ``resource.getrusage(RUSAGE_CHILDREN)``) and wall time, cold and warm, and each
engine entry's compile (CPU s, from ``compile-seconds.json``, which the engine writes in the
cache as it compiles). The compiles are single-threaded, so their CPU time does not depend on
how many cores are free; the wall time does.

The first simulate is measured twice: as a user types it (``engine="auto"``: the scipy
engine on the interpreted kernels while the fast engine is not compiled, nothing compiles)
and with ``--engine fast`` (what the first simulate cost before ``auto``: the fast engine's
run loop compiled).

    python benchmarks/cold_start.py                       # the issue's first simulate
    python benchmarks/cold_start.py --warmup compliant rigid simplest compass
    python benchmarks/cold_start.py --json out.json
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

FIRST = ["simulate", "--slope", "0.18", "--t-end", "5"]


def _run(args: list[str], cache: str) -> dict:
    env = dict(os.environ, RIMLESS_CACHE_DIR=cache)
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    done = subprocess.run([sys.executable, "-m", "rimless", *args], env=env,
                          capture_output=True, text=True)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if done.returncode != 0:
        raise SystemExit(f"rimless {' '.join(args)} failed: {done.stderr.strip()}")
    return {"cpu_s": round(cpu, 2), "wall_s": round(wall, 2),
            "announced": [ln for ln in done.stderr.splitlines()
                          if ln.startswith(("compiling", "rimless: the fast engine"))]}


def measure(args: list[str]) -> dict:
    """``rimless *args`` cold (an empty cache), then warm (the same cache)."""
    with tempfile.TemporaryDirectory(prefix="rimless-cold-") as d:
        cache = str(Path(d) / "cache")
        cold = _run(args, cache)
        try:
            entries = json.loads((Path(cache) / "compile-seconds.json").read_text())
        except OSError:
            entries = {}
        warm = _run(args, cache)
    return {"command": "rimless " + " ".join(args), "cold": cold, "warm": warm,
            "compile_cpu_s": entries}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--warmup", nargs="*", default=None, metavar="MODEL",
                    help="also `rimless warmup --model M` cold, for each model given")
    ap.add_argument("--json", default=None, help="write the figures here")
    a = ap.parse_args()
    out = [measure(FIRST), measure(FIRST + ["--engine", "fast"])]
    for m in a.warmup or ():
        out.append(measure(["warmup", "--model", m]))
    for r in out:
        c, w = r["cold"], r["warm"]
        print(f"{r['command']}: cold {c['cpu_s']:.1f} s CPU / {c['wall_s']:.1f} s wall, "
              f"warm {w['cpu_s']:.1f} s CPU / {w['wall_s']:.1f} s wall")
        for k, v in sorted(r["compile_cpu_s"].items()):
            print(f"  compile {k:<40s} {v:6.1f} s CPU")
        for line in c["announced"]:
            print(f"  announced: {line}")
    if a.json:
        Path(a.json).write_text(json.dumps(out, indent=1))


if __name__ == "__main__":
    main()
