#!/usr/bin/env bash
# Runs every test of mavplan. The tests that need pymavlink (the mock vehicle, the file
# cross-checks) use MAVPLAN_PYTHON when it is set, else make the repository's .venv on first
# use (testkit/src/python.rs), so this is `cargo test` and nothing more.
set -euo pipefail
cd "$(dirname "$0")"
exec cargo test --release --all-targets "$@"
