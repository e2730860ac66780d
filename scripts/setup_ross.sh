#!/usr/bin/env bash
# ROSS beside torchrotor, for benchmarks/ross_compare.py only: its own environment in .venv-ross
# (ROSS 2.3.0 needs plotly < 6; torchrotor does not depend on ROSS).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv-ross
.venv-ross/bin/python -m pip install -q --upgrade pip
.venv-ross/bin/python -m pip install -q "torch==2.13.0"
.venv-ross/bin/python -m pip install -q -e . "ross-rotordynamics==2.3.0" "plotly<6"
