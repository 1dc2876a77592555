/* The internal-force correction law of Mimura, Onodera & Satani (2004), Fig 6, eq (22)-(25).
 *
 * One sample, from the pose target P_ot and the measured internal forces f_i:
 *   1. p_t = A_i(P_ot) = c + R a_i, R = Rz(zeta) Ry(eta) Rx(xi)       input-point targets
 *   2. u = K_i^-1 f_i                                                  eq (23)
 *      law = LAW_PROPORTIONAL (eq 23 read as recomputed every sample): dP_i = u;
 *      law = LAW_ACCUMULATING (df_i read as the increment): s_n = s_{n-1} + u, dP_i = s_n,
 *          s = 0 while the feedback is off (reset when it goes off);
 *      integral term (our extension of the proportional law, off by default):
 *          z_n = z_{n-1} + T_s u / T_I,   dP_i = u + z_n
 *      bound: if max|dP_i| > max_correction, dP_i is scaled down uniformly to it and the
 *      integrator is not advanced in that sample (conditional integration: anti-windup);
 *      the accumulating law stores the bounded sum (clamping: anti-windup);
 *      dp_i = G_i dP_i with G_i of the target triangle (G_i^T = rows 7-9 of G^T)  eq (22)
 *      p*_t = p_t - dp_i                                                eq (25)
 *   3. q_t = IK(p*_t): swing angle phi_i of each linkage plane, then the five-bar motors.
 * The Python reference is models.control (joint_targets, internal_correction);
 * tests/test_controller_law.py and tests/test_controller_laws.py hold the two together to
 * 1e-9 rad.
 * Bad input (non-finite, unreachable, joint limit, singular) holds the last valid targets
 * and reports a warning naming the input; the outputs never become NaN. */
#include <math.h>
#include <stdio.h>
#include <string.h>

#include "model.h"

#define PI 3.14159265358979323846
#define MSG_LEN 512

static const char *const JOINTS[N_JOINTS] = {"theta_11", "theta_12", "theta_21", "theta_22",
                                             "theta_31", "theta_32", "phi_1", "phi_2", "phi_3"};
static const double SIDE[2] = {-1.0, 1.0};           /* motor j at u = SIDE[j] d */
static const int SIDES[N_LEGS][2] = {{0, 1}, {0, 2}, {1, 2}};  /* f_i1, f_i2, f_i3 */

typedef char check_pose_vrs[(vr_zeta_target - vr_x_target == 5) ? 1 : -1];
typedef char check_force_vrs[(vr_f_i3 - vr_f_i1 == 2) ? 1 : -1];
typedef char check_joint_vrs[(vr_phi_3_target - vr_theta_11_target == 8) ? 1 : -1];
typedef char check_dpi_vrs[(vr_dP_i3 - vr_dP_i1 == 2) ? 1 : -1];
typedef char check_k_vrs[(vr_k_i3_n_per_mm - vr_k_i1_n_per_mm == 2) ? 1 : -1];

void model_defaults(ModelData *m) {
    memset(m, 0, sizeof *m);
    m->sample_period = START_sample_period;
    m->base_inradius = START_base_inradius;
    m->plate_circumradius = START_plate_circumradius;
    m->nominal_height = START_nominal_height;
    m->motor_half_spacing = START_motor_half_spacing;
    m->proximal_length = START_proximal_length;
    m->distal_length = START_distal_length;
    m->motor1_min = START_motor1_min;
    m->motor1_max = START_motor1_max;
    m->motor2_min = START_motor2_min;
    m->motor2_max = START_motor2_max;
    m->swing_min = START_swing_min;
    m->swing_max = START_swing_max;
    m->k_i_n_per_mm[0] = START_k_i1_n_per_mm;
    m->k_i_n_per_mm[1] = START_k_i2_n_per_mm;
    m->k_i_n_per_mm[2] = START_k_i3_n_per_mm;
    m->feedback = START_feedback;
    m->redundant = START_redundant;
    m->integral = START_integral;
    m->law = START_law;
    m->integral_time = START_integral_time;
    m->max_correction = START_max_correction;
    m->pose[0] = START_x_target;
    m->pose[1] = START_y_target;
    m->pose[2] = START_z_target;
    m->pose[3] = START_xi_target;
    m->pose[4] = START_eta_target;
    m->pose[5] = START_zeta_target;
    m->f[0] = START_f_i1;
    m->f[1] = START_f_i2;
    m->f[2] = START_f_i3;
}

