/* C API of the nsbswr core for offline work from Python (ctypes): the same kernels as
 * the FMUs, one controller step, one plant step, and a closed-loop point simulation of a
 * waypoint list vectorised over many runs. All functions return 0 on success and a
 * negative NSB_E_* code on bad arguments; nsb_strerror() names the problem. */
#ifndef NSB_CAPI_H
#define NSB_CAPI_H

#include <stdint.h>

#include "failsafe.h"
#include "policy.h"
#include "reach.h"
#include "adapt.h"
#include "risk.h"
#include "types.h"

#define NSB_API_VERSION 1

/* An obstacle as the API's callers give it: x, y, heading, length, width, speed, kappa_lo,
 * kappa_hi, s_max, turn_lo, turn_hi, lat, lat_max, head, path_n, path_x[NSB_OBS_PATH],
 * path_y[...]. */
#define NSB_OBS_ROW (15 + 2 * NSB_OBS_PATH)

enum {
    NSB_OK = 0,
    NSB_E_NULL = -1,     /* a required pointer was NULL */
    NSB_E_RANGE = -2,    /* a parameter is outside its range or not finite */
    NSB_E_WAYPOINT = -3, /* waypoint list empty, too long, or two coincide */
};

/* Closed-loop point simulation. Every run starts from start + e0 where each component of
 * e0 is a truncated Gaussian (sigma = x0_half/2, cut at +-x0_half); every sample draws the
 * derivative disturbance w (bounds w_bound) and the perception error n (bounds n_bound)
 * the same way. Run r uses the generator seeded with seed + r, so runs are reproducible
 * one by one. */
typedef struct {
    nsb_gains gains;
    nsb_limits lim;
    double dt;
    double x0_half[3];
    double w_bound[3];
    double n_bound[3];
    int max_steps;
    int fixed_headings; /* 1: use wp[i].th as given; 0: Eq. 9 headings */
    uint64_t seed;
    /* the controller's speed command within these limits from its previous one, v0 before
     * the first sample (plant.h, nsb_speed_follow); INFINITY: none */
    double a_max, b_max, v0;
} nsb_sim_spec;

int nsb_api_version(void);
int nsb_max_waypoints(void);
/* sizeof the structs, so Python can check its ctypes mirrors. */
int nsb_sizeof(const char *type_name);
const char *nsb_strerror(int code);

int nsb_control_step(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                     const nsb_pose *p, nsb_control_out *out);
int nsb_plant_step_api(const nsb_limits *lim, nsb_pose *p, double V, double gamma,
                       const double w[3], double h);
/* Fill Eq. 9 headings into wp (in place). */
int nsb_headings(nsb_waypoint *wp, int n);

/* Simulate n_runs runs of at most spec->max_steps samples. Per run r and step k in
 * 0..max_steps (state k is the state before sample k; after the mission ends the last
 * state is repeated):
 *   states [(r * (max_steps + 1) + k) * 3 + j]  pose (x, y, theta)      (may be NULL)
 *   target [r * (max_steps + 1) + k]             target index at sample k, n_wp when done
 *   vl     [r * (max_steps + 1) + k]             V_L at sample k w.r.t. that target
 *   sat    [r * (max_steps + 1) + k]             1 when steering saturated at sample k
 *   finish [r]  sample index at which the last waypoint was switched, -1 if never.
 * Any of the per-step arrays may be NULL. */
int nsb_simulate(const nsb_sim_spec *spec, const nsb_waypoint *wp, int n_wp,
                 const nsb_pose *start, int n_runs, double *states, int *target, double *vl,
                 int *sat, int *finish);

/* ---------------------------------------------------------------- reachability */

/* One segment's reachability analysis (see fmu/src/monitor/reach.h); x0 is the initial box as
 * [x_lo, x_hi, y_lo, y_hi, th_lo, th_hi]. boxes / apriori as in nsb_reach. */
int nsb_reach_segment(const nsb_reach_spec *spec, const nsb_waypoint *t, const double x0[6],
                      nsb_reach_result *res, double *boxes, double *apriori);

/* The same while avoiding on orbit o (nsb_reach_avoid). */
int nsb_reach_avoid_segment(const nsb_reach_spec *spec, const nsb_waypoint *t,
                            const nsb_orbit *o, int fixed, const double x0[6],
                            nsb_reach_result *res,
                            double *boxes, double *apriori);

