#!/usr/bin/env bash
# Two forms of one robot's generated code, timed in one binary: `benches/ab/run.sh A.rs B.rs`,
# A and B written by `symdyn-derive emit` (say by two builds of the generator, or one file edited).
# SYMDYN_AB_COPIES (default 4) copies of each; AB_ROUNDS, AB_ONLY as src/main.rs says.
# Not run by CI. A change to symdyn-core itself needs both forms in one core; see docs/speed.md.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
[ $# -eq 2 ] || { echo "usage: $0 A.rs B.rs" >&2; exit 2; }
export SYMDYN_AB_A="$(realpath "$1")" SYMDYN_AB_B="$(realpath "$2")"
cargo run --release --quiet --manifest-path "$here/Cargo.toml"
