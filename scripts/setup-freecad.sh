#!/usr/bin/env bash
# Installs Debian's FreeCAD (freecad-python3, driven by freecadcmd) for the STEP assembly test
# (tests/cad_formats.rs, tests/py/check_freecad.py): 280 MB of packages, 1.3 GB installed,
# 108 s on Debian 12 (measured 2026-12-22, apt lists already fetched).
# Idempotent: does nothing when freecadcmd already imports Part. Needs root (apt-get).
set -euo pipefail
if command -v freecadcmd >/dev/null 2>&1 \
  && freecadcmd -c 'import Part' >/dev/null 2>&1; then
  echo "freecad already installed: $(dpkg-query -W -f='${Version}' freecad-python3 2>/dev/null)"
  exit 0
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends freecad-python3 >/dev/null
freecadcmd -c 'import Part' >/dev/null || { echo "freecadcmd cannot import Part" >&2; exit 1; }
echo "installed: freecad-python3 $(dpkg-query -W -f='${Version}' freecad-python3)"
