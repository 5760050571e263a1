#!/usr/bin/env bash
# The declared lower bounds work: install the lowest versions pyproject.toml allows for every
# direct dependency (uv's --resolution lowest-direct; what they pull in is resolved as usual)
# into a fresh venv, and run the fast test subset there. A bound that fails here is raised.
# Usage: bash scripts/test-lowest.sh [pytest args]   (default: -m "not slow" -q)
set -euo pipefail
cd "$(dirname "$0")/.."
PY=${PYTHON:-python3}
VENV=${LOWEST_VENV:-${TMPDIR:-/tmp}/rimless-venv-lowest}
rm -rf "$VENV"
"$PY" -m venv "$VENV"
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check uv
# Not editable: the tests then import the installed copy, so a file missing from the wheel
# fails here too.
"$VENV/bin/uv" pip install --quiet --python "$VENV/bin/python" --resolution lowest-direct \
    ".[all,test]"
"$VENV/bin/python" -m pip list --format=freeze --disable-pip-version-check > "$VENV/versions.txt"
echo "lowest versions: $(grep -Ei '^(numpy|scipy|numba|click|pandas|tqdm|matplotlib|pillow|imageio-ffmpeg|xarray|zarr|filelock|distributed|sympy|pytest|hypothesis)==' "$VENV/versions.txt" | tr '\n' ' ')"
# The tests import the installed rimless, never ./src: run them from outside the tree's root
# (pytest puts rootdir/tests on sys.path, not src).
if [ $# -eq 0 ]; then set -- -m "not slow" -q; fi
"$VENV/bin/python" -m pytest -p no:cacheprovider "$@"
