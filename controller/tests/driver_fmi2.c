/* Test and benchmark driver: links model.c, cosimulation.c and fmi2Functions.c directly.
 *
 *   driver_fmi2 run N     N doSteps of 5 ms on two instances (memory check under valgrind /
 *                         AddressSanitizer; also misuse calls and FMU state copies)
 *   driver_fmi2 bench N R median over R repetitions of the cost of one doStep of T_s
 *
 * Exit status 0 when every check held; the last line is a summary. */
#define _POSIX_C_SOURCE 199309L  /* clock_gettime under -std=c99 */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <time.h>

#include "fmi2Functions.h"
#include "variables.h"

static int n_warnings, n_errors;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...) {
    (void)env; (void)name; (void)category; (void)message;
    if (status == fmi2Warning) n_warnings++;
    if (status >= fmi2Error) n_errors++;
}

static const fmi2CallbackFunctions CALLBACKS = {logger, calloc, free, NULL, NULL};
static const fmi2ValueReference VR_IN[9] = {vr_x_target, vr_y_target, vr_z_target,
                                            vr_xi_target, vr_eta_target, vr_zeta_target,
                                            vr_f_i1, vr_f_i2, vr_f_i3};
static const fmi2ValueReference VR_Q[9] = {
    vr_theta_11_target, vr_theta_12_target, vr_theta_21_target, vr_theta_22_target,
    vr_theta_31_target, vr_theta_32_target, vr_phi_1_target, vr_phi_2_target, vr_phi_3_target};

#define FAIL(...) do { fprintf(stderr, __VA_ARGS__); fputc('\n', stderr); return 1; } while (0)

static fmi2Component start(const char *name) {
    fmi2Component c = fmi2Instantiate(name, fmi2CoSimulation, INSTANTIATION_TOKEN, "",
                                      &CALLBACKS, fmi2False, fmi2False);
    if (!c) return NULL;
    if (fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0) != fmi2OK ||
        fmi2EnterInitializationMode(c) != fmi2OK || fmi2ExitInitializationMode(c) != fmi2OK) {
        fmi2FreeInstance(c);
        return NULL;
    }
    return c;
}

/* A moving target inside the workspace and forces within +-20 N. */
static void inputs(long n, double u[9]) {
    double t = 0.005 * n;
    u[0] = 0.02 * sin(1.3 * t); u[1] = 0.02 * cos(0.7 * t);
    u[2] = START_z_target + 0.01 * sin(2.1 * t);
    u[3] = 0.15 * sin(0.9 * t); u[4] = 0.2 * sin(1.7 * t); u[5] = 0.1 * cos(1.1 * t);
    u[6] = 20.0 * sin(3.1 * t); u[7] = 15.0 * cos(2.3 * t); u[8] = -10.0 * sin(4.7 * t);
}

