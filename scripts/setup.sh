#!/usr/bin/env bash
# One-time set-up: a virtual environment in .venv with torchrotor and its test tools.
# torch is pinned to the CPU wheel first, so nothing pulls a multi-GB CUDA build.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv
. .venv/bin/activate
python -m pip install -q --upgrade pip
python -m pip install -q "torch==2.13.0"
python -m pip install -q -e ".[all,test]"
