/* Status shim for pythonfmu3 FMUs (FMI 3.0 co-simulation), C99, Linux: the FMI 3 twin of
 * shim2.c. Installed as binaries/x86_64-linux/<modelIdentifier>.so; pythonfmu3's own library
 * is pythonfmu3-export.so next to it, loaded with dlopen. Every call is forwarded; the shim
 *   - returns max(status returned by pythonfmu3, worst status the Python slave logged during
 *     the call): pythonfmu3 returns OK or, on a Python exception, Fatal (and a doStep's own
 *     status), so the slave says "this call failed with fmi3Error" by logging at that status;
 *   - forwards messages to the host: status >= Warning always, OK only with logging on;
 *   - after fmi3Fatal forwards nothing any more (pythonfmu3's Python objects are then already
 *     released: calling on would be a use-after-free); fmi3FreeInstance then only frees the
 *     shim's own memory.
 * Built by fmus/plant/build.py: cc -std=c99 -O2 -shared -fPIC -I<fmi3 headers> shim3.c -ldl
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "slim_needs.h"

#define INNER_NAME "pythonfmu3-export.so"

static void *lib = NULL;
#define X(name) static name##TYPE *p_##name = NULL;
#define FMI3_FUNCS \
    X(fmi3InstantiateCoSimulation) \
    X(fmi3InstantiateModelExchange) \
    X(fmi3InstantiateScheduledExecution) \
    X(fmi3FreeInstance) \
    X(fmi3SetDebugLogging) \
    X(fmi3EnterInitializationMode) \
    X(fmi3ExitInitializationMode) \
    X(fmi3EnterEventMode) \
    X(fmi3Terminate) \
    X(fmi3Reset) \
    X(fmi3GetFloat32) \
    X(fmi3GetFloat64) \
    X(fmi3GetInt8) \
    X(fmi3GetUInt8) \
    X(fmi3GetInt16) \
    X(fmi3GetUInt16) \
    X(fmi3GetInt32) \
    X(fmi3GetUInt32) \
    X(fmi3GetInt64) \
    X(fmi3GetUInt64) \
    X(fmi3GetBoolean) \
    X(fmi3GetString) \
    X(fmi3GetBinary) \
    X(fmi3GetClock) \
    X(fmi3SetFloat32) \
    X(fmi3SetFloat64) \
    X(fmi3SetInt8) \
    X(fmi3SetUInt8) \
    X(fmi3SetInt16) \
    X(fmi3SetUInt16) \
    X(fmi3SetInt32) \
    X(fmi3SetUInt32) \
    X(fmi3SetInt64) \
    X(fmi3SetUInt64) \
    X(fmi3SetBoolean) \
    X(fmi3SetString) \
    X(fmi3SetBinary) \
    X(fmi3SetClock) \
    X(fmi3GetNumberOfVariableDependencies) \
    X(fmi3GetVariableDependencies) \
    X(fmi3GetFMUState) \
    X(fmi3SetFMUState) \
    X(fmi3FreeFMUState) \
    X(fmi3SerializedFMUStateSize) \
    X(fmi3SerializeFMUState) \
    X(fmi3DeserializeFMUState) \
    X(fmi3GetDirectionalDerivative) \
    X(fmi3GetAdjointDerivative) \
    X(fmi3EnterConfigurationMode) \
    X(fmi3ExitConfigurationMode) \
    X(fmi3GetIntervalDecimal) \
    X(fmi3GetIntervalFraction) \
    X(fmi3GetShiftDecimal) \
    X(fmi3GetShiftFraction) \
    X(fmi3SetIntervalDecimal) \
    X(fmi3SetIntervalFraction) \
    X(fmi3SetShiftDecimal) \
    X(fmi3SetShiftFraction) \
    X(fmi3EvaluateDiscreteStates) \
    X(fmi3UpdateDiscreteStates) \
    X(fmi3EnterContinuousTimeMode) \
    X(fmi3CompletedIntegratorStep) \
    X(fmi3SetTime) \
    X(fmi3SetContinuousStates) \
    X(fmi3GetContinuousStateDerivatives) \
    X(fmi3GetEventIndicators) \
    X(fmi3GetContinuousStates) \
    X(fmi3GetNominalsOfContinuousStates) \
    X(fmi3GetNumberOfEventIndicators) \
    X(fmi3GetNumberOfContinuousStates) \
    X(fmi3EnterStepMode) \
    X(fmi3GetOutputDerivatives) \
    X(fmi3DoStep) \
    X(fmi3ActivateModelPartition)
FMI3_FUNCS
#undef X

typedef struct {
    fmi3Instance inner;
    fmi3InstanceEnvironment host_env;
    fmi3LogMessageCallback host_log;
    fmi3Status worst;  /* worst status logged during the current call */
    int logging_on;
    int fatal;
} Shim;

