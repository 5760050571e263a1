"""Output files written atomically: never through a symlink, never over a new file.

Every file rimless writes (figures, CSV tables, animations) is written to a temporary file
in the target's own folder, then published by one system call: ``os.link`` (which refuses
any existing name, a symlink included, and never follows one) where the name must be new,
``os.replace`` (which replaces the directory entry itself, never what a symlink points to)
where replacing is allowed. Nothing half-written is ever seen under the target's name.

The command line checks its output paths while it parses (``rimless.cli._common``) and
``claim``s each with its policy: replaced only with ``--force``. A file or a symlink made
at that name between the parse and the write is then refused (``OutputExists``), not
overwritten nor followed. A path nobody claimed (the API: ``plot_branch(br, "b.png")``) is
replaced as before, atomically.
"""

from __future__ import annotations

import errno
import os
import shutil
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

__all__ = ["OutputExists", "atomic_output", "claim", "release"]

# path (absolute) -> whether an existing file there may be replaced (the CLI's --force)
_CLAIMS: dict[str, bool] = {}


class OutputExists(FileExistsError):
    """The output's name was taken after it was checked: nothing was overwritten."""

    def __init__(self, path: str | Path):
        super().__init__(errno.EEXIST, "appeared while rimless was computing; nothing was "
                         "overwritten (pass --force to replace it)", str(path))


def claim(path: str | Path, replace: bool) -> None:
    """Record the policy for ``path``: ``replace`` an existing file, or refuse one."""
    _CLAIMS[os.path.abspath(path)] = bool(replace)


def release() -> None:
    """Forget every claim (the end of a command)."""
    _CLAIMS.clear()


def _mode() -> int:
    """A new file's permissions under this process's umask (mkstemp makes them 0600)."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def _publish(tmp: str, path: Path) -> None:
    if _CLAIMS.get(os.path.abspath(path), True):
        os.replace(tmp, path)
        return
    try:
        os.link(tmp, path, follow_symlinks=False)
    except FileExistsError:
        raise OutputExists(path) from None
    except OSError as exc:
        if exc.errno not in (errno.EPERM, errno.ENOTSUP, errno.EOPNOTSUPP, errno.EMLINK):
            raise
        # a file system without hard links: an exclusive create that follows no symlink
        try:
            fd = os.open(path, os.O_WRONLY | os.O_CREAT | os.O_EXCL
                         | getattr(os, "O_NOFOLLOW", 0), _mode())
        except FileExistsError:
            raise OutputExists(path) from None
        with os.fdopen(fd, "wb") as dst, open(tmp, "rb") as src:
            shutil.copyfileobj(src, dst)


@contextmanager
def atomic_output(path: str | Path) -> Iterator[Path]:
    """A temporary path beside ``path`` (same suffix) to write to.

    Published as ``path`` when the block ends without an exception, removed in any case.
    """
    path = Path(path)
    folder = path.absolute().parent
    # the temporary name stays within NAME_MAX whatever the target's length
    fd, tmp = tempfile.mkstemp(dir=folder, prefix=f".{path.stem[:40]}.",
                               suffix=f".part{path.suffix}")
    os.close(fd)
    try:
        os.chmod(tmp, _mode())
        yield Path(tmp)
        _publish(tmp, path)
    finally:
        try:
            os.unlink(tmp)
        except FileNotFoundError:
            pass
