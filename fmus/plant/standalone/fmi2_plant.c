/* FMI 2.0 co-simulation library of the self-contained plant FMU, C99, Linux.
 *
 * No Python in the host: every call goes to the plant process (plant_process.h, whose
 * client_* functions build the requests for both FMI versions), which hosts the slim FMU's
 * slave class, so statuses and messages are the slim FMU's. Messages reach the host's logger
 * with '%' escaped (the logger is printf-style): status >= Warning always, OK only with
 * logging on. A Fatal status (a broken FMU, or the plant process gone: the message says
 * which) makes every later call Fatal, without calling the process.
 */
#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "plant_process.h"

typedef struct {
    PlantClient pc;
    fmi2CallbackFunctions host;
    char *name;
    int logging_on;
} Instance;

static void host_log(void *env, int status, const char *category, const char *msg)
{
    Instance *c = (Instance *)env;
    if (!c->host.logger || (status == ST_OK && !c->logging_on)) return;
    size_t n = 0;
    for (const char *p = msg; *p; ++p) n += (*p == '%') ? 2 : 1;
    char *buf = (char *)malloc(n + 1);
    if (!buf) return;
    char *q = buf;
    for (const char *p = msg; *p; ++p) { *q++ = *p; if (*p == '%') *q++ = '%'; }
    *q = 0;
    c->host.logger(c->host.componentEnvironment, c->name, (fmi2Status)status, category, buf);
    free(buf);
}

#define BEGIN(cc) Instance *c = (Instance *)(cc); \
    if (!c) return fmi2Error; \
    if (c->pc.fatal) return fmi2Fatal;

static fmi2Status unsupported(Instance *c, const char *what)
{
    return (fmi2Status)client_error(&c->pc, what);
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                              fmi2String resources, const fmi2CallbackFunctions *f,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    (void)guid; (void)resources;  /* the resources are found from this library's path */
    if (!f) return NULL;
    Instance *c = (Instance *)calloc(1, sizeof *c);
    if (!c) return NULL;
    c->host = *f;
    c->name = strdup(name ? name : "");
    c->logging_on = loggingOn;
    c->pc.log = host_log;
    c->pc.env = c;
    c->pc.fmi = "fmi2";
    c->pc.state = "FMUstate";
    if (type != fmi2CoSimulation) {
        unsupported(c, "fmi2Instantiate: this FMU is co-simulation only (fmi2CoSimulation)");
    } else if (client_open(&c->pc, 2, c->name, visible) < ST_ERROR) {
        return c;
    }
    free(c->name);
    free(c);
    return NULL;
}

void fmi2FreeInstance(fmi2Component cc)
{
    Instance *c = (Instance *)cc;
    if (!c) return;
    client_close(&c->pc);
    free(c->name);
    free(c);
}

fmi2Status fmi2SetDebugLogging(fmi2Component cc, fmi2Boolean on, size_t n,
                               const fmi2String cat[])
{
    (void)n; (void)cat;  /* categories: all of them */
    BEGIN(cc);
    c->logging_on = on;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component cc, fmi2Boolean td, fmi2Real tol, fmi2Real t0,
                               fmi2Boolean sd, fmi2Real t1)
{ BEGIN(cc); return (fmi2Status)client_experiment(&c->pc, OP_SETUP, td, tol, t0, sd, t1); }

static fmi2Status simple(fmi2Component cc, uint32_t op)
{ BEGIN(cc); return (fmi2Status)client_simple(&c->pc, op); }

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return simple(c, OP_ENTER_INIT); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return simple(c, OP_EXIT_INIT); }
fmi2Status fmi2Terminate(fmi2Component c) { return simple(c, OP_TERMINATE); }
fmi2Status fmi2Reset(fmi2Component c) { return simple(c, OP_RESET); }

fmi2Status fmi2GetReal(fmi2Component cc, const fmi2ValueReference vr[], size_t n, fmi2Real v[])
{ BEGIN(cc); return (fmi2Status)client_get(&c->pc, K_REAL, vr, n, v, sizeof *v); }
fmi2Status fmi2GetInteger(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer v[])
{ BEGIN(cc); return (fmi2Status)client_get(&c->pc, K_INTEGER, vr, n, v, sizeof *v); }
fmi2Status fmi2GetBoolean(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
                          fmi2Boolean v[])
{ BEGIN(cc); return (fmi2Status)client_get_booleans(&c->pc, vr, n, v, sizeof *v); }
fmi2Status fmi2GetString(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
                         fmi2String v[])
{ BEGIN(cc); return (fmi2Status)client_get_strings(&c->pc, vr, n, v); }