static int load(fmi3InstanceEnvironment env, fmi3LogMessageCallback log)
{
    if (lib) return 1;
    Dl_info info;
    if (!dladdr((void *)&load, &info) || !info.dli_fname) return 0;
    char path[4096];
    snprintf(path, sizeof path, "%s", info.dli_fname);
    char *slash = strrchr(path, '/');
    size_t used = slash ? (size_t)(slash + 1 - path) : 0;
    snprintf(path + used, sizeof path - used, "%s", INNER_NAME);
    char why[512], msg[2048];
    if (slim_unusable(why, sizeof why)) {
        if (log) log(env, fmi3Fatal, "logStatusFatal", slim_say(msg, sizeof msg, why));
        return 0;
    }
    lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        snprintf(why, sizeof why, "cannot load %.200s: %.250s", path, dlerror());
        if (log) log(env, fmi3Fatal, "logStatusFatal", slim_say(msg, sizeof msg, why));
        return 0;
    }
    /* every function is looked up; one the inner library lacks stays NULL (Error on call) */
#define X(n) p_##n = (n##TYPE *)dlsym(lib, #n);
    FMI3_FUNCS
#undef X
    return p_fmi3InstantiateCoSimulation && p_fmi3FreeInstance;
}

static void shim_log(fmi3InstanceEnvironment env, fmi3Status s, fmi3String category,
                     fmi3String message)
{
    Shim *c = (Shim *)env;
    if (s > c->worst) c->worst = s;
    if (!c->host_log || (s == fmi3OK && !c->logging_on)) return;
    c->host_log(c->host_env, s, category ? category : "", message ? message : "");
}

static fmi3Status finish(Shim *c, fmi3Status s)
{
    if (c->worst > s) s = c->worst;
    if (s == fmi3Fatal) c->fatal = 1;
    return s;
}

