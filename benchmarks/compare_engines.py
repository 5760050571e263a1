"""Old engine against new: the same 40 seeded parameter sets, every number compared.

    python benchmarks/compare_engines.py save FILE.npz [fast|scipy]     # on old main
    python benchmarks/compare_engines.py compare FILE.npz [fast|scipy]  # on the new code

(the engine defaults to fast; ``scipy`` compares the reference paths, whose arithmetic
changed: the new one calls the compiled kernels, the old one the numpy model).

The draw (seed 2026): slope in [0.05, 0.3], k in [300, 1500], c in [0, 8], rd in
[0.025, 0.045], legs in {6, 8, 10}; 10 s runs on the fast engine, dense output off, no
shooting confirmation (``simulate``'s public interface, which both versions share).
Stored per run: the status, the number of steps, every per-step record column and y_plus.
``compare`` prints the largest absolute difference per column (0 where bit-identical).
"""

from __future__ import annotations

import sys

import numpy as np

import rimless
from rimless.hybrid.options import PeriodOptions

N, SEED, T_END = 40, 2026, 10.0


def draw() -> list[dict]:
    rng = np.random.default_rng(SEED)
    return [dict(slope=float(rng.uniform(0.05, 0.3)), k=float(rng.uniform(300, 1500)),
                 c=float(rng.uniform(0, 8)), rd=float(rng.uniform(0.025, 0.045)),
                 legs=int(rng.choice([6, 8, 10]))) for _ in range(N)]


def run_all(engine: str = "fast") -> dict[str, np.ndarray]:
    out: dict[str, np.ndarray] = {}
    for i, kw in enumerate(draw()):
        res = rimless.simulate(rimless.Params(**kw), T_END, engine=engine,
                               period=PeriodOptions(confirm=False))
        out[f"{i}/status"] = np.array(res.status.value)
        out[f"{i}/n_steps"] = np.array(res.steps.n)
        for name, v in res.steps.items():
            out[f"{i}/{name}"] = np.asarray(v, dtype=float)
    return out


def compare(path: str, engine: str = "fast") -> int:
    old = dict(np.load(path))
    new = run_all(engine)
    worst: dict[str, float] = {}
    bad = []
    for key, v in old.items():
        i, col = key.split("/", 1)
        if key not in new:
            bad.append(f"{key}: missing in the new engine")
            continue
        w = new[key]
        if v.dtype.kind in "US" or col == "n_steps":
            if not np.array_equal(v, w):
                bad.append(f"{key}: {v} -> {w}")
            continue
        if v.shape != w.shape:
            bad.append(f"{key}: shape {v.shape} -> {w.shape}")
            continue
        same_nan = np.array_equal(np.isnan(v), np.isnan(w))
        if not same_nan:
            bad.append(f"{key}: NaN pattern differs")
        d = np.abs(v - w)
        d = float(np.nanmax(d)) if d.size and not np.all(np.isnan(d)) else 0.0
        worst[col] = max(worst.get(col, 0.0), d)
    for col in sorted(worst):
        print(f"{col:28s} {worst[col]:.3g}")
    statuses = sorted({str(old[k]) for k in old if k.endswith("/status")})
    print(f"{N} runs, statuses {statuses}; largest difference over all columns "
          f"{max(worst.values()):.3g}")
    for b in bad:
        print("MISMATCH", b)
    return 1 if bad else 0


if __name__ == "__main__":
    if len(sys.argv) not in (3, 4) or sys.argv[1] not in ("save", "compare") or (
            len(sys.argv) == 4 and sys.argv[3] not in ("fast", "scipy")):
        sys.exit(__doc__)
    which = sys.argv[3] if len(sys.argv) == 4 else "fast"
    if sys.argv[1] == "save":
        np.savez_compressed(sys.argv[2], **run_all(which))
    else:
        sys.exit(compare(sys.argv[2], which))
