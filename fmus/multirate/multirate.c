/* Multi-rate adapter: an FMI 2.0 co-simulation FMU that holds another one (the "inner" FMU,
 * under resources/inner/) and steps it with its own communication step H while the importer
 * steps the adapter with a step h that divides H.
 *
 * This is the part the FMU container (fmu-manipulation-toolbox's fmucontainer) lacks: it
 * steps every embedded FMU with the container's one internal step. Our master (and ecos)
 * step a slower component at the start of its window, from the inputs at that instant, and
 * its outputs are the others' from the next grid point on. The adapter does the same:
 *
 *   doStep(t, h) with t on the window grid t_start + m H:  inner doStep(t, H), m += 1
 *   doStep(t, h) inside the window [t_start + (m-1) H, t_start + m H):  nothing (outputs held)
 *
 * Every other call goes to the inner FMU unchanged (inputs set between windows reach it; the
 * latest before a window's start is the one its step uses). resources/multirate.txt gives
 * the inner FMU's model identifier, its GUID, H and the adapter's own GUID, then optionally
 * the value references of held inputs (Real): set in Initialization Mode, they reach the
 * inner FMU at its first step, unless set again before it. The FMU container sets every
 * linked input from its local variables before it lets an FMU leave Initialization Mode,
 * and those of a loop's first FMU are still 0 there (the plant takes a joint target of
 * 0 rad as out of range): held, they are replaced by the container's first real values.
 * Misuse (a step that crosses a window's end, a communication point off the grid, a
 * missing inner FMU, FMU state copies) is an error with a message; the inner FMU's own
 * checks stay in place.
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"

#define PATH_LEN 4096
#define TIME_EPS 1e-9
#define HOLD_MAX 64

#define INNER_FUNCTIONS(X)                                                                  \
    X(SetDebugLogging) X(Instantiate) X(FreeInstance) X(SetupExperiment)                   \
    X(EnterInitializationMode) X(ExitInitializationMode) X(Terminate) X(Reset)             \
    X(GetReal) X(GetInteger) X(GetBoolean) X(GetString)                                     \
    X(SetReal) X(SetInteger) X(SetBoolean) X(SetString)                                     \
    X(GetDirectionalDerivative)                                                             \
    X(SetRealInputDerivatives) X(GetRealOutputDerivatives) X(DoStep) X(CancelStep)          \
    X(GetStatus) X(GetRealStatus) X(GetIntegerStatus) X(GetBooleanStatus)                   \
    X(GetStringStatus)

typedef struct {
    void *lib;
#define FIELD(name) fmi2##name##TYPE *name;
    INNER_FUNCTIONS(FIELD)
#undef FIELD
    fmi2Component inner;
    const fmi2CallbackFunctions *cb;
    char name[256];
    double start, window;  /* [s]: t_start and the inner step H */
    long windows;          /* windows begun: the next starts at t_start + windows H */
    double time;           /* the adapter's time [s] */
    int init;              /* in Initialization Mode */
    size_t n_hold;         /* held inputs: value references, values, set but not passed on */
    fmi2ValueReference hold[HOLD_MAX];
    fmi2Real held[HOLD_MAX];
    int pending[HOLD_MAX];
} Adapter;

/* The message is passed as the logger's format, its '%' doubled: importers that format
 * (the standard's printf-style logger) and importers that do not show the same text. */
static void say(const fmi2CallbackFunctions *cb, const char *name, fmi2Status status,
                const char *message) {
    char buf[PATH_LEN + 512];
    size_t k = 0;
    for (; *message && k + 2 < sizeof buf; message++) {
        if (*message == '%') buf[k++] = '%';
        buf[k++] = *message;
    }
    buf[k] = 0;
    if (cb && cb->logger)
        cb->logger(cb->componentEnvironment, name, status,
                   status >= fmi2Error ? "logStatusError" : "logEvents", buf);
}

static fmi2Status fail(Adapter *a, const char *message) {
    say(a->cb, a->name, fmi2Error, message);
    return fmi2Error;
}

/* resources/ folder from the resource location URI (file:///p, file:/p, file://host/p), with
 * %XX escapes decoded. */
