"""Command line: ``rimless simulate``, ``orbit``, ``continue``, ``bifurcation``, ``sweep``,
``plot-sweep``, ``paper``, ``animate``, ``explore`` and ``warmup``, one module per command group on
shared option types (``_common``) and the model options generated from each model's params
(``_models``).

Everything the user typed is checked while the command line is parsed (output paths
included), so bad input fails in about a second, before the compiled engine is loaded and
before any computation."""

from __future__ import annotations

import os
import sys

import click

from rimless.cli._common import (
    EXIT_BAD_INPUT,
    EXIT_FAILED,
    EXIT_INTERRUPTED,
    EXIT_OK,
    N_LAST,
    one_line,
)
from rimless.cli.analysis import bifurcation, continue2, continue_, design, lyapunov, orbit
from rimless.cli.animate import animate
from rimless.cli.basins import basins
from rimless.cli.explore import explore
from rimless.cli.paper import paper
from rimless.cli.simulate import simulate
from rimless.cli.sweep import plot_sweep, sweep
from rimless.cli.terrain import gsn, mfpt, mfpt_map
from rimless.cli.warmup import warmup
from rimless.hybrid.params import ParameterError

__all__ = ["main", "cli", "EXIT_OK", "EXIT_FAILED", "EXIT_BAD_INPUT", "EXIT_INTERRUPTED",
           "N_LAST"]


@click.group(context_settings={"help_option_names": ["-h", "--help"]})
@click.version_option(package_name="rimless")
def cli() -> None:
    """Passive dynamic walking: the compliant-foot rimless wheel and other walkers (--model).

    \b
    Exit codes:
      0    done; a walker that falls or scuffs is a result, printed with its status
      1    the analysis failed (Newton did not converge, a continuation stopped at
           its first point) or an unexpected error; one line on stderr
      2    bad input; one line on stderr, before any computation
      130  interrupted
    Output paths are checked before any computation; an existing output file is
    replaced only with --force; no folder is created but the one named by sweep
    --store or paper --out.
    """


for _command in (simulate, orbit, continue_, bifurcation, sweep, plot_sweep, paper, animate,
                 continue2, lyapunov, design):
    cli.add_command(_command)
cli.add_command(basins)
cli.add_command(explore)
cli.add_command(mfpt)
cli.add_command(mfpt_map)
cli.add_command(gsn)
cli.add_command(warmup)


def main(argv: list[str] | None = None) -> int:
    """Entry point. Exit codes: 0 done, 1 the analysis failed or an unexpected error, 2 bad
    input, 130 interrupted; every error is one line on stderr, never a traceback (set
    RIMLESS_TRACEBACK=1 to see one for an unexpected error)."""
    from rimless._outputs import release

    try:
        return _main(argv)
    finally:
        release()


def _main(argv: list[str] | None) -> int:
    try:
        cli.main(args=argv, prog_name="rimless", standalone_mode=False)
    except (ParameterError, click.UsageError) as exc:
        msg = exc.format_message() if isinstance(exc, click.ClickException) else str(exc)
        click.echo(f"error: {one_line(msg)}", err=True)
        return EXIT_BAD_INPUT
    except (click.exceptions.Abort, KeyboardInterrupt):
        click.echo("aborted", err=True)
        return EXIT_INTERRUPTED
    except click.exceptions.Exit as exc:
        return exc.exit_code
    except click.ClickException as exc:
        click.echo(f"error: {one_line(exc.format_message())}", err=True)
        return exc.exit_code
    except OSError as exc:  # the machine's refusal (a full disk, a name too long, ...)
        if os.environ.get("RIMLESS_TRACEBACK"):
            raise
        where = " ".join(repr(str(f)) for f in (exc.filename, exc.filename2) if f)
        why = exc.strerror or one_line(exc) or type(exc).__name__
        click.echo(f"error: {where + ': ' if where else ''}{why}", err=True)
        return EXIT_FAILED
    except MemoryError:
        click.echo("error: out of memory: a size beyond this machine that no check refused "
                   "(please report it)", err=True)
        return EXIT_FAILED
    except Exception as exc:  # noqa: BLE001 - reported in one line, exit 1
        if os.environ.get("RIMLESS_TRACEBACK"):
            raise
        click.echo(f"error: unexpected {type(exc).__name__}: {one_line(exc) or '-'} "
                   "(a bug: please report it; RIMLESS_TRACEBACK=1 shows where)", err=True)
        return EXIT_FAILED
    return EXIT_OK


if __name__ == "__main__":
    sys.exit(main())
