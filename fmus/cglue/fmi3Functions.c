/* FMI 3.0 co-simulation interface of a C model (the model
 * sees no FMI type; model.h is its interface).
 * Every function enters through BEGIN, which rejects a call that is illegal in the current
 * state; functions that loop leave through TERMINATE with the worst status seen. The
 * interfaces this FMU does not offer (model exchange, scheduled execution, clocks, event
 * mode) exist, log an error and return fmi3Error. */
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "cosimulation.h"

#define UNUSED(x) (void)(x)

#define M_ALL (S_INSTANTIATED | S_INITIALIZATION_MODE | S_STEP_MODE | S_TERMINATED)
#define M_GET (S_INITIALIZATION_MODE | S_STEP_MODE | S_TERMINATED)
#define M_SET (S_INSTANTIATED | S_INITIALIZATION_MODE | S_STEP_MODE)

#define BEGIN(F, MASK)                                         \
    Instance *inst = (Instance *)instance;                     \
    MStatus status = M_OK;                                     \
    UNUSED(status);                                            \
    if (!inst) return fmi3Error;                               \
    if (cs_reject(inst, "fmi3" #F, (MASK))) return fmi3Error;

#define CHECK(expr)                                            \
    do {                                                       \
        MStatus s_ = (expr);                                   \
        if (s_ > status) status = s_;                          \
        if (status >= M_ERROR) goto TERMINATE;                 \
    } while (0)

/* Scalars only: one value per value reference. */
#define CHECK_ARRAYS(F, vr, nvr, values, nValues)                                          \
    if ((nvr) > 0 && (!(vr) || !(values))) {                                              \
        cs_log(inst, M_ERROR, "fmi3" #F ": NULL value reference or value array");          \
        return fmi3Error;                                                                  \
    }                                                                                      \
    if ((nValues) != (nvr)) {                                                              \
        cs_log(inst, M_ERROR, "fmi3" #F ": nValues = %zu, expected %zu (all variables "    \
               "are scalars)", (size_t)(nValues), (size_t)(nvr));                          \
        return fmi3Error;                                                                  \
    }

static void emit(Instance *inst, MStatus status, const char *category, const char *message) {
    fmi3LogMessageCallback log = (fmi3LogMessageCallback)(size_t)inst->callbacks;
    if (log) log(inst->env, (fmi3Status)status, category, message);
}

static fmi3Status unsupported(Instance *inst, const char *function) {
    if (inst) cs_log(inst, M_ERROR, "%s is not supported by this FMU", function);
    return fmi3Error;
}

static fmi3Status no_such_variable(Instance *inst, const fmi3ValueReference vr[], size_t nvr,
                                   const char *type) {
    return nvr == 0 ? fmi3OK : (fmi3Status)cs_no_such_variable(inst, vr[0], type);
}

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn,
                               size_t nCategories, const fmi3String categories[]) {
    BEGIN(SetDebugLogging, M_ALL)
    UNUSED(nCategories); UNUSED(categories);
    inst->logging_on = loggingOn;
    return (fmi3Status)status;
}

fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName,
                                          fmi3String instantiationToken,
                                          fmi3String resourcePath, fmi3Boolean visible,
                                          fmi3Boolean loggingOn,
                                          fmi3InstanceEnvironment instanceEnvironment,
                                          fmi3LogMessageCallback logMessage) {
    UNUSED(instantiationToken); UNUSED(resourcePath); UNUSED(visible); UNUSED(loggingOn);
    if (logMessage)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateModelExchange: only co-simulation is supported");
    UNUSED(instanceName);
    return NULL;
}

fmi3Instance fmi3InstantiateCoSimulation(fmi3String instanceName,
                                         fmi3String instantiationToken,
                                         fmi3String resourcePath, fmi3Boolean visible,
                                         fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
                                         fmi3Boolean earlyReturnAllowed,
                                         const fmi3ValueReference requiredIntermediateVariables[],
                                         size_t nRequiredIntermediateVariables,
                                         fmi3InstanceEnvironment instanceEnvironment,
                                         fmi3LogMessageCallback logMessage,
                                         fmi3IntermediateUpdateCallback intermediateUpdate) {
    Instance *inst;
    UNUSED(resourcePath); UNUSED(visible); UNUSED(earlyReturnAllowed);
    UNUSED(requiredIntermediateVariables); UNUSED(intermediateUpdate);
    if (!instanceName || !*instanceName) {
        if (logMessage)
            logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                       "fmi3InstantiateCoSimulation: missing instance name");
        return NULL;
    }
    if (!instantiationToken || strcmp(instantiationToken, INSTANTIATION_TOKEN) != 0) {
        if (logMessage)
            logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                       "fmi3InstantiateCoSimulation: wrong instantiationToken (expected "
                       INSTANTIATION_TOKEN ")");
        return NULL;
    }
    if (eventModeUsed || nRequiredIntermediateVariables > 0) {
        if (logMessage)
            logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                       "fmi3InstantiateCoSimulation: event mode and intermediate variables "
                       "are not supported (hasEventMode = false)");
        return NULL;
    }
    inst = cs_instantiate(instanceName, emit, (const void *)(size_t)logMessage,
                          instanceEnvironment, loggingOn);
    if (!inst && logMessage)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateCoSimulation: out of memory");
    return inst;
}

