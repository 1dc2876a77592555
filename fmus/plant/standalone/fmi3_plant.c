/* FMI 3.0 co-simulation library of the self-contained plant FMU, C99, Linux: the FMI 3 twin
 * of fmi2_plant.c. Every call goes to the plant process (plant_process.h), which hosts the
 * slim FMU's FMI 3.0 slave class. fmi3EnterInitializationMode passes the start time on (the
 * slave's experiment setup, then its initialization mode). Messages reach the host's logger:
 * status >= Warning always, OK only with logging on. A Fatal status (a broken FMU, or the
 * plant process gone: the message says which) makes every later call Fatal. Functions of
 * other interface types (model exchange, scheduled execution, clocks, event mode) and of other
 * variable types return fmi3Error with a message.
 */
#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "plant_process.h"

typedef struct {
    PlantProcess proc;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    int logging_on;
    int fatal;
    Buf strings;
    uint32_t ser_id;
    Buf ser;
} Instance;

static void host_log(void *env, int status, const char *category, const char *msg)
{
    Instance *c = (Instance *)env;
    if (!c->log || (status == ST_OK && !c->logging_on)) return;
    c->log(c->env, (fmi3Status)status, category, msg);
}

static fmi3Status call(Instance *c)
{
    int s = plant_call(&c->proc, host_log, c);
    if (s < ST_OK || s > ST_FATAL) s = ST_FATAL;
    if (s == ST_FATAL) c->fatal = 1;
    return (fmi3Status)s;
}

#define BEGIN(i_) Instance *c = (Instance *)(i_); \
    if (!c) return fmi3Error; \
    if (c->fatal) return fmi3Fatal;

static fmi3Status unsupported(Instance *c, const char *what)
{
    if (!c) return fmi3Error;
    if (c->fatal) return fmi3Fatal;
    char msg[200];
    snprintf(msg, sizeof msg, "%s is not supported by this FMU (co-simulation of Float64, "
             "Int32, Boolean and String variables)", what);
    host_log(c, ST_ERROR, "logStatusError", msg);
    return fmi3Error;
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate)
{
    (void)instantiationToken; (void)resourcePath; (void)eventModeUsed; (void)earlyReturnAllowed;
    (void)requiredIntermediateVariables; (void)nRequiredIntermediateVariables;
    (void)intermediateUpdate;
    Instance *c = (Instance *)calloc(1, sizeof *c);
    if (!c) return NULL;
    c->env = instanceEnvironment;
    c->log = logMessage;
    c->logging_on = loggingOn;
    if (plant_start(&c->proc, 3) != 0) {
        host_log(c, ST_FATAL, "logStatusFatal", c->proc.why);
        plant_stop(&c->proc);
        free(c);
        return NULL;
    }
    plant_begin(&c->proc, OP_INSTANTIATE);
    buf_str(&c->proc.req, instanceName);
    buf_u32(&c->proc.req, visible ? 1u : 0u);
    if (call(c) >= fmi3Error) {
        plant_stop(&c->proc);
        free(c);
        return NULL;
    }
    return c;
}

fmi3Instance fmi3InstantiateModelExchange(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage)
{
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible;
    (void)loggingOn;
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                               "this FMU is co-simulation only");
    return NULL;
}

fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible;
    (void)loggingOn; (void)clockUpdate; (void)lockPreemption; (void)unlockPreemption;
    if (logMessage) logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                               "this FMU is co-simulation only");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance)
{
    Instance *c = (Instance *)instance;
    if (!c) return;
    if (!c->fatal) {
        plant_begin(&c->proc, OP_FREE);
        call(c);
    }
    plant_stop(&c->proc);
    buf_free(&c->strings);
    buf_free(&c->ser);
    free(c);
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    (void)nCategories; (void)categories;  /* the categories: all of them */
    BEGIN(instance);
    c->logging_on = loggingOn;
    return fmi3OK;
}

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
    fmi3Float64 tolerance, fmi3Float64 startTime, fmi3Boolean stopTimeDefined,
    fmi3Float64 stopTime)
{
    BEGIN(instance);
    plant_begin(&c->proc, OP_ENTER_INIT);
    buf_u32(&c->proc.req, toleranceDefined ? 1u : 0u);
    buf_f64(&c->proc.req, tolerance);
    buf_f64(&c->proc.req, startTime);
    buf_u32(&c->proc.req, stopTimeDefined ? 1u : 0u);
    buf_f64(&c->proc.req, stopTime);
    return call(c);
}

