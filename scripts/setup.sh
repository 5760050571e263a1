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
# uv installs the locked environment in seconds where pip took 80 s on 2 cores (a fresh venv,
# 1.4 GB); pip installs uv itself
if [ ! -x .venv/bin/uv ]; then
    .venv/bin/python -m pip install --quiet --disable-pip-version-check "uv>=0.5"
fi
.venv/bin/uv pip install --quiet --python .venv/bin/python -c requirements.lock \
    -e ".[all,test,dev]"
