#!/usr/bin/env bash
# Runs every test of mavplan: makes the Python virtual environment with pymavlink (for the
# mock vehicle and the file cross-checks) when it is missing, then the Rust tests.
set -euo pipefail
cd "$(dirname "$0")"
venv=.venv
if ! "$venv/bin/python" -c "import pymavlink" 2>/dev/null; then
  echo "test.sh: creating $venv with sitl/requirements.txt" >&2
  python3 -m venv "$venv"
  "$venv/bin/pip" install --quiet --disable-pip-version-check -r sitl/requirements.txt
fi
export MAVPLAN_PYTHON="$PWD/$venv/bin/python"
cargo test --release --all-targets "$@"