fmi3Instance fmi3InstantiateScheduledExecution(fmi3String instanceName,
                                               fmi3String instantiationToken,
                                               fmi3String resourcePath, fmi3Boolean visible,
                                               fmi3Boolean loggingOn,
                                               fmi3InstanceEnvironment instanceEnvironment,
                                               fmi3LogMessageCallback logMessage,
                                               fmi3ClockUpdateCallback clockUpdate,
                                               fmi3LockPreemptionCallback lockPreemption,
                                               fmi3UnlockPreemptionCallback unlockPreemption) {
    UNUSED(instanceName); UNUSED(instantiationToken); UNUSED(resourcePath); UNUSED(visible);
    UNUSED(loggingOn); UNUSED(clockUpdate); UNUSED(lockPreemption); UNUSED(unlockPreemption);
    if (logMessage)
        logMessage(instanceEnvironment, fmi3Error, "logStatusError",
                   "fmi3InstantiateScheduledExecution: only co-simulation is supported");
    return NULL;
}

void fmi3FreeInstance(fmi3Instance instance) { cs_free((Instance *)instance); }

fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
                                       fmi3Float64 tolerance, fmi3Float64 startTime,
                                       fmi3Boolean stopTimeDefined, fmi3Float64 stopTime) {
    BEGIN(EnterInitializationMode, S_INSTANTIATED)
    UNUSED(toleranceDefined); UNUSED(tolerance); UNUSED(stopTimeDefined); UNUSED(stopTime);
    inst->start_time = inst->time = startTime;
    inst->state = S_INITIALIZATION_MODE;
    return (fmi3Status)status;
}

fmi3Status fmi3ExitInitializationMode(fmi3Instance instance) {
    BEGIN(ExitInitializationMode, S_INITIALIZATION_MODE)
    status = cs_exit_initialization(inst);
    if (status < M_ERROR) inst->state = S_STEP_MODE;
    return (fmi3Status)status;
}

fmi3Status fmi3EnterEventMode(fmi3Instance instance) {
    BEGIN(EnterEventMode, M_ALL)
    return unsupported(inst, "fmi3EnterEventMode (hasEventMode = false)");
}

fmi3Status fmi3Terminate(fmi3Instance instance) {
    BEGIN(Terminate, S_STEP_MODE)
    inst->state = S_TERMINATED;
    return (fmi3Status)status;
}

fmi3Status fmi3Reset(fmi3Instance instance) {
    BEGIN(Reset, M_ALL)
    cs_reset(inst);
    return (fmi3Status)status;
}

/* ---- getters and setters of the types this FMU has ---------------------------------- */

fmi3Status fmi3GetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Float64 values[], size_t nValues) {
    size_t i;
    BEGIN(GetFloat64, M_GET)
    CHECK_ARRAYS(GetFloat64, vr, nvr, values, nValues)
    for (i = 0; i < nvr; i++) CHECK(cs_get_real(inst, vr[i], &values[i]));
TERMINATE:
    return (fmi3Status)status;
}

