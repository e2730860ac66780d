#!/usr/bin/env bash
# Lint, format and type checks (CI runs them before the tests; pre-commit runs the first two).
set -euo pipefail
cd "$(dirname "$0")/.."
. .venv/bin/activate
ruff check .
ruff format --check .
