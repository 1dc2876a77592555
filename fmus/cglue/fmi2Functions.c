/* FMI 2.0 co-simulation interface of a C model (the model
 * sees no FMI type; model.h is its interface).
 * Every function enters through BEGIN, which rejects a call that is illegal in the current
 * state; functions that loop leave through TERMINATE with the worst status seen. */
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "cosimulation.h"

#define UNUSED(x) (void)(x)

#define M_ALL (S_INSTANTIATED | S_INITIALIZATION_MODE | S_STEP_MODE | S_TERMINATED)
#define M_GET (S_INITIALIZATION_MODE | S_STEP_MODE | S_TERMINATED)
#define M_SET (S_INSTANTIATED | S_INITIALIZATION_MODE | S_STEP_MODE)

#define BEGIN(F, MASK)                                         \
    Instance *inst = (Instance *)c;                            \
    MStatus status = M_OK;                                     \
    UNUSED(status);                                            \
    if (!inst) return fmi2Error;                               \
    if (cs_reject(inst, "fmi2" #F, (MASK))) return fmi2Error;

#define CHECK(expr)                                            \
    do {                                                       \
        MStatus s_ = (expr);                                   \
        if (s_ > status) status = s_;                          \
        if (status >= M_ERROR) goto TERMINATE;                 \
    } while (0)

#define CHECK_ARRAYS(F, vr, value, nvr)                                                    \
    if ((nvr) > 0 && (!(vr) || !(value))) {                                               \
        cs_log(inst, M_ERROR, "fmi2" #F ": NULL value reference or value array");          \
        return fmi2Error;                                                                  \
    }

static void emit(Instance *inst, MStatus status, const char *category, const char *message) {
    const fmi2CallbackFunctions *f = (const fmi2CallbackFunctions *)inst->callbacks;
    if (f && f->logger)
        f->logger(f->componentEnvironment, inst->name, (fmi2Status)status, category, message);
}

static MStatus unsupported(Instance *inst, const char *function) {
    cs_log(inst, M_ERROR, "%s is not supported by this FMU", function);
    return M_ERROR;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t nCategories,
                               const fmi2String categories[]) {
    BEGIN(SetDebugLogging, M_ALL)
    UNUSED(nCategories); UNUSED(categories);
    inst->logging_on = loggingOn;
    return (fmi2Status)status;
}

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    Instance *inst;
    UNUSED(fmuResourceLocation); UNUSED(visible);
    if (!functions || !functions->logger) return NULL;
    if (!instanceName || !*instanceName) {
        functions->logger(functions->componentEnvironment, "?", fmi2Error, "logStatusError",
                          "fmi2Instantiate: missing instance name");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                          "logStatusError", "fmi2Instantiate: only co-simulation is supported");
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, INSTANTIATION_TOKEN) != 0) {
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                          "logStatusError", "fmi2Instantiate: wrong GUID (expected "
                          INSTANTIATION_TOKEN ")");
        return NULL;
    }
    inst = cs_instantiate(instanceName, emit, functions, functions->componentEnvironment,
                          loggingOn);
    if (!inst)
        functions->logger(functions->componentEnvironment, instanceName, fmi2Error,
                          "logStatusError", "fmi2Instantiate: out of memory");
    return inst;
}

void fmi2FreeInstance(fmi2Component c) { cs_free((Instance *)c); }

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    BEGIN(SetupExperiment, S_INSTANTIATED)
    UNUSED(toleranceDefined); UNUSED(tolerance); UNUSED(stopTimeDefined); UNUSED(stopTime);
    inst->start_time = inst->time = startTime;
    return (fmi2Status)status;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    BEGIN(EnterInitializationMode, S_INSTANTIATED)
    inst->state = S_INITIALIZATION_MODE;
    return (fmi2Status)status;
}

fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    BEGIN(ExitInitializationMode, S_INITIALIZATION_MODE)
    status = cs_exit_initialization(inst);
    if (status < M_ERROR) inst->state = S_STEP_MODE;
    return (fmi2Status)status;
}