/* The avoidance orbit of an obstacle [x, y, heading, length, width] for clearance q
 * (nsb_orbit_make), direction dir. */
int nsb_orbit_api(const double obstacle[5], double q, double mu, double K_h, double V, int dir,
                  nsb_orbit *o);

/* The avoidance controller at pose p: its steering and whether o obstructs the way to
 * (tx, ty) (avoid.h). */
int nsb_avoid_api(const nsb_orbit *o, const nsb_limits *lim, const nsb_pose *p, double tx,
                  double ty, double *gamma, int *obstructs);

/* Reduce the zonotope (centre, m generators as m x 3 doubles, m <= NSB_MAX_GEN + 14, the
 * zonotope's room before a reduction, NSB_ZONO_CAP) to at
 * most max_gen generators in place (zonotope.h); returns the new count, or a negative
 * NSB_E_ code. */
int nsb_zono_reduce_api(double centre[3], double *gens, int m, int max_gen);

/* Adversarial inner bound (SPEC section 6): maximise dir . x_K over the initial box
 * (start +- spec->x0_half) and bang-bang disturbance and perception sequences, by a
 * discrete costate (Pontryagin) iteration under target t without switching. Every point
 * found is reachable. traj (optional) receives the (K + 1) x 3 states of the best run;
 * *value its objective. Returns the number of iterations used, or a negative error. */
int nsb_adversarial(const nsb_sim_spec *spec, const nsb_waypoint *t, const nsb_pose *start,
                    int K, const double dir[3], int max_iter, double *traj, double *value);

/* The verified fail-safe (failsafe.h): the plan from pose p (nsb_fs_make: first command
 * (V, tg), tg NaN for the law's; then braking at spec->b steering by the law towards
 * wp[cur..n_wp)), checked from box x0 [x_lo, x_hi, y_lo, y_hi, th_lo, th_hi] about p;
 * borders as point lists [x0, y0, ...] (nl, nr points; fewer than 2: none), obstacles as
 * rows of NSB_OBS_ROW (nsb_obstacle: x, y, heading, length, width, speed, kappa_lo,
 * kappa_hi, s_max, turn_lo, turn_hi, lat, lat_max, head, path_n, then NSB_OBS_PATH path x
 * and as many y).
 * The
 * plan goes to *plan (may be NULL). */
int nsb_failsafe_api(const nsb_fs_spec *spec, const nsb_gains *g, const nsb_waypoint *wp,
                     int n_wp, int cur, const double p[3], const double x0[6], double V,
                     double tg, const double *left, int nl, const double *right, int nr,
                     const double *obstacles, int no, nsb_fs_result *res, nsb_fs_plan *plan);

/* Whether a lane change verifies (lanes.h, nsb_lane_verify): from pose p with the box x0
 * about it, the first command V0, then the law towards wp[cur..n_wp) (the waypoints in the
 * new lane) for dist metres, then a stop, against the obstacles (rows as for
 * nsb_failsafe_api); *verified 1 or 0, res the check. */
int nsb_lane_verify_api(const nsb_fs_spec *spec, const nsb_gains *g, const nsb_waypoint *wp,
                        int n_wp, int cur, const double p[3], const double x0[6], double V0,
                        double dist, const double *obstacles, int no, nsb_fs_result *res,
                        int *verified);

/* One sample's fail-safe decision (failsafe.h, nsb_fs_decide) for the command (V, tg) from
 * pose p with the box x0 [x_lo, x_hi, ...] about it; st carries the held plan between
 * calls (zero it before the first). Borders and obstacles as for nsb_failsafe_api. */
int nsb_failsafe_decide_api(const nsb_fs_spec *spec, const nsb_gains *g,
                            const nsb_waypoint *wp, int n_wp, int cur, const double p[3],
                            const double x0[6], double V, double tg, double b_emergency,
                            const double *left, int nl, const double *right, int nr,
                            const double *obstacles, int no, nsb_fs_state *st,
                            nsb_fs_decision *d);

/* Which predictions act (policy.h, nsb_policy_acts) for a hull (n points) checked against
 * borders and static obstacles as in nsb_risk_api: returns 1 (acts), 0 (reported only), or a
 * negative NSB_E_ code. The risk as reported goes to *out when not NULL. */
