"""How often a run near Table I ends ``constraint_error``: the kink complementarity's check
(issue 24, item 1).

    python benchmarks/kink_sample.py [N] [T_END]      # default 1000 sets, 5 s each

"Near Table I": each of slope, rd, k, c and r1 drawn uniformly within +-20 % of its Table I
value (slope 0.18, rd 0.045 m, k 500 N/m, c 5 N s/m, r1 0.05 m), the others at Table I
(8 legs, r2 0.001 m, the paper's contact and trailing foot); seed 2024. A draw with
rd >= r1 (the radius law needs r2 < rd < r1) is drawn again, and the number of such redraws
is printed. rd close to r1 puts the designed ankle angle th_d = (rd - r1)/b near the kink
at 0, where the ankle reaches the clamp of Eq. 4. Each set runs T_END seconds of simulated
time from the paper's start on the fast engine (simulate_batch, one worker), no shooting
confirmation. Prints the status counts and, per constraint_error, the set and its reason.
"""

from __future__ import annotations

import sys
import time
from collections import Counter

import numpy as np

import rimless
from rimless.hybrid.options import PeriodOptions

TABLE_I = dict(slope=0.18, rd=0.045, k=500.0, c=5.0, r1=0.05)
SPREAD, SEED = 0.20, 2024


def draw(n: int) -> tuple[list[rimless.Params], int]:
    rng = np.random.default_rng(SEED)
    out, redraws = [], 0
    while len(out) < n:
        kw = {k: float(v * rng.uniform(1.0 - SPREAD, 1.0 + SPREAD)) for k, v in TABLE_I.items()}
        if not kw["rd"] < kw["r1"]:
            redraws += 1
            continue
        out.append(rimless.Params(**kw))
    return out, redraws


def main(n: int = 1000, t_end: float = 5.0) -> None:
    pts, redraws = draw(n)
    t0 = time.process_time()
    res = rimless.simulate_batch(pts, t_end, period=PeriodOptions(confirm=False), workers=1)
    cpu = time.process_time() - t0
    status = [str(s) for s in res.to_pandas()["status"]]
    counts = Counter(status)
    print(f"{n} sets near Table I (+-{SPREAD:.0%}, seed {SEED}, {redraws} redraws with "
          f"rd >= r1), {t_end:g} s each, {cpu:.1f} s CPU")
    for s, c in counts.most_common():
        print(f"  {s:18s} {c}")
    df = res.to_pandas()
    for i, s in enumerate(status):
        if s == "constraint_error":
            p = pts[i]
            print(f"  constraint_error: slope={p.slope:.5f} rd={p.rd:.6f} k={p.k:.2f} "
                  f"c={p.c:.4f} r1={p.r1:.6f} t={df['t_final'].iloc[i]:.4f}")


if __name__ == "__main__":
    main(*(int(sys.argv[1]),) if len(sys.argv) > 1 else (),
         *(float(sys.argv[2]),) if len(sys.argv) > 2 else ())
