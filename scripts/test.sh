#!/usr/bin/env bash
# Runs every test of the workspace, after installing what the tests need on a
# fresh Debian/Ubuntu machine, from the distribution's packages (never pip
# into the system Python, which PEP 668 forbids there):
# - lavapipe (mesa-vulkan-drivers, libvulkan1: Mesa's software Vulkan
#   driver), so that the bit-for-bit GPU-backend tests run on the fallback
#   adapter instead of being skipped;
# - NumPy and jsonschema for the system python3 (python3-numpy,
#   python3-jsonschema), which the independent NumPy implementation
#   (examples/numpy_ac.py, crosscheck/tests/numpy.rs) and the trace format's
#   JSON Schema (docs/acrl-trace.schema.json, crosscheck/tests/schema.rs)
#   need, unless a python3 on PATH (or $ACRL_PYTHON) already has both.
# - python3-venv where the interpreter cannot make a virtual environment.
# Then `cargo test --workspace --release --no-fail-fast` (every test binary
# runs even when one fails; extra arguments go to `cargo test`), wgpu_runs
# once more with the hardware layout forced (ACRL_WGPU_LAYOUT=32-workgroup),
# and then the
# Python package's suite: its sdist and manylinux wheel are built (maturin,
# auditwheel, in target/pyenv, never the system Python), each is installed
# into a fresh virtual environment with its test extras from PyPI, and pytest
# runs python/tests against each install and the `acrl` binary the cargo
# tests built; against the wheel's install, stubtest checks the typed stubs
# (python/pysrc/acrl/_acrl.pyi) and mypy --strict the examples that use acrl,
# python/tests/typing_check.py and the package. Both parts always run; the
# script fails if either does.
# ACRL_ONLY_PYTHON=1 runs the Python part alone (after a change to python/).
set -euo pipefail
cd "$(dirname "$0")/.."

# ldconfig lives in /sbin, which a user's PATH may leave out.
ldconfig_bin="$(command -v ldconfig || echo /sbin/ldconfig)"
have_lavapipe() {
  ls /usr/share/vulkan/icd.d/lvp_icd*.json >/dev/null 2>&1 && "$ldconfig_bin" -p | grep -q libvulkan.so.1
}

# The first interpreter that imports numpy and jsonschema's 2020-12
# validator: $ACRL_PYTHON, python3 on PATH, then the system's own.
numpy_python() {
  local py
  for py in "${ACRL_PYTHON:-}" python3 /usr/bin/python3; do
    if [ -n "$py" ] && command -v "$py" >/dev/null 2>&1 \
      && "$py" -c "import numpy; from jsonschema import Draft202012Validator" 2>/dev/null; then
      command -v "$py"
      return 0
    fi
  done
  return 1
}

# Whether `$1` can create a virtual environment with pip (Debian's python3
# needs python3-venv for ensurepip).
can_venv() {
  "$1" -c "import ensurepip, venv" 2>/dev/null
}

