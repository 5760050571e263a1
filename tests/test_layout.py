"""The architecture as a test: the import-linter contracts of pyproject.toml hold.

They say (docs/model.md): a layer imports only those below it (cli, plotting, experiments
> sweeps > analysis > models > hybrid: the generic engine imports no model), analysis
reaches a model only through the registry, ``import rimless`` loads no user interface,
matplotlib is imported only in rimless.plotting, basin maps drive the sweep engine (not the
reverse), and no package has an import cycle. The tests below check the same at run time:
no layer fills a slot in one below, and the test oracles are not in the package.
"""

import importlib.util
import os
import subprocess
import sys
from pathlib import Path

import pytest

import rimless

ROOT = Path(__file__).resolve().parents[1]


def test_import_contracts_hold():
    if importlib.util.find_spec("importlinter") is None:
        pytest.skip("import-linter is not installed (pip install -e '.[dev]')")
    # Check the very source the tests import (an editable install or PYTHONPATH=src).
    env = dict(os.environ, PYTHONPATH=str(Path(rimless.__file__).resolve().parents[1]))
    run = subprocess.run(
        [sys.executable, "-c",
         "import sys; from importlinter.cli import lint_imports_command; "
         "sys.exit(lint_imports_command())", "--no-cache"],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr


def _docstring_scope() -> list[str]:
    """The files under ruff's numpydoc rules: the one negated per-file-ignores pattern of
    pyproject.toml (``"!src/rimless/{a.py,b/*.py,...}" = ["D"]``), its alternatives."""
    import re
    import tomllib

    ignores = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["ruff"]["lint"][
        "per-file-ignores"]
    (pattern,) = [k for k, v in ignores.items() if k.startswith("!") and v == ["D"]]
    head, alternatives = re.fullmatch(r"!(.*)\{(.*)\}", pattern).groups()
    return [head + a for a in alternatives.split(",")]


PACKAGE = Path(rimless.__file__).parent


def test_the_docstring_rules_cover_the_public_modules():
    """Every module that defines a name ``import rimless`` exports, every module
    ``rimless/__init__.py`` imports them from, and the model contract (spec, status,
    contract) is checked by ruff's D rules (numpydoc); each scope entry names a file."""
    import ast
    import fnmatch

    scope = _docstring_scope()
    init = ROOT / "src" / "rimless" / "__init__.py"
    modules = {node.module for node in ast.walk(ast.parse(init.read_text()))
               if isinstance(node, ast.ImportFrom) and not node.module.startswith("rimless._")}
    modules |= {getattr(rimless, n).__module__ for n in rimless.__all__
                if hasattr(getattr(rimless, n), "__module__")}
    modules |= {"rimless", "rimless.hybrid.spec", "rimless.hybrid.status",
                "rimless.hybrid.contract"}
    for mod in sorted(modules):
        spec = importlib.util.find_spec(mod)
        # the module's path in the tree (the tests may import an installed copy: the
        # lowest-versions job installs the wheel)
        inside = Path(spec.origin).resolve().relative_to(PACKAGE.resolve()).as_posix()
        path = f"src/rimless/{inside}"
        assert any(fnmatch.fnmatch(path, p) for p in scope), (
            f"{path} ({mod}) is public but outside the numpydoc scope of pyproject.toml")
    for p in scope:
        assert list(ROOT.glob(p)), f"the numpydoc scope names {p}, which matches no file"


def _cpu_limit(seconds: int = 300):
    import resource

    resource.setrlimit(resource.RLIMIT_CPU, (seconds, seconds))


def _fresh(code: str) -> subprocess.CompletedProcess:
    """``code`` in a fresh interpreter on the source the tests import (CPU time bounded:
    a cold engine compiles in a minute)."""
    env = dict(os.environ, PYTHONPATH=str(Path(rimless.__file__).resolve().parents[1]))
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                          text=True, preexec_fn=_cpu_limit)