fmi3Status fmi3SetFloat64(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Float64 values[], size_t nValues) {
    size_t i;
    BEGIN(SetFloat64, M_SET)
    CHECK_ARRAYS(SetFloat64, vr, nvr, values, nValues)
    for (i = 0; i < nvr; i++) CHECK(cs_set_real(inst, vr[i], values[i]));
TERMINATE:
    return (fmi3Status)status;
}

fmi3Status fmi3GetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Int32 values[], size_t nValues) {
    size_t i;
    BEGIN(GetInt32, M_GET)
    CHECK_ARRAYS(GetInt32, vr, nvr, values, nValues)
    for (i = 0; i < nvr; i++) {
        int v = 0;
        CHECK(cs_get_integer(inst, vr[i], &v));
        values[i] = (fmi3Int32)v;
    }
TERMINATE:
    return (fmi3Status)status;
}

fmi3Status fmi3SetInt32(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Int32 values[], size_t nValues) {
    size_t i;
    BEGIN(SetInt32, M_SET)
    CHECK_ARRAYS(SetInt32, vr, nvr, values, nValues)
    for (i = 0; i < nvr; i++) CHECK(cs_set_integer(inst, vr[i], (int)values[i]));
TERMINATE:
    return (fmi3Status)status;
}

fmi3Status fmi3GetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          fmi3Boolean values[], size_t nValues) {
    size_t i;
    BEGIN(GetBoolean, M_GET)
    CHECK_ARRAYS(GetBoolean, vr, nvr, values, nValues)
    for (i = 0; i < nvr; i++) {
        int v = 0;
        CHECK(cs_get_boolean(inst, vr[i], &v));
        values[i] = v != 0;
    }
TERMINATE:
    return (fmi3Status)status;
}

fmi3Status fmi3SetBoolean(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                          const fmi3Boolean values[], size_t nValues) {
    size_t i;
    BEGIN(SetBoolean, M_SET)
    CHECK_ARRAYS(SetBoolean, vr, nvr, values, nValues)
    for (i = 0; i < nvr; i++) CHECK(cs_set_boolean(inst, vr[i], values[i] ? 1 : 0));
TERMINATE:
    return (fmi3Status)status;
}

/* ---- types this FMU has no variable of: any value reference is an error -------------- */

#define NO_GETTER(F, T, MASK, TYPENAME)                                                     \
    fmi3Status fmi3##F(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,    \
                       T values[], size_t nValues) {                                        \
        BEGIN(F, MASK)                                                                      \
        UNUSED(values); UNUSED(nValues);                                                    \
        return status == M_OK ? no_such_variable(inst, vr, nvr, TYPENAME) : fmi3Error;      \
    }
#define NO_SETTER(F, T, MASK, TYPENAME) NO_GETTER(F, const T, MASK, TYPENAME)

NO_GETTER(GetFloat32, fmi3Float32, M_GET, "Float32")
NO_GETTER(GetInt8, fmi3Int8, M_GET, "Int8")
NO_GETTER(GetUInt8, fmi3UInt8, M_GET, "UInt8")
NO_GETTER(GetInt16, fmi3Int16, M_GET, "Int16")
NO_GETTER(GetUInt16, fmi3UInt16, M_GET, "UInt16")
NO_GETTER(GetUInt32, fmi3UInt32, M_GET, "UInt32")
NO_GETTER(GetInt64, fmi3Int64, M_GET, "Int64")
NO_GETTER(GetUInt64, fmi3UInt64, M_GET, "UInt64")
NO_GETTER(GetString, fmi3String, M_GET, "String")
NO_SETTER(SetFloat32, fmi3Float32, M_SET, "Float32")
NO_SETTER(SetInt8, fmi3Int8, M_SET, "Int8")
NO_SETTER(SetUInt8, fmi3UInt8, M_SET, "UInt8")
NO_SETTER(SetInt16, fmi3Int16, M_SET, "Int16")
NO_SETTER(SetUInt16, fmi3UInt16, M_SET, "UInt16")
NO_SETTER(SetUInt32, fmi3UInt32, M_SET, "UInt32")
NO_SETTER(SetInt64, fmi3Int64, M_SET, "Int64")
NO_SETTER(SetUInt64, fmi3UInt64, M_SET, "UInt64")
NO_SETTER(SetString, fmi3String, M_SET, "String")

