/* Co-simulation driver shared by the FMI 2 and FMI 3 glue of every C model (see
 * cosimulation.h). */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "cosimulation.h"

/* The model's variable names, from its generated variables.h. */
static const char *const NAMES[] = VARIABLE_NAMES;

void model_log(const Logger *log, MStatus status, const char *fmt, ...) {
    char buf[512];
    va_list ap;
    if (!log || !log->fn) return;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    log->fn(log->ctx, status, buf);
}

const char *model_variable_name(unsigned vr) {
    return vr < N_VARIABLES ? NAMES[vr] : "?";
}

MStatus model_unexpected(unsigned vr, const char *type, const Logger *log) {
    if (vr < N_VARIABLES)
        model_log(log, M_ERROR, "variable %s (value reference %u) is not of type %s",
                  model_variable_name(vr), vr, type);
    else
        model_log(log, M_ERROR, "Unexpected value reference: %u", vr);
    return M_ERROR;
}

MStatus model_refuse(unsigned vr, double value, const char *allowed, double keep,
                     const Logger *log) {
    model_log(log, M_ERROR, "%s = %g is not allowed: %s; keeping %g", model_variable_name(vr),
              value, allowed, keep);
    return M_ERROR;
}

MStatus model_locked(unsigned vr, const Logger *log) {
    model_log(log, M_ERROR, "%s is a fixed parameter: set it before ExitInitializationMode",
              model_variable_name(vr));
    return M_ERROR;
}

MStatus model_not_settable(unsigned vr, const Logger *log) {
    model_log(log, M_ERROR, "variable %s (value reference %u) is an output or the time; it "
              "cannot be set", model_variable_name(vr), vr);
    return M_ERROR;
}

static void route(void *ctx, MStatus status, const char *message) {
    Instance *inst = (Instance *)ctx;
    if (status < M_WARNING && !inst->logging_on) return;  /* warnings and errors always */
    if (inst->emit)
        inst->emit(inst, status, status >= M_ERROR ? "logStatusError" :
                   status == M_WARNING ? "logStatusWarning" : "logEvents", message);
}

void cs_log(Instance *inst, MStatus status, const char *fmt, ...) {
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    route(inst, status, buf);
}

Instance *cs_instantiate(const char *name, EmitFn emit, const void *callbacks, void *env,
                         int logging_on) {
    Instance *inst = (Instance *)calloc(1, sizeof *inst);
    if (!inst) return NULL;
    inst->name = (char *)malloc(strlen(name ? name : "") + 1);
    if (!inst->name) {
        free(inst);
        return NULL;
    }
    strcpy(inst->name, name ? name : "");
    inst->emit = emit;
    inst->callbacks = callbacks;
    inst->env = env;
    inst->logging_on = logging_on;
    inst->logger.fn = route;
    inst->logger.ctx = inst;
    cs_reset(inst);
    return inst;
}

void cs_free(Instance *inst) {
    if (!inst) return;
    free(inst->name);
    free(inst);
}

void cs_reset(Instance *inst) {
    model_defaults(&inst->m);
    inst->state = S_INSTANTIATED;
    inst->start_time = inst->time = 0.0;
    inst->next_sample = 1;
}

const char *cs_state_name(State s) {
    switch (s) {
    case S_START_AND_END: return "StartAndEnd";
    case S_INSTANTIATED: return "Instantiated";
    case S_INITIALIZATION_MODE: return "InitializationMode";
    case S_STEP_MODE: return "StepMode";
    case S_TERMINATED: return "Terminated";
    default: return "?";
    }
}

int cs_reject(Instance *inst, const char *function, int allowed_states) {
    if (inst->state & allowed_states) return 0;
    cs_log(inst, M_ERROR, "%s: illegal call sequence: not allowed in state %s", function,
           cs_state_name(inst->state));
    return 1;
}

MStatus cs_exit_initialization(Instance *inst) {
    MStatus s = model_initialize(&inst->m, inst->start_time, &inst->logger);
    inst->time = inst->start_time;
    inst->next_sample = 1;
    return s;
}

/* Sample and hold: apply every sample instant t_n = start + n T_s with t < t_n <= t + h,
 * each from the inputs held over the step; the outputs at t + h are those of the latest. */
MStatus cs_do_step(Instance *inst, double t, double h) {
    const double ts = inst->m.sample_period;
    const double t_end = t + h;
    /* Relative to the time itself: a master summing steps drifts by ulps of t. */
    const double eps = TIME_EPS * fmax(fabs(t_end), ts);
    MStatus worst = M_OK;
    if (!(h > 0.0) || !isfinite(h)) {
        cs_log(inst, M_ERROR, "DoStep: communicationStepSize = %g is not allowed; it must be "
               "positive and finite", h);
        return M_ERROR;
    }
    if (!(fabs(t - inst->time) <= TIME_EPS * fmax(1.0, fabs(inst->time)))) {
        cs_log(inst, M_ERROR, "DoStep: currentCommunicationPoint = %.17g s does not match the "
               "FMU's time %.17g s", t, inst->time);
        return M_ERROR;
    }
    while (inst->start_time + inst->next_sample * ts <= t_end + eps) {
        MStatus s = model_sample(&inst->m, inst->start_time + inst->next_sample * ts,
                                 &inst->logger);
        if (s > worst) worst = s;
        inst->next_sample++;
    }
    inst->time = t_end;
    return worst;
}

