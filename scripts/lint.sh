#!/usr/bin/env bash
# Lint, format and type checks (CI runs them before the tests; pre-commit runs the first two;
# mypy checks the annotated code of torchrotor/ and surrogate/, pyproject.toml [tool.mypy]).
set -euo pipefail
cd "$(dirname "$0")/.."
. .venv/bin/activate
ruff check .
ruff format --check .
mypy
