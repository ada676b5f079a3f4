/* NSbSWR.fmu model data: plain values only (copied by fmi2GetFMUstate). */
#ifndef NSB_MODEL_DATA_H
#define NSB_MODEL_DATA_H

#include "sizes.h"
#include "types.h"

typedef struct {
    nsb_waypoint wp[NSB_MAX_WP];
    int n;        /* waypoints in use */
    int cur;      /* current target, n when the mission is done */
    int switches; /* waypoint switches so far */
    nsb_gains gains;
    nsb_limits lim;
} ModelData;

#endif
