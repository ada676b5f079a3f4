/* The verified fail-safe (Pek & Althoff 2020's fail-safe trajectories, the RSS safe
 * distance): a braking manoeuvre from a state box, its swept space enclosed and checked
 * against the obstacles (static as they stand, moving ones against their occupancy at the
 * same time) and the road borders.
 *
 * The manoeuvre: one sample with the command about to be sent (V_cmd, tan gamma), then
 * braking at b from V_cmd to a stop, one sample at a time as the controller commands it
 * (nsb_speed_follow), with the steering held at tan gamma (the vehicle holds the arc it is
 * on). Under a derivative disturbance |w| <= w_bound the state at arc length s(t) of the
 * braking obeys, for the path's own curvature c = tan(gamma) / l_b:
 *   theta(t) in theta0 + c s + [-w3 t, w3 t]
 *   x(t) in x0 + s sinc(c s / 2) cos(theta0 + c s / 2) + [-1, 1] (w3 t s + w1 t)
 *   (y likewise with sin), since |int V (cos theta - cos theta_nominal)| <= int V |w3| t
 *   and int V cos theta_nominal dt is the exact arc, whatever V(t) >= 0 does.
 * Boxes over time blocks [t_j, t_j+1] (s and t as intervals there) give the footprints,
 * whose hull is checked (risk.h) with the margin as LD; a moving obstacle is compared block
 * by block with its occupancy (speed +- obs_a_max t^2 / 2, so its own braking too). */
#ifndef NSB_FAILSAFE_H
#define NSB_FAILSAFE_H

#include "geometry.h"
#include "interval.h"
#include "risk.h"
#include "types.h"

#define NSB_FS_BLOCKS 48 /* time blocks of one manoeuvre at the most */

typedef struct {
    nsb_limits lim;
    nsb_footprint fp;
    double dt;          /* the controller's sample [s] */
    double w_bound[3];  /* derivative disturbance bounds [m/s, m/s, rad/s] */
    double b;           /* braking [m/s^2], > 0 and finite */
    double margin;      /* clearance kept from the obstacles and the borders [m], >= 0 */
    double obs_a_max;   /* bound of a moving obstacle's acceleration and braking [m/s^2] */
} nsb_fs_spec;

typedef struct {
    int verified;     /* 1: the swept space meets nothing within the margin */
    int kind;         /* what it meets first by depth: NSB_RISK_... */
    int obstacle;     /* index into the obstacles of the check (-1: none) */
    double depth;     /* how deep [m] */
    double clearance; /* the smallest clearance to anything checked [m] (1e9: nothing) */
    double t_stop;    /* time to a stand-still [s] */
    double dist;      /* upper bound of the distance travelled [m] */
    int samples;      /* samples to a stand-still */
    int hull_n;
    nsb_pt hull[32];  /* the swept space */
} nsb_fs_result;

/* Check the manoeuvre from box x0 (the state now: measured pose +- its bounds) with the
 * command (V_cmd, tg) for this sample and braking at sp->b after it. Borders as in
 * nsb_risk_check (fewer than 2 points: not given). Returns 0, or -1 for bad arguments
 * (then res says not verified). */
int nsb_failsafe(const nsb_fs_spec *sp, const nsb_iv x0[3], double V_cmd, double tg,
                 const nsb_pt *left, int nl, const nsb_pt *right, int nr,
                 const nsb_obstacle *obs, int no, nsb_fs_result *res);

#endif
