#!/usr/bin/env bash
# Builds CasADi's generated code of the benchmark's robots as timing binaries:
# `benches/peers/casadi.sh WORK ROBOT...` (run.sh calls it). casadi-kin-dyn (its wheel pins pin
# 2.6 and brings its own CasADi library) builds the symbolic functions in a venv of its own,
# through a small C++ exporter; casadi 3.8, in a second venv, generates their C with common
# subexpressions eliminated, compiled with gcc -O3 -march=native (and
# -fno-semantic-interposition, so that its casadi_sq is inlined). Needs PyPI, g++ and gcc.
# Writes WORK/casadi_ROBOT (the binaries) and WORK/casadi_ops.json (n_instructions per function).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
work="$1"
shift
robots_dir="$here/../pinocchio/robots"
venv() {
    [ -x "$work/$1/bin/python" ] || python3 -m venv "$work/$1"
    "$work/$1/bin/python" -m pip install -q --disable-pip-version-check "${@:2}"
}
venv venv-kindyn cmeel-casadi-kin-dyn==1.6.14
kd="$("$work/venv-kindyn/bin/python" -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/cmeel.prefix"
[ -x "$work/export_casadi" ] || g++ -std=c++17 -O1 "$here/export_casadi.cpp" -I"$kd/include" \
    -I"$kd/include/eigen3" -L"$kd/lib" -Wl,-rpath,"$kd/lib" -Wl,-rpath-link,"$kd/lib" \
    -lcasadi-kin-dyn -lcasadi -lpinocchio -lhpp-fcl -lurdfdom_model \
    -o "$work/export_casadi"
venv venv-casadi "casadi>=3.8,<3.9"
include="$("$work/venv-casadi/bin/python" -c 'import casadi, os; print(os.path.dirname(casadi.__file__))')/include"
: > "$work/casadi_ops.json"
for robot in "$@"; do
    d="$work/casadi-$robot"
    mkdir -p "$d"
    nv="$("$work/export_casadi" "$robots_dir/$robot.urdf" "$d")"
    (cd "$d" && "$work/venv-casadi/bin/python" "$here/generate_casadi.py" "$d" "$robot") >> "$work/casadi_ops.json"
    gcc -std=c11 -O3 -march=native -fno-semantic-interposition \
        -DROBOT="$robot" -DROBOT_NAME="\"$robot\"" -DNV="$nv" -DROBOT_HEADER="\"$d/$robot.h\"" \
        -I"$include" "$here/bench_casadi.c" "$d/$robot.c" -lm -o "$work/casadi_$robot"
done