#define BEGIN(i_, name) Shim *c = (Shim *)(i_); \
    if (!c) return fmi3Error; \
    if (c->fatal) return fmi3Fatal; \
    if (!p_##name) { \
        if (c->host_log) c->host_log(c->host_env, fmi3Error, "logStatusError", \
                                     #name " is not supported by this FMU"); \
        return fmi3Error; \
    } \
    c->worst = fmi3OK;
#define FWD(name, params, args) \
    fmi3Status name params { BEGIN(instance, name); return finish(c, p_##name args); }

const char *fmi3GetVersion(void) { return fmi3Version; }

fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate)
{
    if (!load(instanceEnvironment, logMessage)) return NULL;
    Shim *c = (Shim *)calloc(1, sizeof *c);
    if (!c) return NULL;
    c->host_env = instanceEnvironment;
    c->host_log = logMessage;
    c->logging_on = loggingOn;
    /* the inner library forwards messages only with logging on: always on, filtered here */
    c->inner = p_fmi3InstantiateCoSimulation(
        instanceName, instantiationToken, resourcePath, visible, fmi3True, eventModeUsed,
        earlyReturnAllowed, requiredIntermediateVariables, nRequiredIntermediateVariables, c,
        shim_log, intermediateUpdate);
    if (!c->inner) {
        char msg[2048];
        slim_say(msg, sizeof msg, SLIM_IMPORT_FAILED("pythonfmu3"));
        if (logMessage) logMessage(instanceEnvironment, fmi3Fatal, "logStatusFatal", msg);
        free(c);
        return NULL;
    }
    return c;
}

#include "fmi3_cs_only.h"

void fmi3FreeInstance(fmi3Instance instance)
{
    Shim *c = (Shim *)instance;
    if (!c) return;
    if (!c->fatal) p_fmi3FreeInstance(c->inner);
    free(c);
}

fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn, size_t nCategories,
                               const fmi3String categories[])
{
    (void)nCategories; (void)categories;  /* the categories: all of them */
    Shim *c = (Shim *)instance;
    if (!c) return fmi3Error;
    if (c->fatal) return fmi3Fatal;
    c->logging_on = loggingOn;
    return fmi3OK;
}

FWD(fmi3EnterInitializationMode, (fmi3Instance instance, fmi3Boolean toleranceDefined, fmi3Float64
        tolerance, fmi3Float64 startTime, fmi3Boolean stopTimeDefined, fmi3Float64 stopTime),
    (c->inner, toleranceDefined, tolerance, startTime, stopTimeDefined, stopTime))
FWD(fmi3ExitInitializationMode, (fmi3Instance instance),
    (c->inner))
FWD(fmi3EnterEventMode, (fmi3Instance instance),
    (c->inner))
FWD(fmi3Terminate, (fmi3Instance instance),
    (c->inner))
FWD(fmi3Reset, (fmi3Instance instance),
    (c->inner))
FWD(fmi3GetFloat32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, fmi3Float32 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3GetFloat64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, fmi3Float64 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3GetInt8, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, fmi3Int8 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3GetUInt8, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, fmi3UInt8 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3GetInt16, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, fmi3Int16 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3GetUInt16, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, fmi3UInt16 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3GetInt32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, fmi3Int32 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3GetUInt32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, fmi3UInt32 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3GetInt64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, fmi3Int64 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3GetUInt64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, fmi3UInt64 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3GetBoolean, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, fmi3Boolean values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3GetString, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, fmi3String values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3GetBinary, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, size_t valueSizes[], fmi3Binary values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, valueSizes, values, nValues))
FWD(fmi3GetClock, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, fmi3Clock values[]),
    (c->inner, valueReferences, nValueReferences, values))
FWD(fmi3SetFloat32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, const fmi3Float32 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3SetFloat64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, const fmi3Float64 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3SetInt8, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, const fmi3Int8 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3SetUInt8, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, const fmi3UInt8 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3SetInt16, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, const fmi3Int16 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3SetUInt16, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, const fmi3UInt16 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3SetInt32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, const fmi3Int32 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3SetUInt32, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, const fmi3UInt32 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3SetInt64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, const fmi3Int64 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3SetUInt64, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, const fmi3UInt64 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3SetBoolean, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, const fmi3Boolean values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3SetString, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, const fmi3String values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, values, nValues))
FWD(fmi3SetBinary, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, const size_t valueSizes[], const fmi3Binary values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, valueSizes, values, nValues))
FWD(fmi3SetClock, (fmi3Instance instance, const fmi3ValueReference valueReferences[], size_t
        nValueReferences, const fmi3Clock values[]),
    (c->inner, valueReferences, nValueReferences, values))
FWD(fmi3GetNumberOfVariableDependencies, (fmi3Instance instance, fmi3ValueReference
        valueReference, size_t* nDependencies),
    (c->inner, valueReference, nDependencies))
FWD(fmi3GetVariableDependencies, (fmi3Instance instance, fmi3ValueReference dependent, size_t
        elementIndicesOfDependent[], fmi3ValueReference independents[], size_t
        elementIndicesOfIndependents[], fmi3DependencyKind dependencyKinds[], size_t
        nDependencies),
    (c->inner, dependent, elementIndicesOfDependent, independents, elementIndicesOfIndependents,
        dependencyKinds, nDependencies))
