/* Memory-check driver of the FMI 3 glue: links model.c, cosimulation.c and fmi3Functions.c.
 *   driver_fmi3 run N   N doSteps of 5 ms on two instances, with bad input, misuse calls and
 *                       FMU state copies on the way. Exit status 0 when every check held. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "variables.h"

static int n_warnings, n_errors;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message) {
    (void)env; (void)category; (void)message;
    if (status == fmi3Warning) n_warnings++;
    if (status >= fmi3Error) n_errors++;
}

static const fmi3ValueReference VR_IN[9] = {vr_x_target, vr_y_target, vr_z_target,
                                            vr_xi_target, vr_eta_target, vr_zeta_target,
                                            vr_f_i1, vr_f_i2, vr_f_i3};
static const fmi3ValueReference VR_Q[9] = {
    vr_theta_11_target, vr_theta_12_target, vr_theta_21_target, vr_theta_22_target,
    vr_theta_31_target, vr_theta_32_target, vr_phi_1_target, vr_phi_2_target, vr_phi_3_target};

#define FAIL(...) do { fprintf(stderr, __VA_ARGS__); fputc('\n', stderr); return 1; } while (0)

static fmi3Instance start(const char *name) {
    fmi3Instance c = fmi3InstantiateCoSimulation(name, INSTANTIATION_TOKEN, "", fmi3False,
                                                 fmi3False, fmi3False, fmi3False, NULL, 0,
                                                 NULL, logger, NULL);
    if (!c) return NULL;
    if (fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0) != fmi3OK ||
        fmi3ExitInitializationMode(c) != fmi3OK) {
        fmi3FreeInstance(c);
        return NULL;
    }
    return c;
}

static void inputs(long n, double u[9]) {
    double t = 0.005 * n;
    u[0] = 0.02 * sin(1.3 * t); u[1] = 0.02 * cos(0.7 * t);
    u[2] = START_z_target + 0.01 * sin(2.1 * t);
    u[3] = 0.15 * sin(0.9 * t); u[4] = 0.2 * sin(1.7 * t); u[5] = 0.1 * cos(1.1 * t);
    u[6] = 20.0 * sin(3.1 * t); u[7] = 15.0 * cos(2.3 * t); u[8] = -10.0 * sin(4.7 * t);
}

static fmi3Status step(fmi3Instance c, double t, double h) {
    fmi3Boolean ev, term, early;
    fmi3Float64 last;
    return fmi3DoStep(c, t, h, fmi3True, &ev, &term, &early, &last);
}

int main(int argc, char **argv) {
    long n_steps = argc > 2 ? atol(argv[2]) : 100000, n, compared = 0, injected = 0;
    fmi3Instance a = start("a"), b = start("b");
    fmi3Float64 u[9], qa[9], qb[9], h = 0.005, t = 0.0, x;
    fmi3Int32 sa, sb;
    fmi3FMUState state = NULL;
    const fmi3ValueReference vr_st = vr_status, bad_vr = 4242;
    int i;
    if (!a || !b) FAIL("instantiation failed");
    for (n = 0; n < n_steps; n++, t += h) {
        inputs(n, u);
        if (fmi3SetFloat64(a, VR_IN, 9, u, 9) != fmi3OK) FAIL("SetFloat64 a");
        if (n % 1000 == 7) u[n % 9] = NAN, injected++;
        if (n % 1000 == 507) u[2] = 0.3, injected++;
        if (fmi3SetFloat64(b, VR_IN, 9, u, 9) != fmi3OK) FAIL("SetFloat64 b");
        if (step(a, t, h) != fmi3OK) FAIL("DoStep a at %g", t);
        if (step(b, t, h) > fmi3Warning) FAIL("DoStep b at %g", t);
        fmi3GetFloat64(a, VR_Q, 9, qa, 9);
        fmi3GetFloat64(b, VR_Q, 9, qb, 9);
        fmi3GetInt32(a, &vr_st, 1, &sa, 1);
        fmi3GetInt32(b, &vr_st, 1, &sb, 1);
        for (i = 0; i < 9; i++)
            if (!isfinite(qa[i]) || !isfinite(qb[i])) FAIL("non-finite output at %g", t);
        if (sa > ST_BOUNDED) FAIL("a held at %g (status %d)", t, (int)sa);
        if (sb <= ST_BOUNDED && n % 1000 > 520) {
            if (memcmp(qa, qb, sizeof qa) != 0) FAIL("instances differ at %g", t);
            compared++;
        }
        if (n % 10000 == 3) {
            if (step(a, t + 1.0, h) != fmi3Error) FAIL("wrong time accepted");
            if (step(a, t + h, 0.0) != fmi3Error) FAIL("zero step accepted");
            if (fmi3GetFloat64(a, &bad_vr, 1, &x, 1) != fmi3Error) FAIL("unknown vr accepted");
            if (fmi3GetFloat64(a, VR_Q, 9, qa, 3) != fmi3Error) FAIL("nValues accepted");
            if (fmi3GetFMUState(b, &state) != fmi3OK) FAIL("GetFMUState");
            if (fmi3SetFMUState(b, state) != fmi3OK) FAIL("SetFMUState");
        }
    }
    fmi3FreeFMUState(b, &state);
    if (fmi3Terminate(a) != fmi3OK || fmi3Terminate(b) != fmi3OK) FAIL("Terminate");
    if (step(a, t, h) != fmi3Error) FAIL("DoStep after Terminate accepted");
    fmi3FreeInstance(a);
    fmi3FreeInstance(b);
    if (compared < n_steps / 4) FAIL("too few comparisons (%ld)", compared);
    if (n_warnings != injected) FAIL("%d warnings for %ld bad samples", n_warnings, injected);
    printf("ok: steps=%ld compared=%ld warnings=%d errors=%d\n", n_steps, compared,
           n_warnings, n_errors);
    return 0;
}