fmi2Status fmi2SetReal(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real v[])
{ BEGIN(cc); return (fmi2Status)client_set(&c->pc, K_REAL, vr, n, v, sizeof *v); }
fmi2Status fmi2SetInteger(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer v[])
{ BEGIN(cc); return (fmi2Status)client_set(&c->pc, K_INTEGER, vr, n, v, sizeof *v); }
fmi2Status fmi2SetBoolean(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
                          const fmi2Boolean v[])
{ BEGIN(cc); return (fmi2Status)client_set_booleans(&c->pc, vr, n, v, sizeof *v); }
fmi2Status fmi2SetString(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
                         const fmi2String v[])
{ BEGIN(cc); return (fmi2Status)client_set_strings(&c->pc, vr, n, v); }

fmi2Status fmi2GetFMUstate(fmi2Component cc, fmi2FMUstate *s)
{ BEGIN(cc); return (fmi2Status)client_get_state(&c->pc, s); }
fmi2Status fmi2SetFMUstate(fmi2Component cc, fmi2FMUstate s)
{ BEGIN(cc); return (fmi2Status)client_set_state(&c->pc, s); }
fmi2Status fmi2FreeFMUstate(fmi2Component cc, fmi2FMUstate *s)
{ BEGIN(cc); return (fmi2Status)client_free_state(&c->pc, s); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component cc, fmi2FMUstate s, size_t *n)
{ BEGIN(cc); return (fmi2Status)client_state_size(&c->pc, s, n); }
fmi2Status fmi2SerializeFMUstate(fmi2Component cc, fmi2FMUstate s, fmi2Byte b[], size_t n)
{ BEGIN(cc); return (fmi2Status)client_serialize(&c->pc, s, (unsigned char *)b, n); }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component cc, const fmi2Byte b[], size_t n,
                                   fmi2FMUstate *s)
{ BEGIN(cc); return (fmi2Status)client_deserialize(&c->pc, (const unsigned char *)b, n, s); }

fmi2Status fmi2DoStep(fmi2Component cc, fmi2Real t, fmi2Real h, fmi2Boolean noSet)
{
    (void)noSet;
    BEGIN(cc);
    return (fmi2Status)client_do_step(&c->pc, t, h);
}

fmi2Status fmi2CancelStep(fmi2Component cc)
{ BEGIN(cc); return unsupported(c, "fmi2CancelStep: the plant steps synchronously"); }
fmi2Status fmi2GetStatus(fmi2Component cc, const fmi2StatusKind k, fmi2Status *v)
{ (void)k; (void)v; BEGIN(cc); return unsupported(c, "fmi2GetStatus is not supported"); }
fmi2Status fmi2GetRealStatus(fmi2Component cc, const fmi2StatusKind k, fmi2Real *v)
{ (void)k; (void)v; BEGIN(cc); return unsupported(c, "fmi2GetRealStatus is not supported"); }
fmi2Status fmi2GetIntegerStatus(fmi2Component cc, const fmi2StatusKind k, fmi2Integer *v)
{ (void)k; (void)v; BEGIN(cc); return unsupported(c, "fmi2GetIntegerStatus is not supported"); }
fmi2Status fmi2GetBooleanStatus(fmi2Component cc, const fmi2StatusKind k, fmi2Boolean *v)
{ (void)k; (void)v; BEGIN(cc); return unsupported(c, "fmi2GetBooleanStatus is not supported"); }
fmi2Status fmi2GetStringStatus(fmi2Component cc, const fmi2StatusKind k, fmi2String *v)
{ (void)k; (void)v; BEGIN(cc); return unsupported(c, "fmi2GetStringStatus is not supported"); }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component cc, const fmi2ValueReference u[],
    size_t nu, const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real df[])
{
    (void)u; (void)nu; (void)z; (void)nz; (void)dv; (void)df;
    BEGIN(cc);
    return unsupported(c, "fmi2GetDirectionalDerivative is not supported");
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component cc, const fmi2ValueReference vr[],
    size_t n, const fmi2Integer o[], const fmi2Real v[])
{
    (void)vr; (void)n; (void)o; (void)v;
    BEGIN(cc);
    return unsupported(c, "fmi2SetRealInputDerivatives is not supported");
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component cc, const fmi2ValueReference vr[],
    size_t n, const fmi2Integer o[], fmi2Real v[])
{
    (void)vr; (void)n; (void)o; (void)v;
    BEGIN(cc);
    return unsupported(c, "fmi2GetRealOutputDerivatives is not supported");
}