fmi3Status fmi3GetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         size_t valueSizes[], fmi3Binary values[], size_t nValues) {
    BEGIN(GetBinary, M_GET)
    UNUSED(valueSizes); UNUSED(values); UNUSED(nValues);
    return no_such_variable(inst, vr, nvr, "Binary");
}

fmi3Status fmi3SetBinary(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                         const size_t valueSizes[], const fmi3Binary values[], size_t nValues) {
    BEGIN(SetBinary, M_SET)
    UNUSED(valueSizes); UNUSED(values); UNUSED(nValues);
    return no_such_variable(inst, vr, nvr, "Binary");
}

fmi3Status fmi3GetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        fmi3Clock values[]) {
    BEGIN(GetClock, M_ALL)
    UNUSED(values);
    return no_such_variable(inst, vr, nvr, "Clock");
}

fmi3Status fmi3SetClock(fmi3Instance instance, const fmi3ValueReference vr[], size_t nvr,
                        const fmi3Clock values[]) {
    BEGIN(SetClock, M_ALL)
    UNUSED(values);
    return no_such_variable(inst, vr, nvr, "Clock");
}

/* ---- FMU state ----------------------------------------------------------------------- */

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    BEGIN(GetFMUState, M_ALL)
    if (!FMUState) return fmi3Error;
    *FMUState = cs_get_state(inst, (InstanceState *)*FMUState);
    return *FMUState ? (fmi3Status)status : fmi3Error;
}

fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState) {
    BEGIN(SetFMUState, M_ALL)
    if (!FMUState) {
        cs_log(inst, M_ERROR, "fmi3SetFMUState: NULL state");
        return fmi3Error;
    }
    cs_set_state(inst, (const InstanceState *)FMUState);
    return (fmi3Status)status;
}

fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState) {
    BEGIN(FreeFMUState, M_ALL)
    if (FMUState) {
        free(*FMUState);
        *FMUState = NULL;
    }
    return (fmi3Status)status;
}

fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState,
                                      size_t *size) {
    BEGIN(SerializedFMUStateSize, M_ALL)
    if (!FMUState || !size) {
        cs_log(inst, M_ERROR, "fmi3SerializedFMUStateSize: NULL state or size");
        return fmi3Error;
    }
    *size = cs_serialized_size();
    return (fmi3Status)status;
}

fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size) {
    BEGIN(SerializeFMUState, M_ALL)
    return (fmi3Status)cs_serialize(inst, (const InstanceState *)FMUState,
                                    (unsigned char *)serializedState, size);
}

fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState) {
    InstanceState *s;
    BEGIN(DeserializeFMUState, M_ALL)
    if (!FMUState) return fmi3Error;
    s = cs_deserialize(inst, (const unsigned char *)serializedState, size,
                       (InstanceState *)*FMUState);
    if (!s) return fmi3Error;
    *FMUState = s;
    return (fmi3Status)status;
}

/* ---- co-simulation ------------------------------------------------------------------- */

fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                      fmi3Float64 communicationStepSize,
                      fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                      fmi3Boolean *eventHandlingNeeded, fmi3Boolean *terminateSimulation,
                      fmi3Boolean *earlyReturn, fmi3Float64 *lastSuccessfulTime) {
    BEGIN(DoStep, S_STEP_MODE)
    UNUSED(noSetFMUStatePriorToCurrentPoint);
    status = cs_do_step(inst, currentCommunicationPoint, communicationStepSize);
    if (eventHandlingNeeded) *eventHandlingNeeded = false;
    if (terminateSimulation) *terminateSimulation = false;
    if (earlyReturn) *earlyReturn = false;
    if (lastSuccessfulTime) *lastSuccessfulTime = inst->time;
    return (fmi3Status)status;
}

fmi3Status fmi3EnterStepMode(fmi3Instance instance) {
    BEGIN(EnterStepMode, M_ALL)
    return unsupported(inst, "fmi3EnterStepMode (no event mode)");
}

fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance, const fmi3ValueReference vr[],
                                    size_t nvr, const fmi3Int32 orders[],
                                    fmi3Float64 values[], size_t nValues) {
    BEGIN(GetOutputDerivatives, M_ALL)
    UNUSED(vr); UNUSED(nvr); UNUSED(orders); UNUSED(values); UNUSED(nValues);
    return unsupported(inst, "fmi3GetOutputDerivatives (maxOutputDerivativeOrder = 0)");
}

/* ---- not offered: dependencies, derivatives, configuration, clocks, model exchange --- */

fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                               fmi3ValueReference valueReference,
                                               size_t *nDependencies) {
    BEGIN(GetNumberOfVariableDependencies, M_ALL)
    UNUSED(valueReference); UNUSED(nDependencies);
    return unsupported(inst, "fmi3GetNumberOfVariableDependencies");
}

fmi3Status fmi3GetVariableDependencies(fmi3Instance instance, fmi3ValueReference dependent,
                                       size_t elementIndicesOfDependent[],
                                       fmi3ValueReference independents[],
                                       size_t elementIndicesOfIndependents[],
                                       fmi3DependencyKind dependencyKinds[],
                                       size_t nDependencies) {
    BEGIN(GetVariableDependencies, M_ALL)
    UNUSED(dependent); UNUSED(elementIndicesOfDependent); UNUSED(independents);
    UNUSED(elementIndicesOfIndependents); UNUSED(dependencyKinds); UNUSED(nDependencies);
    return unsupported(inst, "fmi3GetVariableDependencies");
}

#define NO_DERIVATIVE(F)                                                                    \
    fmi3Status fmi3##F(fmi3Instance instance, const fmi3ValueReference unknowns[],          \
                       size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns, \
                       const fmi3Float64 seed[], size_t nSeed, fmi3Float64 sensitivity[],   \
                       size_t nSensitivity) {                                               \
        BEGIN(F, M_ALL)                                                                     \
        UNUSED(unknowns); UNUSED(nUnknowns); UNUSED(knowns); UNUSED(nKnowns);               \
        UNUSED(seed); UNUSED(nSeed); UNUSED(sensitivity); UNUSED(nSensitivity);             \
        return unsupported(inst, "fmi3" #F);                                                \
    }
NO_DERIVATIVE(GetDirectionalDerivative)
NO_DERIVATIVE(GetAdjointDerivative)

#define NO_CALL(F)                                                                          \
    fmi3Status fmi3##F(fmi3Instance instance) {                                             \
        BEGIN(F, M_ALL)                                                                     \
        return unsupported(inst, "fmi3" #F);                                                \
    }
NO_CALL(EnterConfigurationMode)
NO_CALL(ExitConfigurationMode)
NO_CALL(EvaluateDiscreteStates)
NO_CALL(EnterContinuousTimeMode)

fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                                  size_t nvr, fmi3Float64 intervals[],
                                  fmi3IntervalQualifier qualifiers[]) {
    BEGIN(GetIntervalDecimal, M_ALL)
    UNUSED(intervals); UNUSED(qualifiers);
    return no_such_variable(inst, vr, nvr, "Clock");
}

fmi3Status fmi3GetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                   size_t nvr, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
                                   fmi3IntervalQualifier qualifiers[]) {
    BEGIN(GetIntervalFraction, M_ALL)
    UNUSED(counters); UNUSED(resolutions); UNUSED(qualifiers);
    return no_such_variable(inst, vr, nvr, "Clock");
}

fmi3Status fmi3GetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                               size_t nvr, fmi3Float64 shifts[]) {
    BEGIN(GetShiftDecimal, M_ALL)
    UNUSED(shifts);
    return no_such_variable(inst, vr, nvr, "Clock");
}

fmi3Status fmi3GetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                size_t nvr, fmi3UInt64 counters[], fmi3UInt64 resolutions[]) {
    BEGIN(GetShiftFraction, M_ALL)
    UNUSED(counters); UNUSED(resolutions);
    return no_such_variable(inst, vr, nvr, "Clock");
}

fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                                  size_t nvr, const fmi3Float64 intervals[]) {
    BEGIN(SetIntervalDecimal, M_ALL)
    UNUSED(intervals);
    return no_such_variable(inst, vr, nvr, "Clock");
}

