/* Status shim for pythonfmu 0.7.0 FMUs (FMI 2.0 CS), C99, Linux.
 *
 * Installed as binaries/linux64/<modelIdentifier>.so; pythonfmu's own library is renamed
 * binaries/linux64/pythonfmu-export.so next to it and loaded with dlopen. Every call is
 * forwarded; the shim
 *   - returns max(status returned by pythonfmu, worst status the Python slave logged during
 *     the call): the slave says "this call failed with fmi2Error" by self.log(msg,
 *     Fmi2Status.error) and returning normally (pythonfmu itself can only return OK,
 *     Discard from do_step == False, or Fatal on an exception);
 *   - forwards messages to the host with '%' escaped (pythonfmu passes the message as the
 *     printf format), always for status >= warning, status OK only if logging is on;
 *   - after fmi2Fatal forwards nothing any more (pythonfmu's Python objects are then already
 *     released: calling on would be a use-after-free); fmi2FreeInstance then only frees
 *     the shim's own memory.
 * Build: gcc -std=c99 -O2 -shared -fPIC -I<fmi2 headers> shim.c -o <id>.so -ldl
 */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "slim_needs.h"

#define INNER_NAME "pythonfmu-export.so"

static void *lib = NULL;
#define X(name) static name##TYPE *p_##name = NULL;
#define FMI2_FUNCS \
    X(fmi2Instantiate) X(fmi2FreeInstance) X(fmi2SetDebugLogging) X(fmi2SetupExperiment) \
    X(fmi2EnterInitializationMode) X(fmi2ExitInitializationMode) X(fmi2Terminate) \
    X(fmi2Reset) X(fmi2GetReal) X(fmi2GetInteger) X(fmi2GetBoolean) X(fmi2GetString) \
    X(fmi2SetReal) X(fmi2SetInteger) X(fmi2SetBoolean) X(fmi2SetString) \
    X(fmi2GetFMUstate) X(fmi2SetFMUstate) X(fmi2FreeFMUstate) X(fmi2SerializedFMUstateSize) \
    X(fmi2SerializeFMUstate) X(fmi2DeSerializeFMUstate) X(fmi2DoStep) X(fmi2CancelStep) \
    X(fmi2GetStatus) X(fmi2GetRealStatus) X(fmi2GetIntegerStatus) X(fmi2GetBooleanStatus) \
    X(fmi2GetStringStatus) X(fmi2GetDirectionalDerivative) X(fmi2SetRealInputDerivatives) \
    X(fmi2GetRealOutputDerivatives)
FMI2_FUNCS
#undef X

typedef struct {
    fmi2Component inner;
    fmi2CallbackFunctions host;   /* the host's callbacks (copied) */
    fmi2CallbackFunctions mine;   /* given to pythonfmu: logger = shim_logger */
    fmi2Status worst;             /* worst status logged during the current call */
    int logging_on;
    int fatal;
    char *name;
} Shim;

static int load(const fmi2CallbackFunctions *f, fmi2String name)
{
    if (lib) return 1;
    Dl_info info;
    if (!dladdr((void *)&load, &info) || !info.dli_fname) return 0;
    char path[4096];
    snprintf(path, sizeof path, "%s", info.dli_fname);
    char *slash = strrchr(path, '/');
    snprintf(slash ? slash + 1 : path, sizeof path - (slash ? (size_t)(slash + 1 - path) : 0),
             "%s", INNER_NAME);
    char why[512], msg[2048];
    if (slim_unusable(why, sizeof why)) {
        slim_say(msg, sizeof msg, why);
        if (f && f->logger)
            f->logger(f->componentEnvironment, name, fmi2Fatal, "logStatusFatal", "%s", msg);
        return 0;
    }
    lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!lib) {
        snprintf(why, sizeof why, "cannot load %.200s: %.250s", path, dlerror());
        slim_say(msg, sizeof msg, why);
        if (f && f->logger)
            f->logger(f->componentEnvironment, name, fmi2Fatal, "logStatusFatal", "%s", msg);
        return 0;
    }
#define X(n) p_##n = (n##TYPE *)dlsym(lib, #n); if (!p_##n) return 0;
    FMI2_FUNCS
#undef X
    return 1;
}

