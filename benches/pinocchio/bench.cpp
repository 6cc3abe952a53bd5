// Pinocchio's counterparts of symdyn's generated functions, timed the way symdyn-side times
// its own: the minimum over repetitions of the mean ns per call over 1000 seeded states.
// Built and run by run.sh; prints one JSON object per (robot, function).
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/compute-all-terms.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/serialization.hpp>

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

int main(int argc, char** argv) {
  const int S = 1000;
  for (int r = 1; r + 1 < argc; r += 2) {
    std::string name = argv[r];
    // The model as Pinocchio's Python URDF parser built it, saved as text by run.sh: the
    // compiled parser library is built without -march=native, and mixing it with this
    // translation unit's Eigen alignment crashes.
    Model model;
    model.loadFromText(argv[r + 1]);
    Data data(model);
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
      std::printf("{\"robot\": \"%s\", \"fn\": \"%s\", \"ns\": %.2f, \"nv\": %d}\n", name.c_str(), fn, ns, (int)model.nv);
    };
    report("rnea", time_ns(S, [&](int k) { rnea(model, data, q[k], v[k], a[k]); }));
    report("crba", time_ns(S, [&](int k) { crba(model, data, q[k]); }));
    report("aba", time_ns(S, [&](int k) { aba(model, data, q[k], v[k], a[k]); }));
    report("computeCoriolisMatrix", time_ns(S, [&](int k) { computeCoriolisMatrix(model, data, q[k], v[k]); }));
    report("computeGeneralizedGravity", time_ns(S, [&](int k) { computeGeneralizedGravity(model, data, q[k]); }));
    report("computeJointTorqueRegressor", time_ns(S, [&](int k) { computeJointTorqueRegressor(model, data, q[k], v[k], a[k]); }));
    report("computeAllTerms", time_ns(S, [&](int k) { computeAllTerms(model, data, q[k], v[k]); }));
    report("computeRNEADerivatives", time_ns(S, [&](int k) { computeRNEADerivatives(model, data, q[k], v[k], a[k]); }));
    report("computeABADerivatives", time_ns(S, [&](int k) { computeABADerivatives(model, data, q[k], v[k], a[k]); }));
  }
}
