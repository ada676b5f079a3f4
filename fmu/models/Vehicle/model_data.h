/* Vehicle.fmu model data: plain values only (copied by fmi2GetFMUstate). */
#ifndef NSB_MODEL_DATA_H
#define NSB_MODEL_DATA_H

#include "rng.h"
#include "types.h"

typedef struct {
    nsb_pose pose;
    nsb_limits lim;
    nsb_rng rng;
} ModelData;

typedef struct {
    int unused;
} ModelScratch;

#endif