static void shim_logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status s,
                        fmi2String category, fmi2String message, ...)
{
    Shim *c = (Shim *)env;
    if (s > c->worst) c->worst = s;
    if (!c->host.logger || (s == fmi2OK && !c->logging_on)) return;
    /* the logger is printf-style: escape '%' (hosts that do not format see the text as is
       unless it contains '%') */
    const char *m = message ? message : "";
    size_t n = 0;
    for (const char *p = m; *p; ++p) n += (*p == '%') ? 2 : 1;
    char stackbuf[1024];
    char *buf = n < sizeof stackbuf ? stackbuf : (char *)malloc(n + 1);
    if (!buf) return;
    char *q = buf;
    for (const char *p = m; *p; ++p) { *q++ = *p; if (*p == '%') *q++ = '%'; }
    *q = 0;
    c->host.logger(c->host.componentEnvironment, name, s, category ? category : "", buf);
    if (buf != stackbuf) free(buf);
}

static fmi2Status finish(Shim *c, fmi2Status s)
{
    if (c->worst > s) s = c->worst;
    if (s == fmi2Fatal) c->fatal = 1;
    return s;
}

#define BEGIN(c_) Shim *c = (Shim *)(c_); \
    if (!c) return fmi2Error; \
    if (c->fatal) return fmi2Fatal; \
    c->worst = fmi2OK;
#define CALL(expr) return finish(c, (expr))

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String name, fmi2Type type, fmi2String guid,
                              fmi2String resources, const fmi2CallbackFunctions *f,
                              fmi2Boolean visible, fmi2Boolean loggingOn)
{
    if (!f || !load(f, name)) return NULL;
    Shim *c = (Shim *)calloc(1, sizeof *c);
    if (!c) return NULL;
    c->host = *f;
    c->mine = *f;
    c->mine.logger = shim_logger;
    c->mine.componentEnvironment = c;
    c->logging_on = loggingOn;
    c->name = strdup(name ? name : "");
    /* pythonfmu forwards log messages only with logging on: always on, filtered here */
    c->inner = p_fmi2Instantiate(name, type, guid, resources, &c->mine, visible, fmi2True);
    if (!c->inner) {
        char msg[2048];
        slim_say(msg, sizeof msg, SLIM_IMPORT_FAILED("pythonfmu"));
        if (f->logger)
            f->logger(f->componentEnvironment, name, fmi2Fatal, "logStatusFatal", "%s", msg);
        free(c->name);
        free(c);
        return NULL;
    }
    return c;
}

void fmi2FreeInstance(fmi2Component cc)
{
    Shim *c = (Shim *)cc;
    if (!c) return;
    if (!c->fatal) p_fmi2FreeInstance(c->inner);
    free(c->name);
    free(c);
}

fmi2Status fmi2SetDebugLogging(fmi2Component cc, fmi2Boolean on, size_t n, const fmi2String cat[])
{
    (void)n; (void)cat;  /* categories: this sketch keeps all */
    BEGIN(cc);
    c->logging_on = on;
    return fmi2OK;
}

fmi2Status fmi2SetupExperiment(fmi2Component cc, fmi2Boolean td, fmi2Real tol, fmi2Real t0,
                               fmi2Boolean sd, fmi2Real t1)
{ BEGIN(cc); CALL(p_fmi2SetupExperiment(c->inner, td, tol, t0, sd, t1)); }
fmi2Status fmi2EnterInitializationMode(fmi2Component cc)
{ BEGIN(cc); CALL(p_fmi2EnterInitializationMode(c->inner)); }
fmi2Status fmi2ExitInitializationMode(fmi2Component cc)
{ BEGIN(cc); CALL(p_fmi2ExitInitializationMode(c->inner)); }
fmi2Status fmi2Terminate(fmi2Component cc) { BEGIN(cc); CALL(p_fmi2Terminate(c->inner)); }
fmi2Status fmi2Reset(fmi2Component cc) { BEGIN(cc); CALL(p_fmi2Reset(c->inner)); }

