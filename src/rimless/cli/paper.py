"""``rimless paper``: every figure of the paper, the analyses beyond it and the report
(the compliant wheel only)."""

from __future__ import annotations

from typing import Any

import click

from rimless.cli._common import PAPER_MARKER, OutputPath, analysis_from, analysis_options, force_option


@click.command()
@click.option("--out", "out_dir", type=OutputPath("folder"), default="paper",
              show_default=True,
              help="output folder (figures, data, report); an existing one is refreshed "
                   f"when it is empty or holds an earlier paper's {PAPER_MARKER}, otherwise "
                   "only with --force")
@click.option("--quick", is_flag=True, help="slope step 0.01 instead of 0.001 (for tests)")
@analysis_options(confirm=False, t_end=False)
@force_option
def paper(out_dir: str, quick: bool, force: bool, **kw: Any) -> None:
    """Regenerate every figure of the paper, the analyses beyond it and the claims report.

    The gait options apply to every brute-force run (each keeps its own duration)."""
    from rimless.experiments.paper.run import run_paper

    _, solver, period = analysis_from(kw)
    o = run_paper(out_dir, quick=quick, progress=True, period=period, solver=solver)
    click.echo(f"wrote {len(o.files)} files to {out_dir}/ in {o.timings['total']:.1f} s; "
               f"open {out_dir}/report.html")

