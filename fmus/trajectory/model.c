/* The scenario's external signals as a sampled source: the pose-target trajectory, the
 * external load step on the plate and the feedback switch (Fig 12).
 *
 * At each sample instant t (t_start + n T_s):
 *   pose target  P_ot(t) = a + (b - a) blend(s),  s = min(max(t / move_time, 0), 1)
 *                quintic: blend = s^3 (10 - 15 s + 6 s^2) (zero velocity and acceleration at
 *                both ends); linear: blend = s; move_time = 0: P_ot = b from the start
 *   load         w(t) = load if t >= load_on_time - 1e-9, else 0
 *   feedback     t >= feedback_on_time - 1e-9
 * The same operations in the same order as cosim.engine.scenario.quintic and the scenario's step
 * functions (numpy's float64, no fused multiply-add: -std=c99), so the values are equal to
 * the last bit. Bad parameters are refused by their setters; the outputs are always
 * finite. */
#include <math.h>
#include <string.h>

#include "model.h"

typedef char check_pose_vrs[(vr_zeta_target - vr_x_target == 5) ? 1 : -1];
typedef char check_wrench_vrs[(vr_t_oz - vr_f_ox == 5) ? 1 : -1];
typedef char check_start_vrs[(vr_zeta_start - vr_x_start == 5) ? 1 : -1];
typedef char check_end_vrs[(vr_zeta_end - vr_x_end == 5) ? 1 : -1];
typedef char check_load_vrs[(vr_t_oz_load - vr_f_ox_load == 5) ? 1 : -1];

/* The outputs at time t from the parameters. */
static void evaluate(ModelData *m, double t) {
    int i;
    if (m->move_time <= 0.0) {
        memcpy(m->pose, m->end, sizeof m->pose);
    } else {
        double s = fmin(fmax(t / m->move_time, 0.0), 1.0);
        double blend = m->profile == PROFILE_LINEAR ? s
                                                    : pow(s, 3.0) * (10.0 - 15.0 * s + 6.0 * s * s);
        for (i = 0; i < N_POSE; i++) m->pose[i] = m->start[i] + (m->end[i] - m->start[i]) * blend;
    }
    for (i = 0; i < N_WRENCH; i++)
        m->wrench[i] = t >= m->load_on_time - SWITCH_EPS ? m->load[i] : 0.0;
    m->feedback = t >= m->feedback_on_time - SWITCH_EPS;
}

void model_defaults(ModelData *m) {
    memset(m, 0, sizeof *m);
    m->sample_period = START_sample_period;
    m->start[0] = START_x_start;
    m->start[1] = START_y_start;
    m->start[2] = START_z_start;
    m->start[3] = START_xi_start;
    m->start[4] = START_eta_start;
    m->start[5] = START_zeta_start;
    m->end[0] = START_x_end;
    m->end[1] = START_y_end;
    m->end[2] = START_z_end;
    m->end[3] = START_xi_end;
    m->end[4] = START_eta_end;
    m->end[5] = START_zeta_end;
    m->move_time = START_move_time;
    m->profile = START_profile;
    m->load[0] = START_f_ox_load;
    m->load[1] = START_f_oy_load;
    m->load[2] = START_f_oz_load;
    m->load[3] = START_t_ox_load;
    m->load[4] = START_t_oy_load;
    m->load[5] = START_t_oz_load;
    m->load_on_time = START_load_on_time;
    m->feedback_on_time = START_feedback_on_time;
    evaluate(m, 0.0);
}

MStatus model_initialize(ModelData *m, double t, const Logger *log) {
    return model_sample(m, t, log);
}

MStatus model_sample(ModelData *m, double t, const Logger *log) {
    (void)log;
    evaluate(m, t);
    return M_OK;
}

/* ---- accessors: one switch per type, unknown references are errors ----------------- */

MStatus model_get_real(const ModelData *m, unsigned vr, double *value, const Logger *log) {
    switch (vr) {
    case vr_x_target: case vr_y_target: case vr_z_target:
    case vr_xi_target: case vr_eta_target: case vr_zeta_target:
        *value = m->pose[vr - vr_x_target]; return M_OK;
    case vr_f_ox: case vr_f_oy: case vr_f_oz: case vr_t_ox: case vr_t_oy: case vr_t_oz:
        *value = m->wrench[vr - vr_f_ox]; return M_OK;
    case vr_x_start: case vr_y_start: case vr_z_start:
    case vr_xi_start: case vr_eta_start: case vr_zeta_start:
        *value = m->start[vr - vr_x_start]; return M_OK;
    case vr_x_end: case vr_y_end: case vr_z_end:
    case vr_xi_end: case vr_eta_end: case vr_zeta_end:
        *value = m->end[vr - vr_x_end]; return M_OK;
    case vr_f_ox_load: case vr_f_oy_load: case vr_f_oz_load:
    case vr_t_ox_load: case vr_t_oy_load: case vr_t_oz_load:
        *value = m->load[vr - vr_f_ox_load]; return M_OK;
    case vr_move_time: *value = m->move_time; return M_OK;
    case vr_load_on_time: *value = m->load_on_time; return M_OK;
    case vr_feedback_on_time: *value = m->feedback_on_time; return M_OK;
    case vr_sample_period: *value = m->sample_period; return M_OK;
    default: return model_unexpected(vr, "Real", log);
    }
}

