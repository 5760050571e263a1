#!/usr/bin/env bash
# The quick development loop: the default (not slow) tests, spread over every core by
# pytest-xdist (from the dev extra). The full run is the README's
# `.venv/bin/python -m pytest -n auto --dist loadgroup` (as CI runs it: each test file on one
# worker, heaviest first, tests/conftest.py); plain `pytest` runs serially.
# Extra arguments go to pytest, e.g. bash scripts/test-fast.sh tests/test_energy.py -x
set -euo pipefail
cd "$(dirname "$0")/.."
exec "${PYTHON:-.venv/bin/python}" -m pytest -m "not slow" -n auto "$@"
