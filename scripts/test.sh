#!/usr/bin/env bash
# The test suite (what CI runs).
set -euo pipefail
cd "$(dirname "$0")/.."
. .venv/bin/activate
python -m pytest tests "$@"