MStatus model_get_integer(const ModelData *m, unsigned vr, int *value, const Logger *log) {
    switch (vr) {
    case vr_profile: *value = m->profile; return M_OK;
    default: return model_unexpected(vr, "Integer", log);
    }
}

MStatus model_get_boolean(const ModelData *m, unsigned vr, int *value, const Logger *log) {
    switch (vr) {
    case vr_feedback: *value = m->feedback; return M_OK;
    default: return model_unexpected(vr, "Boolean", log);
    }
}

/* Store a fixed real parameter: refused after initialization and when outside its range.
 * Before initialization the outputs follow (the values at t = 0), so that an importer that
 * reads them in initialization mode sees the trajectory's start. */
static MStatus set_fixed(ModelData *m, double *slot, unsigned vr, double value, double lo,
                         const char *allowed, int initialized, const Logger *log) {
    if (initialized) return model_locked(vr, log);
    if (!isfinite(value) || value < lo) return model_refuse(vr, value, allowed, *slot, log);
    *slot = value;
    evaluate(m, 0.0);
    return M_OK;
}

MStatus model_set_real(ModelData *m, unsigned vr, double value, int initialized,
                       const Logger *log) {
    const char *finite = "it must be finite";
    switch (vr) {
    case vr_x_start: case vr_y_start: case vr_z_start:
    case vr_xi_start: case vr_eta_start: case vr_zeta_start:
        return set_fixed(m, &m->start[vr - vr_x_start], vr, value, -HUGE_VAL, finite,
                         initialized, log);
    case vr_x_end: case vr_y_end: case vr_z_end:
    case vr_xi_end: case vr_eta_end: case vr_zeta_end:
        return set_fixed(m, &m->end[vr - vr_x_end], vr, value, -HUGE_VAL, finite, initialized,
                         log);
    case vr_f_ox_load: case vr_f_oy_load: case vr_f_oz_load:
    case vr_t_ox_load: case vr_t_oy_load: case vr_t_oz_load:
        return set_fixed(m, &m->load[vr - vr_f_ox_load], vr, value, -HUGE_VAL, finite,
                         initialized, log);
    case vr_move_time:
        return set_fixed(m, &m->move_time, vr, value, 0.0, "it must be >= 0 and finite [s]",
                         initialized, log);
    case vr_load_on_time:
        return set_fixed(m, &m->load_on_time, vr, value, -HUGE_VAL, "it must be finite [s]",
                         initialized, log);
    case vr_feedback_on_time:
        return set_fixed(m, &m->feedback_on_time, vr, value, -HUGE_VAL,
                         "it must be finite [s]", initialized, log);
    case vr_sample_period:
        if (initialized) return model_locked(vr, log);
        if (!(value > 0.0 && isfinite(value)))
            return model_refuse(vr, value, "it must be positive and finite [s]",
                                m->sample_period, log);
        m->sample_period = value;
        return M_OK;
    case vr_time: case vr_x_target: case vr_y_target: case vr_z_target:
    case vr_xi_target: case vr_eta_target: case vr_zeta_target:
    case vr_f_ox: case vr_f_oy: case vr_f_oz: case vr_t_ox: case vr_t_oy: case vr_t_oz:
        return model_not_settable(vr, log);
    default: return model_unexpected(vr, "Real", log);
    }
}

MStatus model_set_integer(ModelData *m, unsigned vr, int value, int initialized,
                          const Logger *log) {
    switch (vr) {
    case vr_profile:
        if (initialized) return model_locked(vr, log);
        if (value != PROFILE_QUINTIC && value != PROFILE_LINEAR) {
            model_log(log, M_ERROR, "profile = %d is not allowed: it must be %d (quintic) or "
                      "%d (linear); keeping %d", value, PROFILE_QUINTIC, PROFILE_LINEAR,
                      m->profile);
            return M_ERROR;
        }
        m->profile = value;
        evaluate(m, 0.0);
        return M_OK;
    default: return model_unexpected(vr, "Integer", log);
    }
}

MStatus model_set_boolean(ModelData *m, unsigned vr, int value, int initialized,
                          const Logger *log) {
    (void)m; (void)value; (void)initialized;
    switch (vr) {
    case vr_feedback: return model_not_settable(vr, log);
    default: return model_unexpected(vr, "Boolean", log);
    }
}
