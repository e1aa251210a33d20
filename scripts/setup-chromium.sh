#!/usr/bin/env bash
# Installs Debian's chromium for the report render test (tests/report_chromium.rs).
# Idempotent: does nothing when chromium is already installed. Needs root (apt-get).
set -euo pipefail
if command -v chromium >/dev/null 2>&1 && chromium --version >/dev/null 2>&1; then
  echo "chromium already installed: $(chromium --version 2>/dev/null | head -n1)"
  exit 0
fi
export DEBIAN_FRONTEND=noninteractive
apt-get update -qq
apt-get install -y -qq --no-install-recommends chromium fonts-dejavu-core >/dev/null
echo "installed: $(chromium --version 2>/dev/null | head -n1)"
