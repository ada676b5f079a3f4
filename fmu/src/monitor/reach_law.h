/* The closed-loop equations of law.inc on intervals and on interval-AD numbers: the one
 * sample map F(x, w, n) = arc(x, control(x + n), w) of SPEC section 6, its natural
 * interval extension and its interval Jacobian over a box. */
#ifndef NSB_REACH_LAW_H
#define NSB_REACH_LAW_H

#include "ad.h"
#include "ad2.h"
#include "avoid.h"
#include "types.h"

/* Interval errors and controls at a box of seen poses (natural extension). */
typedef struct {
    nsb_iv d, e_VT, e_th, e_x, e_y, xP, V_L, B, c_c, V_raw, V, tg, gamma;
} nsb_law_iv;

void rl_control_iv(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                   const nsb_iv seen[3], nsb_law_iv *o);
/* The arc over one sample on intervals, from V and tg = tan(gamma) (clipped inside). */
void rl_arc_iv(const nsb_limits *lim, nsb_iv x[3], nsb_iv V, nsb_iv tg, const nsb_iv w[3],
               double h);

/* A linear relaxation f(u) in alpha + beta (u - uc) + [-delta, delta] of the two
 * regularisation terms (k = 0: u / (u^2 + e2), k = 1: u^2 / (u^2 + e2)) over a range of
 * u = sin(e_theta): their slopes reach 1 / e2, so a Taylor form over a box straddling
 * +-eps is poor, while the relaxation's error band is bounded by their range. */
typedef struct {
    int on;       /* 0: use the exact function */
    nsb_iv dom;   /* the u for which the relaxation holds */
    nsb_iv range; /* alpha +- delta (informative) */
    double uc, alpha, beta, delta;
} nsb_relax1;

#define NSB_NRELAX 4 /* 0: s/(s^2+eps^2), 1: s^2/(s^2+eps^2), 2: speed clip, 3: curvature clip */

typedef struct {
    nsb_relax1 f[NSB_NRELAX];
    /* sin^2 e_VT taken as sigma_mid + a pseudo-input in [-sigma_rad, sigma_rad] (AD
     * direction 8) instead of a^2 / d^2, whose derivative is unbounded where the set covers
     * the target; off when sigma_on == 0 */
    int sigma_on;
    double sigma_mid, sigma_rad;
    /* the speed clip's limits as intervals (a rate-limited command whose previous value is
     * uncertain, reach.h): clip k = 2 is then clip(u, [vL], [vH]) for every limit in them;
     * off when vset == 0 (the law's own [0, V_max]) */
    int vset;
    nsb_iv vL, vH;
} nsb_relax;

/* The range of sin^2 e_VT over a box of seen poses, in [0, 1]. */
nsb_iv rl_sin2_vt(const nsb_waypoint *t, const nsb_iv seen[3]);

/* Fit the two regularisation relaxations over u (16-piece rigorous error bound, best of
 * two slopes). */
void rl_relax(const nsb_iv *u, double e2, nsb_relax *rx);
/* Relax clip k (2: speed, 3: curvature) over the argument range u when u straddles a
 * limit; otherwise switch it off (the exact clip is smooth over u). */
void rl_relax_clip(nsb_relax *rx, int k, nsb_iv u, double lo, double hi);
/* The same for the speed clip with interval limits (rx->vset, rx->vL, rx->vH set first):
 * relaxed wherever its derivative over u is not a single 0 or 1. */
void rl_relax_vclip(nsb_relax *rx, nsb_iv u);

/* F on first-order interval-AD numbers over box x (not differentiated), disturbance box w
 * and perception box n: the value part is the natural extension of F, the derivative part
 * the interval Jacobian with respect to (w1..w3: 0-2, the relaxation errors of rx when rx
 * is not NULL: 3-6, n1..n3: 7-9, sigma of rx: 10). A w or n of exactly [0, 0] is not differentiated unless
 * seed_all (its column is then zero, and costs nothing). Also returns the control enclosure
 * over the seen box. */
typedef struct {
    nsb_ad F[3];
    nsb_iv V, tg; /* the controls over the seen box (for the a priori box) */
} nsb_step_ad;

void rl_step_ad(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                const nsb_iv x[3], const nsb_iv w[3], const nsb_iv n[3], double h,
                const nsb_relax *rx, int seed_all, nsb_step_ad *out);

/* F(x, 0, 0) over box x on first-order AD numbers, for the same (relaxed) function as
 * rl_step_ad2 with the relaxation errors at zero: with jac, seeded in the state directions
 * (0-2), an enclosure of F(x) and of the Jacobian J_x over x; without, the value alone
 * (the derivative parts are zero). rl_point_jac: the same at a point c, with jac. */
void rl_state_ad(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                 const nsb_iv x[3], double h, const nsb_relax *rx, int jac, nsb_ad F[3]);
void rl_point_jac(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                  const double c[3], double h, const nsb_relax *rx, nsb_ad F[3]);

/* F(x, 0, 0) on second-order AD numbers in the state directions over box x: value,
 * Jacobian J_x and Hessians (kink set when a clip straddles a limit). */
typedef struct {
    nsb_ad2 F[3];
    int kink;
} nsb_step_ad2;

void rl_step_ad2(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                 const nsb_iv x[3], double h, const nsb_relax *rx, nsb_step_ad2 *out);

/* The avoidance closed loop (avoid.inc) over one sample, speed o->V held: F(x, w, n) =
 * arc(x, tg(x + n), w). rl_avoid_iv: its natural extension over boxes (and the tan gamma
 * enclosure); rl_avoid_ad: the same on AD numbers seeded in x (directions NSB_AVD_X..+2),
 * w (NSB_AVD_W..) and n (NSB_AVD_N..; a w or n of exactly [0, 0] is not seeded), whose
 * value part is the natural extension and derivative part the Jacobian over the boxes. */
#define NSB_AVD_X 0
#define NSB_AVD_W 3
#define NSB_AVD_N 6
void rl_avoid_iv(const nsb_orbit *o, const nsb_limits *lim, const nsb_iv x[3],
                 const nsb_iv w[3], const nsb_iv n[3], double h, nsb_iv F[3], nsb_iv *tg);
void rl_avoid_ad(const nsb_orbit *o, const nsb_limits *lim, const nsb_iv x[3],
                 const nsb_iv w[3], const nsb_iv n[3], double h, nsb_ad F[3], nsb_iv *tg);
/* F(x, 0, 0) of the avoidance loop on second-order AD numbers over box x (kink set when
 * the steering clip straddles its limit). */
void rl_avoid_ad2(const nsb_orbit *o, const nsb_limits *lim, const nsb_iv x[3], double h,
                  nsb_step_ad2 *out);

#endif
