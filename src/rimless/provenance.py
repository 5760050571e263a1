"""Where a result came from: package version, the project's git revision, command, date.

``provenance()`` is what every written artefact (the paper's report and run.json, sweep
stores) records, so that a figure can be traced to the code that made it. The revision is
that of rimless itself, never of the repository the user happens to run in or keeps a copy
of the package in: git is asked only when the package's own source folder is the tracked
``src/rimless`` of a checkout whose history holds rimless's first commit (an editable
install of a clone or fork); otherwise the revision baked into the wheel when it was built
from such a checkout (``_build_revision.txt``, see hatch_build.py); otherwise the install
metadata (pip's ``direct_url.json`` of an install from a git URL); otherwise ``"unknown"``.
"""

from __future__ import annotations

import json
import shlex
import subprocess
import sys
from datetime import UTC, datetime
from pathlib import Path

__all__ = ["provenance", "git_revision", "command_line"]

_PKG = Path(__file__).resolve().parent
# The first commit of rimless: every clone and fork has it, a copy of the files does not.
ROOT_COMMIT = "f22030cc29841d7d5e3c8b11454d9842614408db"
BUILD_REVISION_FILE = "_build_revision.txt"


def _git(top: Path, *args: str) -> str | None:
    try:
        out = subprocess.run(["git", "-C", str(top), *args], capture_output=True, text=True,
                             timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() if out.returncode == 0 else None


def _checkout_of_project(pkg: Path) -> Path | None:
    """The root of the git checkout of rimless holding ``pkg``, else None: ``pkg`` is its
    tracked ``src/rimless``, its pyproject names rimless, and its history holds
    ROOT_COMMIT (in a shallow clone, which cannot show that, the other two suffice)."""
    top = _git(pkg, "rev-parse", "--show-toplevel")
    if not top:
        return None
    root = Path(top).resolve()
    try:
        pyproject = (root / "pyproject.toml").read_text()
    except OSError:
        return None
    if (root / "src" / "rimless").resolve() != pkg or 'name = "rimless"' not in pyproject:
        return None
    if _git(root, "ls-files", "--error-unmatch", "src/rimless/__init__.py") is None:
        return None
    if _git(root, "rev-parse", "--is-shallow-repository") == "true":
        return root
    if _git(root, "merge-base", "--is-ancestor", ROOT_COMMIT, "HEAD") is None:
        return None
    return root


def git_revision(pkg: Path | None = None) -> str:
    """The project's commit (40 hex digits, `` (modified)`` when its tracked files differ
    from it), from the checkout holding the package, the revision baked at build time, the
    install metadata, or ``"unknown"``."""
    pkg = _PKG if pkg is None else Path(pkg).resolve()
    root = _checkout_of_project(pkg)
    if root is not None:
        rev = _git(root, "rev-parse", "HEAD")
        if rev:
            dirty = _git(root, "status", "--porcelain", "--untracked-files=no")
            return rev + (" (modified)" if dirty else "")
    try:
        baked = (pkg / BUILD_REVISION_FILE).read_text().strip()
    except OSError:
        baked = ""
    if baked:
        return baked
    try:
        from importlib.metadata import PackageNotFoundError, distribution

        text = distribution("rimless").read_text("direct_url.json")
    except (ImportError, PackageNotFoundError):
        text = None
    if text:
        try:
            commit = json.loads(text).get("vcs_info", {}).get("commit_id")
        except (ValueError, AttributeError):
            commit = None
        if commit:
            return str(commit)
    return "unknown"


def command_line(argv: list[str] | None = None) -> str:
    """The command that is running: inside a ``rimless`` CLI command, that command with the
    options the user set (rebuilt from click's context, so it is right also when ``main``
    is called with an argument list); otherwise the process's own ``sys.argv``."""
    if argv is None:
        try:
            import click

            ctx = click.get_current_context(silent=True)
        except ImportError:
            ctx = None
        if ctx is not None:
            words = ctx.command_path.split()
            for prm in ctx.command.params:
                if not isinstance(prm, click.Option):
                    continue
                src = ctx.get_parameter_source(prm.name)
                if src is None or src.name == "DEFAULT":
                    continue
                val = ctx.params.get(prm.name)
                if prm.is_flag:
                    if val:
                        words.append(prm.opts[0])
                else:
                    words += [prm.opts[0], str(val)]
            return shlex.join(words)
        argv = sys.argv
    argv = list(argv)
    if argv and argv[0].endswith("__main__.py"):
        argv[:1] = [Path(sys.executable).name, "-m", Path(argv[0]).parent.name]
    return shlex.join(argv)


def provenance(command: str | None = None) -> dict[str, str]:
    """``{"package", "version", "revision", "command", "date"}``: the date in UTC, ISO 8601
    to the second."""
    from rimless._version import __version__

    return {"package": "rimless", "version": __version__, "revision": git_revision(),
            "command": command_line() if command is None else command,
            "date": datetime.now(UTC).replace(microsecond=0).isoformat()}
