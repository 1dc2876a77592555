/* Controller FMU: value references, the model data and the feature defines.
 *
 * The value-reference enum, the status enum and the start values come from the generated
 * variables.h (controller/variables.py is the one table; `python -m fmus build`
 * writes the header next to the sources of the FMU). SI units throughout, except
 * the gains k_i_n_per_mm[] that the paper gives in N/mm (its "internal stiffness"). */
#ifndef CONFIG_H
#define CONFIG_H

#include "variables.h"

#define MODEL_IDENTIFIER Controller
#define N_LEGS 3
#define N_JOINTS 9

/* Relative tolerance on time: communication points and sample instants. */
#define TIME_EPS 1e-9

typedef struct {
    /* fixed parameters [m, rad, s] */
    double sample_period;
    double base_inradius, plate_circumradius, nominal_height;
    double motor_half_spacing, proximal_length, distal_length;
    double motor1_min, motor1_max, motor2_min, motor2_max, swing_min, swing_max;
    /* tunable parameters */
    double k_i_n_per_mm[N_LEGS];  /* [N/mm] at the edge; model.c converts with N_PER_MM */
    int feedback, redundant, integral;
    int law;                    /* LAW_PROPORTIONAL or LAW_ACCUMULATING (variables.h) */
    double integral_time;       /* [s] */
    double max_correction;      /* [m] */
    /* inputs */
    double pose[6];             /* x, y, z [m], xi, eta, zeta [rad] */
    double f[N_LEGS];           /* internal forces [N] */
    /* outputs, held between samples */
    double q[N_JOINTS];         /* joint targets [rad] */
    double dpi[N_LEGS];         /* applied internal displacement [m] */
    int status;                 /* ControllerStatus */
    /* state of the integral term [m] */
    double z[N_LEGS];
    /* state of the accumulating law: the bounded sum s_n of the corrections [m] */
    double s[N_LEGS];
} ModelData;

#endif
