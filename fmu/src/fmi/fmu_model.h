/* The interface between the generic FMI wrappers (fmi2_wrapper.c, fmi3_wrapper.c) and one
 * model. Each model provides vars.h (generated per FMI version), a ModelData struct of plain
 * data and the functions below; the wrapper owns the call sequence, argument checks and
 * logging. Nothing here depends on the FMI version: the model is compiled unchanged into
 * the FMI 2.0 and the FMI 3.0 FMU. */
#ifndef NSB_FMU_MODEL_H
#define NSB_FMU_MODEL_H

#include <stdarg.h>

#include "vars.h" /* defines NSB_FMI_VERSION (2 or 3) */
#include "model_data.h" /* per model: typedef struct {...} ModelData; */

/* Status of a model call; the same numbers as fmi2Status and fmi3Status. */
typedef enum {
    NSB_OK = 0,
    NSB_WARNING = 1,
    NSB_DISCARD = 2,
    NSB_ERROR = 3,
    NSB_FATAL = 4,
} nsb_status;

/* The FMI functions a model's messages are about, named as the importer called them. */
#if NSB_FMI_VERSION == 3
#define NSB_FN_EXIT_INIT "fmi3ExitInitializationMode"
#define NSB_FN_DO_STEP "fmi3DoStep"
#else
#define NSB_FN_EXIT_INIT "fmi2ExitInitializationMode"
#define NSB_FN_DO_STEP "fmi2DoStep"
#endif

/* All state of an instance that fmi2GetFMUstate / fmi3GetFMUState copies: plain data only. */
typedef struct {
    double r[NSB_NR];
    int i[NSB_NI];
    int b[NSB_NB]; /* 0 or 1 */
    double t_start;
    long long steps; /* internal samples done since t_start */
    double t_comm;   /* the communication point the importer is at (between samples: the
                      * outputs of the last sample are held) */
    int state;       /* call-sequence state (wrapper) */
    ModelData m;
} ModelState;

typedef struct Instance Instance;

/* Per-instance scratch memory of the model (ModelScratch from model_data.h): allocated with
 * the importer's allocator at instantiation, not part of the FMU state. */
ModelScratch *nsb_scratch(Instance *inst);

/* Log through the importer's callback; category is one of the XML's LogCategories. */
void nsb_log(Instance *inst, nsb_status status, const char *category, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* Leaving initialization: check parameter consistency, set up ModelData, compute the
 * outputs at the start time. Return NSB_ERROR (after logging why) to refuse. */
nsb_status model_start(Instance *inst, ModelState *s);

/* One communication step of n internal samples of length dt. */
nsb_status model_step(Instance *inst, ModelState *s, int n);

/* A deserialized FMU state, its variables already checked like the setters'
 * values: NULL when the model's own data are consistent, else what is wrong (a count or
 * index out of its array, a non-finite value the model computes with). */
const char *model_state_check(const ModelState *s);

#endif
