/* The plant process beside the host (plant_process.h). C99 + POSIX, Linux. */
#define _GNU_SOURCE
#include "plant_process.h"

#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

extern char **environ;

/* ---- buffers ------------------------------------------------------------------------ */
void buf_reset(Buf *b) { b->n = 0; b->pos = 0; b->bad = 0; }
void buf_free(Buf *b) { free(b->d); b->d = NULL; b->n = b->cap = b->pos = 0; }

void buf_put(Buf *b, const void *p, size_t n)
{
    if (b->n + n > b->cap) {
        size_t cap = b->cap ? b->cap : 256;
        while (cap < b->n + n) cap *= 2;
        unsigned char *d = (unsigned char *)realloc(b->d, cap);
        if (!d) { b->bad = 1; return; }
        b->d = d;
        b->cap = cap;
    }
    if (n) memcpy(b->d + b->n, p, n);
    b->n += n;
}

void buf_u32(Buf *b, uint32_t v) { buf_put(b, &v, 4); }
void buf_i32(Buf *b, int32_t v) { buf_put(b, &v, 4); }
void buf_f64(Buf *b, double v) { buf_put(b, &v, 8); }
void buf_blob(Buf *b, const void *p, size_t n) { buf_u32(b, (uint32_t)n); buf_put(b, p, n); }
void buf_str(Buf *b, const char *s) { buf_blob(b, s ? s : "", s ? strlen(s) : 0); }

int buf_take(Buf *b, void *p, size_t n)
{
    if (b->bad || b->pos + n > b->n) { b->bad = 1; memset(p, 0, n); return 0; }
    memcpy(p, b->d + b->pos, n);
    b->pos += n;
    return 1;
}

uint32_t buf_take_u32(Buf *b) { uint32_t v = 0; buf_take(b, &v, 4); return v; }

/* ---- where the FMU is ------------------------------------------------------------------ */
static int fmu_root(char *out, size_t n)
{
    Dl_info info;
    if (!dladdr((void *)&fmu_root, &info) || !info.dli_fname) return -1;
    char *real = realpath(info.dli_fname, NULL);
    if (!real) return -1;
    /* <root>/binaries/<platform>/<id>.so */
    for (int k = 0; k < 3; ++k) {
        char *slash = strrchr(real, '/');
        if (!slash) { free(real); return -1; }
        *slash = 0;
    }
    int ok = snprintf(out, n, "%s", real) < (int)n;
    free(real);
    return ok ? 0 : -1;
}

/* ---- the process -------------------------------------------------------------------- */
static void gone(PlantProcess *p, const char *what)
{
    if (p->gone) return;
    p->gone = 1;
    int st = 0;
    pid_t r = 0;
    for (int k = 0; k < 200 && p->pid > 0; ++k) {  /* up to 2 s for it to end */
        r = waitpid(p->pid, &st, WNOHANG);
        if (r != 0) break;
        struct timespec ts = {0, 10000000};
        nanosleep(&ts, NULL);
    }
    char how[160];
    if (r == p->pid && WIFEXITED(st))
        snprintf(how, sizeof how, "it exited with code %d", WEXITSTATUS(st));
    else if (r == p->pid && WIFSIGNALED(st))
        snprintf(how, sizeof how, "it was killed by signal %d (%s)", WTERMSIG(st),
                 strsignal(WTERMSIG(st)));
    else
        snprintf(how, sizeof how, "its state is unknown");
    if (r == p->pid) p->pid = -1;
    snprintf(p->why, sizeof p->why,
             "the plant process (pid %ld) %s: %s; the instance cannot continue (its own "
             "messages, if any, went to the host's standard error)", (long)p->pid, what, how);
}

static char *env_entry(const char *name, const char *value)
{
    size_t n = strlen(name) + strlen(value) + 2;
    char *e = (char *)malloc(n);
    if (e) snprintf(e, n, "%s=%s", name, value);
    return e;
}

static int dropped(const char *e)
{
    return strncmp(e, "PYTHON", 6) == 0 || strncmp(e, "LD_PRELOAD=", 11) == 0 ||
           strncmp(e, "LD_LIBRARY_PATH=", 16) == 0;
}

