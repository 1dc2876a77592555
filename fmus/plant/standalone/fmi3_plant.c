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
    PlantClient pc;
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback log;
    int logging_on;
} Instance;

static void host_log(void *env, int status, const char *category, const char *msg)
{
    Instance *c = (Instance *)env;
    if (!c->log || (status == ST_OK && !c->logging_on)) return;
    c->log(c->env, (fmi3Status)status, category, msg);
}

#define BEGIN(i_) Instance *c = (Instance *)(i_); \
    if (!c) return fmi3Error; \
    if (c->pc.fatal) return fmi3Fatal;

static fmi3Status unsupported(Instance *c, const char *what)
{
    if (!c) return fmi3Error;
    if (c->pc.fatal) return fmi3Fatal;
    char msg[200];
    snprintf(msg, sizeof msg, "%s is not supported by this FMU (co-simulation of Float64, "
             "Int32, Boolean and String variables)", what);
    return (fmi3Status)client_error(&c->pc, msg);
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
    c->pc.log = host_log;
    c->pc.env = c;
    c->pc.fmi = "fmi3";
    c->pc.state = "FMUState";
    if (client_open(&c->pc, 3, instanceName, visible) < ST_ERROR) return c;
    free(c);
    return NULL;
}

#include "fmi3_cs_only.h"

void fmi3FreeInstance(fmi3Instance instance)
{
    Instance *c = (Instance *)instance;
    if (!c) return;
    client_close(&c->pc);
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

/* the slave's experiment setup, then its initialization mode */
fmi3Status fmi3EnterInitializationMode(fmi3Instance instance, fmi3Boolean toleranceDefined,
    fmi3Float64 tolerance, fmi3Float64 startTime, fmi3Boolean stopTimeDefined,
    fmi3Float64 stopTime)
{
    BEGIN(instance);
    return (fmi3Status)client_experiment(&c->pc, OP_ENTER_INIT, toleranceDefined, tolerance,
                                         startTime, stopTimeDefined, stopTime);
}

static fmi3Status simple(fmi3Instance instance, uint32_t op)
{ BEGIN(instance); return (fmi3Status)client_simple(&c->pc, op); }

fmi3Status fmi3ExitInitializationMode(fmi3Instance i) { return simple(i, OP_EXIT_INIT); }
fmi3Status fmi3Terminate(fmi3Instance i) { return simple(i, OP_TERMINATE); }
fmi3Status fmi3Reset(fmi3Instance i) { return simple(i, OP_RESET); }

static fmi3Status scalars(Instance *c, const char *what, size_t nvr, size_t nvalues)
{
    if (nvr == nvalues) return fmi3OK;
    char msg[160];
    snprintf(msg, sizeof msg, "%s: %zu value references, %zu values (every variable of this "
             "FMU is a scalar)", what, nvr, nvalues);
    return (fmi3Status)client_error(&c->pc, msg);
}

/* fmi3Get<T> / fmi3Set<T>: the scalars' count checked, then the client's request */
#define ACCESS(name, T, request) \
    fmi3Status name(fmi3Instance instance, const fmi3ValueReference valueReferences[], \
                    size_t nValueReferences, T values[], size_t nValues) \
    { \
        BEGIN(instance); \
        if (scalars(c, #name, nValueReferences, nValues)) return fmi3Error; \
        return (fmi3Status)request; \
    }
#define VR valueReferences, nValueReferences
ACCESS(fmi3GetFloat64, fmi3Float64, client_get(&c->pc, K_REAL, VR, values, sizeof *values))
ACCESS(fmi3GetInt32, fmi3Int32, client_get(&c->pc, K_INTEGER, VR, values, sizeof *values))
ACCESS(fmi3GetBoolean, fmi3Boolean, client_get_booleans(&c->pc, VR, values, sizeof *values))
ACCESS(fmi3GetString, fmi3String, client_get_strings(&c->pc, VR, values))
ACCESS(fmi3SetFloat64, const fmi3Float64,
       client_set(&c->pc, K_REAL, VR, values, sizeof *values))
ACCESS(fmi3SetInt32, const fmi3Int32,
       client_set(&c->pc, K_INTEGER, VR, values, sizeof *values))
ACCESS(fmi3SetBoolean, const fmi3Boolean,
       client_set_booleans(&c->pc, VR, values, sizeof *values))
ACCESS(fmi3SetString, const fmi3String, client_set_strings(&c->pc, VR, values))
#undef VR
#undef ACCESS

fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{ BEGIN(instance); return (fmi3Status)client_get_state(&c->pc, FMUState); }
fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{ BEGIN(instance); return (fmi3Status)client_set_state(&c->pc, FMUState); }
fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{ BEGIN(instance); return (fmi3Status)client_free_state(&c->pc, FMUState); }
fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState,
                                      size_t *size)
{ BEGIN(instance); return (fmi3Status)client_state_size(&c->pc, FMUState, size); }
fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                 fmi3Byte serializedState[], size_t size)
{ BEGIN(instance); return (fmi3Status)client_serialize(&c->pc, FMUState, serializedState, size); }
fmi3Status fmi3DeserializeFMUState(fmi3Instance instance, const fmi3Byte serializedState[],
                                   size_t size, fmi3FMUState *FMUState)
{
    BEGIN(instance);
    return (fmi3Status)client_deserialize(&c->pc, serializedState, size, FMUState);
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
    fmi3Status st = (fmi3Status)client_do_step(&c->pc, currentCommunicationPoint,
                                               communicationStepSize);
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
