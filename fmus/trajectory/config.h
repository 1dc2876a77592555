/* Trajectory source FMU: the model data and the feature defines.
 *
 * The value-reference enum, the profile enum and the start values come from the generated
 * variables.h (fmus/trajectory/variables.py is the one table). SI units throughout. */
#ifndef CONFIG_H
#define CONFIG_H

#include "variables.h"

#define MODEL_IDENTIFIER Trajectory
#define N_POSE 6
#define N_WRENCH 6

/* Relative tolerance on time: communication points and sample instants. */
#define TIME_EPS 1e-9
/* Absolute tolerance of the switching times (the scenario's `t >= t_on - 1e-9`). */
#define SWITCH_EPS 1e-9

typedef struct {
    /* fixed parameters */
    double sample_period;          /* [s] */
    double start[N_POSE], end[N_POSE];  /* [m, rad] */
    double move_time;              /* [s], >= 0 */
    int profile;                   /* TrajectoryProfile */
    double load[N_WRENCH];         /* [N, N m] */
    double load_on_time;           /* [s] */
    double feedback_on_time;       /* [s] */
    /* outputs, held between samples */
    double pose[N_POSE];
    double wrench[N_WRENCH];
    int feedback;
} ModelData;

#endif
