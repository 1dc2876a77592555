/* The plant process beside the host: start it, call it, end it (plant_process.c). C99, Linux.
 *
 * The FMU's library starts resources/python/bin/python3 -I resources/plant_server.py with a
 * socket as fd 3; each FMI call is one request and one reply on it (server.py has the frames).
 * The child's environment is the host's without PYTHON*, LD_PRELOAD and LD_LIBRARY_PATH, plus
 * LD_LIBRARY_PATH=resources/python/lib; its stdout goes to the host's stderr. The child ends
 * when the socket closes: the instance freed, or the host gone (its descriptors closed).
 */
#ifndef PLANT_PROCESS_H
#define PLANT_PROCESS_H

#include <stddef.h>
#include <stdint.h>
#include <sys/types.h>

enum {
    OP_INSTANTIATE = 1, OP_SETUP, OP_ENTER_INIT, OP_EXIT_INIT, OP_DO_STEP, OP_TERMINATE,
    OP_RESET, OP_GET, OP_SET, OP_GET_STATE, OP_SET_STATE, OP_FREE_STATE, OP_SERIALIZE,
    OP_DESERIALIZE, OP_FREE
};
enum { K_REAL = 0, K_INTEGER, K_BOOLEAN, K_STRING };
enum { ST_OK = 0, ST_WARNING, ST_DISCARD, ST_ERROR, ST_FATAL };

typedef struct {
    unsigned char *d;
    size_t n, cap, pos; /* pos: the read position */
    int bad;            /* a read past the end, or out of memory */
} Buf;

void buf_reset(Buf *b);
void buf_free(Buf *b);
void buf_put(Buf *b, const void *p, size_t n);
void buf_u32(Buf *b, uint32_t v);
void buf_i32(Buf *b, int32_t v);
void buf_f64(Buf *b, double v);
void buf_blob(Buf *b, const void *p, size_t n);
void buf_str(Buf *b, const char *s);
int buf_take(Buf *b, void *p, size_t n);  /* 0 if the reply was short */
uint32_t buf_take_u32(Buf *b);

/* the host's logger, called once per message of a reply */
typedef void (*plant_log_fn)(void *env, int status, const char *category, const char *msg);

typedef struct {
    pid_t pid;
    int fd;
    int gone;         /* the process ended or cannot be reached */
    char why[4800];    /* what happened, for the message */
    Buf req, rep;     /* the request being built, the last reply's payload */
} PlantProcess;

/* Start the process for FMI `fmi_version` with this library's FMU root (found from this
 * library's own path). 0, or -1 with p->why set. */
int plant_start(PlantProcess *p, int fmi_version);
/* Start a request of kind op in p->req. */
void plant_begin(PlantProcess *p, uint32_t op);
/* Send p->req, read the reply: messages to log(env, ...), payload in p->rep. Returns the
 * reply's status, or ST_FATAL with p->why set (and logged) if the process is gone. */
int plant_call(PlantProcess *p, plant_log_fn log, void *env);
/* End the process (close its socket, wait for it a little, kill it if it hangs). */
void plant_stop(PlantProcess *p);

/* ---- the FMI calls' requests, once for both versions (fmi2_plant.c, fmi3_plant.c) ------
 * Each returns the call's status (ST_*); after an ST_FATAL (a broken FMU, the process gone)
 * the caller refuses every call (c->fatal). Messages name fmi (e.g. "fmi2") and the state
 * word ("FMUstate" in FMI 2, "FMUState" in FMI 3). FMU states stay in the plant process: a
 * state pointer is its id there. */
typedef struct {
    PlantProcess proc;
    plant_log_fn log;   /* the version's host logger, called with env */
    void *env;
    const char *fmi, *state;
    int fatal;
    Buf strings;        /* GetString's values, valid until the next call */
    uint32_t ser_id;    /* the state serialised last (size, then bytes) */
    Buf ser;
} PlantClient;

/* Start the process and instantiate in it; on a failure the process is stopped. */
int client_open(PlantClient *c, int fmi_version, const char *name, int visible);
/* Free the instance (unless fatal) and end the process. */
void client_close(PlantClient *c);
int client_call(PlantClient *c);
int client_error(PlantClient *c, const char *msg);  /* logs msg, returns ST_ERROR */
int client_simple(PlantClient *c, uint32_t op);     /* a request without arguments */
/* The experiment (FMI 2 SetupExperiment, FMI 3 EnterInitializationMode): op and its times. */
int client_experiment(PlantClient *c, uint32_t op, int tol_defined, double tol, double start,
                      int stop_defined, double stop);
/* n values of `size` bytes of kind (K_REAL: double, K_INTEGER: int32) */
int client_get(PlantClient *c, uint32_t kind, const uint32_t vr[], size_t n, void *out,
               size_t size);
int client_set(PlantClient *c, uint32_t kind, const uint32_t vr[], size_t n,
               const void *values, size_t size);
/* Booleans as the version has them: n values of `size` bytes, non-zero true */
int client_get_booleans(PlantClient *c, const uint32_t vr[], size_t n, void *out,
                        size_t size);
int client_set_booleans(PlantClient *c, const uint32_t vr[], size_t n, const void *values,
                        size_t size);
int client_get_strings(PlantClient *c, const uint32_t vr[], size_t n, const char *out[]);
int client_set_strings(PlantClient *c, const uint32_t vr[], size_t n,
                       const char *const values[]);
int client_do_step(PlantClient *c, double t, double h);
int client_get_state(PlantClient *c, void **state);
int client_set_state(PlantClient *c, void *state);
int client_free_state(PlantClient *c, void **state);
int client_state_size(PlantClient *c, void *state, size_t *size);
int client_serialize(PlantClient *c, void *state, unsigned char out[], size_t size);
int client_deserialize(PlantClient *c, const unsigned char data[], size_t size, void **state);

#endif