static int run(long n_steps) {
    fmi2Component a = start("a"), b = start("b");
    fmi2Real u[9], qa[9], qb[9], h = 0.005, t = 0.0;
    fmi2Integer sa, sb;
    fmi2FMUstate state = NULL;
    fmi2ValueReference bad_vr = 4242;
    long n, compared = 0, injected = 0;
    int i;
    if (!a || !b) FAIL("instantiation failed");
    for (n = 0; n < n_steps; n++, t += h) {
        inputs(n, u);
        if (fmi2SetReal(a, VR_IN, 9, u) != fmi2OK) FAIL("SetReal a");
        /* b alone gets bad input, on steps that cross a sample instant (n % 4 == 3) */
        if (n % 1000 == 7) u[n % 9] = NAN, injected++;
        if (n % 1000 == 507) u[2] = 0.3, injected++;  /* an unreachable pose */
        if (fmi2SetReal(b, VR_IN, 9, u) != fmi2OK) FAIL("SetReal b");
        if (fmi2DoStep(a, t, h, fmi2True) != fmi2OK) FAIL("DoStep a at %g", t);
        if (fmi2DoStep(b, t, h, fmi2True) > fmi2Warning) FAIL("DoStep b at %g", t);
        fmi2GetReal(a, VR_Q, 9, qa);
        fmi2GetReal(b, VR_Q, 9, qb);
        fmi2GetInteger(a, (const fmi2ValueReference[]){vr_status}, 1, &sa);
        fmi2GetInteger(b, (const fmi2ValueReference[]){vr_status}, 1, &sb);
        for (i = 0; i < 9; i++)
            if (!isfinite(qa[i]) || !isfinite(qb[i])) FAIL("non-finite output at %g", t);
        if (sa > ST_BOUNDED) FAIL("a held at %g (status %d)", t, (int)sa);
        if (sb <= ST_BOUNDED && n % 1000 > 520) {  /* b recovered: same law, same output */
            if (memcmp(qa, qb, sizeof qa) != 0) FAIL("instances differ at %g", t);
            compared++;
        }
        if (n % 10000 == 3) {  /* misuse and state copies on the way */
            fmi2Real x;
            if (fmi2DoStep(a, t + 1.0, h, fmi2True) != fmi2Error) FAIL("wrong time accepted");
            if (fmi2DoStep(a, t + h, -h, fmi2True) != fmi2Error) FAIL("negative step accepted");
            if (fmi2GetReal(a, &bad_vr, 1, &x) != fmi2Error) FAIL("unknown vr accepted");
            if (fmi2GetFMUstate(b, &state) != fmi2OK) FAIL("GetFMUstate");
            if (fmi2SetFMUstate(b, state) != fmi2OK) FAIL("SetFMUstate");
        }
    }
    fmi2FreeFMUstate(b, &state);
    if (fmi2Terminate(a) != fmi2OK || fmi2Terminate(b) != fmi2OK) FAIL("Terminate");
    if (fmi2DoStep(a, t, h, fmi2True) != fmi2Error) FAIL("DoStep after Terminate accepted");
    fmi2FreeInstance(a);
    fmi2FreeInstance(b);
    if (compared < n_steps / 4) FAIL("too few comparisons (%ld)", compared);
    if (n_warnings != injected) FAIL("%d warnings for %ld bad samples", n_warnings, injected);
    printf("ok: steps=%ld compared=%ld warnings=%d errors=%d\n", n_steps, compared,
           n_warnings, n_errors);
    return 0;
}

static int cmp(const void *x, const void *y) {
    double a = *(const double *)x, b = *(const double *)y;
    return (a > b) - (a < b);
}

static int bench(long n_steps, int reps) {
    fmi2Component c = start("bench");
    double *per = (double *)malloc(sizeof(double) * (size_t)reps), t = 0.0, sink = 0.0;
    const double ts = START_sample_period;
    fmi2Real u[9], q[9];
    int r;
    long n;
    if (!c || !per) FAIL("bench setup failed");
    for (r = 0; r < reps; r++) {
        struct timespec t0, t1;
        clock_gettime(CLOCK_MONOTONIC, &t0);
        for (n = 0; n < n_steps; n++, t += ts) {  /* every step applies one sample */
            inputs(n, u);
            fmi2SetReal(c, VR_IN, 9, u);
            if (fmi2DoStep(c, t, ts, fmi2True) != fmi2OK) FAIL("bench DoStep");
            fmi2GetReal(c, VR_Q, 9, q);
            sink += q[0];
        }
        clock_gettime(CLOCK_MONOTONIC, &t1);
        per[r] = ((t1.tv_sec - t0.tv_sec) * 1e9 + (t1.tv_nsec - t0.tv_nsec)) / n_steps;
    }
    qsort(per, (size_t)reps, sizeof *per, cmp);
    printf("doStep_ns_median=%.1f min=%.1f max=%.1f steps=%ld reps=%d (sink %g)\n",
           per[reps / 2], per[0], per[reps - 1], n_steps, reps, sink);
    free(per);
    fmi2Terminate(c);
    fmi2FreeInstance(c);
    return 0;
}

int main(int argc, char **argv) {
    long n = argc > 2 ? atol(argv[2]) : 100000;
    if (argc > 1 && strcmp(argv[1], "bench") == 0) return bench(n, argc > 3 ? atoi(argv[3]) : 7);
    return run(n);
}
