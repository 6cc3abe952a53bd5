#!/usr/bin/env bash
# The build budgets of a user's crate, from cold: `examples/build-budget/measure.sh`.
# Needs pip (PyPI) for example-robot-data's URDFs. Prints wall seconds of:
#   1. the Panda (7 joints), cold, dependencies included;
#   2. the Panda again after one link mass changed in its URDF;
#   3. the empty crate (no robot), cold;
#   4. TALOS reduced (32 joints) on top of the empty crate's build.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
work="${TMPDIR:-/tmp}/symdyn-build-budget"
mkdir -p "$work" "$here/robots"
python3 -m pip download -q --no-deps example-robot-data==6.0.0 -d "$work"
unzip -qo "$work"/example_robot_data-*.whl -d "$work/erd"
r="$work/erd/cmeel.prefix/share/example-robot-data/robots"
sed -e 's/type="prismatic"/type="fixed"/' "$r/panda_description/urdf/panda.urdf" > "$here/robots/panda.urdf"
cp "$r/talos_data/robots/talos_reduced.urdf" "$here/robots/humanoid.urdf"

seconds() { local t0; t0=$(date +%s.%N); "$@" > "$work/log" 2>&1 || { cat "$work/log"; exit 1; }; echo "$(date +%s.%N) - $t0" | bc; }
build() { cargo build --release --quiet --manifest-path "$here/Cargo.toml" "$@"; }

rm -rf "$work/target-panda" "$work/target-empty"
export CARGO_TARGET_DIR="$work/target-panda"
echo "panda cold:          $(seconds build --features panda --timings) s"
# One mass: link1's, from 2.74 (or whatever it is) to itself plus 0.5 kg.
python3 - "$here/robots/panda.urdf" <<'PY'
import re, sys
p = sys.argv[1]; s = open(p).read()
m = re.search(r'<mass value="([0-9.]+)"', s)
s = s[:m.start(1)] + repr(float(m.group(1)) + 0.5) + s[m.end(1):]
open(p, "w").write(s)
PY
echo "panda, one mass:     $(seconds build --features panda) s"
export CARGO_TARGET_DIR="$work/target-empty"
echo "empty cold:          $(seconds build) s"
echo "humanoid over empty: $(seconds build --features humanoid --timings) s"
echo "timings: $work/target-panda/cargo-timings, $work/target-empty/cargo-timings"
