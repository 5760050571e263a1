"""How many runs of the report's physical-wheel table end ``painleve`` (issue 24 item 4).

    python benchmarks/painleve_count.py [--workers N]

The section's grids (experiments/paper/physical.py at the full settings): the Fig. 5 points
(every r_d and k of the paper, slopes 0.05-0.35 every 0.01 rad) and the Fig. 6 line (r_d
0.045, k 800, every 0.005 rad), 30 s from the paper's start, for each friction coefficient
of the section (mu = 0.6, 1; mu = inf has no sliding, so no Painleve case). Printed: the
status counts per mu and the Painleve count over the section's whole table, which holds
these runs and as many again without slip and bilateral (4 contacts, 1,732 rows with the
snapped trailing foot). Before the lift-off resolution (3896145): 304 ``painleve``.
"""

from __future__ import annotations

import sys
import time
from collections import Counter

from rimless import simulate_batch
from rimless.experiments.paper.common import grid
from rimless.experiments.paper.physical import PhysicalConfig, variant_kw
from rimless.experiments.paper.run import PaperConfig
from rimless.models.compliant.params import Params


def main(workers: int) -> None:
    cfg, pcfg = PaperConfig(), PhysicalConfig()
    pts = ([dict(rd=rd, k=k, slope=float(s)) for rd in cfg.rds for k in cfg.ks
            for s in grid(cfg.slope_min, cfg.slope_max, pcfg.fig5_step)]
           + [dict(rd=cfg.fig6_rd, k=cfg.fig6_k, slope=float(s))
              for s in grid(cfg.slope_min, cfg.slope_max, pcfg.fig6_step)])
    total = Counter()
    for mu in (m for m in pcfg.mus if m < float("inf")):
        t0 = time.perf_counter()
        res = simulate_batch([Params(**kw, **variant_kw(mu)) for kw in pts], cfg.t_end,
                             n_last=cfg.n_last, workers=workers)
        c = Counter(res.summary.status)
        total += c
        print(f"mu {mu:g}: {len(pts)} runs, {dict(sorted(c.items()))} "
              f"({time.perf_counter() - t0:.0f} s)", flush=True)
    print(f"painleve over the table: {total.get('painleve', 0)}")


if __name__ == "__main__":
    args = sys.argv[1:]
    main(int(args[args.index("--workers") + 1]) if "--workers" in args else 1)