fmi2Status fmi2Terminate(fmi2Component c) {
    BEGIN(Terminate, S_STEP_MODE)
    inst->state = S_TERMINATED;
    return (fmi2Status)status;
}

fmi2Status fmi2Reset(fmi2Component c) {
    BEGIN(Reset, M_ALL)
    cs_reset(inst);
    return (fmi2Status)status;
}

fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       fmi2Real value[]) {
    size_t i;
    BEGIN(GetReal, M_GET)
    CHECK_ARRAYS(GetReal, vr, value, nvr)
    for (i = 0; i < nvr; i++) CHECK(cs_get_real(inst, vr[i], &value[i]));
TERMINATE:
    return (fmi2Status)status;
}

fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Integer value[]) {
    size_t i;
    BEGIN(GetInteger, M_GET)
    CHECK_ARRAYS(GetInteger, vr, value, nvr)
    for (i = 0; i < nvr; i++) CHECK(cs_get_integer(inst, vr[i], &value[i]));
TERMINATE:
    return (fmi2Status)status;
}

fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          fmi2Boolean value[]) {
    size_t i;
    BEGIN(GetBoolean, M_GET)
    CHECK_ARRAYS(GetBoolean, vr, value, nvr)
    for (i = 0; i < nvr; i++) CHECK(cs_get_boolean(inst, vr[i], &value[i]));
TERMINATE:
    return (fmi2Status)status;
}

fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         fmi2String value[]) {
    BEGIN(GetString, M_GET)
    CHECK_ARRAYS(GetString, vr, value, nvr)
    return nvr > 0 ? (fmi2Status)cs_no_such_variable(inst, vr[0], "String") : fmi2OK;
}

fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                       const fmi2Real value[]) {
    size_t i;
    BEGIN(SetReal, M_SET)
    CHECK_ARRAYS(SetReal, vr, value, nvr)
    for (i = 0; i < nvr; i++) CHECK(cs_set_real(inst, vr[i], value[i]));
TERMINATE:
    return (fmi2Status)status;
}

fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Integer value[]) {
    size_t i;
    BEGIN(SetInteger, M_SET)
    CHECK_ARRAYS(SetInteger, vr, value, nvr)
    for (i = 0; i < nvr; i++) CHECK(cs_set_integer(inst, vr[i], value[i]));
TERMINATE:
    return (fmi2Status)status;
}

fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                          const fmi2Boolean value[]) {
    size_t i;
    BEGIN(SetBoolean, M_SET)
    CHECK_ARRAYS(SetBoolean, vr, value, nvr)
    for (i = 0; i < nvr; i++) CHECK(cs_set_boolean(inst, vr[i], value[i]));
TERMINATE:
    return (fmi2Status)status;
}

fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                         const fmi2String value[]) {
    BEGIN(SetString, M_SET)
    CHECK_ARRAYS(SetString, vr, value, nvr)
    return nvr > 0 ? (fmi2Status)cs_no_such_variable(inst, vr[0], "String") : fmi2OK;
}

fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    BEGIN(GetFMUstate, M_ALL)
    if (!FMUstate) return fmi2Error;
    *FMUstate = cs_get_state(inst, (InstanceState *)*FMUstate);
    return *FMUstate ? fmi2OK : fmi2Error;
}

fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate) {
    BEGIN(SetFMUstate, M_ALL)
    if (!FMUstate) {
        cs_log(inst, M_ERROR, "fmi2SetFMUstate: NULL state");
        return fmi2Error;
    }
    cs_set_state(inst, (const InstanceState *)FMUstate);
    return (fmi2Status)status;
}

fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate) {
    BEGIN(FreeFMUstate, M_ALL)
    if (FMUstate) {
        free(*FMUstate);
        *FMUstate = NULL;
    }
    return (fmi2Status)status;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate, size_t *size) {
    BEGIN(SerializedFMUstateSize, M_ALL)
    if (!FMUstate || !size) {
        cs_log(inst, M_ERROR, "fmi2SerializedFMUstateSize: NULL state or size");
        return fmi2Error;
    }
    *size = cs_serialized_size();
    return (fmi2Status)status;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate, fmi2Byte serialized[],
                                 size_t size) {
    BEGIN(SerializeFMUstate, M_ALL)
    return (fmi2Status)cs_serialize(inst, (const InstanceState *)FMUstate,
                                    (unsigned char *)serialized, size);
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serialized[], size_t size,
                                   fmi2FMUstate *FMUstate) {
    InstanceState *s;
    BEGIN(DeSerializeFMUstate, M_ALL)
    if (!FMUstate) return fmi2Error;
    s = cs_deserialize(inst, (const unsigned char *)serialized, size,
                       (InstanceState *)*FMUstate);
    if (!s) return fmi2Error;
    *FMUstate = s;
    return (fmi2Status)status;
}

fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference vUnknown_ref[],
                                        size_t nUnknown, const fmi2ValueReference vKnown_ref[],
                                        size_t nKnown, const fmi2Real dvKnown[],
                                        fmi2Real dvUnknown[]) {
    BEGIN(GetDirectionalDerivative, M_ALL)
    UNUSED(vUnknown_ref); UNUSED(nUnknown); UNUSED(vKnown_ref); UNUSED(nKnown);
    UNUSED(dvKnown); UNUSED(dvUnknown);
    return (fmi2Status)unsupported(inst, "fmi2GetDirectionalDerivative");
}

fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t nvr, const fmi2Integer order[],
                                       const fmi2Real value[]) {
    BEGIN(SetRealInputDerivatives, M_ALL)
    UNUSED(vr); UNUSED(nvr); UNUSED(order); UNUSED(value);
    return (fmi2Status)unsupported(inst, "fmi2SetRealInputDerivatives");
}

fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t nvr, const fmi2Integer order[],
                                        fmi2Real value[]) {
    BEGIN(GetRealOutputDerivatives, M_ALL)
    UNUSED(vr); UNUSED(nvr); UNUSED(order); UNUSED(value);
    return (fmi2Status)unsupported(inst, "fmi2GetRealOutputDerivatives");
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                      fmi2Real communicationStepSize,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    BEGIN(DoStep, S_STEP_MODE)
    UNUSED(noSetFMUStatePriorToCurrentPoint);
    status = cs_do_step(inst, currentCommunicationPoint, communicationStepSize);
    return (fmi2Status)status;
}

fmi2Status fmi2CancelStep(fmi2Component c) {
    BEGIN(CancelStep, S_STEP_MODE)
    return (fmi2Status)unsupported(inst, "fmi2CancelStep (DoStep never runs asynchronously)");
}

fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value) {
    BEGIN(GetStatus, S_STEP_MODE | S_TERMINATED)
    UNUSED(s); UNUSED(value);
    return (fmi2Status)unsupported(inst, "fmi2GetStatus");
}

fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value) {
    BEGIN(GetRealStatus, S_STEP_MODE | S_TERMINATED)
    if (s == fmi2LastSuccessfulTime && value) {
        *value = inst->time;
        return (fmi2Status)status;
    }
    return (fmi2Status)unsupported(inst, "fmi2GetRealStatus for this status kind");
}

fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s, fmi2Integer *value) {
    BEGIN(GetIntegerStatus, S_STEP_MODE | S_TERMINATED)
    UNUSED(s); UNUSED(value);
    return (fmi2Status)unsupported(inst, "fmi2GetIntegerStatus");
}

fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s, fmi2Boolean *value) {
    BEGIN(GetBooleanStatus, S_STEP_MODE | S_TERMINATED)
    if (s == fmi2Terminated && value) {
        *value = fmi2False;
        return (fmi2Status)status;
    }
    return (fmi2Status)unsupported(inst, "fmi2GetBooleanStatus for this status kind");
}

fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s, fmi2String *value) {
    BEGIN(GetStringStatus, S_STEP_MODE | S_TERMINATED)
    UNUSED(s); UNUSED(value);
    return (fmi2Status)unsupported(inst, "fmi2GetStringStatus");
}
