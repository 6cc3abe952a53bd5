/* CasADi's generated C of one robot (generate_casadi.py), timed the way symdyn-side times its
 * own functions: the minimum over 30 repetitions of the mean ns per call over 1000 seeded
 * states. Built per robot by run.sh with -DROBOT=<name> -DNV=<joints>; prints one JSON object
 * per function. */
#define _POSIX_C_SOURCE 199309L
#include <stdio.h>
#include <time.h>

#include ROBOT_HEADER

#define CAT(a, b) a##_##b
#define FN(robot, f) CAT(robot, f)
#define S 1000

static double now_ns(void) {
    struct timespec t;
    clock_gettime(CLOCK_MONOTONIC, &t);
    return (double)t.tv_sec * 1e9 + (double)t.tv_nsec;
}

/* xorshift64*, uniform in [-2, 2): seeded states, as the other benches use. */
static unsigned long long seed = 42;
static double uniform(void) {
    seed ^= seed >> 12;
    seed ^= seed << 25;
    seed ^= seed >> 27;
    return (double)((seed * 2685821657736338717ULL) >> 11) / 9007199254740992.0 * 4.0 - 2.0;
}

typedef int (*casadi_fn)(const casadi_real **, casadi_real **, casadi_int *, casadi_real *, int);
typedef int (*casadi_work)(casadi_int *, casadi_int *, casadi_int *, casadi_int *);

static double q[S][NV], v[S][NV], a[S][NV];
static casadi_real out[NV * NV], w[1 << 16];
static casadi_int iw[1 << 10];

static void bench(const char *name, casadi_fn f, casadi_work work) {
    casadi_int n_arg, n_res, n_iw, n_w;
    work(&n_arg, &n_res, &n_iw, &n_w);
    (void)n_arg;
    (void)n_res;
    if (n_w > (1 << 16) || n_iw > (1 << 10)) {
        fprintf(stderr, "%s: work arrays too small (%lld, %lld)\n", name, (long long)n_w, (long long)n_iw);
        return;
    }
    double best = 1e300;
    for (int rep = 0; rep < 30; ++rep) {
        double t0 = now_ns();
        for (int k = 0; k < S; ++k) {
            const casadi_real *arg[3] = {q[k], v[k], a[k]};
            casadi_real *res[1] = {out};
            f(arg, res, iw, w, 0);
        }
        double t = (now_ns() - t0) / S;
        if (t < best) best = t;
    }
    printf("{\"robot\": \"%s\", \"fn\": \"%s\", \"ns\": %.2f, \"peer\": \"casadi\"}\n", ROBOT_NAME, name, best);
}

int main(void) {
    for (int k = 0; k < S; ++k)
        for (int i = 0; i < NV; ++i) {
            q[k][i] = uniform();
            v[k][i] = uniform();
            a[k][i] = uniform();
        }
#define BENCH(f) bench(#f, FN(ROBOT, f), FN(ROBOT, CAT(f, work)))
    BENCH(inverse_dynamics);
    BENCH(mass_matrix);
    BENCH(gravity);
    BENCH(forward_dynamics);
    BENCH(forward_dynamics_ldl);
    return 0;
}
