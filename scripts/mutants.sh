#!/usr/bin/env bash
# Mutation testing of the reference's equation files (reference/src: agent,
# policy, forward, tiles, fast/) against the release test binaries of
# acrl-reference and acrl-proofs-tests, every mutant compiled in one build
# behind a run-time switch (scripts/mutants/, scripts/mutants.py), then the
# exhaustive detmath tests. Works on the committed tree (HEAD) in
# target/mutants/. Flags go to scripts/mutants.py (--list, --only IDS, --jobs N).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 scripts/mutants.py "$@"