static int uri_to_path(const char *uri, char *out, size_t n) {
    const char *p = uri;
    size_t k = 0;
    if (!uri) return 0;
    if (strncmp(p, "file://", 7) == 0) {
        p += 7;
        if (*p != '/') p = strchr(p, '/');  /* a host part: skip it */
        if (!p) return 0;
    } else if (strncmp(p, "file:", 5) == 0) {
        p += 5;
    }
    for (; *p && k + 1 < n; p++) {
        if (p[0] == '%' && p[1] && p[2]) {
            char hex[3] = {p[1], p[2], 0};
            out[k++] = (char)strtol(hex, NULL, 16);
            p += 2;
        } else {
            out[k++] = *p;
        }
    }
    out[k] = 0;
    while (k > 1 && out[k - 1] == '/') out[--k] = 0;
    return !*p;
}

const char *fmi2GetTypesPlatform(void) { return fmi2TypesPlatform; }
const char *fmi2GetVersion(void) { return fmi2Version; }

fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType, fmi2String fmuGUID,
                              fmi2String fmuResourceLocation,
                              const fmi2CallbackFunctions *functions, fmi2Boolean visible,
                              fmi2Boolean loggingOn) {
    char res[PATH_LEN], path[PATH_LEN], msg[PATH_LEN + 256], uri[PATH_LEN];
    char id[256], guid[256], own[256];
    const char *name = instanceName && *instanceName ? instanceName : "?";
    double window = 0.0;
    unsigned vr;
    FILE *f;
    Adapter *a;
    if (!functions || !functions->logger) return NULL;
    if (fmuType != fmi2CoSimulation) {
        say(functions, name, fmi2Error, "fmi2Instantiate: only co-simulation is supported");
        return NULL;
    }
    if (!uri_to_path(fmuResourceLocation, res, sizeof res)) {
        say(functions, name, fmi2Error, "fmi2Instantiate: fmuResourceLocation is not a file "
            "URI of the FMU's resources folder");
        return NULL;
    }
    snprintf(path, sizeof path, "%s/multirate.txt", res);
    f = fopen(path, "r");
    if (!f || fscanf(f, "%255s %255s %lf %255s", id, guid, &window, own) != 4 ||
        !(window > 0.0 && isfinite(window))) {
        snprintf(msg, sizeof msg, "fmi2Instantiate: cannot read the inner FMU's identifier, "
                 "GUID and step and the adapter's GUID from %s", path);
        if (f) fclose(f);
        say(functions, name, fmi2Error, msg);
        return NULL;
    }
    a = (Adapter *)calloc(1, sizeof *a);
    if (!a) {
        fclose(f);
        say(functions, name, fmi2Error, "fmi2Instantiate: out of memory");
        return NULL;
    }
    while (a->n_hold < HOLD_MAX && fscanf(f, "%u", &vr) == 1) a->hold[a->n_hold++] = vr;
    fclose(f);
    if (!fmuGUID || strcmp(fmuGUID, own) != 0) {
        snprintf(msg, sizeof msg, "fmi2Instantiate: wrong GUID (expected %s)", own);
        say(functions, name, fmi2Error, msg);
        free(a);
        return NULL;
    }
    a->cb = functions;
    a->window = window;
    snprintf(a->name, sizeof a->name, "%s", name);
    snprintf(path, sizeof path, "%s/inner/binaries/linux64/%s.so", res, id);
    a->lib = dlopen(path, RTLD_NOW | RTLD_LOCAL);
    if (!a->lib) {
        snprintf(msg, sizeof msg, "fmi2Instantiate: cannot load the inner FMU %s: %s", path,
                 dlerror());
        say(functions, name, fmi2Error, msg);
        free(a);
        return NULL;
    }
#define LOAD(fn)                                                                            \
    *(void **)(&a->fn) = dlsym(a->lib, "fmi2" #fn);                                         \
    if (!a->fn) {                                                                           \
        snprintf(msg, sizeof msg, "fmi2Instantiate: the inner FMU %s lacks fmi2" #fn, path); \
        say(functions, name, fmi2Error, msg);                                               \
        dlclose(a->lib);                                                                    \
        free(a);                                                                            \
        return NULL;                                                                        \
    }
    INNER_FUNCTIONS(LOAD)
#undef LOAD
    snprintf(uri, sizeof uri, "file://%s/inner/resources", res);
    a->inner = a->Instantiate(instanceName, fmuType, guid, uri, functions, visible, loggingOn);
    if (!a->inner) {
        say(functions, name, fmi2Error, "fmi2Instantiate: the inner FMU failed to instantiate");
        dlclose(a->lib);
        free(a);
        return NULL;
    }
    return a;
}

void fmi2FreeInstance(fmi2Component c) {
    Adapter *a = (Adapter *)c;
    if (!a) return;
    a->FreeInstance(a->inner);
    dlclose(a->lib);
    free(a);
}

#define A Adapter *a = (Adapter *)c; if (!a) return fmi2Error;

fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn, size_t n,
                               const fmi2String categories[]) {
    A return a->SetDebugLogging(a->inner, loggingOn, n, categories);
}

fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                               fmi2Real tolerance, fmi2Real startTime,
                               fmi2Boolean stopTimeDefined, fmi2Real stopTime) {
    fmi2Status s;
    A s = a->SetupExperiment(a->inner, toleranceDefined, tolerance, startTime, stopTimeDefined,
                             stopTime);
    if (s <= fmi2Warning) {
        a->start = a->time = startTime;
        a->windows = 0;
    }
    return s;
}

