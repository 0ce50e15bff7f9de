#!/usr/bin/env bash
# Runs every test of the workspace, after installing what the tests need on a
# fresh Debian machine: lavapipe (Mesa's software Vulkan driver), so that the
# bit-for-bit GPU-backend tests run on the fallback adapter instead of being
# skipped. Extra arguments go to `cargo test`.
set -euo pipefail
cd "$(dirname "$0")/.."

have_lavapipe() {
  ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1 && ldconfig -p | grep -q libvulkan.so.1
}

if ! have_lavapipe; then
  echo "scripts/test.sh: installing lavapipe (mesa-vulkan-drivers, libvulkan1)" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq mesa-vulkan-drivers libvulkan1 >/dev/null
  have_lavapipe || { echo "scripts/test.sh: lavapipe still missing after install" >&2; exit 1; }
fi

# Mesa's Vulkan loader complains on every device creation when there is no
# runtime directory (as in CI containers); give it one.
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  XDG_RUNTIME_DIR="$(mktemp -d)"
  export XDG_RUNTIME_DIR
fi

# Release: the statistical and long bit-exact tests run 10^6-step loops.
exec cargo test --workspace --release "$@"
