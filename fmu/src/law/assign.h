/* Sequential target assignment (SPEC section 4, Algorithm 1, Eq. 9) and the one-sample
 * navigator that the FMU, the C API simulation and (later) the monitor all share. */
#ifndef NSB_ASSIGN_H
#define NSB_ASSIGN_H

#include "types.h"

/* Fill wp[i].th by Eq. 9 for every i with fixed[i] == 0 (fixed may be NULL). The last
 * waypoint keeps the previous heading unless fixed; a single waypoint keeps its own.
 * Returns -1 - i when waypoints i and i+1 coincide (heading undefined), else 0. */
int nsb_wp_headings(nsb_waypoint *wp, int n, const int *fixed);

/* The switch rule of Algorithm 1 for one waypoint:
 * (d <= E_d and |e_th| <= E_angle) or x^P >= 0. */
int nsb_switch_rule(const nsb_waypoint *t, const nsb_pose *p);

/* Apply the rule in a loop from index cur (passed waypoints are skipped); returns the new
 * index, n when the mission is complete. */
int nsb_assign(const nsb_waypoint *wp, int n, int cur, const nsb_pose *p);

/* One sample of the navigator: assignment on pose p, then the control law on the
 * current target. */
typedef struct {
    const nsb_waypoint *wp;
    int n;
    nsb_gains gains;
    nsb_limits lim;
    int cur; /* current target index, n when done */
} nsb_nav;

/* Returns 1 when the mission is complete (out then holds V = 0, gamma = 0), else 0. */
int nsb_nav_sample(nsb_nav *nav, const nsb_pose *p, nsb_control_out *out);

#endif