fmi2Status fmi2EnterInitializationMode(fmi2Component c) {
    fmi2Status s;
    A s = a->EnterInitializationMode(a->inner);
    if (s <= fmi2Warning) a->init = 1;
    return s;
}
fmi2Status fmi2ExitInitializationMode(fmi2Component c) {
    A a->init = 0;
    return a->ExitInitializationMode(a->inner);
}
fmi2Status fmi2Terminate(fmi2Component c) { A return a->Terminate(a->inner); }
fmi2Status fmi2Reset(fmi2Component c) {
    fmi2Status s;
    A s = a->Reset(a->inner);
    if (s <= fmi2Warning) {
        a->start = a->time = 0.0;
        a->windows = 0;
        a->init = 0;
        memset(a->pending, 0, sizeof a->pending);
    }
    return s;
}

static int held(const Adapter *a, fmi2ValueReference vr) {
    size_t i;
    for (i = 0; i < a->n_hold; i++)
        if (a->hold[i] == vr) return (int)i;
    return -1;
}

/* In Initialization Mode a held input is kept here; afterwards a set supersedes it. */
fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t n,
                       const fmi2Real value[]) {
    fmi2Status s, worst = fmi2OK;
    size_t i;
    int k;
    A
    if (!a->init || !a->n_hold || !vr || !value) {
        for (i = 0; vr && i < n; i++)
            if ((k = held(a, vr[i])) >= 0) a->pending[k] = 0;
        return a->SetReal(a->inner, vr, n, value);
    }
    for (i = 0; i < n; i++) {
        if ((k = held(a, vr[i])) >= 0) {
            a->held[k] = value[i];
            a->pending[k] = 1;
        } else if ((s = a->SetReal(a->inner, &vr[i], 1, &value[i])) > worst) {
            worst = s;
        }
    }
    return worst;
}

static fmi2Status pass_held(Adapter *a) {
    fmi2Status s, worst = fmi2OK;
    size_t i;
    for (i = 0; i < a->n_hold; i++) {
        if (!a->pending[i]) continue;
        a->pending[i] = 0;
        if ((s = a->SetReal(a->inner, &a->hold[i], 1, &a->held[i])) > worst) worst = s;
    }
    return worst;
}

#define FORWARD(F, T)                                                                       \
    fmi2Status fmi2##F(fmi2Component c, const fmi2ValueReference vr[], size_t n, T value[]) { \
        A return a->F(a->inner, vr, n, value);                                              \
    }
FORWARD(GetReal, fmi2Real)
FORWARD(GetInteger, fmi2Integer)
FORWARD(GetBoolean, fmi2Boolean)
FORWARD(GetString, fmi2String)
FORWARD(SetInteger, const fmi2Integer)
FORWARD(SetBoolean, const fmi2Boolean)
FORWARD(SetString, const fmi2String)
#undef FORWARD

/* An FMU state would have to hold the adapter's window count as well: not offered
 * (canGetAndSetFMUstate = false). */
