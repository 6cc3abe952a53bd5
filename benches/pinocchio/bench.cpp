// Pinocchio's counterparts of symdyn's generated functions, timed the way symdyn-side times
// its own: the minimum over repetitions of the mean ns per call over 1000 seeded states.
// Built and run by run.sh; prints one JSON object per (robot, function).
#include <pinocchio/algorithm/aba-derivatives.hpp>
#include <pinocchio/algorithm/aba.hpp>
#include <pinocchio/algorithm/centroidal.hpp>
#include <pinocchio/algorithm/compute-all-terms.hpp>
#include <pinocchio/algorithm/crba.hpp>
#include <pinocchio/algorithm/joint-configuration.hpp>
#include <pinocchio/algorithm/regressor.hpp>
#include <pinocchio/algorithm/rnea-derivatives.hpp>
#include <pinocchio/algorithm/rnea.hpp>
#include <pinocchio/serialization.hpp>

#include "harness.hpp"

#include <cstdio>
#include <string>

using namespace pinocchio;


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
    const bench::States st(model, S);
    const auto &q = st.q, &v = st.v, &a = st.a;
    auto report = [&](const char* fn, double ns) {
      std::printf("{\"robot\": \"%s\", \"fn\": \"%s\", \"ns\": %.2f, \"nv\": %d}\n", name.c_str(), fn, ns, (int)model.nv);
    };
    report("rnea", bench::time_ns(S, [&](int k) { rnea(model, data, q[k], v[k], a[k]); }));
    report("crba", bench::time_ns(S, [&](int k) { crba(model, data, q[k]); }));
    report("aba", bench::time_ns(S, [&](int k) { aba(model, data, q[k], v[k], a[k]); }));
    report("computeCoriolisMatrix", bench::time_ns(S, [&](int k) { computeCoriolisMatrix(model, data, q[k], v[k]); }));
    report("computeGeneralizedGravity", bench::time_ns(S, [&](int k) { computeGeneralizedGravity(model, data, q[k]); }));
    report("computeJointTorqueRegressor", bench::time_ns(S, [&](int k) { computeJointTorqueRegressor(model, data, q[k], v[k], a[k]); }));
    report("computeAllTerms", bench::time_ns(S, [&](int k) { computeAllTerms(model, data, q[k], v[k]); }));
    report("computeRNEADerivatives", bench::time_ns(S, [&](int k) { computeRNEADerivatives(model, data, q[k], v[k], a[k]); }));
    report("computeABADerivatives", bench::time_ns(S, [&](int k) { computeABADerivatives(model, data, q[k], v[k], a[k]); }));
    report("ccrba", bench::time_ns(S, [&](int k) { ccrba(model, data, q[k], v[k]); }));
  }
}