int plant_start(PlantProcess *p, int fmi_version)
{
    memset(p, 0, sizeof *p);
    p->pid = -1;
    p->fd = -1;
    char root[2048], res[2064], home[2080], python[2100], script[2100], lib[2100];
    if (fmu_root(root, sizeof root) != 0) {
        snprintf(p->why, sizeof p->why, "cannot find the FMU's folder from its library");
        p->gone = 1;
        return -1;
    }
    snprintf(res, sizeof res, "%s/resources", root);
    snprintf(home, sizeof home, "%s/python", res);
    snprintf(python, sizeof python, "%s/bin/python3", home);
    snprintf(script, sizeof script, "%s/plant_server.py", res);
    snprintf(lib, sizeof lib, "%s/lib", home);
    struct stat sb;
    if (stat(python, &sb) != 0 || stat(script, &sb) != 0) {
        snprintf(p->why, sizeof p->why, "this FMU's Python is missing: %s or %s does not "
                 "exist (the FMU was not unpacked whole)", python, script);
        p->gone = 1;
        return -1;
    }
    /* unzipping loses the executable bit (Python's zipfile, some hosts) */
    if (access(python, X_OK) != 0 && chmod(python, 0755) != 0) {
        snprintf(p->why, sizeof p->why, "cannot make %s executable: %s", python,
                 strerror(errno));
        p->gone = 1;
        return -1;
    }
    int sv[2];
    if (socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) {
        snprintf(p->why, sizeof p->why, "socketpair: %s", strerror(errno));
        p->gone = 1;
        return -1;
    }
    int child = sv[1];
    if (child == 3) {  /* dup2(3, 3) would keep close-on-exec */
        child = fcntl(sv[1], F_DUPFD_CLOEXEC, 10);
        close(sv[1]);
    }
    size_t n = 0;
    while (environ && environ[n]) ++n;
    char **envp = (char **)calloc(n + 8, sizeof *envp);
    char *own[6] = {env_entry("LD_LIBRARY_PATH", lib), env_entry("PYTHONHOME", home),
                    env_entry("PYTHONNOUSERSITE", "1"),
                    env_entry("PYTHONDONTWRITEBYTECODE", "1"), NULL, NULL};
    size_t m = 0;
    if (envp) {
        for (size_t k = 0; k < n; ++k)
            if (!dropped(environ[k])) envp[m++] = environ[k];
        for (int k = 0; own[k]; ++k) envp[m++] = own[k];
        envp[m] = NULL;
    }
    char fmi[8], fd[8];
    snprintf(fmi, sizeof fmi, "%d", fmi_version);
    snprintf(fd, sizeof fd, "3");
    char *argv[] = {python, "-s", script, fd, fmi, res, NULL};
    posix_spawn_file_actions_t fa;
    posix_spawn_file_actions_init(&fa);
    posix_spawn_file_actions_adddup2(&fa, child, 3);
    posix_spawn_file_actions_adddup2(&fa, 2, 1);  /* the plant's prints: the host's stderr */
    posix_spawnattr_t attr;
    posix_spawnattr_init(&attr);
    sigset_t none;
    sigemptyset(&none);
    posix_spawnattr_setsigmask(&attr, &none);
    sigset_t dfl;  /* signals the host ignores or handles start at their default */
    sigemptyset(&dfl);
    sigaddset(&dfl, SIGPIPE);
    sigaddset(&dfl, SIGINT);
    sigaddset(&dfl, SIGTERM);
    posix_spawnattr_setsigdefault(&attr, &dfl);
    posix_spawnattr_setflags(&attr, POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
    int rc = envp ? posix_spawn(&p->pid, python, &fa, &attr, argv, envp) : ENOMEM;
    posix_spawn_file_actions_destroy(&fa);
    posix_spawnattr_destroy(&attr);
    for (int k = 0; own[k]; ++k) free(own[k]);
    free(envp);
    close(child);
    if (rc != 0) {
        close(sv[0]);
        p->pid = -1;
        snprintf(p->why, sizeof p->why, "cannot start %s: %s", python, strerror(rc));
        p->gone = 1;
        return -1;
    }
    p->fd = sv[0];
    return 0;
}

void plant_begin(PlantProcess *p, uint32_t op)
{
    buf_reset(&p->req);
    buf_u32(&p->req, 0);  /* the length, filled in by plant_call */
    buf_u32(&p->req, op);
}

static int send_all(int fd, const unsigned char *d, size_t n)
{
    while (n) {
        ssize_t w = send(fd, d, n, MSG_NOSIGNAL);
        if (w < 0 && errno == EINTR) continue;
        if (w <= 0) return -1;
        d += w;
        n -= (size_t)w;
    }
    return 0;
}

static int recv_all(int fd, unsigned char *d, size_t n)
{
    while (n) {
        ssize_t r = recv(fd, d, n, 0);
        if (r < 0 && errno == EINTR) continue;
        if (r <= 0) return -1;
        d += r;
        n -= (size_t)r;
    }
    return 0;
}

static int fail(PlantProcess *p, plant_log_fn log, void *env, const char *what)
{
    gone(p, what);
    if (log) log(env, ST_FATAL, "logStatusFatal", p->why);
    return ST_FATAL;
}

int plant_call(PlantProcess *p, plant_log_fn log, void *env)
{
    if (p->gone) {
        if (log) log(env, ST_FATAL, "logStatusFatal", p->why);
        return ST_FATAL;
    }
    if (p->req.bad) {
        if (log) log(env, ST_ERROR, "logStatusError", "out of memory");
        return ST_ERROR;
    }
    uint32_t len = (uint32_t)(p->req.n - 4);
    memcpy(p->req.d, &len, 4);
    if (send_all(p->fd, p->req.d, p->req.n) != 0)
        return fail(p, log, env, "cannot be reached");
    uint32_t n = 0;
    if (recv_all(p->fd, (unsigned char *)&n, 4) != 0)
        return fail(p, log, env, "ended during the call");
    buf_reset(&p->rep);
    if (n) {
        buf_put(&p->rep, NULL, 0);
        if (p->rep.cap < n) {
            unsigned char *d = (unsigned char *)realloc(p->rep.d, n);
            if (!d) return fail(p, log, env, "sent a reply too large for memory");
            p->rep.d = d;
            p->rep.cap = n;
        }
        if (recv_all(p->fd, p->rep.d, n) != 0)
            return fail(p, log, env, "ended during the call");
        p->rep.n = n;
    }
    int32_t status = ST_FATAL;
    buf_take(&p->rep, &status, 4);
    uint32_t nlog = buf_take_u32(&p->rep);
    for (uint32_t k = 0; k < nlog && !p->rep.bad; ++k) {
        int32_t s = 0;
        buf_take(&p->rep, &s, 4);
        uint32_t nc = buf_take_u32(&p->rep);
        if (p->rep.bad || p->rep.pos + nc > p->rep.n) { p->rep.bad = 1; break; }
        char *cat = (char *)malloc(nc + 1);
        if (cat) { memcpy(cat, p->rep.d + p->rep.pos, nc); cat[nc] = 0; }
        p->rep.pos += nc;
        uint32_t nm = buf_take_u32(&p->rep);
        if (p->rep.bad || p->rep.pos + nm > p->rep.n) { free(cat); p->rep.bad = 1; break; }
        char *msg = (char *)malloc(nm + 1);
        if (msg) { memcpy(msg, p->rep.d + p->rep.pos, nm); msg[nm] = 0; }
        p->rep.pos += nm;
        if (log && cat && msg) log(env, s, cat, msg);
        free(cat);
        free(msg);
    }
    if (p->rep.bad) {
        if (log) log(env, ST_FATAL, "logStatusFatal", "the plant process sent a broken reply");
        return ST_FATAL;
    }
    return status;
}

void plant_stop(PlantProcess *p)
{
    if (p->fd >= 0) {
        close(p->fd);
        p->fd = -1;
    }
    if (p->pid > 0) {
        int st;
        pid_t r = 0;
        for (int k = 0; k < 300; ++k) {  /* it ends at the end of its socket: up to 3 s */
            r = waitpid(p->pid, &st, WNOHANG);
            if (r != 0) break;
            struct timespec ts = {0, 10000000};
            nanosleep(&ts, NULL);
        }
        if (r == 0) {
            kill(p->pid, SIGKILL);
            waitpid(p->pid, &st, 0);
        }
        p->pid = -1;
    }
    buf_free(&p->req);
    buf_free(&p->rep);
}

/* ---- the FMI calls' requests ---------------------------------------------------------- */
int client_call(PlantClient *c)
{
    int s = plant_call(&c->proc, c->log, c->env);
    if (s < ST_OK || s > ST_FATAL) s = ST_FATAL;
    if (s == ST_FATAL) c->fatal = 1;
    return s;
}

int client_error(PlantClient *c, const char *msg)
{
    c->log(c->env, ST_ERROR, "logStatusError", msg);
    return ST_ERROR;
}

int client_open(PlantClient *c, int fmi_version, const char *name, int visible)
{
    if (plant_start(&c->proc, fmi_version) != 0) {
        c->log(c->env, ST_FATAL, "logStatusFatal", c->proc.why);
        plant_stop(&c->proc);
        return ST_FATAL;
    }
    plant_begin(&c->proc, OP_INSTANTIATE);
    buf_str(&c->proc.req, name);
    buf_u32(&c->proc.req, visible ? 1u : 0u);
    int s = client_call(c);
    if (s >= ST_ERROR) plant_stop(&c->proc);
    return s;
}

void client_close(PlantClient *c)
{
    if (!c->fatal) client_simple(c, OP_FREE);
    plant_stop(&c->proc);
    buf_free(&c->strings);
    buf_free(&c->ser);
}

int client_simple(PlantClient *c, uint32_t op)
{
    plant_begin(&c->proc, op);
    return client_call(c);
}

int client_experiment(PlantClient *c, uint32_t op, int tol_defined, double tol, double start,
                      int stop_defined, double stop)
{
    plant_begin(&c->proc, op);
    buf_u32(&c->proc.req, tol_defined ? 1u : 0u);
    buf_f64(&c->proc.req, tol);
    buf_f64(&c->proc.req, start);
    buf_u32(&c->proc.req, stop_defined ? 1u : 0u);
    buf_f64(&c->proc.req, stop);
    return client_call(c);
}

static int request(PlantClient *c, uint32_t op, uint32_t kind, const uint32_t vr[], size_t n)
{
    plant_begin(&c->proc, op);
    buf_u32(&c->proc.req, kind);
    buf_u32(&c->proc.req, (uint32_t)n);
    buf_put(&c->proc.req, vr, n * sizeof *vr);
    return op == OP_GET ? client_call(c) : ST_OK;
}

int client_get(PlantClient *c, uint32_t kind, const uint32_t vr[], size_t n, void *out,
               size_t size)
{
    int s = request(c, OP_GET, kind, vr, n);
    if (s != ST_FATAL) buf_take(&c->proc.rep, out, n * size);
    return s;
}

int client_set(PlantClient *c, uint32_t kind, const uint32_t vr[], size_t n,
               const void *values, size_t size)
{
    request(c, OP_SET, kind, vr, n);
    buf_put(&c->proc.req, values, n * size);
    return client_call(c);
}

static int flag(const unsigned char *p, size_t size)
{
    for (size_t b = 0; b < size; ++b)
        if (p[b]) return 1;
    return 0;
}

int client_get_booleans(PlantClient *c, const uint32_t vr[], size_t n, void *out, size_t size)
{
    int s = request(c, OP_GET, K_BOOLEAN, vr, n);
    if (s == ST_FATAL) return s;
    for (size_t k = 0; k < n; ++k) {
        int32_t v = 0;
        buf_take(&c->proc.rep, &v, 4);
        if (size == sizeof(int32_t)) ((int32_t *)out)[k] = v != 0;  /* fmi2Boolean */
        else ((unsigned char *)out)[k] = v != 0;                    /* fmi3Boolean */
    }
    return s;
}

int client_set_booleans(PlantClient *c, const uint32_t vr[], size_t n, const void *values,
                        size_t size)
{
    request(c, OP_SET, K_BOOLEAN, vr, n);
    for (size_t k = 0; k < n; ++k)
        buf_i32(&c->proc.req, flag((const unsigned char *)values + k * size, size));
    return client_call(c);
}

int client_get_strings(PlantClient *c, const uint32_t vr[], size_t n, const char *out[])
{
    int s = request(c, OP_GET, K_STRING, vr, n);
    if (s == ST_FATAL) return s;
    /* copy the strings out of the reply, each NUL-terminated; their offsets in out[] until
     * the copy is whole (the buffer may move while it grows), then pointers */
    Buf *r = &c->proc.rep;
    buf_reset(&c->strings);
    for (size_t k = 0; k < n; ++k) {
        uint32_t len = buf_take_u32(r);
        if (r->bad || r->pos + len > r->n) len = 0;
        out[k] = (const char *)(uintptr_t)c->strings.n;
        buf_put(&c->strings, r->d + r->pos, len);
        r->pos += len;
        buf_put(&c->strings, "", 1);
    }
    if (c->strings.bad) {
        char msg[64];
        snprintf(msg, sizeof msg, "%sGetString: out of memory", c->fmi);
        return client_error(c, msg);
    }
    for (size_t k = 0; k < n; ++k)
        out[k] = (const char *)c->strings.d + (uintptr_t)out[k];
    return s;
}

int client_set_strings(PlantClient *c, const uint32_t vr[], size_t n,
                       const char *const values[])
{
    request(c, OP_SET, K_STRING, vr, n);
    for (size_t k = 0; k < n; ++k) buf_str(&c->proc.req, values[k]);
    return client_call(c);
}

int client_do_step(PlantClient *c, double t, double h)
{
    plant_begin(&c->proc, OP_DO_STEP);
    buf_f64(&c->proc.req, t);
    buf_f64(&c->proc.req, h);
    return client_call(c);
}

static int null_state(PlantClient *c, const char *verb)
{
    char msg[96];
    snprintf(msg, sizeof msg, "%s%s%s: %s is NULL", c->fmi, verb, c->state, c->state);
    return client_error(c, msg);
}

/* a state's id in the plant process: the pointer's value */
#define STATE_ID(s) ((uint32_t)(uintptr_t)(s))

static int take_state(PlantClient *c, int s, void **state)
{
    if (s != ST_FATAL) *state = (void *)(uintptr_t)buf_take_u32(&c->proc.rep);
    return s;
}

int client_get_state(PlantClient *c, void **state)
{
    if (!state) return null_state(c, "Get");
    plant_begin(&c->proc, OP_GET_STATE);
    buf_u32(&c->proc.req, STATE_ID(*state));  /* non-zero: overwrite that state */
    return take_state(c, client_call(c), state);
}

int client_set_state(PlantClient *c, void *state)
{
    plant_begin(&c->proc, OP_SET_STATE);
    buf_u32(&c->proc.req, STATE_ID(state));
    return client_call(c);
}

int client_free_state(PlantClient *c, void **state)
{
    if (!state || !*state) return ST_OK;
    plant_begin(&c->proc, OP_FREE_STATE);
    buf_u32(&c->proc.req, STATE_ID(*state));
    if (STATE_ID(*state) == c->ser_id) c->ser_id = 0;
    *state = NULL;
    return client_call(c);
}

static int serialize(PlantClient *c, uint32_t id)
{
    if (id && id == c->ser_id) return ST_OK;
    plant_begin(&c->proc, OP_SERIALIZE);
    buf_u32(&c->proc.req, id);
    int s = client_call(c);
    if (s >= ST_ERROR) return s;
    uint32_t len = buf_take_u32(&c->proc.rep);
    if (c->proc.rep.bad || c->proc.rep.pos + len > c->proc.rep.n) {
        char msg[96];
        snprintf(msg, sizeof msg, "%sSerialize%s: broken reply", c->fmi, c->state);
        return client_error(c, msg);
    }
    buf_reset(&c->ser);
    buf_put(&c->ser, c->proc.rep.d + c->proc.rep.pos, len);
    c->ser_id = id;
    return s;
}

int client_state_size(PlantClient *c, void *state, size_t *size)
{
    int s = serialize(c, STATE_ID(state));
    if (s < ST_ERROR && size) *size = c->ser.n;
    return s;
}

int client_serialize(PlantClient *c, void *state, unsigned char out[], size_t size)
{
    int s = serialize(c, STATE_ID(state));
    if (s >= ST_ERROR) return s;
    if (size < c->ser.n) {
        char msg[200];
        snprintf(msg, sizeof msg, "%sSerialize%s: the buffer holds %zu bytes, the state "
                 "needs %zu (%sSerialized%sSize)", c->fmi, c->state, size, c->ser.n, c->fmi,
                 c->state);
        return client_error(c, msg);
    }
    memcpy(out, c->ser.d, c->ser.n);
    return s;
}

int client_deserialize(PlantClient *c, const unsigned char data[], size_t size, void **state)
{
    if (!state) return null_state(c, c->fmi[3] == '2' ? "DeSerialize" : "Deserialize");
    plant_begin(&c->proc, OP_DESERIALIZE);
    buf_blob(&c->proc.req, data, size);
    return take_state(c, client_call(c), state);
}
