#!/usr/bin/env bash
# The Python package's tests (issue 20), run by scripts/test.sh after `cargo test`:
#   1. a fresh venv in target/pyvenv-package, with the pinned test tools of
#      tests/python/requirements.txt (numpy, scipy, pytest, dask, pandas, matplotlib, mypy);
#   2. `pip install .` from the repository root, as a user runs it: pip builds the wheel from
#      source with maturin (pyproject.toml) and installs `import soller` and the `soller`
#      command. MATURIN_PEP517_ARGS="--profile dev" builds it with cargo's dev profile so that
#      it reuses the dependencies `cargo test` just compiled (a release build from scratch
#      takes minutes more on 2 cores; the code is the same);
#   3. pytest tests/python (every result against the cargo-built binary's JSON), the
#      package's docstring examples, and mypy on the package and examples/python.
#
#   bash scripts/test-python.sh            (after `cargo build`)
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"
PYTHON_BOOT="${SOLLER_BOOT_PYTHON:-python3}"
VENV="$ROOT/target/pyvenv-package"
export SOLLER_BIN="${SOLLER_BIN:-$ROOT/target/debug/soller}"

say() { echo "test-python: $*"; }
die() { echo "test-python: ERROR: $*" >&2; exit 1; }

[[ -x "$SOLLER_BIN" ]] || die "no soller binary at $SOLLER_BIN (run cargo build first)"

say "fresh venv $VENV"
rm -rf "$VENV"
"$PYTHON_BOOT" -m venv "$VENV" || die "venv creation failed"
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --no-input \
    --only-binary=:all: -r tests/python/requirements.txt || die "pip install of the test tools failed"

say "pip install . (maturin, dev profile)"
MATURIN_PEP517_ARGS="--profile dev" "$VENV/bin/python" -m pip install --quiet \
    --disable-pip-version-check --no-input . || die "pip install . failed"
"$VENV/bin/python" -c 'import soller, sys; print("test-python: soller", soller.__version__, "from", soller.__file__)'
[[ -x "$VENV/bin/soller" ]] || die "the wheel did not install the soller command"

say "pytest tests/python"
"$VENV/bin/python" -m pytest -q -p no:cacheprovider tests/python

say "docstring examples (pytest --doctest-modules --pyargs soller)"
"$VENV/bin/python" -m pytest -q -p no:cacheprovider --doctest-modules --pyargs soller

say "mypy (the package's annotations and stubs; examples/python)"
"$VENV/bin/python" -m mypy python/soller examples/python

say "passed"
