/* The controller law, free of FMI types: the FMI glue (fmi2Functions.c, fmi3Functions.c via
 * cosimulation.c) calls these functions; they report through a Logger. */
#ifndef MODEL_H
#define MODEL_H

#include <stddef.h>
#include "config.h"

/* Same numbering as fmi2Status and fmi3Status. */
typedef enum { M_OK = 0, M_WARNING = 1, M_DISCARD = 2, M_ERROR = 3, M_FATAL = 4 } MStatus;

typedef struct {
    void (*fn)(void *ctx, MStatus status, const char *message);
    void *ctx;
} Logger;

void model_log(const Logger *log, MStatus status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

const char *model_variable_name(unsigned vr);

void model_defaults(ModelData *m);
/* Check the parameters as a whole, compute the sample at the start time (falling back to
 * the nominal pose when the initial inputs are bad). M_ERROR if no valid target exists. */
MStatus model_initialize(ModelData *m, const Logger *log);
/* One controller sample from the current inputs: new targets, or the last ones held. */
MStatus model_sample(ModelData *m, const Logger *log);

/* Accessors; `initialized` is nonzero after initialization (fixed parameters locked). */
MStatus model_get_real(const ModelData *m, unsigned vr, double *value, const Logger *log);
MStatus model_get_integer(const ModelData *m, unsigned vr, int *value, const Logger *log);
MStatus model_get_boolean(const ModelData *m, unsigned vr, int *value, const Logger *log);
MStatus model_set_real(ModelData *m, unsigned vr, double value, int initialized,
                       const Logger *log);
MStatus model_set_integer(ModelData *m, unsigned vr, int value, int initialized,
                          const Logger *log);
MStatus model_set_boolean(ModelData *m, unsigned vr, int value, int initialized,
                          const Logger *log);

#endif
