#!/usr/bin/env bash
# The quick development loop: the default (not slow) tests, spread over every core by
# pytest-xdist (from the dev extra). The full, deterministic run is the README's plain
# `.venv/bin/python -m pytest` (serial, as CI runs it); -n is kept out of addopts for that.
# Extra arguments go to pytest, e.g. bash scripts/test-fast.sh tests/test_energy.py -x
set -euo pipefail
cd "$(dirname "$0")/.."
exec "${PYTHON:-.venv/bin/python}" -m pytest -m "not slow" -n auto "$@"
