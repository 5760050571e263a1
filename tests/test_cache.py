"""The compiled engines' on-disk cache: a complete source key, a private folder, no planted
code ever loaded, no race between simultaneous starts, one line before compiling."""

import ast
import dataclasses
import functools
import importlib.util
import inspect
import json
import multiprocessing
import os
import pickle
import shutil
import stat
import subprocess
import sys
import tempfile
import types
from pathlib import Path

import pytest
from numba.core import event

import rimless
from rimless import Params
from rimless.hybrid import _cache, compiled
from rimless.models.compliant.model import SPEC as COMPLIANT

PACKAGE = Path(rimless.__file__).resolve().parent
OTHER_UID = 65534  # "nobody"
KEY = "0123456789abcdef"  # a cache key (source_key's form)


def _module_file(name: str) -> Path:
    return Path(importlib.util.find_spec(name).origin).resolve()


@functools.cache
def _imports(path: Path, package: str) -> dict[str, str]:
    """Each name an import statement of the file binds -> the module it comes from."""
    out = {}
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out.update({(a.asname or a.name.split(".")[0]): a.name for a in node.names})
        elif isinstance(node, ast.ImportFrom):
            base = importlib.util.resolve_name("." * node.level + (node.module or ""), package)
            for a in node.names:
                try:  # a submodule (from ..model import compliant), or a name in a module
                    sub = importlib.util.find_spec(f"{base}.{a.name}")
                except (ImportError, AttributeError):
                    sub = None
                out[a.asname or a.name] = f"{base}.{a.name}" if sub else base
    return out


def _globals_needed(f) -> set[str]:
    """Modules a compiled function reads: an imported name, a module, a function's module."""
    need = set()
    imports = _imports(Path(inspect.getsourcefile(f)), sys.modules[f.__module__].__package__)
    codes = [f.__code__]
    while codes:
        code = codes.pop()
        codes += [c for c in code.co_consts if isinstance(c, types.CodeType)]
        for name in code.co_names:
            v = f.__globals__.get(name)
            if name in imports:
                need.add(imports[name])
            elif isinstance(v, types.ModuleType):
                need.add(v.__name__)
            elif hasattr(v, "py_func") or isinstance(v, types.FunctionType):
                need.add(getattr(v, "py_func", v).__module__)
    return need


def _missing_sources(module, sources) -> set[str]:
    """Package modules the compiled engine ``module`` depends on that ``sources`` leaves
    out, following every module it reaches: the package modules each imports (but
    ``_cache``, which holds no compiled code), the module of each compiled function, and
    the module of every global one reads. The generated module itself stands for the
    template (``compiled.TEMPLATE``), which must be in ``sources``."""
    from numba.core.dispatcher import Dispatcher

    have = {Path(p).resolve() for p in sources}
    missing = set() if compiled.TEMPLATE in have else {"hybrid/_loop.py"}
    seen, todo = set(), [module]
    n_funcs = 0
    while todo:
        mod = todo.pop()
        if mod.__name__ in seen:
            continue
        seen.add(mod.__name__)
        need = {m for m in _imports(Path(mod.__file__), mod.__package__ or "").values()
                if m.startswith("rimless.") and m != "rimless.hybrid._cache"}
        funcs = [v.py_func for v in vars(mod).values() if isinstance(v, Dispatcher)]
        n_funcs += len(funcs)
        for f in funcs:
            need.add(f.__module__)
            need |= _globals_needed(f)
        for m in need:
            if m == module.__name__ or not m.startswith("rimless."):
                continue
            if _module_file(m) not in have:
                missing.add(str(_module_file(m).relative_to(PACKAGE)))
            todo.append(importlib.import_module(m))
    assert n_funcs > 40, "expected the engine's and the kernels' compiled functions"
    return missing


def _engine():
    return compiled.engine(COMPLIANT)


def _sources(spec=COMPLIANT):
    return compiled.engine_sources(spec, Path(spec.kernel_module().__file__).resolve())


def test_source_list_is_complete():
    """The generated engine's key covers every source its compiled code comes from, and the
    check finds each one left out: the generated terms, the trailing foot's kernels and the
    parameter layout with the radius law (modules the kernels call into), the decorator's
    options, the template."""
    eng = _engine()
    assert _missing_sources(eng, _sources()) == set()
    assert _missing_sources(eng, _sources(dataclasses.replace(COMPLIANT, sources=()))) == {
        "models/compliant/_generated.py", "models/compliant/trailing.py",
        "models/compliant/layout.py"}
    for left_out in ("hybrid/jit.py", "hybrid/_loop.py"):
        fewer = [p for p in _sources() if not str(p).endswith(left_out)]
        assert _missing_sources(eng, fewer) == {left_out}