int nsb_policy_acts_api(const double *hull, int n, const double *left, int nl,
                        const double *right, int nr, const double *obs, int no, double LD,
                        nsb_risk *out);

/* Geometry kernels (for the shapely comparison tests and Python plots); points as
 * [x0, y0, x1, y1, ...]. */
int nsb_geo_hull(const double *pts, int n, double *out); /* returns the vertex count */
/* The convex hull of pts, simplified to at most max_n (>= 3) vertices that still enclose it
 * (geo_hull_reduce): counter-clockwise into out (room for n); returns the vertex count. */
int nsb_geo_hull_enclosing(const double *pts, int n, int max_n, double *out);
/* The same through the monitor's streaming accumulator (points added `chunk` at a time,
 * 1..64, the buffer compacted whenever it fills): the exact hull, for tests of the
 * accumulator's compaction. */
int nsb_geo_acc_hull(const double *pts, int n, int chunk, double *out);
double nsb_geo_seg_dist(const double seg1[4], const double seg2[4], double closest[4]);
int nsb_geo_convex_intersect(const double *P, int n, const double *Q, int m);
double nsb_geo_convex_dist(const double *P, int n, const double *Q, int m, double closest[4]);
double nsb_geo_polyline_side(const double *line, int n, const double p[2]);
/* The polyline offset by d to its left (mitred joints), n points into out. */
int nsb_geo_polyline_offset(const double *line, int n, double d, double *out);
/* A moving obstacle's occupancy over [t0, t1] (occupancy.h): o one NSB_OBS_ROW row; its
 * rectangles' 4 corners each into r (up to 6 of them: NSB_OCC_PIECES), their number into
 * *pieces. */
int nsb_occupancy_api(const double *o, double t0, double t1, double a_max, double LD,
                      double *r, int *pieces);
/* Risk check of a hull against boundaries and obstacles (see risk.h); obstacles as
 * [x, y, th, length, width, speed] rows; apriori (steps x 6, or NULL: every obstacle
 * static) with dt, fp = [length, width, rear] and a_max for moving obstacles. */
int nsb_risk_api(const double *hull, int n, const double *left, int nl, const double *right,
                 int nr, const double *obs, int no, double LD, const double *apriori,
                 int steps, double dt, const double fp[3], double a_max, nsb_risk *out);

/* The K_theta -> rotation table of one segment (adapt.h): rotation[j] [rad] for K[j]. */
int nsb_gain_table_api(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                       const nsb_pose *start, double dt, int steps, const double *K, int m,
                       double *rotation);

/* Boundary windows of the co-simulation master (geometry.h): geo_polyline_locate and
 * geo_polyline_window on flat (x, y) arrays; s: the vertices' arc lengths. The window takes
 * 2 <= m <= NSB_MAX_BND points. */
int nsb_polyline_locate(const double *line, const double *s, int n, const double *pts, int np,
                        double *out);
int nsb_polyline_window(const double *line, const double *s, int n, double lo, double hi, int m,
                        double inward, double *out);

/* Interval operations for the inclusion property tests: op code (see NSB_OP_*), operands
 * a = [lo, hi], b = [lo, hi] (ignored by unary operations), result out = [lo, hi]. */
enum {
    NSB_OP_ADD, NSB_OP_SUB, NSB_OP_MUL, NSB_OP_DIV, NSB_OP_SQR, NSB_OP_SQRT, NSB_OP_SIN,
    NSB_OP_COS, NSB_OP_TAN, NSB_OP_ATAN, NSB_OP_ATAN2, NSB_OP_SINC, NSB_OP_DSINC, NSB_OP_WRAP
};
int nsb_iv_eval(int op, const double a[2], const double b[2], double out[2]);
/* The one-sample closed-loop map F(x, 0, 0) of the reachability (exact regularisation
 * terms, no relaxation) on second-order interval AD over box[6] = (x_lo, x_hi, y_lo, ...):
 * out[60] = value (3 x [lo, hi]), Jacobian (3 x 3 x [lo, hi], row = component) and Hessians
 * (3 components x 6 entries 00 01 02 11 12 22 x [lo, hi]). Returns 1 when a clip straddles a
 * limit over the box (the Hessian is then not an enclosure), 0, or an error code < 0. */
int nsb_step_ad2_api(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                     const double box[6], double h, double out[60]);

#endif
