#!/usr/bin/env bash
# Mutation testing of four file sets (the reference's equation files, the
# environments, the report's statistics and the journal's admission, the
# cross-checker's comparison: SETS in scripts/mutants.py), each against the
# release tests that guard it, every mutant compiled in one build behind a
# run-time switch (scripts/mutants/, scripts/mutants.py), then the exhaustive
# detmath tests. See docs/verification.md. Works on the committed tree (HEAD)
# in target/mutants/. Flags go to scripts/mutants.py (--list, --only IDS,
# --sets NAMES, --jobs N).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 scripts/mutants.py "$@"
# The exhaustive detmath tests (every f32 input of exp, ln, sin/cos): about
# 5 minutes on an idle 2-core machine, 11 under load, too long for CI.
# ACRL_SKIP_EXHAUSTIVE=1, or any flag (a partial run), skips them.
if [ $# -eq 0 ] && [ "${ACRL_SKIP_EXHAUSTIVE:-0}" != 1 ]; then
  cargo test --release -p acrl-reference --lib detmath::tests::exhaustive -- --ignored
fi