def test_the_engine_loads_no_layer_above_it_at_run_time():
    """The engine (every module of rimless.hybrid), imported without the package's own
    ``__init__`` (which loads every layer) and run, batch included, loads no analysis,
    sweeps or user interface, and leaves no slot for a layer above to fill: the
    confirmation is an argument (``confirm=``), not a callback that an import installs.
    (The model registry, rimless.models, is found by name at run time: ``resolve``.)"""
    run = _fresh(
        "import importlib, pkgutil, sys, types\n"
        "import rimless as _r\n"
        "pkg = types.ModuleType('rimless'); pkg.__path__ = list(_r.__path__)\n"
        "for n in [n for n in sys.modules if n == 'rimless' or n.startswith('rimless.')]:\n"
        "    del sys.modules[n]\n"
        "sys.modules['rimless'] = pkg\n"
        "import rimless.hybrid as h\n"
        "for m in pkgutil.iter_modules(h.__path__):\n"
        "    if m.name not in ('_loop', '_tangent', '_rk45', '_dop853'):  # templates\n"
        "        importlib.import_module('rimless.hybrid.' + m.name)\n"
        "from rimless.hybrid.batch import simulate_batch\n"
        "from rimless.hybrid.simulate import simulate\n"
        "import rimless.hybrid.simulate as s, rimless.hybrid.batch as b\n"
        "slots = [n for m in (s, b) for n in vars(m) if 'install' in n or n == 'confirmation']\n"
        "assert not slots, slots\n"
        "r = simulate(None, 0.3, engine='scipy')\n"
        "res = simulate_batch([r.params], 0.3, n_last=1)\n"
        "above = sorted(n for n in sys.modules if n.split('.')[:2] in (\n"
        "    ['rimless', 'analysis'], ['rimless', 'sweeps'], ['rimless', 'cli'],\n"
        "    ['rimless', 'plotting'], ['rimless', 'experiments']))\n"
        "assert not above, above\n")
    assert run.returncode == 0, run.stdout + run.stderr


def test_no_layer_installs_into_one_below():
    """No module of the package keeps a registry that a layer above fills when imported
    (the shooting confirmation, the sweep engine for basin maps): nothing named
    ``install_*`` anywhere."""
    src = Path(rimless.__file__).resolve().parent
    hits = [f"{p.relative_to(src)}:{i}" for p in sorted(src.rglob("*.py"))
            for i, line in enumerate(p.read_text().splitlines(), 1)
            if "def install_" in line or "install_confirmation" in line
            or "install_sweep" in line]
    assert not hits, hits


def test_the_engine_confirms_only_what_it_is_passed():
    """``period.confirm=True`` without a confirmation is refused by the engine's entry points
    (it does not shoot by itself); the package's ``rimless.simulate`` passes the shooting."""
    from rimless import ParameterError, PeriodOptions
    from rimless.analysis import SHOOTING
    from rimless.hybrid.batch import simulate_batch
    from rimless.hybrid.confirm import Confirmation
    from rimless.hybrid.simulate import simulate

    assert isinstance(SHOOTING, Confirmation)
    for call in (lambda: simulate(period=PeriodOptions(confirm=True)),
                 lambda: simulate_batch([rimless.Params()], period=PeriodOptions(confirm=True))):
        with pytest.raises(ParameterError, match="confirm=True asks for confirmation"):
            call()
    with pytest.raises(ParameterError, match="confirm: expected a confirmation"):
        simulate(confirm=print)
    assert rimless.simulate.__module__ == "rimless.analysis.confirmed"
    assert rimless.simulate_batch.__module__ == "rimless.analysis.confirmed"


def test_basins_live_above_the_sweep_engine():
    """Basin maps drive the sweep engine, so they live in rimless.sweeps (above it), not in
    rimless.analysis (below it); the package's names still reach them."""
    import rimless.analysis

    b = importlib.import_module("rimless.sweeps.basins")  # the attribute is the function

    assert rimless.basins is b.basins and rimless.basin_fractions is b.basin_fractions
    assert not hasattr(rimless.analysis, "basins")
    assert importlib.util.find_spec("rimless.analysis.basins") is None


def test_no_module_is_in_an_import_cycle():
    """No two modules of the package import each other, directly or through others,
    imports inside functions included (the paper's run and its sections, the compliant
    kernels and their trailing foot, the sweep engine and the package's __init__ were)."""
    if importlib.util.find_spec("grimp") is None:
        pytest.skip("grimp (with import-linter) is not installed (pip install -e '.[dev]')")
    import grimp

    graph = grimp.build_graph("rimless")
    cycles = sorted({tuple(sorted((m, w))) for m in graph.modules
                     for w in graph.find_modules_directly_imported_by(m)
                     if graph.find_shortest_chain(importer=w, imported=m) is not None})
    assert not cycles, cycles


def test_the_test_oracles_are_not_in_the_package():
    """The compliant wheel's numpy oracle and its penalty-contact model check the package
    from outside: they live beside the tests, not in what is installed."""
    src = Path(rimless.__file__).resolve().parent
    assert not [p for p in src.rglob("*.py") if p.stem in ("oracle", "penalty")]
    for name in ("rimless.models.compliant.oracle", "rimless.models.compliant.penalty"):
        assert importlib.util.find_spec(name) is None, name
    here = Path(__file__).resolve().parent
    assert (here / "compliant_oracle.py").is_file() and (here / "compliant_penalty.py").is_file()