def test_key_changes_with_every_source(tmp_path):
    """A change in any source (the generated terms included, which numba's own cache would
    not notice) or in the spec's tables gives another cache folder."""
    eng = _engine()
    copies = []
    for i, src in enumerate(_sources()):
        dst = tmp_path / f"{i}_{src.name}"
        dst.write_bytes(src.read_bytes())
        copies.append(dst)
    head = compiled.generated(COMPLIANT)
    key = _cache.source_key(tuple(copies), head)
    assert key == Path(eng.__file__).parent.name  # same bytes, same key
    for c in copies:
        original = c.read_bytes()
        c.write_bytes(original + b"\n# changed\n")
        assert _cache.source_key(tuple(copies), head) != key
        c.write_bytes(original)
    other = compiled.generated(dataclasses.replace(COMPLIANT, section=(2, 6)))
    assert _cache.source_key(tuple(copies), other) != key
    # the generated crossings are part of the key (a change of their generator's output)
    assert _cache.source_key(tuple(copies), compiled.header(COMPLIANT)) != key
    assert _cache.source_key(tuple(copies), head) == key


def test_cache_is_written_under_the_keyed_folder():
    rimless.simulate(Params(), 1.0, engine="fast")
    folder = Path(_engine().__file__).parent
    assert folder.parent == _cache.cache_root()
    assert list(folder.rglob("*.nbi")), "numba wrote no index in the keyed folder"


def test_a_new_cache_folder_is_private(tmp_path, capfd):
    root = tmp_path / "a" / "cache"
    d = _cache.cache_dir(KEY, root)
    assert d == root / KEY
    for p in (root, d):
        assert stat.S_IMODE(p.stat().st_mode) == 0o700
    assert _cache.cache_dir(KEY, root) == d  # and it is accepted again
    assert capfd.readouterr().err == ""


def _group_writable(root):
    root.chmod(0o770)


def _other_writable(root):
    root.chmod(0o707)


def _foreign(root):
    os.chown(root, OTHER_UID, -1)


def _foreign_key_dir(root):
    os.chown(root / KEY, OTHER_UID, -1)


def _open_parent(root):
    root.parent.chmod(0o777)  # anyone could replace the root


def _open_file_below(root):
    root.chmod(0o755)  # others may enter: what is below must be closed to them
    f = root / KEY / "sub" / "x.nbi"
    f.parent.mkdir(mode=0o755)
    f.write_bytes(b"")
    f.chmod(0o666)


def _a_file(root):
    shutil.rmtree(root)
    root.write_text("not a folder")


UNSAFE = [_group_writable, _other_writable, _foreign, _foreign_key_dir, _open_parent,
          _open_file_below, _a_file]


@pytest.mark.parametrize("spoil", UNSAFE, ids=[f.__name__.strip("_") for f in UNSAFE])
def test_unsafe_folders_are_refused_without_fallback(spoil, tmp_path, capfd, monkeypatch):
    if os.geteuid() != 0 and spoil in (_foreign, _foreign_key_dir):
        pytest.skip("giving a folder to another user needs root")
    monkeypatch.setattr(tempfile, "tempdir", str(tmp_path / "tmp"))
    (tmp_path / "tmp").mkdir()
    root = tmp_path / "p" / "cache"
    assert _cache.cache_dir(KEY, root) is not None
    capfd.readouterr()
    spoil(root)
    assert _cache.cache_dir(KEY, root) is None
    err = capfd.readouterr().err
    assert err.startswith("rimless: not caching the compiled fast engine: ") and \
        err.count("\n") == 1, err
    assert list((tmp_path / "tmp").iterdir()) == []  # no fallback to a shared place


MODULE = "import numba\n\n\n@numba.njit(cache=CACHE)\ndef plus_one(x):\n    return x + 1\n"


def _load(path: Path, root: Path, name: str):
    """Import the module at ``path`` as ``name`` with its dispatchers made under
    ``numba_cache(root)``; returns (module, cache folder or None)."""
    with _cache.numba_cache(KEY, root) as d:
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        mod.CACHE = d is not None
        spec.loader.exec_module(mod)
    return mod, d


class _Plant:
    """Unpickling it makes a folder: the sign that planted code ran."""

    def __init__(self, marker):
        self.marker = str(marker)

    def __reduce__(self):
        return os.makedirs, (self.marker, 0o777, True)


@pytest.mark.parametrize("spoil", [_group_writable, _foreign, _open_parent],
                         ids=["group-writable", "foreign", "open-parent"])
def test_a_planted_pickle_is_never_loaded(spoil, tmp_path, capfd):
    if os.geteuid() != 0 and spoil is _foreign:
        pytest.skip("giving a folder to another user needs root")
    src = tmp_path / "src" / "planted.py"
    src.parent.mkdir()
    src.write_text(MODULE)
    root = tmp_path / "p" / "cache"
    mod, d = _load(src, root, "planted_a")
    assert d is not None and mod.plus_one(1) == 2
    index = list(d.rglob("*.nbi"))
    assert index, "numba wrote no index"
    marker = tmp_path / "planted-code-ran"
    for f in index:
        f.write_bytes(pickle.dumps(_Plant(marker)))
    # the plant works: in a safe folder numba loads it, and its code runs
    mod, _ = _load(src, root, "planted_b")
    assert mod.plus_one(1) == 2 and marker.exists()
    marker.rmdir()
    capfd.readouterr()
    spoil(root)
    mod, d = _load(src, root, "planted_c")
    assert d is None and mod.plus_one(1) == 2
    assert not marker.exists(), "a pickle planted in an unsafe cache folder was loaded"
    assert "not caching" in capfd.readouterr().err


