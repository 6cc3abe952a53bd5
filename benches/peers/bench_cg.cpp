// Pinocchio's own code generation (CppADCodeGen, pinocchio/codegen/cppadcg-algo.hpp) of the
// functions symdyn generates, timed the way symdyn-side times its own: the minimum over 30
// repetitions of the mean ns per call over 1000 seeded states. Each function's C is generated
// and compiled (CppADCodeGen's gcc, its default -Ofast) into a library in the working folder at
// start-up. `bench_cg NAME MODEL.txt ...`, the models as run.sh saves them; prints one JSON
// object per (robot, function), with `"peer": "pinocchio-cg"`.
#include <pinocchio/codegen/cppadcg-algo.hpp>
#include <pinocchio/serialization.hpp>

#include "../pinocchio/harness.hpp"

#include <cstdio>
#include <string>

using namespace pinocchio;

// Generates, compiles and loads the library of `cg` (named after the robot, so that the three
// robots' libraries do not collide).
template <class CG> CG& ready(CG& cg) {
  cg.initLib();
  cg.loadLib();
  return cg;
}

int main(int argc, char** argv) {
  const int S = 1000;
  for (int r = 1; r + 1 < argc; r += 2) {
    std::string name = argv[r];
    Model model;
    model.loadFromText(argv[r + 1]);
    model.name = name;
    const bench::States st(model, S);
    const auto &q = st.q, &v = st.v, &a = st.a;
    auto report = [&](const char* fn, double ns) {
      std::printf("{\"robot\": \"%s\", \"fn\": \"%s\", \"ns\": %.2f, \"peer\": \"pinocchio-cg\"}\n", name.c_str(), fn, ns);
      std::fflush(stdout);
    };
    CodeGenRNEA<double> rnea(model);
    ready(rnea);
    report("inverse_dynamics", bench::time_ns(S, [&](int k) { rnea.evalFunction(q[k], v[k], a[k]); }));
    CodeGenCRBA<double> crba(model);
    ready(crba);
    report("mass_matrix", bench::time_ns(S, [&](int k) { crba.evalFunction(q[k]); }));
    CodeGenABA<double> aba(model);
    ready(aba);
    report("forward_dynamics", bench::time_ns(S, [&](int k) { aba.evalFunction(q[k], v[k], a[k]); }));
    CodeGenRNEADerivatives<double> drnea(model);
    ready(drnea);
    report("inverse_dynamics_derivatives", bench::time_ns(S, [&](int k) { drnea.evalFunction(q[k], v[k], a[k]); }));
    CodeGenABADerivatives<double> daba(model);
    ready(daba);
    report("forward_dynamics_derivatives", bench::time_ns(S, [&](int k) { daba.evalFunction(q[k], v[k], a[k]); }));
  }
}