fmi3Status fmi3SetIntervalFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                   size_t nvr, const fmi3UInt64 counters[],
                                   const fmi3UInt64 resolutions[]) {
    BEGIN(SetIntervalFraction, M_ALL)
    UNUSED(counters); UNUSED(resolutions);
    return no_such_variable(inst, vr, nvr, "Clock");
}

fmi3Status fmi3SetShiftDecimal(fmi3Instance instance, const fmi3ValueReference vr[],
                               size_t nvr, const fmi3Float64 shifts[]) {
    BEGIN(SetShiftDecimal, M_ALL)
    UNUSED(shifts);
    return no_such_variable(inst, vr, nvr, "Clock");
}

fmi3Status fmi3SetShiftFraction(fmi3Instance instance, const fmi3ValueReference vr[],
                                size_t nvr, const fmi3UInt64 counters[],
                                const fmi3UInt64 resolutions[]) {
    BEGIN(SetShiftFraction, M_ALL)
    UNUSED(counters); UNUSED(resolutions);
    return no_such_variable(inst, vr, nvr, "Clock");
}

fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance, fmi3Boolean *discreteStatesNeedUpdate,
                                    fmi3Boolean *terminateSimulation,
                                    fmi3Boolean *nominalsOfContinuousStatesChanged,
                                    fmi3Boolean *valuesOfContinuousStatesChanged,
                                    fmi3Boolean *nextEventTimeDefined,
                                    fmi3Float64 *nextEventTime) {
    BEGIN(UpdateDiscreteStates, M_ALL)
    UNUSED(discreteStatesNeedUpdate); UNUSED(terminateSimulation);
    UNUSED(nominalsOfContinuousStatesChanged); UNUSED(valuesOfContinuousStatesChanged);
    UNUSED(nextEventTimeDefined); UNUSED(nextEventTime);
    return unsupported(inst, "fmi3UpdateDiscreteStates (no event mode)");
}

fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                       fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                       fmi3Boolean *enterEventMode,
                                       fmi3Boolean *terminateSimulation) {
    BEGIN(CompletedIntegratorStep, M_ALL)
    UNUSED(noSetFMUStatePriorToCurrentPoint); UNUSED(enterEventMode);
    UNUSED(terminateSimulation);
    return unsupported(inst, "fmi3CompletedIntegratorStep (co-simulation only)");
}

fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time) {
    BEGIN(SetTime, M_ALL)
    UNUSED(time);
    return unsupported(inst, "fmi3SetTime (co-simulation only)");
}

#define NO_STATE_ARRAY(F, T)                                                                \
    fmi3Status fmi3##F(fmi3Instance instance, T values[], size_t n) {                       \
        BEGIN(F, M_ALL)                                                                     \
        UNUSED(values); UNUSED(n);                                                          \
        return unsupported(inst, "fmi3" #F " (co-simulation only)");                        \
    }
NO_STATE_ARRAY(SetContinuousStates, const fmi3Float64)
NO_STATE_ARRAY(GetContinuousStateDerivatives, fmi3Float64)
NO_STATE_ARRAY(GetEventIndicators, fmi3Float64)
NO_STATE_ARRAY(GetContinuousStates, fmi3Float64)
NO_STATE_ARRAY(GetNominalsOfContinuousStates, fmi3Float64)

fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance, size_t *nEventIndicators) {
    BEGIN(GetNumberOfEventIndicators, M_ALL)
    if (nEventIndicators) *nEventIndicators = 0;
    return (fmi3Status)status;
}

fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance, size_t *nContinuousStates) {
    BEGIN(GetNumberOfContinuousStates, M_ALL)
    if (nContinuousStates) *nContinuousStates = 0;
    return (fmi3Status)status;
}

fmi3Status fmi3ActivateModelPartition(fmi3Instance instance, fmi3ValueReference clockReference,
                                      fmi3Float64 activationTime) {
    BEGIN(ActivateModelPartition, M_ALL)
    UNUSED(clockReference); UNUSED(activationTime);
    return unsupported(inst, "fmi3ActivateModelPartition (no scheduled execution)");
}
