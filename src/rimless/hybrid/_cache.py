"""On-disk cache of the compiled engines: a private per-user folder keyed by their sources.

numba keys a cached function on its own file only, so a change in a function it calls from
another module would go unnoticed. A model's compiled engine (``rimless.hybrid.compiled``)
is therefore generated into, and cached under, a folder named by a hash of every source it
depends on (the engine template, the model's kernels and the modules they compile, numba's
and numpy's versions): any change of any of them compiles afresh.

numba's cache files are pickles, and loading a pickle runs code. The folder is used only when
nobody else can write into it: it and every folder inside it belong to this user and are not
writable by group or others, and every folder above it belongs to this user or root and is
not writable by others (unless sticky, like /tmp). A new folder is created with mode 0700.
When the folder is unsafe or cannot be written, caching is skipped with one line on stderr;
there is no fallback to any other place.
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import stat
import sys
import tempfile
import time
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from importlib.metadata import version
from pathlib import Path

__all__ = ["cache_dir", "cache_root", "estimate", "numba_cache", "read_figures", "source_key",
           "watch_compiles", "write_figures"]

_TIMING = "compile-seconds.json"  # in the cache root: each engine entry's last cold compile [s]
# Until this machine has measured its own (a cold compile of an entry records its seconds in
# _TIMING): the CPU seconds of each entry's cold compile measured by
# ``python benchmarks/cold_start.py --warmup compliant rigid simplest compass`` on the 2-core
# development machine at e8fa88e + this change, load about 1 (the compile is single-threaded:
# CPU and wall agreed within 1 %); other entries and models: the first guess below.
_MEASURED = {"compliant.run": 97, "compliant.run_batch": 61, "compliant_dop853.run": 79,
             "compliant_dop853.run_batch": 80, "rigid.run": 12, "rigid.run_batch": 4,
             "rigid_dop853.run": 20, "rigid_dop853.run_batch": 5, "simplest.run": 12,
             "simplest.run_batch": 4, "simplest_dop853.run": 17,
             "simplest_dop853.run_batch": 4, "compass.run": 15, "compass.run_batch": 6,
             "compass_dop853.run": 24, "compass_dop853.run_batch": 5,
             # the tangent engines (exact Jacobians), from a second such run (load 1-2)
             "compliant_tangent_differences.run": 92,
             "compliant_tangent_differences_dop853.run": 169,
             "rigid_tangent_analytic.run": 11, "rigid_tangent_analytic_dop853.run": 21,
             "simplest_tangent_analytic.run": 15, "simplest_tangent_analytic_dop853.run": 35,
             "compass_tangent_analytic.run": 14, "compass_tangent_analytic_dop853.run": 26}
_DEFAULT_SECONDS = 50
# A compiled entry point of an engine, as announced: the engine's two loops by name, every
# other dispatcher (the cached entry points that Python callers and the reference engine
# use: flow, event, reset, ...) as one.
_LOOPS = ("run", "run_batch")


def source_key(sources: Sequence[Path], text: str = "") -> str:
    """Hash of every source the compiled code depends on, of ``text`` (a generated part)
    and of numba's and numpy's versions (16 hex digits)."""
    h = hashlib.sha256()
    for p in sources:
        h.update(Path(p).read_bytes())
    h.update(text.encode())
    h.update(version("numba").encode())
    h.update(version("numpy").encode())
    return h.hexdigest()[:16]


def cache_root() -> Path:
    """``$RIMLESS_CACHE_DIR``, else ``$XDG_CACHE_HOME/rimless/numba``, else
    ``~/.cache/rimless/numba``."""
    root = os.environ.get("RIMLESS_CACHE_DIR")
    if not root:
        base = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"),
                                                                 ".cache")
        root = os.path.join(base, "rimless", "numba")
    return Path(root).absolute()


def _closed(path: Path, st: os.stat_result, uid: int) -> str | None:
    if st.st_uid != uid:
        return f"{path} belongs to user {st.st_uid}, not to this user ({uid})"
    if st.st_mode & 0o022:
        return f"{path} is writable by group or others (mode {stat.S_IMODE(st.st_mode):o})"
    return None


def _unsafe(root: Path, key_dir: Path) -> str | None:
    """Why code loaded from ``key_dir`` (inside ``root``) could be someone else's, or None."""
    uid = os.geteuid()
    link = os.lstat(root)
    if stat.S_ISLNK(link.st_mode) and link.st_uid not in (uid, 0):
        return f"{root} is a link that belongs to user {link.st_uid}"
    st = os.stat(root)
    if not stat.S_ISDIR(st.st_mode):
        return f"{root} is not a folder"
    reason = _closed(root, st, uid)
    if reason:
        return reason
    for parent in root.resolve().parents:  # whoever can write there can replace the root
        pst = os.stat(parent)
        if pst.st_uid not in (uid, 0):
            return f"{parent} (above {root}) belongs to user {pst.st_uid}"
        if pst.st_mode & 0o022 and not pst.st_mode & stat.S_ISVTX:
            return f"{parent} (above {root}) is writable by group or others"
    reason = _closed(key_dir, os.lstat(key_dir), uid)
    if reason or not st.st_mode & 0o077:
        return reason  # a root closed to others hides everything below it
    for dirpath, dirnames, filenames in os.walk(key_dir):
        for name in dirnames + filenames:
            p = Path(dirpath) / name
            reason = _closed(p, os.lstat(p), uid)
            if reason:
                return reason
    return None


