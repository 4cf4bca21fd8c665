#!/usr/bin/env bash
# Installs clang and its runtimes (libFuzzer, ASan, UBSan: Debian's libclang-rt-dev, the runtime
# package of the default clang, libclang-rt-14-dev on Debian 12) if missing, for scripts/fuzz.sh
# and scripts/sanitize.sh. Idempotent, like scripts/setup.sh. Needs root (or sudo).
set -euo pipefail
packages=(clang libclang-rt-dev)
# shellcheck source=scripts/apt_install.sh
source "$(dirname "${BASH_SOURCE[0]}")/apt_install.sh"
apt_install_missing setup_clang "clang and its runtimes present" "${packages[@]}"
