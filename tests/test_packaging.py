"""Packaging habits: one version source, a LICENSE that matches pyproject, a typed package,
and a wheel that ships them."""

import importlib
import importlib.util
import os
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

import rimless
import rimless._version

ROOT = Path(__file__).resolve().parents[1]
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text())
SRC = ROOT / "src" / "rimless"


def test_version_is_pyprojects():
    """The installed metadata (the tests run on an install of this tree) is the one source,
    and no module writes a version of its own."""
    assert rimless.__version__ == PYPROJECT["project"]["version"]
    writers = [p.relative_to(ROOT) for p in SRC.rglob("*.py")
               if "__version__ =" in p.read_text()]
    assert writers == [Path("src/rimless/_version.py")]


def test_version_without_metadata_says_so(monkeypatch):
    """A source tree on sys.path that was never installed: the version is 0+unknown."""
    def missing(name):
        raise importlib.metadata.PackageNotFoundError(name)

    monkeypatch.setattr(importlib.metadata, "version", missing)
    try:
        assert importlib.reload(rimless._version).__version__ == "0+unknown"
    finally:
        monkeypatch.undo()
        importlib.reload(rimless._version)


def test_license_matches_pyproject():
    project = PYPROJECT["project"]
    assert project["license"] == "MIT"
    assert project["license-files"] == ["LICENSE"]
    text = (ROOT / "LICENSE").read_text()
    assert text.startswith("MIT License\n")
    assert "Copyright (c) 2026 rimless developers" in text


def test_wheel_ships_py_typed_license_and_revision(tmp_path):
    """Build the wheel from this tree (hatchling from the dev extra, no download) and look
    inside: the PEP 561 marker, the license file and its SPDX expression, the revision."""
    if importlib.util.find_spec("hatchling") is None:
        pytest.skip("hatchling is not installed (pip install -e '.[dev]')")
    assert (SRC / "py.typed").is_file()
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation",
                    "--quiet", "--wheel-dir", str(tmp_path), str(ROOT)], check=True,
                   capture_output=True)
    (wheel,) = tmp_path.glob("rimless-*.whl")
    with zipfile.ZipFile(wheel) as zf:
        names = zf.namelist()
        dist = next(n.split("/")[0] for n in names if n.endswith(".dist-info/METADATA"))
        meta = zf.read(f"{dist}/METADATA").decode()
        baked = (zf.read("rimless/_build_revision.txt").decode().strip()
                 if "rimless/_build_revision.txt" in names else "unknown")
    assert "rimless/py.typed" in names
    assert f"{dist}/licenses/LICENSE" in names
    assert "License-Expression: MIT" in meta.splitlines()
    assert f"Version: {PYPROJECT['project']['version']}" in meta.splitlines()
    # hatch_build.py baked the revision provenance reports for this tree ("unknown", and no
    # file, where the tree is not a checkout of rimless).
    from rimless.provenance import git_revision

    assert baked == git_revision(SRC)


# ---- optional extras ----------------------------------------------------------------------
# The module each extra brings, as the code imports it.
OPTIONAL = {"matplotlib": "plot", "PIL": "plot", "imageio_ffmpeg": "plot", "markdown_it": "plot",
            "xarray": "sweeps", "zarr": "sweeps", "filelock": "sweeps", "distributed": "dask",
            "sympy": "derive", "dash": "explore", "plotly": "explore"}


@pytest.mark.parametrize("module,extra", sorted(OPTIONAL.items()))
def test_missing_extra_names_its_pip_command(monkeypatch, module, extra):
    """With the module unimportable (None in sys.modules makes import fail as if it were not
    installed), require raises an ImportError naming the extra and the command."""
    from rimless._optional import require

    monkeypatch.setitem(sys.modules, module, None)
    with pytest.raises(ImportError, match=rf'rimless\[{extra}\]') as err:
        require(module, extra)
    assert f'pip install "rimless[{extra}]"' in str(err.value)
    assert err.value.name == module and isinstance(err.value.__cause__, ImportError)


def test_require_returns_the_module_and_rejects_an_unknown_extra():
    from rimless._optional import require

    assert require("json", "plot") is sys.modules["json"]
    with pytest.raises(ValueError, match="expected one of plot, sweeps, dask, derive, explore"):
        require("json", "plots")


def test_extras_in_pyproject_are_those_require_names():
    from rimless._optional import EXTRAS

    extras = set(PYPROJECT["project"]["optional-dependencies"])
    # bench: benchmarks/race.py's (heyoka, jax, diffrax), never imported by the package
    assert set(EXTRAS) | {"all", "test", "dev", "bench"} == extras
    assert set(OPTIONAL.values()) == set(EXTRAS)


def test_core_runs_without_any_extra():
    """A core-only install: with every optional module blocked, ``import rimless`` and a
    short run of each engine work, and no optional module was imported on the way."""
    code = (
        "import sys\n"
        f"for m in {sorted(OPTIONAL)!r}: sys.modules[m] = None\n"
        "import rimless\n"
        "assert rimless.simulate(rimless.Params(), 0.5).steps.n >= 1\n"
        "assert rimless.simulate(rimless.Params(), 0.5, engine='scipy').steps.n >= 1\n"
        "print('ok')\n")
    env = dict(os.environ, PYTHONPATH=str(Path(rimless.__file__).resolve().parents[1]),
               NUMBA_NUM_THREADS="1")
    run = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                         timeout=300)
    assert run.returncode == 0 and run.stdout.strip() == "ok", run.stderr
