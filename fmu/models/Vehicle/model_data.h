/* Vehicle.fmu model data: plain values only (copied by the FMU state functions). */
#ifndef NSB_MODEL_DATA_H
#define NSB_MODEL_DATA_H

#include "rng.h"
#include "plant.h"
#include "types.h"

typedef struct {
    nsb_pose pose;
    nsb_limits lim;
    double V;       /* the speed applied over the last sample [m/s] */
    double a_max, b_emergency; /* longitudinal limits [m/s^2] (INFINITY: none) */
    nsb_rng rng;
} ModelData;

typedef struct {
    int unused;
} ModelScratch;

#endif