static fmi3Status simple(fmi3Instance instance, uint32_t op)
{
    BEGIN(instance);
    plant_begin(&c->proc, op);
    return call(c);
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance i) { return simple(i, OP_EXIT_INIT); }
fmi3Status fmi3Terminate(fmi3Instance i) { return simple(i, OP_TERMINATE); }
fmi3Status fmi3Reset(fmi3Instance i) { return simple(i, OP_RESET); }

static fmi3Status get(Instance *c, uint32_t kind, const fmi3ValueReference vr[], size_t n,
                      void *out, size_t size)
{
    plant_begin(&c->proc, OP_GET);
    buf_u32(&c->proc.req, kind);
    buf_u32(&c->proc.req, (uint32_t)n);
    buf_put(&c->proc.req, vr, n * sizeof *vr);
    fmi3Status s = call(c);
    if (s != fmi3Fatal && out) buf_take(&c->proc.rep, out, n * size);
    return s;
}

static fmi3Status set(Instance *c, uint32_t kind, const fmi3ValueReference vr[], size_t n,
                      const void *values, size_t size)
{
    plant_begin(&c->proc, OP_SET);
    buf_u32(&c->proc.req, kind);
    buf_u32(&c->proc.req, (uint32_t)n);
    buf_put(&c->proc.req, vr, n * sizeof *vr);
    buf_put(&c->proc.req, values, n * size);
    return call(c);
}

static fmi3Status scalars(Instance *c, const char *what, size_t nvr, size_t nvalues)
{
    if (nvr == nvalues) return fmi3OK;
    char msg[160];
    snprintf(msg, sizeof msg, "%s: %zu value references, %zu values (every variable of this "
             "FMU is a scalar)", what, nvr, nvalues);
    host_log(c, ST_ERROR, "logStatusError", msg);
    return fmi3Error;
}

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
    size_t nValueReferences, fmi3Float64 values[], size_t nValues)
{
    BEGIN(instance);
    if (scalars(c, "fmi3GetFloat64", nValueReferences, nValues)) return fmi3Error;
    return get(c, K_REAL, valueReferences, nValueReferences, values, sizeof *values);
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
    size_t nValueReferences, fmi3Int32 values[], size_t nValues)
{
    BEGIN(instance);
    if (scalars(c, "fmi3GetInt32", nValueReferences, nValues)) return fmi3Error;
    return get(c, K_INTEGER, valueReferences, nValueReferences, values, sizeof *values);
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
    size_t nValueReferences, fmi3Boolean values[], size_t nValues)
{
    BEGIN(instance);
    if (scalars(c, "fmi3GetBoolean", nValueReferences, nValues)) return fmi3Error;
    fmi3Status s = get(c, K_BOOLEAN, valueReferences, nValueReferences, NULL, 0);
    if (s == fmi3Fatal) return s;
    for (size_t k = 0; k < nValueReferences; ++k) {
        int32_t v = 0;
        buf_take(&c->proc.rep, &v, 4);
        values[k] = v != 0;
    }
    return s;
}

