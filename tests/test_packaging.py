"""Packaging habits: one version source, a LICENSE that matches pyproject, a typed package,
and a wheel that ships them."""

import importlib
import importlib.util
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


def test_wheel_ships_py_typed_and_license(tmp_path):
    """Build the wheel from this tree (hatchling from the dev extra, no download) and look
    inside: the PEP 561 marker, the license file and its SPDX expression."""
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
    assert "rimless/py.typed" in names
    assert f"{dist}/licenses/LICENSE" in names
    assert "License-Expression: MIT" in meta.splitlines()
    assert f"Version: {PYPROJECT['project']['version']}" in meta.splitlines()
