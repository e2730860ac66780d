#!/usr/bin/env bash
# One-time set-up: a virtual environment in .venv with torchrotor, all its extras and its test tools.
# torch is installed first, pinned to 2.13.0, so that nothing later pulls another build.  Which
# build of 2.13.0 that is depends on where pip looks: a CPU wheel where the pip configuration
# serves one (this project's machines), PyPI's default (a CUDA build on Linux x86_64) elsewhere.
# TORCH_INDEX_URL=https://download.pytorch.org/whl/cpu asks PyTorch's own index for the CPU build.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m venv .venv
. .venv/bin/activate
python -m pip install -q --upgrade pip
if [ -n "${TORCH_INDEX_URL:-}" ]; then
    python -m pip install -q "torch==2.13.0" --index-url "$TORCH_INDEX_URL"
else
    python -m pip install -q "torch==2.13.0"
fi
python -m pip install -q -e ".[all,test]"
