#!/usr/bin/env bash
# Installs the independent validators used by the test suite, from scratch, into target/:
#   target/pyenv  Python venv with the versions pinned in tests/py/requirements.txt
#                 (trimesh, manifold3d, numpy, lxml + networkx for trimesh's 3MF loader)
#   target/node   npm `gltf-validator` and `puppeteer-core` (the studio's browser test)
#                 pinned by tests/js/package.json + package-lock.json,
#                 installed with `npm ci`
#   Debian's chromium and freecad-python3 (apt, only when missing: scripts/setup-*.sh)
# Idempotent: each install writes a stamp (hash of its pin files and of the interpreter); when
# the stamp matches and the tools still import, nothing is reinstalled. Fails loudly otherwise.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

PYTHON_BOOT="${SOLLER_BOOT_PYTHON:-python3}"
PYENV="$ROOT/target/pyenv"
NODEDIR="$ROOT/target/node"
REQ="$ROOT/tests/py/requirements.txt"
PKG="$ROOT/tests/js/package.json"
LOCK="$ROOT/tests/js/package-lock.json"

die() { echo "setup-test-env: ERROR: $*" >&2; exit 1; }
say() { echo "setup-test-env: $*"; }

command -v "$PYTHON_BOOT" >/dev/null || die "no '$PYTHON_BOOT' on PATH (need Python >= 3.10 with venv)"
command -v node >/dev/null || die "no 'node' on PATH (need Node.js >= 18)"
command -v npm >/dev/null || die "no 'npm' on PATH"
for f in "$REQ" "$PKG" "$LOCK"; do [[ -f "$f" ]] || die "missing $f"; done

mkdir -p "$ROOT/target"

# ---------------------------------------------------------------- python
py_stamp="$( { cat "$REQ"; "$PYTHON_BOOT" -c 'import sys; print(sys.version)'; } | sha256sum | cut -d' ' -f1)"
py_ok() {
    [[ -x "$PYENV/bin/python" ]] || return 1
    [[ "$(cat "$PYENV/.soller-stamp" 2>/dev/null)" == "$py_stamp" ]] || return 1
    "$PYENV/bin/python" -c 'import numpy, trimesh, manifold3d, lxml, networkx, ezdxf, OCP, klayout.db, gdstk, skimage, xraylib, h5py, nexusformat' 2>/dev/null || return 1
}
if py_ok; then
    say "python env up to date ($PYENV)"
else
    say "installing python env into $PYENV"
    rm -rf "$PYENV"
    "$PYTHON_BOOT" -m venv "$PYENV" || die "python venv creation failed"
    "$PYENV/bin/python" -m pip install --quiet --disable-pip-version-check --no-input \
        --only-binary=:all: -r "$REQ" || die "pip install -r $REQ failed"
    # Refuse a half-installed env: every pin must be exactly what is installed.
    "$PYENV/bin/python" - "$REQ" <<'PY' || die "installed versions differ from $REQ"
import sys
from importlib.metadata import version
bad = []
for line in open(sys.argv[1]):
    line = line.split("#", 1)[0].strip()
    if not line:
        continue
    name, want = line.split("==")
    have = version(name)
    if have != want:
        bad.append(f"{name}: want {want}, have {have}")
    else:
        print(f"  {name}=={have}")
if bad:
    sys.exit("\n".join(bad))
PY
    "$PYENV/bin/python" -c 'import numpy, trimesh, manifold3d, lxml, networkx, ezdxf, OCP, klayout.db, gdstk, xraylib' || die "import check failed"
    echo "$py_stamp" >"$PYENV/.soller-stamp"
fi

# ---------------------------------------------------------------- node
node_stamp="$( { cat "$PKG" "$LOCK"; node --version; } | sha256sum | cut -d' ' -f1)"
node_ok() {
    [[ "$(cat "$NODEDIR/.soller-stamp" 2>/dev/null)" == "$node_stamp" ]] || return 1
    NODE_PATH="$NODEDIR/node_modules" node -e 'require("gltf-validator"); require("puppeteer-core")' 2>/dev/null || return 1
}
if node_ok; then
    say "node env up to date ($NODEDIR)"
else
    say "installing gltf-validator and puppeteer-core into $NODEDIR"
    rm -rf "$NODEDIR"
    mkdir -p "$NODEDIR"
    cp "$PKG" "$LOCK" "$NODEDIR/"
    npm ci --prefix "$NODEDIR" --no-audit --no-fund --ignore-scripts --loglevel=error \
        || die "npm ci failed"
    NODE_PATH="$NODEDIR/node_modules" node -e '
        const v = require("gltf-validator");
        console.log("  gltf-validator " + v.version());
        console.log("  puppeteer-core " + require("puppeteer-core/package.json").version);' || die "gltf-validator or puppeteer-core does not load"
    echo "$node_stamp" >"$NODEDIR/.soller-stamp"
fi

# ---------------------------------------------------------------- chromium (report render test)
bash "$ROOT/scripts/setup-chromium.sh" || die "chromium install failed"

# ---------------------------------------------------------------- freecad (STEP assembly test)
bash "$ROOT/scripts/setup-freecad.sh" || die "freecad install failed"

say "ready: SOLLER_PYTHON=$PYENV/bin/python NODE_PATH=$NODEDIR/node_modules"