def cache_dir(key: str, root: Path | None = None) -> Path | None:
    """The cache folder ``root / key`` (``source_key``), created (mode 0700) if missing;
    None, after one line on stderr, when it is unsafe or cannot be written (no caching)."""
    root = cache_root() if root is None else Path(root).absolute()
    key_dir = root / key
    try:
        root.parent.mkdir(parents=True, exist_ok=True)
        for d in (root, key_dir):
            try:
                d.mkdir(mode=0o700)
            except FileExistsError:
                pass
        reason = _unsafe(root, key_dir)
        if reason is None:
            # numba's own write test; a unique name, so simultaneous starts cannot collide
            tempfile.TemporaryFile(dir=key_dir).close()
    except OSError as exc:
        reason = f"{exc.strerror or exc} ({exc.filename or root})"
    if reason is not None:
        print(f"rimless: not caching the compiled fast engine: {reason}", file=sys.stderr,
              flush=True)
        return None
    return key_dir


def read_figures(path: Path) -> dict[str, float]:
    """The finite numbers of the JSON object in ``path`` by name ({} when it is missing or
    not such an object): the cache's small records (``compile-seconds.json``, ``auto``'s)."""
    try:
        got = json.loads(path.read_text())
    except (OSError, ValueError):
        return {}
    return {k: float(v) for k, v in got.items()
            if isinstance(v, (int, float)) and math.isfinite(v)} if isinstance(got, dict) else {}


def write_figures(path: Path, figures: dict[str, float]) -> None:
    """Write ``figures`` as a JSON object to ``path`` atomically (a unique temporary file,
    then a rename), its folder created (mode 0700) if missing; OSError when it cannot be."""
    path.parent.mkdir(parents=True, exist_ok=True, mode=0o700)
    fd, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
    with os.fdopen(fd, "w") as f:
        json.dump(figures, f, indent=1, sort_keys=True)
    os.replace(tmp, path)


def _timings(root: Path) -> dict[str, float]:
    return read_figures(root / _TIMING)


def estimate(root: Path, entry: str) -> tuple[int, str]:
    """The estimate of ``entry``'s compile [s] and where it comes from."""
    got = _timings(root).get(entry)
    if got is not None:
        return max(1, round(got)), "as measured here"
    if entry in _MEASURED:
        return _MEASURED[entry], "as measured on a 2-core machine"
    return _DEFAULT_SECONDS, "a first guess"


