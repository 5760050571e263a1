#!/usr/bin/env bash
# Create .venv in the project root and install rimless (editable) with every extra, the test
# and the development tools, at the versions of requirements.lock.
# Idempotent: a second run only checks that everything is in place.
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
if [ ! -x .venv/bin/python ]; then
    "$PY" -m venv .venv
fi
.venv/bin/python -m pip install --quiet --disable-pip-version-check -c requirements.lock \
    -e ".[all,test,dev]"