def _start(root, barrier, results):
    barrier.wait()
    d = _cache.cache_dir(KEY, root)
    results.put(str(d))


def test_simultaneous_starts_all_get_the_cache(tmp_path, capfd):
    """80 processes resolving a new cache folder at the same instant: every one gets it
    (the old write test used one shared probe name, and 2 of 80 fell back elsewhere)."""
    ctx = multiprocessing.get_context("fork")
    n = 80
    barrier, results = ctx.Barrier(n), ctx.Queue()
    root = tmp_path / "fresh" / "cache"
    procs = [ctx.Process(target=_start, args=(root, barrier, results)) for _ in range(n)]
    for p in procs:
        p.start()
    got = [results.get(timeout=60) for _ in range(n)]
    for p in procs:
        p.join(timeout=60)
        assert p.exitcode == 0
    assert got == [str(root / KEY)] * n
    assert "not caching" not in capfd.readouterr().err


def test_one_line_before_compiling_and_none_when_warm(tmp_path, capfd):
    src = tmp_path / "src" / "kernelish.py"
    src.parent.mkdir()
    src.write_text(MODULE + "\n\n@numba.njit(cache=CACHE)\ndef plus_two(x):\n"
                   "    return plus_one(plus_one(x))\n")
    other = tmp_path / "src" / "other.py"
    other.write_text(MODULE)
    root = tmp_path / "cache"

    def run(name, notice):
        mod, _ = _load(src, root, name)
        listener = _cache._listener(notice)
        event.register("numba:compile", listener)
        try:
            assert mod.plus_two(1) == 3 and mod.plus_one(1) == 2
            o, _ = _load(other, root, name + "_other")
            assert o.plus_one(1) == 2  # not one of the notice's sources: no line
        finally:
            event.unregister("numba:compile", listener)
        return capfd.readouterr().err

    err = run("cold", _cache._Notice(root, True, (src,)))
    # (a module of no registered model: no figure measured elsewhere, the first guess)
    assert err == (f"compiling the fast engine kernelish (its entry points for Python "
                   f"callers), about {_cache._DEFAULT_SECONDS} s (a first guess), once per "
                   "machine\n")
    # measured (CPU s), per engine entry, for the next estimate
    seconds = json.loads((root / _cache._TIMING).read_text())["kernelish.entry points"]
    assert 0 < seconds < 60
    assert run("warm", _cache._Notice(root, True, (src,))) == ""  # loaded from the cache
    src.write_text(src.read_text() + "\n")  # stale now: compiles, with the measured time
    assert run("changed", _cache._Notice(root, True, (src,))) == (
        f"compiling the fast engine kernelish (its entry points for Python callers), about "
        f"{max(1, round(seconds))} s (as measured here), once per machine\n")


def test_a_warm_cache_prints_nothing(tmp_path):
    rimless.simulate(Params(), 1.0, engine="fast")  # warm (compiles if the cache is cold)
    r = subprocess.run([sys.executable, "-m", "rimless", "simulate", "--t-end", "1"],
                       capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""


@pytest.mark.slow
def test_a_cold_start_says_it_compiles_once(tmp_path):
    """The smallest model's engine (the rigid wheel's): the notice is the engine's, the same
    for every model, and this compile is the cheapest one."""
    env = dict(os.environ, RIMLESS_CACHE_DIR=str(tmp_path / "cache"))
    cmd = [sys.executable, "-m", "rimless", "simulate", "--model", "rigid", "--t-end", "1",
           "--engine", "fast"]  # (auto would run the scipy path: test_auto)
    first = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
    assert first.returncode == 0, first.stderr
    lines = first.stderr.splitlines()
    # one line, before the one entry this run compiles (the walk's loop), with its estimate
    assert len(lines) == 1 and lines[0].startswith("compiling the fast engine rigid (run), "
                                                   "about ") \
        and lines[0].endswith("), once per machine"), first.stderr
    measured = json.loads((tmp_path / "cache" / "compile-seconds.json").read_text())
    assert set(measured) == {"rigid.run"} and 0 < measured["rigid.run"] < 600
    second = subprocess.run(cmd, capture_output=True, text=True, timeout=600, env=env)
    assert second.returncode == 0 and second.stderr == "", second.stderr


def test_threads_asking_at_once_get_one_engine():
    """Threads that ask for a model's engine at the same time (a scan over parameters on a
    thread pool) share one build: it sets numba's process-wide cache folder while the
    dispatchers are made, so two builds at once could cache into the wrong folder."""
    from concurrent.futures import ThreadPoolExecutor

    from rimless.models import get

    spec = dataclasses.replace(get("simplest"))  # a new spec object: built afresh here
    with ThreadPoolExecutor(4) as pool:
        modules = list(pool.map(lambda _: compiled.engine(spec), range(4)))
    assert all(m is modules[0] for m in modules)
