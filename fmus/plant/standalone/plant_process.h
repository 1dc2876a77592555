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

#endif