FWD(fmi3GetFMUState, (fmi3Instance instance, fmi3FMUState* FMUState),
    (c->inner, FMUState))
FWD(fmi3SetFMUState, (fmi3Instance instance, fmi3FMUState FMUState),
    (c->inner, FMUState))
FWD(fmi3FreeFMUState, (fmi3Instance instance, fmi3FMUState* FMUState),
    (c->inner, FMUState))
FWD(fmi3SerializedFMUStateSize, (fmi3Instance instance, fmi3FMUState FMUState, size_t* size),
    (c->inner, FMUState, size))
FWD(fmi3SerializeFMUState, (fmi3Instance instance, fmi3FMUState FMUState, fmi3Byte
        serializedState[], size_t size),
    (c->inner, FMUState, serializedState, size))
FWD(fmi3DeserializeFMUState, (fmi3Instance instance, const fmi3Byte serializedState[], size_t
        size, fmi3FMUState* FMUState),
    (c->inner, serializedState, size, FMUState))
FWD(fmi3GetDirectionalDerivative, (fmi3Instance instance, const fmi3ValueReference unknowns[],
        size_t nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64
        seed[], size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity),
    (c->inner, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity))
FWD(fmi3GetAdjointDerivative, (fmi3Instance instance, const fmi3ValueReference unknowns[], size_t
        nUnknowns, const fmi3ValueReference knowns[], size_t nKnowns, const fmi3Float64 seed[],
        size_t nSeed, fmi3Float64 sensitivity[], size_t nSensitivity),
    (c->inner, unknowns, nUnknowns, knowns, nKnowns, seed, nSeed, sensitivity, nSensitivity))
FWD(fmi3EnterConfigurationMode, (fmi3Instance instance),
    (c->inner))
FWD(fmi3ExitConfigurationMode, (fmi3Instance instance),
    (c->inner))
FWD(fmi3GetIntervalDecimal, (fmi3Instance instance, const fmi3ValueReference valueReferences[],
        size_t nValueReferences, fmi3Float64 intervals[], fmi3IntervalQualifier qualifiers[]),
    (c->inner, valueReferences, nValueReferences, intervals, qualifiers))
FWD(fmi3GetIntervalFraction, (fmi3Instance instance, const fmi3ValueReference valueReferences[],
        size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[],
        fmi3IntervalQualifier qualifiers[]),
    (c->inner, valueReferences, nValueReferences, counters, resolutions, qualifiers))
FWD(fmi3GetShiftDecimal, (fmi3Instance instance, const fmi3ValueReference valueReferences[],
        size_t nValueReferences, fmi3Float64 shifts[]),
    (c->inner, valueReferences, nValueReferences, shifts))
FWD(fmi3GetShiftFraction, (fmi3Instance instance, const fmi3ValueReference valueReferences[],
        size_t nValueReferences, fmi3UInt64 counters[], fmi3UInt64 resolutions[]),
    (c->inner, valueReferences, nValueReferences, counters, resolutions))
FWD(fmi3SetIntervalDecimal, (fmi3Instance instance, const fmi3ValueReference valueReferences[],
        size_t nValueReferences, const fmi3Float64 intervals[]),
    (c->inner, valueReferences, nValueReferences, intervals))
FWD(fmi3SetIntervalFraction, (fmi3Instance instance, const fmi3ValueReference valueReferences[],
        size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]),
    (c->inner, valueReferences, nValueReferences, counters, resolutions))
FWD(fmi3SetShiftDecimal, (fmi3Instance instance, const fmi3ValueReference valueReferences[],
        size_t nValueReferences, const fmi3Float64 shifts[]),
    (c->inner, valueReferences, nValueReferences, shifts))
FWD(fmi3SetShiftFraction, (fmi3Instance instance, const fmi3ValueReference valueReferences[],
        size_t nValueReferences, const fmi3UInt64 counters[], const fmi3UInt64 resolutions[]),
    (c->inner, valueReferences, nValueReferences, counters, resolutions))
