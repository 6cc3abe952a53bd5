#!/usr/bin/env bash
# symdyn against Pinocchio 4.1 C++ on the same URDFs, in one session: `benches/pinocchio/run.sh`.
# Not run by CI; Pinocchio is a comparison, never a dependency. Needs pip (PyPI), g++ and cargo.
#
# Pinocchio is built header-only from the `pin` wheel twice, with -O3 -march=native and with
# AVX-512 off as well (often faster on this kind of machine); the faster build counts per function.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
work="${TMPDIR:-/tmp}/symdyn-pinocchio"
mkdir -p "$work" "$here/robots"

python3 -m pip install -q pin==4.1.0 cmeel-eigen
python3 -m pip download -q --no-deps example-robot-data==6.0.0 -d "$work"
unzip -qo "$work"/example_robot_data-*.whl -d "$work/erd"
r="$work/erd/cmeel.prefix/share/example-robot-data/robots"
cp "$r/double_pendulum_description/urdf/double_pendulum.urdf" "$here/robots/planar_2r.urdf"
cp "$r/ur_description/urdf/ur5_robot.urdf" "$here/robots/ur5.urdf"
# The Panda arm without its fingers, for both libraries: 7 joints.
sed -e 's/type="prismatic"/type="fixed"/' "$r/panda_description/urdf/panda.urdf" > "$here/robots/panda.urdf"
# The floating bases: the quadruped and the humanoid symdyn ships, on Pinocchio's free-flyer.
cp "$r/solo_description/robots/solo12.urdf" "$here/robots/solo12.urdf"
cp "$r/g1_description/urdf/g1_29dof_rev_1_0.urdf" "$here/robots/g1.urdf"

prefix="$(python3 -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/cmeel.prefix"
build() {
    g++ -std=c++17 -O3 -march=native -DNDEBUG \
        -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
        "$@" "$here/bench.cpp" \
        -I"$prefix/include" -I"$prefix/include/eigen3" -L"$prefix/lib" -Wl,-rpath,"$prefix/lib" \
        -lboost_serialization
}
# Each build takes several minutes; it is redone only when bench.cpp or harness.hpp changes.
if [ ! -x "$work/pin_noavx512" ] || [ "$here/bench.cpp" -nt "$work/pin_noavx512" ] \
    || [ "$here/harness.hpp" -nt "$work/pin_noavx512" ]; then
    build -o "$work/pin_native" &
    build -mno-avx512f -o "$work/pin_noavx512" &
    wait
fi

# The code-generating peers (PEERS=0 leaves them out): CasADi's generated C, built by
# benches/peers/casadi.sh in venvs of its own, and Pinocchio's CppADCodeGen backend
# (benches/peers/pinocchio_cg.sh).
casadi_bins=()
cg=false
if [ "${PEERS:-1}" != 0 ]; then
    "$here/../peers/casadi.sh" "$work" planar_2r ur5 panda
    casadi_bins=("$work"/casadi_planar_2r "$work"/casadi_ur5 "$work"/casadi_panda)
    "$here/../peers/pinocchio_cg.sh" "$work"
    cg=true
fi

args=()
for robot in planar_2r ur5 panda solo12 g1; do
    python3 -c 'import sys, pinocchio as pin
root = [pin.JointModelFreeFlyer()] if sys.argv[3] == "floating" else []
pin.buildModelFromUrdf(sys.argv[1], *root).saveToText(sys.argv[2])' \
        "$here/robots/$robot.urdf" "$work/$robot.txt" \
        "$(case $robot in solo12|g1) echo floating ;; *) echo fixed ;; esac)"
    args+=("$robot" "$work/$robot.txt")
done
# RUNS=N alternates the three binaries N times (default 1), and compare.py keeps each minimum:
# on a shared machine one run's timings drift by up to 2x (the README's table took RUNS=12).
: > "$work/pin_native.json"
: > "$work/pin_noavx512.json"
: > "$work/symdyn.json"
: > "$work/casadi.json"
: > "$work/pinocchio_cg.json"
for _ in $(seq "${RUNS:-1}"); do
    "$work/pin_native" "${args[@]}" >> "$work/pin_native.json"
    "$work/pin_noavx512" "${args[@]}" >> "$work/pin_noavx512.json"
    cargo run --release --quiet --manifest-path "$here/symdyn-side/Cargo.toml" >> "$work/symdyn.json"
    for bin in "${casadi_bins[@]}"; do "$bin" >> "$work/casadi.json"; done
    # The arms only (the first three robots): CppADCodeGen's gcc takes over 20 minutes on the
    # G1's forward dynamics alone, and the floating robots' targets are against Pinocchio.
    if $cg; then (cd "$work/cg" && "$work/bench_cg" "${args[@]:0:6}") >> "$work/pinocchio_cg.json"; fi
done
python3 "$here/compare.py" "$work/symdyn.json" "$work/pin_native.json" "$work/pin_noavx512.json" \
    "$work/casadi.json" "$work/pinocchio_cg.json"
if [ -s "$work/casadi_ops.json" ]; then
    echo
    echo "CasADi's n_instructions per function (benches/peers/generate_casadi.py):"
    cat "$work/casadi_ops.json"
fi
