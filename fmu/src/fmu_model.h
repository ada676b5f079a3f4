/* The interface between the generic FMI 2.0 wrapper (fmi2_wrapper.c) and one model.
 * Each model provides vars.h (generated), a ModelData struct of plain data and the
 * functions below; the wrapper owns the call sequence, argument checks and logging. */
#ifndef NSB_FMU_MODEL_H
#define NSB_FMU_MODEL_H

#include <stdarg.h>

#include "fmi2Functions.h"
#include "vars.h"
#include "model_data.h" /* per model: typedef struct {...} ModelData; */

/* All state of an instance that fmi2GetFMUstate copies: plain data only. */
typedef struct {
    double r[NSB_NR];
    fmi2Integer i[NSB_NI];
    fmi2Boolean b[NSB_NB];
    double t_start;
    long long steps; /* internal samples done since t_start */
    double t_comm;   /* the communication point the importer is at (between samples: the
                      * outputs of the last sample are held) */
    int state;       /* call-sequence state (wrapper) */
    ModelData m;
} ModelState;

typedef struct Instance Instance;

/* Per-instance scratch memory of the model (ModelScratch from model_data.h): allocated with
 * the importer's allocator at fmi2Instantiate, not part of the FMU state. */
ModelScratch *nsb_scratch(Instance *inst);

/* Log through the importer's callback; category is one of the XML's LogCategories. */
void nsb_log(Instance *inst, fmi2Status status, const char *category, const char *fmt, ...)
#if defined(__GNUC__)
    __attribute__((format(printf, 4, 5)))
#endif
    ;

/* Leaving initialization: check parameter consistency, set up ModelData, compute the
 * outputs at the start time. Return fmi2Error (after logging why) to refuse. */
fmi2Status model_start(Instance *inst, ModelState *s);

/* One communication step of n internal samples of length dt. */
fmi2Status model_step(Instance *inst, ModelState *s, int n);

/* A state from fmi2DeSerializeFMUstate, its variables already checked like fmi2Set*
 * values: NULL when the model's own data are consistent, else what is wrong (a count or
 * index out of its array, a non-finite value the model computes with). */
const char *model_state_check(const ModelState *s);

#endif