/* ---- geometry (models/geometry.py) ------------------------------------------------- */

typedef struct {
    double mid[N_LEGS][3], e[N_LEGS][3], out[N_LEGS][3], a[N_LEGS][3];
} Frames;

static double dot3(const double *a, const double *b) {
    return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

static void frames(const ModelData *m, Frames *fr) {
    double b[N_LEGS][3], rb = 2.0 * m->base_inradius;
    int i, c;
    for (i = 0; i < N_LEGS; i++) {
        double ang_b = PI + (2.0 * PI / 3.0) * i, ang_a = (2.0 * PI / 3.0) * i;
        b[i][0] = rb * cos(ang_b); b[i][1] = rb * sin(ang_b); b[i][2] = 0.0;
        fr->a[i][0] = m->plate_circumradius * cos(ang_a);
        fr->a[i][1] = m->plate_circumradius * sin(ang_a);
        fr->a[i][2] = 0.0;
    }
    for (i = 0; i < N_LEGS; i++) {
        int j = (i + 1) % N_LEGS, k = (i + 2) % N_LEGS;
        double d[3], nd, nm;
        for (c = 0; c < 3; c++) {
            fr->mid[i][c] = 0.5 * (b[j][c] + b[k][c]);
            d[c] = b[k][c] - b[j][c];
        }
        nd = sqrt(dot3(d, d));
        nm = sqrt(dot3(fr->mid[i], fr->mid[i]));
        for (c = 0; c < 3; c++) {
            fr->e[i][c] = d[c] / nd;
            fr->out[i][c] = fr->mid[i][c] / nm;
        }
    }
}

static void matmul3(const double a[3][3], const double b[3][3], double r[3][3]) {
    int i, j;
    for (i = 0; i < 3; i++)
        for (j = 0; j < 3; j++) r[i][j] = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
}

static void input_points(const Frames *fr, const double pose[6], double pts[N_LEGS][3]) {
    double cx = cos(pose[3]), sx = sin(pose[3]), cy = cos(pose[4]), sy = sin(pose[4]);
    double cz = cos(pose[5]), sz = sin(pose[5]);
    const double rx[3][3] = {{1.0, 0.0, 0.0}, {0.0, cx, -sx}, {0.0, sx, cx}};
    const double ry[3][3] = {{cy, 0.0, sy}, {0.0, 1.0, 0.0}, {-sy, 0.0, cy}};
    const double rz[3][3] = {{cz, -sz, 0.0}, {sz, cz, 0.0}, {0.0, 0.0, 1.0}};
    double t[3][3], r[3][3];
    int i, c;
    matmul3(rz, ry, t);
    matmul3(t, rx, r);
    for (i = 0; i < N_LEGS; i++)
        for (c = 0; c < 3; c++) pts[i][c] = pose[c] + dot3(fr->a[i], r[c]);
}

/* ---- inverse kinematics (models/kinematics.py joints_from_points) ------------------ */

static int joints_from_points(const ModelData *m, const Frames *fr, double p[N_LEGS][3],
                              double q[N_JOINTS], char *why, size_t n) {
    const double l1 = m->proximal_length, l2 = m->distal_length;
    const double lo[N_JOINTS] = {m->motor1_min, m->motor2_min, m->motor1_min, m->motor2_min,
                                 m->motor1_min, m->motor2_min, m->swing_min, m->swing_min,
                                 m->swing_min};
    const double hi[N_JOINTS] = {m->motor1_max, m->motor2_max, m->motor1_max, m->motor2_max,
                                 m->motor1_max, m->motor2_max, m->swing_max, m->swing_max,
                                 m->swing_max};
    double u[N_LEGS], v[N_LEGS];
    int i, j, c;
    for (i = 0; i < N_LEGS; i++) {
        double rel[3], w[3];
        for (c = 0; c < 3; c++) rel[c] = p[i][c] - fr->mid[i][c];
        u[i] = dot3(rel, fr->e[i]);
        for (c = 0; c < 3; c++) w[c] = rel[c] - u[i] * fr->e[i][c];
        v[i] = sqrt(dot3(w, w));
        if (v[i] < 1e-9) {
            snprintf(why, n, "input point A_%d lies on the swing axis of leg %d (distance "
                     "%.3g m): its linkage plane (swing phi_%d) is undefined", i + 1, i + 1,
                     v[i], i + 1);
            return ST_HELD_SINGULAR;
        }
        q[6 + i] = atan2(dot3(w, fr->out[i]), w[2]);
    }
    for (i = 0; i < N_LEGS; i++) {
        for (j = 0; j < 2; j++) {
            double du = u[i] - SIDE[j] * m->motor_half_spacing, dv = v[i];
            double dist = hypot(du, dv);
            double cos_b = (l1 * l1 + dist * dist - l2 * l2) / (2.0 * l1 * fmax(dist, 1e-300));
            double alpha, beta;
            if (!(cos_b >= -1.0 && cos_b <= 1.0)) {
                snprintf(why, n, "leg %d, motor %d: input point at %.2f mm from the motor; "
                         "reachable %.2f .. %.2f mm", i + 1, j + 1, dist * 1e3,
                         fabs(l2 - l1) * 1e3, (l1 + l2) * 1e3);
                return ST_HELD_UNREACHABLE;
            }
            alpha = atan2(dv, du);
            beta = acos(cos_b);
            q[2 * i + j] = j == 0 ? alpha + beta : alpha - beta;
        }
    }
    for (i = 0; i < N_JOINTS; i++) {
        if (!(q[i] >= lo[i] && q[i] <= hi[i])) {
            snprintf(why, n, "joint %s = %.3f deg is outside its range [%g, %g] deg",
                     JOINTS[i], q[i] * 180.0 / PI, lo[i] * 180.0 / PI,
                     hi[i] * 180.0 / PI);
            return ST_HELD_JOINT_LIMIT;
        }
    }
    return ST_OK;
}

/* ---- the law ------------------------------------------------------------------------ */

/* p*_t = p_t - G_i dP_i, G_i^T rows: e_jk at A_j, -e_jk at A_k (models/statics.py). */
static int correct_points(double p[N_LEGS][3], const double dpi[N_LEGS], char *why,
                          size_t n) {
    double e[N_LEGS][3], dp[N_LEGS][3] = {{0.0}};
    int r, c;
    for (r = 0; r < N_LEGS; r++) {
        int j = SIDES[r][0], k = SIDES[r][1];
        double d[3], len;
        for (c = 0; c < 3; c++) d[c] = p[k][c] - p[j][c];
        len = sqrt(dot3(d, d));
        if (!(len > 1e-12)) {
            snprintf(why, n, "input points A_%d and A_%d coincide (distance %.3g m): side "
                     "%d%d has no direction", j + 1, k + 1, len, j + 1, k + 1);
            return ST_HELD_SINGULAR;
        }
        for (c = 0; c < 3; c++) e[r][c] = d[c] / len;
    }
    for (r = 0; r < N_LEGS; r++) {
        int j = SIDES[r][0], k = SIDES[r][1];
        for (c = 0; c < 3; c++) {
            dp[j][c] += e[r][c] * dpi[r];
            dp[k][c] -= e[r][c] * dpi[r];
        }
    }
    for (r = 0; r < N_LEGS; r++)
        for (c = 0; c < 3; c++) p[r][c] -= dp[r][c];
    return ST_OK;
}

MStatus model_sample(ModelData *m, double t, const Logger *log) {
    double u[N_LEGS], zc[N_LEGS] = {0.0}, d[N_LEGS] = {0.0}, p[N_LEGS][3], q[N_JOINTS];
    const int accumulating = m->feedback && m->law == LAW_ACCUMULATING;
    char why[MSG_LEN];
    int i, code, bounded = 0;
    Frames fr;
    (void)t;  /* the law does not depend on the sample instant */
    for (i = 0; i < 6 + N_LEGS; i++) {
        double x = i < 6 ? m->pose[i] : m->f[i - 6];
        if (!isfinite(x)) {
            m->status = ST_HELD_NONFINITE;
            model_log(log, M_WARNING, "input %s = %g is not finite; holding the last valid "
                      "joint targets", model_variable_name(vr_x_target + i), x);
            return M_WARNING;
        }
    }
    if (m->feedback) {
        double peak = 0.0;
        for (i = 0; i < N_LEGS; i++) {
            u[i] = m->f[i] / (m->k_i_n_per_mm[i] * N_PER_MM);
            if (m->integral) zc[i] = m->z[i] + m->sample_period * u[i] / m->integral_time;
            d[i] = accumulating ? m->s[i] + u[i] : u[i] + zc[i];
            peak = fmax(peak, fabs(d[i]));
        }
        if (peak > m->max_correction) {
            for (i = 0; i < N_LEGS; i++) d[i] = d[i] * (m->max_correction / peak);
            bounded = 1;
        }
    }
    frames(m, &fr);
    input_points(&fr, m->pose, p);
    code = correct_points(p, d, why, sizeof why);
    if (code == ST_OK) code = joints_from_points(m, &fr, p, q, why, sizeof why);
    if (code != ST_OK) {
        m->status = code;
        model_log(log, M_WARNING, "pose target (x_target, y_target, z_target, xi_target, "
                  "eta_target, zeta_target) = (%.6g m, %.6g m, %.6g m, %.6g rad, %.6g rad, "
                  "%.6g rad) with f_i = (%.6g, %.6g, %.6g) N: %s; holding the last valid "
                  "joint targets", m->pose[0], m->pose[1], m->pose[2], m->pose[3],
                  m->pose[4], m->pose[5], m->f[0], m->f[1], m->f[2], why);
        return M_WARNING;
    }
    memcpy(m->q, q, sizeof q);
    memcpy(m->dpi, d, sizeof d);
    if (!bounded) memcpy(m->z, zc, sizeof zc);  /* zc = 0 unless feedback and integral */
    if (accumulating) memcpy(m->s, d, sizeof d);  /* the bounded sum */
    else memset(m->s, 0, sizeof m->s);
    m->status = bounded ? ST_BOUNDED : ST_OK;
    return M_OK;
}

/* ---- parameters -------------------------------------------------------------------- */

static MStatus check_range(const char *name, double lo, double hi, const Logger *log) {
    if (lo < hi) return M_OK;
    model_log(log, M_ERROR, "joint limits: %s_min = %g rad must be below %s_max = %g rad",
              name, lo, name, hi);
    return M_ERROR;
}

MStatus model_initialize(ModelData *m, double t, const Logger *log) {
    const double nominal[6] = {0.0, 0.0, m->nominal_height, 0.0, 0.0, 0.0};
    double p[N_LEGS][3];
    char why[MSG_LEN];
    Frames fr;
    if (check_range("motor1", m->motor1_min, m->motor1_max, log) != M_OK ||
        check_range("motor2", m->motor2_min, m->motor2_max, log) != M_OK ||
        check_range("swing", m->swing_min, m->swing_max, log) != M_OK)
        return M_ERROR;
    if (!(m->plate_circumradius < 2.0 * m->base_inradius)) {
        model_log(log, M_ERROR, "plate_circumradius = %g m must be below the base "
                  "circumradius 2 base_inradius = %g m", m->plate_circumradius,
                  2.0 * m->base_inradius);
        return M_ERROR;
    }
    frames(m, &fr);
    input_points(&fr, nominal, p);
    if (joints_from_points(m, &fr, p, m->q, why, sizeof why) != ST_OK) {
        model_log(log, M_ERROR, "the nominal pose (0, 0, nominal_height = %g m) has no valid "
                  "joint targets with these parameters: %s", m->nominal_height, why);
        return M_ERROR;
    }
    memset(m->dpi, 0, sizeof m->dpi);
    memset(m->z, 0, sizeof m->z);
    memset(m->s, 0, sizeof m->s);
    m->status = ST_OK;
    {
        /* The start's sample gives the outputs (the initial unknowns: what the first sample
         * of the inputs set so far yields) but sums nothing: the first step's sample takes
         * the same measurement (Gauss-Seidel: the one at the start) and is the first to
         * count, so neither the integral nor the accumulating sum counts it twice. */
        MStatus st = model_sample(m, t, log);
        memset(m->z, 0, sizeof m->z);
        memset(m->s, 0, sizeof m->s);
        return st;
    }
}

/* ---- accessors: one switch per type, unknown references are errors ----------------- */

MStatus model_get_real(const ModelData *m, unsigned vr, double *value, const Logger *log) {
    switch (vr) {
    case vr_x_target: case vr_y_target: case vr_z_target:
    case vr_xi_target: case vr_eta_target: case vr_zeta_target:
        *value = m->pose[vr - vr_x_target]; return M_OK;
    case vr_f_i1: case vr_f_i2: case vr_f_i3: *value = m->f[vr - vr_f_i1]; return M_OK;
    case vr_theta_11_target: case vr_theta_12_target: case vr_theta_21_target:
    case vr_theta_22_target: case vr_theta_31_target: case vr_theta_32_target:
    case vr_phi_1_target: case vr_phi_2_target: case vr_phi_3_target:
        *value = m->q[vr - vr_theta_11_target]; return M_OK;
    case vr_dP_i1: case vr_dP_i2: case vr_dP_i3: *value = m->dpi[vr - vr_dP_i1]; return M_OK;
    case vr_k_i1_n_per_mm: case vr_k_i2_n_per_mm: case vr_k_i3_n_per_mm:
        *value = m->k_i_n_per_mm[vr - vr_k_i1_n_per_mm]; return M_OK;
    case vr_integral_time: *value = m->integral_time; return M_OK;
    case vr_max_correction: *value = m->max_correction; return M_OK;
    case vr_sample_period: *value = m->sample_period; return M_OK;
    case vr_base_inradius: *value = m->base_inradius; return M_OK;
    case vr_plate_circumradius: *value = m->plate_circumradius; return M_OK;
    case vr_nominal_height: *value = m->nominal_height; return M_OK;
    case vr_motor_half_spacing: *value = m->motor_half_spacing; return M_OK;
    case vr_proximal_length: *value = m->proximal_length; return M_OK;
    case vr_distal_length: *value = m->distal_length; return M_OK;
    case vr_motor1_min: *value = m->motor1_min; return M_OK;
    case vr_motor1_max: *value = m->motor1_max; return M_OK;
    case vr_motor2_min: *value = m->motor2_min; return M_OK;
    case vr_motor2_max: *value = m->motor2_max; return M_OK;
    case vr_swing_min: *value = m->swing_min; return M_OK;
    case vr_swing_max: *value = m->swing_max; return M_OK;
    default: return model_unexpected(vr, "Real", log);
    }
}

MStatus model_get_integer(const ModelData *m, unsigned vr, int *value, const Logger *log) {
    switch (vr) {
    case vr_status: *value = m->status; return M_OK;
    case vr_law: *value = m->law; return M_OK;
    default: return model_unexpected(vr, "Integer", log);
    }
}

MStatus model_get_boolean(const ModelData *m, unsigned vr, int *value, const Logger *log) {
    switch (vr) {
    case vr_swings_driven: *value = m->redundant; return M_OK;
    case vr_feedback: *value = m->feedback; return M_OK;
    case vr_redundant: *value = m->redundant; return M_OK;
    case vr_integral: *value = m->integral; return M_OK;
    default: return model_unexpected(vr, "Boolean", log);
    }
}

/* Store a fixed parameter: refused after initialization and when outside its range. */
static MStatus set_fixed(double *slot, unsigned vr, double value, int positive, int initialized,
                         const Logger *log) {
    if (initialized) return model_locked(vr, log);
    if (!isfinite(value) || (positive && !(value > 0.0)))
        return model_refuse(vr, value, positive ? "it must be positive and finite" :
                            "it must be finite", *slot, log);
    *slot = value;
    return M_OK;
}

MStatus model_set_real(ModelData *m, unsigned vr, double value, int initialized,
                       const Logger *log) {
    switch (vr) {
    case vr_x_target: case vr_y_target: case vr_z_target:
    case vr_xi_target: case vr_eta_target: case vr_zeta_target:
        m->pose[vr - vr_x_target] = value; return M_OK;  /* checked at the sample */
    case vr_f_i1: case vr_f_i2: case vr_f_i3: m->f[vr - vr_f_i1] = value; return M_OK;
    case vr_k_i1_n_per_mm: case vr_k_i2_n_per_mm: case vr_k_i3_n_per_mm: {
        double *k = &m->k_i_n_per_mm[vr - vr_k_i1_n_per_mm];
        if (!(value > K_I_LO_N_PER_MM && value <= K_I_HI_N_PER_MM))  /* NaN fails too */
            return model_refuse(vr, value, "it must be in " K_I_RANGE " [N/mm]", *k, log);
        *k = value; return M_OK;
    }
    case vr_integral_time:
        if (!(value > 0.0 && isfinite(value)))
            return model_refuse(vr, value, "it must be positive and finite [s]",
                                m->integral_time, log);
        m->integral_time = value; return M_OK;
    case vr_max_correction:
        if (!(value > 0.0))
            return model_refuse(vr, value, "it must be positive [m] (inf: no bound)",
                                m->max_correction, log);
        m->max_correction = value; return M_OK;
    case vr_sample_period: return set_fixed(&m->sample_period, vr, value, 1, initialized, log);
    case vr_base_inradius: return set_fixed(&m->base_inradius, vr, value, 1, initialized, log);
    case vr_plate_circumradius:
        return set_fixed(&m->plate_circumradius, vr, value, 1, initialized, log);
    case vr_nominal_height: return set_fixed(&m->nominal_height, vr, value, 1, initialized, log);
    case vr_motor_half_spacing:
        return set_fixed(&m->motor_half_spacing, vr, value, 0, initialized, log);
    case vr_proximal_length:
        return set_fixed(&m->proximal_length, vr, value, 1, initialized, log);
    case vr_distal_length: return set_fixed(&m->distal_length, vr, value, 1, initialized, log);
    case vr_motor1_min: return set_fixed(&m->motor1_min, vr, value, 0, initialized, log);
    case vr_motor1_max: return set_fixed(&m->motor1_max, vr, value, 0, initialized, log);
    case vr_motor2_min: return set_fixed(&m->motor2_min, vr, value, 0, initialized, log);
    case vr_motor2_max: return set_fixed(&m->motor2_max, vr, value, 0, initialized, log);
    case vr_swing_min: return set_fixed(&m->swing_min, vr, value, 0, initialized, log);
    case vr_swing_max: return set_fixed(&m->swing_max, vr, value, 0, initialized, log);
    case vr_time: case vr_theta_11_target: case vr_theta_12_target: case vr_theta_21_target:
    case vr_theta_22_target: case vr_theta_31_target: case vr_theta_32_target:
    case vr_phi_1_target: case vr_phi_2_target: case vr_phi_3_target:
    case vr_dP_i1: case vr_dP_i2: case vr_dP_i3:
        return model_not_settable(vr, log);
    default: return model_unexpected(vr, "Real", log);
    }
}

MStatus model_set_integer(ModelData *m, unsigned vr, int value, int initialized,
                          const Logger *log) {
    (void)initialized;
    switch (vr) {
    case vr_law:
        if (value != LAW_PROPORTIONAL && value != LAW_ACCUMULATING)
            return model_refuse(vr, value, "it must be " LAW_TEXT, m->law, log);
        if (value == LAW_ACCUMULATING && m->integral) {
            model_log(log, M_ERROR, "law = %d (accumulating) is not allowed with integral = "
                      "true: the integral term extends the proportional law only; set "
                      "integral = false first; keeping law = %d", value, m->law);
            return M_ERROR;
        }
        if (value != m->law) memset(m->s, 0, sizeof m->s);  /* a new law starts from zero */
        m->law = value; return M_OK;
    case vr_status: return model_not_settable(vr, log);
    default: return model_unexpected(vr, "Integer", log);
    }
}

MStatus model_set_boolean(ModelData *m, unsigned vr, int value, int initialized,
                          const Logger *log) {
    (void)initialized;
    switch (vr) {
    case vr_feedback:
        m->feedback = value != 0;
        if (!m->feedback) {
            memset(m->z, 0, sizeof m->z);
            memset(m->s, 0, sizeof m->s);
        }
        return M_OK;
    case vr_redundant: m->redundant = value != 0; return M_OK;
    case vr_integral:
        if (value && m->law != LAW_PROPORTIONAL) {
            model_log(log, M_ERROR, "integral = true is not allowed with law = %d: the "
                      "integral term extends the proportional law (law = %d) only; keeping "
                      "integral = false", m->law, LAW_PROPORTIONAL);
            return M_ERROR;
        }
        m->integral = value != 0; if (!m->integral) memset(m->z, 0, sizeof m->z);
        return M_OK;
    case vr_swings_driven: return model_not_settable(vr, log);
    default: return model_unexpected(vr, "Boolean", log);
    }
}
