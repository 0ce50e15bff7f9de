#!/usr/bin/env bash
# Runs every test of the workspace, after installing what the tests need on a
# fresh Debian/Ubuntu machine, from the distribution's packages (never pip
# into the system Python, which PEP 668 forbids there):
# - lavapipe (mesa-vulkan-drivers, libvulkan1: Mesa's software Vulkan
#   driver), so that the bit-for-bit GPU-backend tests run on the fallback
#   adapter instead of being skipped;
# - NumPy for the system python3 (python3-numpy), which the independent
#   NumPy implementation (examples/numpy_ac.py, gpu-sweep/tests/
#   crosscheck_numpy.rs) needs, unless a python3 on PATH (or $ACRL_PYTHON)
#   already has it.
# Then `cargo test --workspace --release --no-fail-fast` (every test binary
# runs even when one fails). Extra arguments go to `cargo test`.
set -euo pipefail
cd "$(dirname "$0")/.."

have_lavapipe() {
  ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1 && ldconfig -p | grep -q libvulkan.so.1
}

# The first interpreter that imports numpy: $ACRL_PYTHON, python3 on PATH,
# then the system's own.
numpy_python() {
  local py
  for py in "${ACRL_PYTHON:-}" python3 /usr/bin/python3; do
    if [ -n "$py" ] && command -v "$py" >/dev/null 2>&1 && "$py" -c "import numpy" 2>/dev/null; then
      command -v "$py"
      return 0
    fi
  done
  return 1
}

packages=()
have_lavapipe || packages+=(mesa-vulkan-drivers libvulkan1)
numpy_python >/dev/null || packages+=(python3 python3-numpy)
if [ ${#packages[@]} -gt 0 ]; then
  echo "scripts/test.sh: installing ${packages[*]}" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${packages[@]}" >/dev/null
fi
have_lavapipe || { echo "scripts/test.sh: lavapipe still missing after install" >&2; exit 1; }
ACRL_PYTHON="$(numpy_python)" || {
  echo "scripts/test.sh: no python3 with NumPy after installing python3-numpy" >&2
  exit 1
}
export ACRL_PYTHON
echo "scripts/test.sh: NumPy from $ACRL_PYTHON" >&2

# Mesa's Vulkan loader complains on every device creation when there is no
# runtime directory (as in CI containers); give it one.
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  XDG_RUNTIME_DIR="$(mktemp -d)"
  export XDG_RUNTIME_DIR
fi

# Release: the statistical and long bit-exact tests run 10^6-step loops.
exec cargo test --workspace --release --no-fail-fast "$@"