FWD(fmi3EvaluateDiscreteStates, (fmi3Instance instance),
    (c->inner))
FWD(fmi3UpdateDiscreteStates, (fmi3Instance instance, fmi3Boolean* discreteStatesNeedUpdate,
        fmi3Boolean* terminateSimulation, fmi3Boolean* nominalsOfContinuousStatesChanged,
        fmi3Boolean* valuesOfContinuousStatesChanged, fmi3Boolean* nextEventTimeDefined,
        fmi3Float64* nextEventTime),
    (c->inner, discreteStatesNeedUpdate, terminateSimulation, nominalsOfContinuousStatesChanged,
        valuesOfContinuousStatesChanged, nextEventTimeDefined, nextEventTime))
FWD(fmi3EnterContinuousTimeMode, (fmi3Instance instance),
    (c->inner))
FWD(fmi3CompletedIntegratorStep, (fmi3Instance instance, fmi3Boolean
        noSetFMUStatePriorToCurrentPoint, fmi3Boolean* enterEventMode, fmi3Boolean*
        terminateSimulation),
    (c->inner, noSetFMUStatePriorToCurrentPoint, enterEventMode, terminateSimulation))
FWD(fmi3SetTime, (fmi3Instance instance, fmi3Float64 time),
    (c->inner, time))
FWD(fmi3SetContinuousStates, (fmi3Instance instance, const fmi3Float64 continuousStates[], size_t
        nContinuousStates),
    (c->inner, continuousStates, nContinuousStates))
FWD(fmi3GetContinuousStateDerivatives, (fmi3Instance instance, fmi3Float64 derivatives[], size_t
        nContinuousStates),
    (c->inner, derivatives, nContinuousStates))
FWD(fmi3GetEventIndicators, (fmi3Instance instance, fmi3Float64 eventIndicators[], size_t
        nEventIndicators),
    (c->inner, eventIndicators, nEventIndicators))
FWD(fmi3GetContinuousStates, (fmi3Instance instance, fmi3Float64 continuousStates[], size_t
        nContinuousStates),
    (c->inner, continuousStates, nContinuousStates))
FWD(fmi3GetNominalsOfContinuousStates, (fmi3Instance instance, fmi3Float64 nominals[], size_t
        nContinuousStates),
    (c->inner, nominals, nContinuousStates))
FWD(fmi3GetNumberOfEventIndicators, (fmi3Instance instance, size_t* nEventIndicators),
    (c->inner, nEventIndicators))
FWD(fmi3GetNumberOfContinuousStates, (fmi3Instance instance, size_t* nContinuousStates),
    (c->inner, nContinuousStates))
FWD(fmi3EnterStepMode, (fmi3Instance instance),
    (c->inner))
FWD(fmi3GetOutputDerivatives, (fmi3Instance instance, const fmi3ValueReference valueReferences[],
        size_t nValueReferences, const fmi3Int32 orders[], fmi3Float64 values[], size_t nValues),
    (c->inner, valueReferences, nValueReferences, orders, values, nValues))
FWD(fmi3DoStep, (fmi3Instance instance, fmi3Float64 currentCommunicationPoint, fmi3Float64
        communicationStepSize, fmi3Boolean noSetFMUStatePriorToCurrentPoint, fmi3Boolean*
        eventHandlingNeeded, fmi3Boolean* terminateSimulation, fmi3Boolean* earlyReturn,
        fmi3Float64* lastSuccessfulTime),
    (c->inner, currentCommunicationPoint, communicationStepSize, noSetFMUStatePriorToCurrentPoint,
        eventHandlingNeeded, terminateSimulation, earlyReturn, lastSuccessfulTime))
FWD(fmi3ActivateModelPartition, (fmi3Instance instance, fmi3ValueReference clockReference,
        fmi3Float64 activationTime),
    (c->inner, clockReference, activationTime))
