/* The reachability monitor (ITbRA, SPEC section 6): from the state box at the moment a
 * waypoint is assigned, enclose every state of the sampled closed loop (controller on the
 * perturbed seen pose, zero-order hold, derivative disturbance w, perception error n)
 * until the whole set satisfies the switch rule, and the swept footprint as a convex hull.
 *
 * Two modes behind one call: the paper's interval Taylor method (Algorithm 2, Eqs. 13,
 * 17-20) and the enhanced mean-value form on a zonotope (the default). The result is
 * VERIFIED with the proven sets, or UNVERIFIED with the step and the reason, or ERROR for
 * bad arguments: never a silent box. */
#ifndef NSB_REACH_H
#define NSB_REACH_H

#include "avoid.h"
#include "geometry.h"
#include "interval.h"
#include "sizes.h"
#include "types.h"

#include <stddef.h>


enum { NSB_REACH_OFF = 0, NSB_REACH_PAPER = 1, NSB_REACH_ENHANCED = 2 };
enum { NSB_RS_NONE = 0, NSB_RS_VERIFIED = 1, NSB_RS_UNVERIFIED = 2, NSB_RS_ERROR = 3 };
enum {
    NSB_RR_OK = 0,
    NSB_RR_BAD_INPUT = 1,     /* ERROR: an argument is out of range */
    NSB_RR_HORIZON = 2,       /* no t_f within the horizon */
    NSB_RR_HEADING = 3,       /* heading width > pi/2, or |e_theta| reaches pi/2 */
    NSB_RR_NONFINITE = 4,     /* a bound became infinite or NaN */
    NSB_RR_TARGET_INSIDE = 5, /* the target lies in the set: e_VT undefined */
    NSB_RR_PICARD = 6,        /* paper mode: no a priori enclosure found */
    NSB_RR_LITERAL = 7,       /* the literal 1/sin law has no enclosure at e_theta = 0 */
    NSB_RR_STOPPED = 8,       /* the caller's early stop (nsb_reach_until) ended it */
};

typedef struct {
    nsb_gains gains;
    nsb_limits lim;
    double dt;
    int mode;       /* NSB_REACH_PAPER or NSB_REACH_ENHANCED */
    int order;      /* paper: Taylor order k, 1..8 */
    int generators; /* enhanced: zonotope generators kept, 4..NSB_MAX_GEN */
    int horizon;    /* at most this many steps */
    double w_bound[3]; /* derivative disturbance bounds [m/s, m/s, rad/s] */
    double n_bound[3]; /* perception error bounds [m, m, rad] */
    nsb_footprint fp;
    int pieces; /* enhanced: zonotopes the set may be split into, 1..NSB_MAX_PIECES (1: none) */
    /* Longitudinal limits of the speed command (speed.h): each sample the controller sends
     * clip(V_law, V_prev - b_max dt, V_prev + a_max dt) within [0, V_max], V_prev its last
     * command, which lies in v0 when the analysis starts. a_max = b_max = inf (the paper's
     * instantaneous speed) is the law's own V; otherwise the analysis carries the interval
     * of the command through the steps. */
    double a_max, b_max; /* m/s^2, > 0 (inf: no limit) */
    nsb_iv v0;           /* the command of the sample before the first one [m/s] */
} nsb_reach_spec;

typedef struct {
    int status; /* NSB_RS_... */
    int reason; /* NSB_RR_... */
    int steps;  /* steps integrated */
    int t_f;    /* step at which the whole set switched, -1 if not */
    int fail_step;
    nsb_iv exit_box[3]; /* hull of the states that switch: the next segment's initial set */
    nsb_iv last_box[3];
    int hull_n;
    nsb_pt hull[NSB_MAX_HULL];
    double cpu_us;
    char message[200];
    int pieces; /* the most zonotopes the enhanced mode's set was split into (1: never) */
} nsb_reach_result;

/* Check a specification and a target before an analysis: 1 if usable, else 0 with the
 * reason in why (what was expected and what came). */
int nsb_reach_check(const nsb_reach_spec *spec, const nsb_waypoint *t, char *why, size_t n);

/* Analyse one segment towards target t from the initial box x0. acc is scratch for the
 * hull. boxes (optional) receives (horizon + 1) x 3 x [lo, hi] step boxes, apriori
 * (optional) horizon x 3 x [lo, hi] inter-sample boxes; rows past res->steps are
 * untouched. Returns res->status. */
int nsb_reach(const nsb_reach_spec *spec, const nsb_waypoint *t, const nsb_iv x0[3],
              nsb_hull_acc *acc, nsb_reach_result *res, double *boxes, double *apriori);

/* An early stop for nsb_reach_until: every `every` steps the analysis compacts its
 * footprint accumulator to the exact convex hull of the reachable space so far (hull[0..n),
 * counter-clockwise; contained in every later hull, the final one included) and asks fn,
 * with the steps done (apriori rows 0..steps-1 are written); a nonzero answer ends the
 * analysis UNVERIFIED with reason NSB_RR_STOPPED and fn's why (at most nwhy chars) in the
 * message. For a caller that only needs to know whether the reachable space enters a
 * region: once the partial hull does, the whole one does. */
typedef struct {
    int (*fn)(void *ctx, const nsb_pt *hull, int n, int steps, char *why, size_t nwhy);
    void *ctx;
    int every;
} nsb_reach_stop;

/* nsb_reach with an early stop (NULL: none). */
int nsb_reach_until(const nsb_reach_spec *spec, const nsb_waypoint *t, const nsb_iv x0[3],
                    nsb_hull_acc *acc, nsb_reach_result *res, double *boxes, double *apriori,
                    const nsb_reach_stop *stop);

/* The same while the vehicle avoids an obstacle on orbit o (avoid.h). With fixed > 0: the
 * avoidance closed loop alone from x0 over fixed steps (or until the switch rule holds for
 * the whole set), VERIFIED when every step is enclosed. With fixed = 0: until every state
 * has left avoidance by avoid.h's obstruction test on the seen poses, then the nominal law
 * from the states that left, in chunks of consecutive steps, each entering at any step of
 * its chunk (so the rows of a sample cover every such entry time), to the switch rule; the
 * hull covers both parts. work: 6 (2 horizon + 1) doubles, needed when boxes or apriori
 * are given. */
int nsb_reach_avoid(const nsb_reach_spec *spec, const nsb_waypoint *t, const nsb_orbit *o,
                    int fixed, const nsb_iv x0[3], nsb_hull_acc *acc, nsb_reach_result *res,
                    double *boxes, double *apriori, double *work);

#endif
