/* The FMI 3.0 instantiation functions of the interface types the plant FMU does not offer
 * (model exchange, scheduled execution): NULL with an error message. Included by the FMI 3
 * libraries of both plant FMUs (shim3.c, standalone/fmi3_plant.c) after fmi3Functions.h. */
#ifndef FMI3_CS_ONLY_H
#define FMI3_CS_ONLY_H

static void cs_only(fmi3InstanceEnvironment env, fmi3LogMessageCallback log)
{
    if (log) log(env, fmi3Error, "logStatusError", "this FMU is co-simulation only");
}

fmi3Instance fmi3InstantiateModelExchange(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage)
{
    (void)instanceName; (void)instantiationToken; (void)resourcePath; (void)visible;
    (void)loggingOn;
    cs_only(instanceEnvironment, logMessage);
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
    cs_only(instanceEnvironment, logMessage);
    return NULL;
}

#endif
