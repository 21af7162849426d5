#!/usr/bin/env bash
# Builds the Python package into a fresh venv as a new user would (one `pip install` of
# ./bindings/python, which builds the wheel through maturin), installs the test dependencies, and
# runs the pytest suite. Usage: scripts/python_check.sh [pytest args...]
set -euo pipefail
cd "$(dirname "$0")/.."
PYTHON="${PYTHON:-python3}"
VENV="${STRINGNET_VENV:-$(mktemp -d)/venv}"
if ! "$PYTHON" -c 'import venv, ensurepip' >/dev/null 2>&1; then
    # Debian's python3 ships venv separately.
    if command -v apt-get >/dev/null 2>&1; then
        apt-get update -qq && apt-get install -y -qq python3-venv >/dev/null
    fi
fi
"$PYTHON" -m venv "$VENV"
"$VENV/bin/python" -m pip install -q --upgrade pip
"$VENV/bin/python" -m pip install -q ./bindings/python
"$VENV/bin/python" -m pip install -q pytest pettingzoo gymnasium numpy pandas pyarrow
# Ray is optional: when it cannot be installed on this Python the Ray test skips and says so.
"$VENV/bin/python" -m pip install -q ray || echo "note: pip install ray failed; the Ray test will be skipped"
# The CLI comparison test uses the release binary when it is built.
set +e
"$VENV/bin/python" -m pytest bindings/python/tests -q "$@"
status=$?
set -e
if [ "$status" -eq 5 ]; then
    echo "error: pytest collected no tests" >&2
    exit 1
fi
exit "$status"
