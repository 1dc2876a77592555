/* FMI 2.0 co-simulation library of the self-contained plant FMU, C99, Linux.
 *
 * No Python in the host: every call goes to the plant process (plant_process.h), which hosts
 * the slim FMU's slave class, so statuses and messages are the slim FMU's. Messages reach the
 * host's logger with '%' escaped (the logger is printf-style): status >= Warning always, OK
 * only with logging on. A Fatal status (a broken FMU, or the plant process gone: the message
 * says which) makes every later call Fatal, without calling the process.
 */
#define _GNU_SOURCE
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "plant_process.h"

typedef struct {
    PlantProcess proc;
    fmi2CallbackFunctions host;
    char *name;
    int logging_on;
    int fatal;
    Buf strings;          /* fmi2GetString's values, valid until the next call */
    const char **string_ptrs;
    size_t n_string_ptrs;
    uint32_t ser_id;      /* the state serialised last (size, then bytes) */
    Buf ser;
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

static fmi2Status call(Instance *c)
{
    int s = plant_call(&c->proc, host_log, c);
    if (s < ST_OK || s > ST_FATAL) s = ST_FATAL;
    if (s == ST_FATAL) c->fatal = 1;
    return (fmi2Status)s;
}

#define BEGIN(cc) Instance *c = (Instance *)(cc); \
    if (!c) return fmi2Error; \
    if (c->fatal) return fmi2Fatal;

static fmi2Status unsupported(Instance *c, const char *what)
{
    host_log(c, ST_ERROR, "logStatusError", what);
    return fmi2Error;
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
    if (type != fmi2CoSimulation) {
        host_log(c, ST_ERROR, "logStatusError",
                 "fmi2Instantiate: this FMU is co-simulation only (fmi2CoSimulation)");
        free(c->name);
        free(c);
        return NULL;
    }
    if (plant_start(&c->proc, 2) != 0) {
        host_log(c, ST_FATAL, "logStatusFatal", c->proc.why);
        plant_stop(&c->proc);
        free(c->name);
        free(c);
        return NULL;
    }
    plant_begin(&c->proc, OP_INSTANTIATE);
    buf_str(&c->proc.req, c->name);
    buf_u32(&c->proc.req, visible ? 1u : 0u);
    if (call(c) >= fmi2Error) {
        plant_stop(&c->proc);
        free(c->name);
        free(c);
        return NULL;
    }
    return c;
}

void fmi2FreeInstance(fmi2Component cc)
{
    Instance *c = (Instance *)cc;
    if (!c) return;
    if (!c->fatal) {
        plant_begin(&c->proc, OP_FREE);
        call(c);
    }
    plant_stop(&c->proc);
    buf_free(&c->strings);
    buf_free(&c->ser);
    free(c->string_ptrs);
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
{
    BEGIN(cc);
    plant_begin(&c->proc, OP_SETUP);
    buf_u32(&c->proc.req, td ? 1u : 0u);
    buf_f64(&c->proc.req, tol);
    buf_f64(&c->proc.req, t0);
    buf_u32(&c->proc.req, sd ? 1u : 0u);
    buf_f64(&c->proc.req, t1);
    return call(c);
}

static fmi2Status simple(fmi2Component cc, uint32_t op)
{
    BEGIN(cc);
    plant_begin(&c->proc, op);
    return call(c);
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) { return simple(c, OP_ENTER_INIT); }
fmi2Status fmi2ExitInitializationMode(fmi2Component c) { return simple(c, OP_EXIT_INIT); }
fmi2Status fmi2Terminate(fmi2Component c) { return simple(c, OP_TERMINATE); }
fmi2Status fmi2Reset(fmi2Component c) { return simple(c, OP_RESET); }

static fmi2Status get(Instance *c, uint32_t kind, const fmi2ValueReference vr[], size_t n,
                      void *out, size_t size)
{
    plant_begin(&c->proc, OP_GET);
    buf_u32(&c->proc.req, kind);
    buf_u32(&c->proc.req, (uint32_t)n);
    buf_put(&c->proc.req, vr, n * sizeof *vr);
    fmi2Status s = call(c);
    if (s != fmi2Fatal) buf_take(&c->proc.rep, out, n * size);
    return s;
}

fmi2Status fmi2GetReal(fmi2Component cc, const fmi2ValueReference vr[], size_t n, fmi2Real v[])
{ BEGIN(cc); return get(c, K_REAL, vr, n, v, sizeof *v); }
fmi2Status fmi2GetInteger(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
                          fmi2Integer v[])
{ BEGIN(cc); return get(c, K_INTEGER, vr, n, v, sizeof *v); }
fmi2Status fmi2GetBoolean(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
                          fmi2Boolean v[])
{ BEGIN(cc); return get(c, K_BOOLEAN, vr, n, v, sizeof *v); }

fmi2Status fmi2GetString(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
                         fmi2String v[])
{
    BEGIN(cc);
    plant_begin(&c->proc, OP_GET);
    buf_u32(&c->proc.req, K_STRING);
    buf_u32(&c->proc.req, (uint32_t)n);
    buf_put(&c->proc.req, vr, n * sizeof *vr);
    fmi2Status s = call(c);
    if (s == fmi2Fatal) return s;
    /* copy the strings out of the reply, each NUL-terminated, then point at them */
    buf_reset(&c->strings);
    size_t *offs = (size_t *)calloc(n ? n : 1, sizeof *offs);
    if (!offs) return unsupported(c, "fmi2GetString: out of memory");
    for (size_t k = 0; k < n; ++k) {
        uint32_t len = buf_take_u32(&c->proc.rep);
        offs[k] = c->strings.n;
        if (c->proc.rep.bad || c->proc.rep.pos + len > c->proc.rep.n) len = 0;
        buf_put(&c->strings, c->proc.rep.d + c->proc.rep.pos, len);
        c->proc.rep.pos += len;
        buf_put(&c->strings, "", 1);
    }
    if (n > c->n_string_ptrs) {
        free(c->string_ptrs);
        c->string_ptrs = (const char **)calloc(n, sizeof *c->string_ptrs);
        c->n_string_ptrs = c->string_ptrs ? n : 0;
    }
    if (c->strings.bad || (n && !c->string_ptrs)) {
        free(offs);
        return unsupported(c, "fmi2GetString: out of memory");
    }
    for (size_t k = 0; k < n; ++k) v[k] = (const char *)c->strings.d + offs[k];
    free(offs);
    return s;
}

static fmi2Status set(Instance *c, uint32_t kind, const fmi2ValueReference vr[], size_t n,
                      const void *values, size_t size)
{
    plant_begin(&c->proc, OP_SET);
    buf_u32(&c->proc.req, kind);
    buf_u32(&c->proc.req, (uint32_t)n);
    buf_put(&c->proc.req, vr, n * sizeof *vr);
    buf_put(&c->proc.req, values, n * size);
    return call(c);
}

fmi2Status fmi2SetReal(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real v[])
{ BEGIN(cc); return set(c, K_REAL, vr, n, v, sizeof *v); }
fmi2Status fmi2SetInteger(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
                          const fmi2Integer v[])
{ BEGIN(cc); return set(c, K_INTEGER, vr, n, v, sizeof *v); }
fmi2Status fmi2SetBoolean(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
                          const fmi2Boolean v[])
{ BEGIN(cc); return set(c, K_BOOLEAN, vr, n, v, sizeof *v); }

fmi2Status fmi2SetString(fmi2Component cc, const fmi2ValueReference vr[], size_t n,
                         const fmi2String v[])
{
    BEGIN(cc);
    plant_begin(&c->proc, OP_SET);
    buf_u32(&c->proc.req, K_STRING);
    buf_u32(&c->proc.req, (uint32_t)n);
    buf_put(&c->proc.req, vr, n * sizeof *vr);
    for (size_t k = 0; k < n; ++k) buf_str(&c->proc.req, v[k]);
    return call(c);
}

/* An FMU state is the plant process's id of it, as a pointer. */
fmi2Status fmi2GetFMUstate(fmi2Component cc, fmi2FMUstate *s)
{
    BEGIN(cc);
    if (!s) return unsupported(c, "fmi2GetFMUstate: FMUstate is NULL");
    plant_begin(&c->proc, OP_GET_STATE);
    buf_u32(&c->proc.req, (uint32_t)(uintptr_t)*s);  /* non-zero: overwrite that state */
    fmi2Status st = call(c);
    if (st != fmi2Fatal) *s = (fmi2FMUstate)(uintptr_t)buf_take_u32(&c->proc.rep);
    return st;
}

fmi2Status fmi2SetFMUstate(fmi2Component cc, fmi2FMUstate s)
{
    BEGIN(cc);
    plant_begin(&c->proc, OP_SET_STATE);
    buf_u32(&c->proc.req, (uint32_t)(uintptr_t)s);
    return call(c);
}

fmi2Status fmi2FreeFMUstate(fmi2Component cc, fmi2FMUstate *s)
{
    BEGIN(cc);
    if (!s || !*s) return fmi2OK;
    plant_begin(&c->proc, OP_FREE_STATE);
    buf_u32(&c->proc.req, (uint32_t)(uintptr_t)*s);
    if ((uint32_t)(uintptr_t)*s == c->ser_id) c->ser_id = 0;
    *s = NULL;
    return call(c);
}

static fmi2Status serialize(Instance *c, uint32_t id)
{
    if (id && id == c->ser_id) return fmi2OK;
    plant_begin(&c->proc, OP_SERIALIZE);
    buf_u32(&c->proc.req, id);
    fmi2Status st = call(c);
    if (st >= fmi2Error) return st;
    uint32_t len = buf_take_u32(&c->proc.rep);
    if (c->proc.rep.bad || c->proc.rep.pos + len > c->proc.rep.n)
        return unsupported(c, "fmi2SerializeFMUstate: broken reply");
    buf_reset(&c->ser);
    buf_put(&c->ser, c->proc.rep.d + c->proc.rep.pos, len);
    c->ser_id = id;
    return st;
}

fmi2Status fmi2SerializedFMUstateSize(fmi2Component cc, fmi2FMUstate s, size_t *n)
{
    BEGIN(cc);
    fmi2Status st = serialize(c, (uint32_t)(uintptr_t)s);
    if (st < fmi2Error && n) *n = c->ser.n;
    return st;
}

fmi2Status fmi2SerializeFMUstate(fmi2Component cc, fmi2FMUstate s, fmi2Byte b[], size_t n)
{
    BEGIN(cc);
    fmi2Status st = serialize(c, (uint32_t)(uintptr_t)s);
    if (st >= fmi2Error) return st;
    if (n < c->ser.n) {
        char msg[160];
        snprintf(msg, sizeof msg, "fmi2SerializeFMUstate: the buffer holds %zu bytes, the "
                 "state needs %zu (fmi2SerializedFMUstateSize)", n, c->ser.n);
        return unsupported(c, msg);
    }
    memcpy(b, c->ser.d, c->ser.n);
    return st;
}

fmi2Status fmi2DeSerializeFMUstate(fmi2Component cc, const fmi2Byte b[], size_t n,
                                   fmi2FMUstate *s)
{
    BEGIN(cc);
    if (!s) return unsupported(c, "fmi2DeSerializeFMUstate: FMUstate is NULL");
    plant_begin(&c->proc, OP_DESERIALIZE);
    buf_blob(&c->proc.req, b, n);
    fmi2Status st = call(c);
    if (st != fmi2Fatal) *s = (fmi2FMUstate)(uintptr_t)buf_take_u32(&c->proc.rep);
    return st;
}

fmi2Status fmi2DoStep(fmi2Component cc, fmi2Real t, fmi2Real h, fmi2Boolean noSet)
{
    (void)noSet;
    BEGIN(cc);
    plant_begin(&c->proc, OP_DO_STEP);
    buf_f64(&c->proc.req, t);
    buf_f64(&c->proc.req, h);
    return call(c);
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