static fmi2Status no_state(fmi2Component c, const char *function) {
    char msg[128];
    A
    snprintf(msg, sizeof msg, "%s is not supported by the multi-rate adapter", function);
    return fail(a, msg);
}
fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *s) {
    (void)s;
    return no_state(c, "fmi2GetFMUstate");
}
fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate s) {
    (void)s;
    return no_state(c, "fmi2SetFMUstate");
}
fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *s) {
    (void)s;
    return no_state(c, "fmi2FreeFMUstate");
}
fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate s, size_t *size) {
    (void)s; (void)size;
    return no_state(c, "fmi2SerializedFMUstateSize");
}
fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate s, fmi2Byte b[], size_t size) {
    (void)s; (void)b; (void)size;
    return no_state(c, "fmi2SerializeFMUstate");
}
fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte b[], size_t size,
                                   fmi2FMUstate *s) {
    (void)b; (void)size; (void)s;
    return no_state(c, "fmi2DeSerializeFMUstate");
}
fmi2Status fmi2GetDirectionalDerivative(fmi2Component c, const fmi2ValueReference u[],
                                        size_t nu, const fmi2ValueReference k[], size_t nk,
                                        const fmi2Real dk[], fmi2Real du[]) {
    A return a->GetDirectionalDerivative(a->inner, u, nu, k, nk, dk, du);
}
fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                       size_t n, const fmi2Integer order[],
                                       const fmi2Real value[]) {
    A return a->SetRealInputDerivatives(a->inner, vr, n, order, value);
}
fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                        size_t n, const fmi2Integer order[], fmi2Real value[]) {
    A return a->GetRealOutputDerivatives(a->inner, vr, n, order, value);
}

fmi2Status fmi2DoStep(fmi2Component c, fmi2Real t, fmi2Real h,
                      fmi2Boolean noSetFMUStatePriorToCurrentPoint) {
    char msg[512];
    double next, end;
    fmi2Status s;
    A
    next = a->start + a->windows * a->window;  /* start of the next window */
    end = t + h;
    if (!(h > 0.0) || !isfinite(h)) {
        snprintf(msg, sizeof msg, "fmi2DoStep: communicationStepSize = %g is not allowed; it "
                 "must be positive and finite", h);
        return fail(a, msg);
    }
    if (!(fabs(t - a->time) <= TIME_EPS * fmax(1.0, fabs(a->time)))) {
        snprintf(msg, sizeof msg, "fmi2DoStep: currentCommunicationPoint = %.17g s does not "
                 "match the FMU's time %.17g s", t, a->time);
        return fail(a, msg);
    }
    if (fabs(t - next) <= TIME_EPS * fmax(1.0, fabs(next))) {  /* a window begins: step it */
        if (end > next + a->window * (1.0 + TIME_EPS)) {
            snprintf(msg, sizeof msg, "fmi2DoStep: the step from %.9g s over %g s is longer "
                     "than the inner FMU's step %g s: it must divide it", t, h, a->window);
            return fail(a, msg);
        }
        s = pass_held(a);
        if (s > fmi2Warning) return s;
        s = a->DoStep(a->inner, t, a->window, noSetFMUStatePriorToCurrentPoint);
        if (s > fmi2Warning) return s;
        a->windows++;
    } else if (end <= next + TIME_EPS * fmax(1.0, fabs(next))) {
        s = fmi2OK;  /* inside the window: the inner FMU has stepped already, outputs held */
    } else {
        snprintf(msg, sizeof msg, "fmi2DoStep: the step from %.9g s over %g s crosses the "
                 "inner FMU's window end at %.9g s: the importer's step must divide %g s", t,
                 h, next, a->window);
        return fail(a, msg);
    }
    a->time = end;
    return s;
}

fmi2Status fmi2CancelStep(fmi2Component c) { A return a->CancelStep(a->inner); }
fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind k, fmi2Status *v) {
    A return a->GetStatus(a->inner, k, v);
}
fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind k, fmi2Real *v) {
    A
    if (k == fmi2LastSuccessfulTime && v) {
        *v = a->time;
        return fmi2OK;
    }
    return a->GetRealStatus(a->inner, k, v);
}
fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind k, fmi2Integer *v) {
    A return a->GetIntegerStatus(a->inner, k, v);
}
fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind k, fmi2Boolean *v) {
    A return a->GetBooleanStatus(a->inner, k, v);
}
fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind k, fmi2String *v) {
    A return a->GetStringStatus(a->inner, k, v);
}