fmi3Status fmi3GetString(fmi3Instance instance, const fmi3ValueReference valueReferences[],
    size_t nValueReferences, fmi3String values[], size_t nValues)
{
    BEGIN(instance);
    if (scalars(c, "fmi3GetString", nValueReferences, nValues)) return fmi3Error;
    fmi3Status s = get(c, K_STRING, valueReferences, nValueReferences, NULL, 0);
    if (s == fmi3Fatal) return s;
    /* copy the strings out of the reply, each NUL-terminated, then point at them */
    Buf *r = &c->proc.rep;
    buf_reset(&c->strings);
    for (size_t k = 0; k < nValueReferences; ++k) {
        uint32_t len = buf_take_u32(r);
        if (r->bad || r->pos + len > r->n) len = 0;
        buf_put(&c->strings, r->d + r->pos, len);
        r->pos += len;
        buf_put(&c->strings, "", 1);
    }
    if (c->strings.bad) return unsupported(c, "fmi3GetString (out of memory)");
    size_t off = 0;
    for (size_t k = 0; k < nValueReferences; ++k) {
        values[k] = (const char *)c->strings.d + off;
        off += strlen(values[k]) + 1;
    }
    return s;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference valueReferences[],
    size_t nValueReferences, const fmi3Float64 values[], size_t nValues)
{
    BEGIN(instance);
    if (scalars(c, "fmi3SetFloat64", nValueReferences, nValues)) return fmi3Error;
    return set(c, K_REAL, valueReferences, nValueReferences, values, sizeof *values);
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference valueReferences[],
    size_t nValueReferences, const fmi3Int32 values[], size_t nValues)
{
    BEGIN(instance);
    if (scalars(c, "fmi3SetInt32", nValueReferences, nValues)) return fmi3Error;
    return set(c, K_INTEGER, valueReferences, nValueReferences, values, sizeof *values);
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference valueReferences[],
    size_t nValueReferences, const fmi3Boolean values[], size_t nValues)
{
    BEGIN(instance);
    if (scalars(c, "fmi3SetBoolean", nValueReferences, nValues)) return fmi3Error;
    plant_begin(&c->proc, OP_SET);
    buf_u32(&c->proc.req, K_BOOLEAN);
    buf_u32(&c->proc.req, (uint32_t)nValueReferences);
    buf_put(&c->proc.req, valueReferences, nValueReferences * sizeof *valueReferences);
    for (size_t k = 0; k < nValueReferences; ++k) buf_i32(&c->proc.req, values[k] ? 1 : 0);
    return call(c);
}

fmi3Status fmi3SetString(fmi3Instance instance, const fmi3ValueReference valueReferences[],
    size_t nValueReferences, const fmi3String values[], size_t nValues)
{
    BEGIN(instance);
    if (scalars(c, "fmi3SetString", nValueReferences, nValues)) return fmi3Error;
    plant_begin(&c->proc, OP_SET);
    buf_u32(&c->proc.req, K_STRING);
    buf_u32(&c->proc.req, (uint32_t)nValueReferences);
    buf_put(&c->proc.req, valueReferences, nValueReferences * sizeof *valueReferences);
    for (size_t k = 0; k < nValueReferences; ++k) buf_str(&c->proc.req, values[k]);
    return call(c);
}

/* An FMU state is the plant process's id of it, as a pointer. */
fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    BEGIN(instance);
    if (!FMUState) return unsupported(c, "fmi3GetFMUState with FMUState NULL");
    plant_begin(&c->proc, OP_GET_STATE);
    buf_u32(&c->proc.req, (uint32_t)(uintptr_t)*FMUState);  /* non-zero: overwrite it */
    fmi3Status st = call(c);
    if (st != fmi3Fatal) *FMUState = (fmi3FMUState)(uintptr_t)buf_take_u32(&c->proc.rep);
    return st;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    BEGIN(instance);
    plant_begin(&c->proc, OP_SET_STATE);
    buf_u32(&c->proc.req, (uint32_t)(uintptr_t)FMUState);
    return call(c);
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    BEGIN(instance);
    if (!FMUState || !*FMUState) return fmi3OK;
    plant_begin(&c->proc, OP_FREE_STATE);
    buf_u32(&c->proc.req, (uint32_t)(uintptr_t)*FMUState);
    if ((uint32_t)(uintptr_t)*FMUState == c->ser_id) c->ser_id = 0;
    *FMUState = NULL;
    return call(c);
}

