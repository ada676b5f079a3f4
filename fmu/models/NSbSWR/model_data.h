/* NSbSWR.fmu model data: plain values only (copied by fmi2GetFMUstate). */
#ifndef NSB_MODEL_DATA_H
#define NSB_MODEL_DATA_H

#include "geometry.h"
#include "reach.h"
#include "sizes.h"
#include "types.h"

typedef struct {
    nsb_waypoint wp[NSB_MAX_WP];
    int n;        /* waypoints in use */
    int cur;      /* current target, n when the mission is done */
    int switches; /* waypoint switches so far */
    nsb_gains gains;
    nsb_limits lim;
    nsb_reach_spec reach;   /* monitor settings (mode 0: off) */
    double x0_half[3];      /* global initial-box half-widths */
    double unc[NSB_MAX_WP][3]; /* per-period overrides (< 0: global) */
    int rerun;              /* re-run every rerun samples (0: only at assignment) */
    long long last_analysis; /* sample of the last analysis */
    int analyses;
    double K_nom;     /* the nominal K_theta (the parameter) */
    int adapt_mode;   /* 0 off, 2 online */
    double adapt_margin;
    int adapt_tries;
} ModelData;

/* Scratch of the monitor's hull (not part of the FMU state). */
typedef nsb_hull_acc ModelScratch;

#endif
