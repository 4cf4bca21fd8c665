#!/usr/bin/env bash
# Sourced by scripts/setup.sh and scripts/setup_clang.sh: apt_install_missing installs the given
# Debian packages that are not yet installed (idempotent: nothing to do, no `apt-get update`,
# when all are present; otherwise `apt-get update` once, then one `apt-get install`). Uses sudo
# unless run as root.
#
#   apt_install_missing TAG PRESENT_MESSAGE PACKAGE...
#     TAG              prefix of the messages ("setup")
#     PRESENT_MESSAGE  printed as "TAG: PRESENT_MESSAGE" when nothing is missing
apt_install_missing() {
  local tag=$1 present=$2
  shift 2
  local missing=() p
  for p in "$@"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then
    echo "$tag: $present"
    return 0
  fi
  local sudo=""
  [ "$(id -u)" -eq 0 ] || sudo="sudo"
  echo "$tag: installing ${missing[*]}"
  export DEBIAN_FRONTEND=noninteractive
  $sudo apt-get update -qq
  $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
}