static fmi3Status serialize(Instance *c, uint32_t id)
{
    if (id && id == c->ser_id) return fmi3OK;
    plant_begin(&c->proc, OP_SERIALIZE);
    buf_u32(&c->proc.req, id);
    fmi3Status st = call(c);
    if (st >= fmi3Error) return st;
    uint32_t len = buf_take_u32(&c->proc.rep);
    if (c->proc.rep.bad || c->proc.rep.pos + len > c->proc.rep.n)
        return unsupported(c, "fmi3SerializeFMUState (a broken reply)");
    buf_reset(&c->ser);
    buf_put(&c->ser, c->proc.rep.d + c->proc.rep.pos, len);
    c->ser_id = id;
    return st;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState,
                                      size_t *size)
{
    BEGIN(instance);
    fmi3Status st = serialize(c, (uint32_t)(uintptr_t)FMUState);
    if (st < fmi3Error && size) *size = c->ser.n;
    return st;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size)
{
    BEGIN(instance);
    fmi3Status st = serialize(c, (uint32_t)(uintptr_t)FMUState);
    if (st >= fmi3Error) return st;
    if (size < c->ser.n) {
        char msg[160];
        snprintf(msg, sizeof msg, "fmi3SerializeFMUState: the buffer holds %zu bytes, the "
                 "state needs %zu (fmi3SerializedFMUStateSize)", size, c->ser.n);
        host_log(c, ST_ERROR, "logStatusError", msg);
        return fmi3Error;
    }
    memcpy(serializedState, c->ser.d, c->ser.n);
    return st;
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState)
{
    BEGIN(instance);
    if (!FMUState) return unsupported(c, "fmi3DeserializeFMUState with FMUState NULL");
    plant_begin(&c->proc, OP_DESERIALIZE);
    buf_blob(&c->proc.req, serializedState, size);
    fmi3Status st = call(c);
    if (st != fmi3Fatal) *FMUState = (fmi3FMUState)(uintptr_t)buf_take_u32(&c->proc.rep);
    return st;
}

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
    fmi3Float64 communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint,
    fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
    fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime)
{
    (void)noSetFMUStatePriorToCurrentPoint;
    BEGIN(instance);
    if (eventHandlingNeeded) *eventHandlingNeeded = fmi3False;
    if (terminateSimulation) *terminateSimulation = fmi3False;
    if (earlyReturn) *earlyReturn = fmi3False;
    plant_begin(&c->proc, OP_DO_STEP);
    buf_f64(&c->proc.req, currentCommunicationPoint);
    buf_f64(&c->proc.req, communicationStepSize);
    fmi3Status st = call(c);
    if (lastSuccessfulTime)
        *lastSuccessfulTime = st == fmi3OK || st == fmi3Warning
            ? currentCommunicationPoint + communicationStepSize : currentCommunicationPoint;
    return st;
}

