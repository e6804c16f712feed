#!/usr/bin/env bash
# Install everything cvs-embedded needs on a fresh Debian 12 machine, then the package itself.
# Safe to re-run: Debian packages are installed only when missing.
set -euo pipefail
cd "$(dirname "$0")/.."

DEB_PACKAGES=(libopencv-dev libeigen3-dev doctest-dev)
missing=()
for p in "${DEB_PACKAGES[@]}"; do
  dpkg -s "$p" >/dev/null 2>&1 || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  echo "bootstrap: installing Debian packages: ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${missing[@]}" >/dev/null
fi

PY=${PYTHON:-python3}
echo "bootstrap: installing cvs-embedded and its test dependencies with $PY"
"$PY" -m pip install -q --disable-pip-version-check ".[test]" 2>&1 | grep -v -E "^WARNING: (Running pip as|Location)" || true
"$PY" -c "import cvs_embedded, cvs_embedded._core" || { echo "bootstrap: the package did not install" >&2; exit 1; }