packages=()
have_lavapipe || packages+=(mesa-vulkan-drivers libvulkan1)
numpy_python >/dev/null || packages+=(python3 python3-numpy python3-jsonschema)
venv_python="$(numpy_python || command -v python3 || echo /usr/bin/python3)"
can_venv "$venv_python" || packages+=(python3-venv)
if [ ${#packages[@]} -gt 0 ]; then
  echo "scripts/test.sh: installing ${packages[*]}" >&2
  SUDO=""
  [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  # dpkg needs ldconfig and friends from /usr/sbin and /sbin on PATH.
  PATH="$PATH:/usr/sbin:/sbin" $SUDO apt-get update -qq
  PATH="$PATH:/usr/sbin:/sbin" DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq "${packages[@]}" >/dev/null
fi
have_lavapipe || { echo "scripts/test.sh: lavapipe still missing after install" >&2; exit 1; }
ACRL_PYTHON="$(numpy_python)" || {
  echo "scripts/test.sh: no python3 with NumPy and jsonschema >= 4 (its 2020-12 validator) after installing" \
    "python3-numpy python3-jsonschema (older distributions ship jsonschema 3): point ACRL_PYTHON at an" \
    "interpreter with both (python3 -m venv v && v/bin/pip install numpy jsonschema)" >&2
  exit 1
}
export ACRL_PYTHON
echo "scripts/test.sh: NumPy and jsonschema from $ACRL_PYTHON" >&2

# Mesa's Vulkan loader complains on every device creation when there is no
# runtime directory (as in CI containers); give it one.
if [ -z "${XDG_RUNTIME_DIR:-}" ]; then
  XDG_RUNTIME_DIR="$(mktemp -d)"
  export XDG_RUNTIME_DIR
fi

# Release: the statistical and long bit-exact tests run 10^6-step loops.
cargo_status=0
started=$SECONDS
if [ "${ACRL_ONLY_PYTHON:-0}" != 1 ]; then
cargo test --workspace --release --no-fail-fast "$@" || cargo_status=$?
# The hardware adapters' learner layout (32 invocations per instance,
# docs/gpu.md layout D) forced on lavapipe, gathering through workgroup
# memory: every wgpu_runs instance bit for bit again (about 100 s here).
# `--workspace`, as above, so that cargo resolves the same features and
# reuses the build instead of recompiling acrl-gpu-sweep for `-p` alone.
ACRL_WGPU_LAYOUT=32-workgroup cargo test --workspace --release --test wgpu_runs || cargo_status=$?
fi
cargo_seconds=$((SECONDS - started))

# The Python package (python/), as users get it: an sdist and a manylinux
# wheel built into target/python-dist, each installed into a fresh virtual
# environment (never the system Python) with its test extras from PyPI, and
# the pytest suite run against each install (never against python/pysrc).
# Every step's failure is reported and fails the script; pytest's own exit
# codes are named. The cargo target directory is cargo's own
# (CARGO_TARGET_DIR or a config's build.target-dir are honoured).
target_dir="$(cargo metadata --no-deps --format-version 1 \
  | "$ACRL_PYTHON" -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')"

# The typed stubs against the install in venv $1: stubtest compares
# acrl/_acrl.pyi (and the pure-Python modules' annotations) with the built
# module, every argument name, default and kind; then mypy --strict checks the
# examples that import acrl, a typed use of the whole API
# (python/tests/typing_check.py) and the installed package itself. Either
# failing fails the script, with mypy's messages above ours.
typing_checks() {
  local venv="$1" status=0 examples
  examples=$(grep -l -E '^(import acrl|from acrl)' examples/*.py) || examples=""
  echo "scripts/test.sh: stubtest and mypy --strict against $(basename "$venv")" >&2
  # From python/, where no `acrl` directory shadows the installed package.
  (cd python && "$venv/bin/python" -m mypy.stubtest acrl --allowlist stubtest-allowlist.txt) || {
    echo "scripts/test.sh: stubtest: python/pysrc/acrl/_acrl.pyi (or an annotation) disagrees with the" \
      "built module: fix the stub, or the Rust signature (allowlist only what stubtest cannot see," \
      "python/stubtest-allowlist.txt)" >&2
    status=1
  }
  # Two runs (mypy takes files or a package, not both), one cache.
  # shellcheck disable=SC2086 # one path per word
  "$venv/bin/python" -m mypy --strict --cache-dir "$venv/mypy-cache" $examples \
    python/tests/typing_check.py || {
    echo "scripts/test.sh: mypy --strict: type errors in the examples or python/tests/typing_check.py" \
      "(above)" >&2
    status=1
  }
  "$venv/bin/python" -m mypy --strict --cache-dir "$venv/mypy-cache" -p acrl || {
    echo "scripts/test.sh: mypy --strict: type errors in the installed acrl (above)" >&2
    status=1
  }
  return $status
}

# A fresh venv at $1 with the package installed from $2 (a wheel or an sdist)
# and its test and typing extras; then pytest against that install (mypy
# required: ACRL_REQUIRE_MYPY=1), and with a third argument `typing`,
# typing_checks.
suite_against() {
  local venv="$PWD/$1" artifact="$2" status=0
  rm -rf "$venv"
  "$venv_python" -m venv "$venv" || return 1
  "$venv/bin/python" -m pip install -q --disable-pip-version-check "${artifact}[test,typing]" || return 1
  # The module imported must be the installed one.
  "$venv/bin/python" -c 'import acrl, sys; sys.exit(0 if acrl.__file__.startswith(sys.prefix) else
    f"acrl imported from {acrl.__file__}, not from the venv")' || return 1
  echo "scripts/test.sh: pytest against $(basename "$artifact")" >&2
  (cd python && ACRL_BIN="$target_dir/release/acrl" ACRL_REQUIRE_MYPY=1 "$venv/bin/python" -m pytest -q -p no:cacheprovider tests) || status=$?
  case $status in
    0) ;;
    1) echo "scripts/test.sh: pytest: some Python tests failed ($artifact)" >&2 ;;
    5) echo "scripts/test.sh: pytest collected no tests (python/tests missing?)" >&2 ;;
    *) echo "scripts/test.sh: pytest stopped with exit status $status (2: interrupted, 3: internal error, 4: usage error)" >&2 ;;
  esac
  if [ "${3:-}" = typing ]; then
    typing_checks "$venv" || status=1
  fi
  return $status
}

python_suite() {
  local tools=target/pyenv dist=target/python-dist
  venv_python="$(numpy_python || command -v python3)"
  if [ ! -x "$tools/bin/python" ]; then
    echo "scripts/test.sh: creating $tools from $venv_python" >&2
    "$venv_python" -m venv "$tools" || return 1
  fi
  "$tools/bin/python" -m pip install -q --disable-pip-version-check \
    "maturin>=1.9,<2" "auditwheel>=6" || return 1
  rm -rf "$dist"
  "$tools/bin/maturin" sdist --manifest-path python/Cargo.toml --out "$dist" || return 1
  # The wheel: maturin refuses to tag it manylinux_2_34 unless it is.
  "$tools/bin/maturin" build --release --quiet --manifest-path python/Cargo.toml \
    --compatibility manylinux_2_34 --out "$dist" --interpreter "$tools/bin/python" || return 1
  local wheel sdist
  wheel="$(ls "$dist"/acrl_reference-*.whl)" && sdist="$(ls "$dist"/acrl_reference-*.tar.gz)" || return 1
  local shown
  shown="$("$tools/bin/auditwheel" show "$wheel" | tr -s ' \n' '  ')" || return 1
  echo "scripts/test.sh: auditwheel: ${shown%%. The wheel references*}" >&2
  grep -q 'consistent with the following platform tag: "manylinux_2_34_x86_64"' <<<"$shown" || {
    echo "scripts/test.sh: auditwheel does not call $wheel manylinux_2_34" >&2
    return 1
  }
  if [ ! -x "$target_dir/release/acrl" ]; then
    cargo build --release -p acrl-gpu-sweep --bin acrl || return 1
  fi
  local status=0
  # The stubs are checked once, against the wheel (the sdist's build is the same module).
  suite_against target/pyenv-wheel "$wheel" typing || status=1
  # pip builds the sdist in a temporary copy whose files all carry the
  # archive's fixed date, so cargo's mtime fingerprints would call an earlier
  # build of acrl's own crates fresh: its own target directory, acrl's crates
  # forgotten in it (the registry's dependencies stay, and are immutable).
  local sdist_target="$target_dir/python-sdist"
  rm -rf "$sdist_target"/release/.fingerprint/acrl-* "$sdist_target"/release/build/acrl-*
  CARGO_TARGET_DIR="$sdist_target" suite_against target/pyenv-sdist "$sdist" || status=1
  return $status
}
python_status=0
started=$SECONDS
python_suite || python_status=$?
echo "scripts/test.sh: cargo test took ${cargo_seconds} s, the Python package's wheel and suite $((SECONDS - started)) s" >&2

if [ "$cargo_status" -ne 0 ] || [ "$python_status" -ne 0 ]; then
  echo "scripts/test.sh: FAILED (cargo test exit status $cargo_status, Python suite $python_status)" >&2
  exit 1
fi
