#!/usr/bin/env bash
# Installs clang and its runtimes (libFuzzer, ASan, UBSan: Debian's libclang-rt-dev, the runtime
# package of the default clang, libclang-rt-14-dev on Debian 12) if missing, for scripts/fuzz.sh
# and scripts/sanitize.sh. Idempotent, like scripts/setup.sh. Needs root (or sudo).
set -euo pipefail
packages=(clang libclang-rt-dev)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "setup_clang: clang and its runtimes present"
  exit 0
fi
SUDO=""
[ "$(id -u)" -eq 0 ] || SUDO="sudo"
echo "setup_clang: installing ${missing[*]}"
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
