#!/usr/bin/env bash
# Builds the timing binary of Pinocchio's own code generation (CppADCodeGen):
# `benches/peers/pinocchio_cg.sh WORK` (run.sh calls it) writes WORK/bench_cg, built against the
# `pin` wheel run.sh installs, with `cmeel-cppad` and `cmeel-cppadcodegen` (headers). The binary
# generates and compiles each function's library in its working folder when it starts (CppADCodeGen
# calls gcc with its default -Ofast), about a minute per robot the first time. Its own compile
# takes several minutes; it is redone only when bench_cg.cpp or harness.hpp changes.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
work="$1"
python3 -m pip install -q --disable-pip-version-check cmeel-cppad cmeel-cppadcodegen
prefix="$(python3 -c 'import sysconfig; print(sysconfig.get_paths()["purelib"])')/cmeel.prefix"
if [ ! -x "$work/bench_cg" ] || [ "$here/bench_cg.cpp" -nt "$work/bench_cg" ] \
    || [ "$here/../pinocchio/harness.hpp" -nt "$work/bench_cg" ]; then
    g++ -std=c++17 -O2 -DNDEBUG \
        -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
        "$here/bench_cg.cpp" -I"$prefix/include" -I"$prefix/include/eigen3" -L"$prefix/lib" \
        -Wl,-rpath,"$prefix/lib" -lboost_serialization -ldl -o "$work/bench_cg"
fi
mkdir -p "$work/cg"
