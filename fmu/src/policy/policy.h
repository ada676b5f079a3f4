/* What acts on a prediction (docs/method.md): the risk checks of an analysis against the
 * surroundings, which predictions act, theta_R, and the early stop of Algorithm 3's
 * re-verifications. Plain structs in and out, no FMI: NSbSWR.fmu's monitor and the C API
 * (tests) call the same functions. */
#ifndef NSB_POLICY_H
#define NSB_POLICY_H

#include "geometry.h"
#include "reach.h"
#include "risk.h"
#include "sizes.h"

#define NSB_POLICY_HORIZON 3000 /* steps of inter-sample boxes a check reads at the most */

/* The surroundings of one check: boundary polylines (fewer than 2 points: none), the valid
 * obstacles with the input slot each came from, the safety distance. */
typedef struct {
    nsb_pt left[NSB_MAX_BND], right[NSB_MAX_BND];
    int nl, nr;
    nsb_obstacle obs[NSB_MAX_OBS];
    int slot[NSB_MAX_OBS], no;
    double LD;
    double LD_moving; /* the margin kept from moving obstacles' occupancy (LD: from the
                       * borders and the static ones) */
} nsb_env;

/* An analysis' hull (and, for moving obstacles, its inter-sample boxes in mv) against the
 * LD-offset borders and the LD-grown obstacles (risk.h); rk says no risk, NaN clearances,
 * when the check cannot run. */
void nsb_policy_check(const nsb_env *e, const nsb_reach_result *res, const nsb_motion *mv,
                      nsb_risk *rk);

/* Whether rk's prediction acts: it enters an obstacle grown by LD or crosses a border
 * itself; one that only enters the road's LD margin does not. */
int nsb_policy_acts(const nsb_env *e, const nsb_reach_result *res, const nsb_motion *mv,
                    const nsb_risk *rk);

/* The check while avoiding (every obstacle step by step on the inter-sample footprints, a
 * static one as it stands); returns whether the prediction acts. */
int nsb_policy_check_avoid(const nsb_env *e, const nsb_reach_result *res,
                           const nsb_motion *mv, nsb_risk *rk);

/* theta_R (Fig. 13) of a prediction from pose p. */
double nsb_policy_theta_R(const nsb_env *e, const nsb_reach_result *res, const nsb_risk *rk,
                          const nsb_pose *p);

/* The early stop of a re-verification (Algorithm 3's candidates): its analysis ends once
 * the reachable space so far enters a border or a static obstacle at least LESS_DEEP times
 * as deep as the best result so far (asked every STOP_EVERY steps; nsb_risk_entry_depth).
 * The final hull contains the partial one, so the candidate could then be neither clear nor
 * kept instead of the best (an obstacle's depth cannot decrease as the hull grows; a border's vertex-based
 * depth could only understate a hull that already holds a vertex that deep). */
#define NSB_STOP_EVERY 4 /* steps; every 16: the two_bends re-verifications take 20 % longer */

/* A candidate that does not clear replaces the best result only if it is VERIFIED (an
 * UNVERIFIED hull covers part of the segment and understates its depth) and enters at most
 * this share as deep: a depth a few centimetres smaller is within the hull's own slack,
 * while the changed gain moves the nominal path (with a coarser guard cut, a candidate
 * 0.6 % shallower than the nominal took the ego on two_bends into the parked car it passes
 * at 0.73 m under the nominal gain). */
#define NSB_LESS_DEEP 0.9

/* The early stop of a re-verification (nsb_reach_stop's fn): ends it once the reachable
 * space so far enters a border or a static obstacle at least `best` deep. */
typedef struct {
    const nsb_env *env;
    double best;
} nsb_policy_stop_ctx;

int nsb_policy_stop(void *ctx, const nsb_pt *hull, int n, int steps, char *why, size_t nwhy);

/* What a risk kind names in messages: "nothing", "the left border", ... */
const char *nsb_policy_what(int kind);

/* Messages of a policy call, for the caller to log (the kernel has no logger). */
#define NSB_MSGS 24
typedef struct {
    int n;
    char cat[NSB_MSGS][20];
    char text[NSB_MSGS][320];
} nsb_msgs;

/* Algorithm 3 and the speed lever, as settings: the nominal gains (K_th the nominal
 * K_theta), the limits, adaptation (0 off, 1 the offline table, 2 online), its margin
 * [rad] and tries, the early stop; the speed fallback (slow_on), its lever for acting
 * static and border predictions (slow_static) and re-check interval [samples]. */
typedef struct {
    nsb_gains gains;
    nsb_limits lim;
    int adapt_mode;
    double adapt_margin;
    int adapt_tries, early_stop;
    int slow_on, slow_static, slow_recheck;
    int table_n;
    const double *table_K, *table_rot;
} nsb_policy;

typedef struct {
    double K;            /* K_theta chosen for the segment */
    double speed_factor; /* 1 nominal, < 1 a slower set-point speed, 0 stop (moving obstacle) */
    double th_R;         /* theta_R the prediction asked for (0: none) */
    int risk;            /* the nominal analysis predicted an intersection */
    int mitigated, unmitigated, speed_changed;
    int tried, analyses; /* re-verifications; analyses run in all */
    int last_status;     /* status of the last analysis run */
    nsb_reach_result res; /* the analysis kept, and its risk */
    nsb_risk rk;
} nsb_policy_out;

/* The monitor for target t from pose p with the initial box x0 (Algorithm 3 and the speed
 * lever): analyse with the nominal K_theta; on a predicted intersection estimate theta_R,
 * build the K_theta -> rotation table (online: this segment's own), re-verify up to
 * adapt_tries candidates and keep the first that clears (else the least deep if clearly
 * shallower, NSB_LESS_DEEP); then, if still unmitigated and it is a moving obstacle's or it
 * acts, re-verify at 0.75, 0.5, 0.25 V_T; a moving obstacle none clears is waited for.
 * acc and apriori (NSB_POLICY_HORIZON * 6) are scratch; mv's inter-sample boxes are
 * apriori. time [s] and cur only label the messages. Returns 0, or -1 for bad input. */
int nsb_policy_assess(const nsb_policy *pol, const nsb_reach_spec *sp, const nsb_waypoint *t,
                      const nsb_pose *p, const nsb_iv x0[3], const nsb_env *env,
                      nsb_hull_acc *acc, double *apriori, double obs_a_max, double time,
                      int cur, nsb_msgs *log, nsb_policy_out *out);

/* The monitor while avoiding an obstacle on orbit o (its slot labels the messages). First
 * the nominal law from here: verified and not acting, with the obstacle before the target
 * (the law passes it in this segment), avoidance is not needed (any more): *clear. Else
 * the orbit over `fixed` steps: in its direction, and (`both`: avoidance new or not
 * verified) the other one and at half and a quarter of V_full (never below 1 m/s), the
 * first clear one kept in *o. Scratch as nsb_policy_assess, work as nsb_reach_avoid's. */
typedef struct {
    int clear;    /* the nominal law: no need to avoid */
    int ok;       /* an orbit verified clear (now in *o) */
    int tried, analyses;
    nsb_reach_result res; /* the analysis kept, and its risk */
    nsb_risk rk;
} nsb_policy_avoid_out;

int nsb_policy_avoid(const nsb_reach_spec *sp, const nsb_waypoint *t, nsb_orbit *o, int fixed,
                     int both, double V_full, const nsb_iv x0[3], const nsb_env *env,
                     nsb_hull_acc *acc, double *apriori, double *work, double obs_a_max,
                     double time, int cur, int slot, nsb_msgs *log, nsb_policy_avoid_out *out);

#endif
