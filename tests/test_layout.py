"""The architecture as a test: the import-linter contracts of pyproject.toml hold.

They say (docs/model.md): a layer imports only those below it (cli, plotting, experiments
> sweeps > analysis > models > hybrid: the generic engine imports no model), analysis
reaches a model only through the registry, ``import rimless`` loads no user interface, and
matplotlib is imported only in rimless.plotting.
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
