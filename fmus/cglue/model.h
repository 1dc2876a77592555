/* The interface every C model of this project implements, free of FMI types: the FMI glue
 * (fmi2Functions.c, fmi3Functions.c via cosimulation.c) calls these functions; they report
 * through a Logger. Each model brings its config.h: ModelData (with a `sample_period`), the
 * generated variables.h (value references with `vr_time`, N_VARIABLES, the start values, the
 * instantiation token) and TIME_EPS. */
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

/* Provided by the glue (cosimulation.c), for every model: a formatted message to the logger,
 * and the name of a value reference (from variables.h; "?" if there is none). */
void model_log(const Logger *log, MStatus status, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 3, 4)))
#endif
    ;

const char *model_variable_name(unsigned vr);
/* The accessors' refusals, each logged as an error naming the variable; they return M_ERROR:
 * a value reference unknown or not of that type, a value outside what is allowed (`keep`
 * is the value kept), a fixed parameter set after initialization, an output or the time
 * set. */
MStatus model_unexpected(unsigned vr, const char *type, const Logger *log);
MStatus model_refuse(unsigned vr, double value, const char *allowed, double keep,
                     const Logger *log);
MStatus model_locked(unsigned vr, const Logger *log);
MStatus model_not_settable(unsigned vr, const Logger *log);

/* Implemented by each model (model.c). */
void model_defaults(ModelData *m);
/* Check the parameters as a whole and take the sample at the start time `t` [s] (the
 * outputs before the first step). M_ERROR if the parameters admit no valid output. */
MStatus model_initialize(ModelData *m, double t, const Logger *log);
/* One sample at the sample instant `t` [s] from the current inputs: new outputs, or the
 * last ones held. */
MStatus model_sample(ModelData *m, double t, const Logger *log);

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