#define GETSET(T, CT) \
fmi2Status fmi2Get##T(fmi2Component cc, const fmi2ValueReference vr[], size_t n, CT v[]) \
{ BEGIN(cc); CALL(p_fmi2Get##T(c->inner, vr, n, v)); } \
fmi2Status fmi2Set##T(fmi2Component cc, const fmi2ValueReference vr[], size_t n, const CT v[]) \
{ BEGIN(cc); CALL(p_fmi2Set##T(c->inner, vr, n, v)); }
GETSET(Real, fmi2Real)
GETSET(Integer, fmi2Integer)
GETSET(Boolean, fmi2Boolean)
GETSET(String, fmi2String)

fmi2Status fmi2GetFMUstate(fmi2Component cc, fmi2FMUstate *s)
{ BEGIN(cc); CALL(p_fmi2GetFMUstate(c->inner, s)); }
fmi2Status fmi2SetFMUstate(fmi2Component cc, fmi2FMUstate s)
{ BEGIN(cc); CALL(p_fmi2SetFMUstate(c->inner, s)); }
fmi2Status fmi2FreeFMUstate(fmi2Component cc, fmi2FMUstate *s)
{ BEGIN(cc); CALL(p_fmi2FreeFMUstate(c->inner, s)); }
fmi2Status fmi2SerializedFMUstateSize(fmi2Component cc, fmi2FMUstate s, size_t *n)
{ BEGIN(cc); CALL(p_fmi2SerializedFMUstateSize(c->inner, s, n)); }
fmi2Status fmi2SerializeFMUstate(fmi2Component cc, fmi2FMUstate s, fmi2Byte b[], size_t n)
{ BEGIN(cc); CALL(p_fmi2SerializeFMUstate(c->inner, s, b, n)); }
fmi2Status fmi2DeSerializeFMUstate(fmi2Component cc, const fmi2Byte b[], size_t n, fmi2FMUstate *s)
{ BEGIN(cc); CALL(p_fmi2DeSerializeFMUstate(c->inner, b, n, s)); }

fmi2Status fmi2DoStep(fmi2Component cc, fmi2Real t, fmi2Real h, fmi2Boolean noSet)
{ BEGIN(cc); CALL(p_fmi2DoStep(c->inner, t, h, noSet)); }
fmi2Status fmi2CancelStep(fmi2Component cc) { BEGIN(cc); CALL(p_fmi2CancelStep(c->inner)); }
fmi2Status fmi2GetStatus(fmi2Component cc, const fmi2StatusKind k, fmi2Status *v)
{ BEGIN(cc); CALL(p_fmi2GetStatus(c->inner, k, v)); }
fmi2Status fmi2GetRealStatus(fmi2Component cc, const fmi2StatusKind k, fmi2Real *v)
{ BEGIN(cc); CALL(p_fmi2GetRealStatus(c->inner, k, v)); }
fmi2Status fmi2GetIntegerStatus(fmi2Component cc, const fmi2StatusKind k, fmi2Integer *v)
{ BEGIN(cc); CALL(p_fmi2GetIntegerStatus(c->inner, k, v)); }
fmi2Status fmi2GetBooleanStatus(fmi2Component cc, const fmi2StatusKind k, fmi2Boolean *v)
{ BEGIN(cc); CALL(p_fmi2GetBooleanStatus(c->inner, k, v)); }
fmi2Status fmi2GetStringStatus(fmi2Component cc, const fmi2StatusKind k, fmi2String *v)
{ BEGIN(cc); CALL(p_fmi2GetStringStatus(c->inner, k, v)); }
fmi2Status fmi2GetDirectionalDerivative(fmi2Component cc, const fmi2ValueReference u[], size_t nu,
    const fmi2ValueReference z[], size_t nz, const fmi2Real dv[], fmi2Real df[])
{ BEGIN(cc); CALL(p_fmi2GetDirectionalDerivative(c->inner, u, nu, z, nz, dv, df)); }
fmi2Status fmi2SetRealInputDerivatives(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
    const fmi2Integer o[], const fmi2Real v[])
{ BEGIN(cc); CALL(p_fmi2SetRealInputDerivatives(c->inner, vr, n, o, v)); }
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
    const fmi2Integer o[], fmi2Real v[])
{ BEGIN(cc); CALL(p_fmi2GetRealOutputDerivatives(c->inner, vr, n, o, v)); }
