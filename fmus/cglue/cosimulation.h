/* The co-simulation driver shared by fmi2Functions.c and fmi3Functions.c and by every C
 * model (the controller, the trajectory source): instance bookkeeping, FMI states, logging,
 * sample-and-hold stepping and FMU state copies. */
#ifndef COSIMULATION_H
#define COSIMULATION_H

#include "model.h"

/* FMI states as a bitmask: each API function lists the states it is allowed in. */
typedef enum {
    S_START_AND_END = 1 << 0,
    S_INSTANTIATED = 1 << 1,
    S_INITIALIZATION_MODE = 1 << 2,
    S_STEP_MODE = 1 << 3,
    S_TERMINATED = 1 << 4
} State;
/* An error status from a setter or DoStep refuses the offending value or call and leaves
 * the state unchanged, so the importer may correct it and go on, or terminate. */

struct Instance;
typedef void (*EmitFn)(struct Instance *inst, MStatus status, const char *category,
                       const char *message);

typedef struct Instance {
    ModelData m;
    State state;
    double start_time, time;  /* [s] */
    long next_sample;         /* index n of the next sample instant start_time + n T_s */
    char *name;
    int logging_on;
    EmitFn emit;              /* FMI-version specific logger call */
    const void *callbacks;    /* fmi2CallbackFunctions* or fmi3LogMessageCallback */
    void *env;                /* componentEnvironment / instanceEnvironment */
    Logger logger;            /* what the model logs through: routes to emit */
} Instance;

/* A snapshot for Get/SetFMUState. */
typedef struct {
    ModelData m;
    State state;
    double start_time, time;
    long next_sample;
} InstanceState;

Instance *cs_instantiate(const char *name, EmitFn emit, const void *callbacks, void *env,
                         int logging_on);
void cs_free(Instance *inst);
void cs_reset(Instance *inst);
const char *cs_state_name(State s);
void cs_log(Instance *inst, MStatus status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;
/* Reject a call not allowed in the current state: returns nonzero if rejected. */
int cs_reject(Instance *inst, const char *function, int allowed_states);

MStatus cs_exit_initialization(Instance *inst);
MStatus cs_do_step(Instance *inst, double t, double h);

MStatus cs_get_real(Instance *inst, unsigned vr, double *value);
MStatus cs_set_real(Instance *inst, unsigned vr, double value);
MStatus cs_get_integer(Instance *inst, unsigned vr, int *value);
MStatus cs_set_integer(Instance *inst, unsigned vr, int value);
MStatus cs_get_boolean(Instance *inst, unsigned vr, int *value);
MStatus cs_set_boolean(Instance *inst, unsigned vr, int value);

/* The error for a type this FMU has no variable of (String, Binary, Clock, Float32...). */
MStatus cs_no_such_variable(Instance *inst, unsigned vr, const char *type);

InstanceState *cs_get_state(Instance *inst, InstanceState *reuse);
void cs_set_state(Instance *inst, const InstanceState *s);
/* Serialized FMU state: a header (magic, the instantiation token, the snapshot's size) and
 * the snapshot's bytes, valid for an FMU of the same build only (the token says which). */
size_t cs_serialized_size(void);
MStatus cs_serialize(Instance *inst, const InstanceState *s, unsigned char *out, size_t size);
/* A new snapshot (or *reuse) from serialized bytes; NULL with an error logged if they are
 * not a state of this build. */
InstanceState *cs_deserialize(Instance *inst, const unsigned char *in, size_t size,
                              InstanceState *reuse);

#endif
