/* NSbSWR.fmu model data: plain values only (copied by the FMU state functions). */
#ifndef NSB_MODEL_DATA_H
#define NSB_MODEL_DATA_H

#include "avoid.h"
#include "failsafe.h"
#include "geometry.h"
#include "plant.h"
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
    int adapt_early_stop; /* re-verifications stop once no better than the best */
    int slow_on, slow_recheck;
    int slow_static; /* the speed lever for acting static and border predictions too */
    double speed_factor; /* 1 nominal, 0.5 / 0.25 slow, 0 stop (speed fallback) */
    int avoid_on;           /* limit-cycle avoidance enabled */
    nsb_avoid_params avoid; /* its parameters */
    int avoid_dir;          /* 0 not avoiding, +1 / -1 orbit direction */
    int avoid_slot;         /* obstacle slot avoided (-1: none) */
    nsb_orbit orbit;        /* the orbit while avoid_dir != 0 */
    int avoid_new;          /* avoidance just started: the monitor tries both directions */
    int avoid_ok;           /* the orbit in use is verified (else the nominal law drives) */
    int avoid_cleared;      /* the monitor verified the nominal law clear of the obstacle */
    double cleared_x, cleared_y; /* standing at (cleared_x, cleared_y), until the next target */
    nsb_accel acc;      /* longitudinal limits (INFINITY: none) */
    int fs_on;          /* the verified fail-safe */
    int fs_resumed;     /* left fail-safe braking: the monitor runs again */
    double fs_margin;
    nsb_fs_state fs;    /* its held plan and the last command sent (fs.V_prev, fs.tg_prev) */
    int lane_on;        /* verified lane changes */
    double lane_ahead;  /* how far ahead an obstructing static obstacle starts one [m] */
    nsb_waypoint base[NSB_MAX_WP]; /* the waypoints as given (wp: where they are now) */
    double lane_off[2][NSB_MAX_WP]; /* metres to the adjacent lane's centre: left, right */
    int lane;           /* the lane the waypoints ahead are in: 0 own, +1 left, -1 right */
    int lane_changes;
    int lane_wait;      /* samples until the next try */
    double lane_ox, lane_oy, lane_olen; /* the static obstacle a change passes (or waits
                                         * to pass) */
    int lane_wants;     /* a change waits for its gap (past lane_ox, lane_oy) */
    int lane_back;      /* just moved back: the next analysis keeps the nominal K_theta */
    double lane_room;   /* the fail-safe stops this much short of that obstacle meanwhile,
                         * room to pull out [m] */
    int table_n; /* table mode: the offline K_theta -> rotation table */
    double table_K[34], table_rot[34];
} ModelData;

#define NSB_MAX_HORIZON 3000 /* samples an analysis may take (reach.horizon's maximum) */

/* Scratch of the monitor (not part of the FMU state): the hull accumulator and the last
 * analysis' inter-sample boxes (for the step-by-step check of moving obstacles). */
typedef struct {
    nsb_hull_acc acc;
    double apriori[NSB_MAX_HORIZON * 6];
    double work[(2 * NSB_MAX_HORIZON + 1) * 6]; /* nsb_reach_avoid's rows of its second part */
    nsb_fs_plan plan; /* a fail-safe plan being checked */
} ModelScratch;

#endif