/* What a get reads. In initialization mode the outputs are initial unknowns (FMI: a host may
 * read them there): the values ExitInitializationMode will give, from the parameters and
 * inputs set so far, taken on a copy (nothing is decided before ExitInitializationMode). */
static const ModelData *view(Instance *inst, ModelData *copy) {
    if (inst->state == S_INITIALIZATION_MODE) {
        const Logger quiet = {NULL, NULL};  /* its errors are ExitInitializationMode's */
        *copy = inst->m;
        if (model_initialize(copy, inst->start_time, &quiet) <= M_WARNING) return copy;
    }
    return &inst->m;
}

MStatus cs_get_real(Instance *inst, unsigned vr, double *value) {
    ModelData copy;
    if (vr == vr_time) {
        *value = inst->time;
        return M_OK;
    }
    return model_get_real(view(inst, &copy), vr, value, &inst->logger);
}

MStatus cs_set_real(Instance *inst, unsigned vr, double value) {
    return model_set_real(&inst->m, vr, value, inst->state == S_STEP_MODE, &inst->logger);
}

MStatus cs_get_integer(Instance *inst, unsigned vr, int *value) {
    ModelData copy;
    return model_get_integer(view(inst, &copy), vr, value, &inst->logger);
}

MStatus cs_set_integer(Instance *inst, unsigned vr, int value) {
    return model_set_integer(&inst->m, vr, value, inst->state == S_STEP_MODE, &inst->logger);
}

MStatus cs_get_boolean(Instance *inst, unsigned vr, int *value) {
    ModelData copy;
    return model_get_boolean(view(inst, &copy), vr, value, &inst->logger);
}

MStatus cs_set_boolean(Instance *inst, unsigned vr, int value) {
    return model_set_boolean(&inst->m, vr, value, inst->state == S_STEP_MODE, &inst->logger);
}

MStatus cs_no_such_variable(Instance *inst, unsigned vr, const char *type) {
    return model_unexpected(vr, type, &inst->logger);
}

InstanceState *cs_get_state(Instance *inst, InstanceState *reuse) {
    InstanceState *s = reuse ? reuse : (InstanceState *)malloc(sizeof *s);
    if (!s) {
        cs_log(inst, M_ERROR, "GetFMUState: out of memory");
        return NULL;
    }
    memset(s, 0, sizeof *s);  /* defined padding: the serialized bytes are reproducible */
    s->m = inst->m;
    s->state = inst->state;
    s->start_time = inst->start_time;
    s->time = inst->time;
    s->next_sample = inst->next_sample;
    return s;
}

void cs_set_state(Instance *inst, const InstanceState *s) {
    inst->m = s->m;
    inst->state = s->state;
    inst->start_time = s->start_time;
    inst->time = s->time;
    inst->next_sample = s->next_sample;
}

#define STATE_MAGIC "CSFMUST1"
#define TOKEN_LEN 64

typedef struct {
    char magic[8];
    char token[TOKEN_LEN];  /* INSTANTIATION_TOKEN, zero padded */
    unsigned long long size;  /* sizeof(InstanceState) */
} StateHeader;

size_t cs_serialized_size(void) { return sizeof(StateHeader) + sizeof(InstanceState); }

static void state_header(StateHeader *h) {
    memset(h, 0, sizeof *h);
    memcpy(h->magic, STATE_MAGIC, sizeof h->magic);
    strncpy(h->token, INSTANTIATION_TOKEN, TOKEN_LEN - 1);
    h->size = sizeof(InstanceState);
}

MStatus cs_serialize(Instance *inst, const InstanceState *s, unsigned char *out, size_t size) {
    StateHeader h;
    if (!s || !out) {
        cs_log(inst, M_ERROR, "SerializeFMUState: NULL state or buffer");
        return M_ERROR;
    }
    if (size < cs_serialized_size()) {
        cs_log(inst, M_ERROR, "SerializeFMUState: buffer of %lu bytes; the state needs %lu",
               (unsigned long)size, (unsigned long)cs_serialized_size());
        return M_ERROR;
    }
    state_header(&h);
    memcpy(out, &h, sizeof h);
    memcpy(out + sizeof h, s, sizeof *s);
    return M_OK;
}

InstanceState *cs_deserialize(Instance *inst, const unsigned char *in, size_t size,
                              InstanceState *reuse) {
    StateHeader want, got;
    InstanceState *s;
    if (!in || size != cs_serialized_size()) {
        cs_log(inst, M_ERROR, "DeserializeFMUState: %lu bytes; a state of this FMU has %lu",
               (unsigned long)(in ? size : 0), (unsigned long)cs_serialized_size());
        return NULL;
    }
    state_header(&want);
    memcpy(&got, in, sizeof got);
    if (memcmp(&want, &got, sizeof want) != 0) {
        cs_log(inst, M_ERROR, "DeserializeFMUState: not a state of this build (expected "
               "instantiation token %s)", INSTANTIATION_TOKEN);
        return NULL;
    }
    s = reuse ? reuse : (InstanceState *)malloc(sizeof *s);
    if (!s) {
        cs_log(inst, M_ERROR, "DeserializeFMUState: out of memory");
        return NULL;
    }
    memcpy(s, in + sizeof got, sizeof *s);
    return s;
}
