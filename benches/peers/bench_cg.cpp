// Pinocchio's own code generation (CppADCodeGen, pinocchio/codegen/cppadcg-algo.hpp) of the
// functions symdyn generates, timed the way symdyn-side times its own: the minimum over 30
// repetitions of the mean ns per call over 1000 seeded states. Each function's C is generated
// and compiled (CppADCodeGen's gcc, its default -Ofast) into a library in the working folder at
// start-up. `bench_cg NAME MODEL.txt ...`, the models as run.sh saves them; prints one JSON
// object per (robot, function), with `"peer": "pinocchio-cg"`.
#include <pinocchio/codegen/cppadcg-algo.hpp>
#include <pinocchio/serialization.hpp>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

using namespace pinocchio;

template <class F> double time_ns(int states, F f) {
  double best = 1e300;
  for (int rep = 0; rep < 30; ++rep) {
    auto t0 = std::chrono::steady_clock::now();
    for (int k = 0; k < states; ++k) f(k);
    auto t1 = std::chrono::steady_clock::now();
    best = std::min(best, std::chrono::duration<double, std::nano>(t1 - t0).count() / states);
  }
  return best;
}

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
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    auto vec = [&](int n) { Eigen::VectorXd v(n); for (int i = 0; i < n; ++i) v[i] = u(rng); return v; };
    std::vector<Eigen::VectorXd> q, v, a;
    for (int k = 0; k < S; ++k) {
      q.push_back(integrate(model, neutral(model), vec(model.nv)));
      v.push_back(vec(model.nv));
      a.push_back(vec(model.nv));
    }
    auto report = [&](const char* fn, double ns) {
      std::printf("{\"robot\": \"%s\", \"fn\": \"%s\", \"ns\": %.2f, \"peer\": \"pinocchio-cg\"}\n", name.c_str(), fn, ns);
      std::fflush(stdout);
    };
    CodeGenRNEA<double> rnea(model);
    ready(rnea);
    report("inverse_dynamics", time_ns(S, [&](int k) { rnea.evalFunction(q[k], v[k], a[k]); }));
    CodeGenCRBA<double> crba(model);
    ready(crba);
    report("mass_matrix", time_ns(S, [&](int k) { crba.evalFunction(q[k]); }));
    CodeGenABA<double> aba(model);
    ready(aba);
    report("forward_dynamics", time_ns(S, [&](int k) { aba.evalFunction(q[k], v[k], a[k]); }));
    CodeGenRNEADerivatives<double> drnea(model);
    ready(drnea);
    report("inverse_dynamics_derivatives", time_ns(S, [&](int k) { drnea.evalFunction(q[k], v[k], a[k]); }));
    CodeGenABADerivatives<double> daba(model);
    ready(daba);
    report("forward_dynamics_derivatives", time_ns(S, [&](int k) { daba.evalFunction(q[k], v[k], a[k]); }));
  }
}
