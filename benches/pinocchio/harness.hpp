// The timing method every C++ side of the benchmark shares with symdyn-side: the minimum over
// repetitions of the mean ns per call, over the same 1000 seeded states.
#pragma once

#include <pinocchio/algorithm/joint-configuration.hpp>

#include <algorithm>
#include <chrono>
#include <random>
#include <vector>

namespace bench {

/// The minimum over 30 repetitions of the mean ns of `f(k)` over k < states.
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

/// Seeded states (q, v, a) of `model`, entries uniform in [-2, 2).
struct States {
  std::vector<Eigen::VectorXd> q, v, a;
  States(const pinocchio::Model& model, int count) {
    std::mt19937_64 rng(42);
    std::uniform_real_distribution<double> u(-2.0, 2.0);
    auto vec = [&](int n) { Eigen::VectorXd x(n); for (int i = 0; i < n; ++i) x[i] = u(rng); return x; };
    for (int k = 0; k < count; ++k) {
      q.push_back(pinocchio::integrate(model, pinocchio::neutral(model), vec(model.nv)));
      v.push_back(vec(model.nv));
      a.push_back(vec(model.nv));
    }
  }
};

}  // namespace bench
