#!/usr/bin/env bash
# THE test command: installs the independent validators (pinned), proves they can fail, then
# runs every cargo test with them wired in.
#
#   bash scripts/test.sh [extra cargo test args...]
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

echo "==> test env (scripts/setup-test-env.sh)"
bash scripts/setup-test-env.sh

export SOLLER_PYTHON="$ROOT/target/pyenv/bin/python"
export SOLLER_NODE="${SOLLER_NODE:-$(command -v node)}"
export SOLLER_GLTF_VALIDATOR="$ROOT/tests/js/validate_gltf.js"
export NODE_PATH="$ROOT/target/node/node_modules"
unset SOLLER_BIN  # always test the real binary

echo "==> validator selftest (tests/py/selftest.py: good meshes pass, broken ones fail)"
"$SOLLER_PYTHON" tests/py/selftest.py

echo "==> cargo test --all-targets"
cargo test --all-targets "$@"

echo "==> Python package (scripts/test-python.sh: fresh venv, pip install ., pytest, mypy)"
bash scripts/test-python.sh

echo "==> cargo test --doc (documentation examples)"
cargo test --doc "$@"

echo "==> cargo test -p soller-kernels (the RCWA's optimised kernels crate, with its doc example)"
cargo test -p soller-kernels "$@"