/* ---- not supported: fmi3Error with a message ------------------------------------------ */
#pragma GCC diagnostic ignored "-Wunused-parameter"
#define UNSUPPORTED(name, params) \
    fmi3Status name params { return unsupported((Instance *)instance, #name); }
UNSUPPORTED(fmi3EnterEventMode, (fmi3Instance instance))
UNSUPPORTED(fmi3GetFloat32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Float32 values[], size_t nValues))
UNSUPPORTED(fmi3GetInt8, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Int8 values[], size_t nValues))
UNSUPPORTED(fmi3GetUInt8, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt8 values[], size_t nValues))
UNSUPPORTED(fmi3GetInt16, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Int16 values[], size_t nValues))
UNSUPPORTED(fmi3GetUInt16, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt16 values[], size_t nValues))
UNSUPPORTED(fmi3GetUInt32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt32 values[], size_t nValues))
UNSUPPORTED(fmi3GetInt64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Int64 values[], size_t nValues))
UNSUPPORTED(fmi3GetUInt64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt64 values[], size_t nValues))
UNSUPPORTED(fmi3GetBinary, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, size_t valueSizes[], fmi3Binary values[], size_t nValues))
UNSUPPORTED(fmi3GetClock, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Clock values[]))
UNSUPPORTED(fmi3SetFloat32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Float32 values[], size_t nValues))
UNSUPPORTED(fmi3SetInt8, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int8 values[], size_t nValues))
UNSUPPORTED(fmi3SetUInt8, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt8 values[], size_t nValues))
UNSUPPORTED(fmi3SetInt16, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int16 values[], size_t nValues))
UNSUPPORTED(fmi3SetUInt16, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt16 values[], size_t nValues))
UNSUPPORTED(fmi3SetUInt32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt32 values[], size_t nValues))
UNSUPPORTED(fmi3SetInt64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int64 values[], size_t nValues))
UNSUPPORTED(fmi3SetUInt64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt64 values[], size_t nValues))
UNSUPPORTED(fmi3SetBinary, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const size_t valueSizes[], const fmi3Binary values[], size_t nValues))
UNSUPPORTED(fmi3SetClock, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Clock values[]))
UNSUPPORTED(fmi3GetNumberOfVariableDependencies, (fmi3Instance instance, fmi3ValueReference valueReference, size_t* nDependencies))
UNSUPPORTED(fmi3GetVariableDependencies, (fmi3Instance instance, fmi3ValueReference dependent, size_t elementIndicesOfDependent[], fmi3ValueReference independents[], size_t elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[], size_t nDependencies))
UNSUPPORTED(fmi3GetDirectionalDerivative, (fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity))
UNSUPPORTED(fmi3GetAdjointDerivative, (fmi3Instance instance, const fmi3ValueReference unknowns[], size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity))
UNSUPPORTED(fmi3EnterConfigurationMode, (fmi3Instance instance))
UNSUPPORTED(fmi3ExitConfigurationMode, (fmi3Instance instance))
UNSUPPORTED(fmi3GetIntervalDecimal, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]))
UNSUPPORTED(fmi3GetIntervalFraction, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[], fmi3IntervalQualifier qualifiers[]))
UNSUPPORTED(fmi3GetShiftDecimal, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3Float64 shifts[]))
UNSUPPORTED(fmi3GetShiftFraction, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[]))
UNSUPPORTED(fmi3SetIntervalDecimal, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Float64 intervals[]))
UNSUPPORTED(fmi3SetIntervalFraction, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]))
UNSUPPORTED(fmi3SetShiftDecimal, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Float64 shifts[]))
UNSUPPORTED(fmi3SetShiftFraction, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]))
UNSUPPORTED(fmi3EvaluateDiscreteStates, (fmi3Instance instance))
UNSUPPORTED(fmi3UpdateDiscreteStates, (fmi3Instance instance, fmi3Boolean* discreteStatesNeedUpdate, fmi3Boolean* terminateSimulation, fmi3Boolean* nominalsOfContinuousStatesChanged, fmi3Boolean* valuesOfContinuousStatesChanged, fmi3Boolean* nextEventTimeDefined, fmi3Float64* nextEventTime))
UNSUPPORTED(fmi3EnterContinuousTimeMode, (fmi3Instance instance))
UNSUPPORTED(fmi3CompletedIntegratorStep, (fmi3Instance instance, fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean* enterEventMode, fmi3Boolean* terminateSimulation))
UNSUPPORTED(fmi3SetTime, (fmi3Instance instance, fmi3Float64 time))
UNSUPPORTED(fmi3SetContinuousStates, (fmi3Instance instance, const fmi3Float64 continuousStates[], size_t nContinuousStates))
UNSUPPORTED(fmi3GetContinuousStateDerivatives, (fmi3Instance instance, fmi3Float64 derivatives[], size_t nContinuousStates))
UNSUPPORTED(fmi3GetEventIndicators, (fmi3Instance instance, fmi3Float64 eventIndicators[], size_t nEventIndicators))
UNSUPPORTED(fmi3GetContinuousStates, (fmi3Instance instance, fmi3Float64 continuousStates[], size_t nContinuousStates))
UNSUPPORTED(fmi3GetNominalsOfContinuousStates, (fmi3Instance instance, fmi3Float64 nominals[], size_t nContinuousStates))
UNSUPPORTED(fmi3GetNumberOfEventIndicators, (fmi3Instance instance, size_t* nEventIndicators))
UNSUPPORTED(fmi3GetNumberOfContinuousStates, (fmi3Instance instance, size_t* nContinuousStates))
UNSUPPORTED(fmi3EnterStepMode, (fmi3Instance instance))
UNSUPPORTED(fmi3GetOutputDerivatives, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues))
UNSUPPORTED(fmi3ActivateModelPartition, (fmi3Instance instance, fmi3ValueReference clockReference, fmi3Float64 activationTime))
