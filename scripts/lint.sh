#!/usr/bin/env bash
# Static checks: ruff (style, bugbear, numpy rules) and mypy (types). Runs both and fails
# if either fails, so one run lists everything. Uses the project's .venv unless PYTHON names
# another interpreter.
set -uo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-.venv/bin/python}
rc=0
"$PY" -m ruff check src tests benchmarks || rc=1
"$PY" -m mypy src/rimless || rc=1
exit $rc