def _record(root: Path, entry: str, seconds: float) -> None:
    """Keep ``entry``'s compile time for the next estimate (written atomically; only the next
    estimate is lost when it cannot be)."""
    try:
        write_figures(root / _TIMING, _timings(root) | {entry: round(seconds, 1)})
    except OSError:
        pass


class _Notice:
    """Says, before each engine entry's first compilation in a process, which entry of which
    model's engine compiles and how long that takes (``estimate``), and records how long it
    took (the next estimate). A warm cache compiles nothing: no line. ``sources``: the
    generated engines' files, each with its label (the engine's name: ``compliant``,
    ``compliant_dop853``, ``compliant_tangent_analytic``, ...)."""

    def __init__(self, root: Path, cached: bool, sources: Sequence[Path] = ()):
        self.root, self.cached = root, cached
        self.files: dict[str, str] = {}
        for p in sources:
            self.watch(p)
        self.shown: set[str] = set()
        self.depth, self.entry, self.t0 = 0, "", 0.0

    def watch(self, path: Path) -> None:
        """Count the compiles of ``path``'s functions, labelled by the engine's name."""
        self.files[os.path.realpath(path)] = Path(path).stem.removeprefix("engine_")

    def start(self, event) -> None:
        if self.depth == 0:
            f = getattr(event.data["dispatcher"], "py_func", None)
            label = None if f is None else self.files.get(
                os.path.realpath(f.__code__.co_filename))
            if f is None or label is None:
                return
            fn = f.__name__ if f.__name__ in _LOOPS else "entry points"
            self.entry = f"{label}.{fn}"
            if self.entry not in self.shown:
                self.shown.add(self.entry)
                seconds, source = estimate(self.root, self.entry)
                tail = ("once per machine" if self.cached else
                        "in every process (the compiled code is not cached, see above)")
                what = fn if fn != "entry points" else "its entry points for Python callers"
                print(f"compiling the fast engine {label} ({what}), about {seconds} s "
                      f"({source}), {tail}", file=sys.stderr, flush=True)
            self.t0 = time.process_time()
        self.depth += 1

    def end(self, event) -> None:
        if self.depth == 0:
            return
        self.depth -= 1
        if self.depth == 0 and self.cached:
            # CPU time: the figure the "cold start" bounds, and not inflated by load
            _record(self.root, self.entry, time.process_time() - self.t0)


def _listener(notice: _Notice):
    """A numba listener of "numba:compile" events (fired only when something compiles: a
    cache hit fires none) that forwards them to ``notice``."""
    from numba.core import event

    class Listener(event.Listener):
        def on_start(self, ev):
            notice.start(ev)

        def on_end(self, ev):
            notice.end(ev)

    return Listener()


_notice: _Notice | None = None


def watch_compiles(path: Path, cached: bool) -> None:
    """Announce the compilation of the entries of the generated engine ``path`` (one line
    per entry and process, before its first compile; ``cached``: whether the result is
    kept on disk)."""
    global _notice
    from numba.core import event

    if _notice is None:
        _notice = _Notice(cache_root(), cached)
        event.register("numba:compile", _listener(_notice))
    _notice.watch(path)
    _notice.cached = _notice.cached and cached


@contextmanager
def numba_cache(key: str, root: Path | None = None) -> Iterator[Path | None]:
    """While an engine's dispatchers are created: numba's cache folder is the keyed folder
    (yielded; None when caching is skipped, then compile with ``cache=False``)."""
    import numba

    d = cache_dir(key, root)
    # numba.config (py.typed) makes its options through globals() at import: mypy sees none
    previous = numba.config.CACHE_DIR  # type: ignore[attr-defined]  # set via globals()
    if d is not None:
        # read by each dispatcher as it is created
        numba.config.CACHE_DIR = str(d)  # type: ignore[attr-defined]  # set via globals()
    try:
        yield d
    finally:
        numba.config.CACHE_DIR = previous  # type: ignore[attr-defined]  # set via globals()
