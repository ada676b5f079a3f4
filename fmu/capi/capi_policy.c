/* The C API's policy: the risk check of a hull, a moving obstacle's occupancy, Algorithm
 * 3's gain table, the verified fail-safe and its per-sample decision, and whether a
 * prediction acts. */
#include "capi_int.h"
#include "lanes.h"

API int nsb_risk_api(const double *hull, int n, const double *left, int nl, const double *right,
                     int nr, const double *obs, int no, double LD, const double *apriori,
                     int steps, double dt, const double fp[3], double a_max, nsb_risk *out)
{
    if (!out) {
        return NSB_E_NULL;
    }
    nsb_obstacle o[NSB_MAX_OBS];
    for (int j = 0; j < no && j < NSB_MAX_OBS; j++) {
        const double *r = obs + 6 * j;
        double row[NSB_OBS_ROW] = {0.0};
        memcpy(row, r, 6 * sizeof *r);
        o[j] = obstacle_row(row);
    }
    nsb_motion mv = {apriori, steps, dt, {4.0, 1.8, 0.7}, a_max, -1.0};
    if (fp) {
        mv.fp.length = fp[0], mv.fp.width = fp[1], mv.fp.rear = fp[2];
    }
    return nsb_risk_check((const nsb_pt *)hull, n, (const nsb_pt *)left, nl, (const nsb_pt *)right,
                          nr, o, no, LD, apriori ? &mv : NULL, out) == 0 ? NSB_OK : NSB_E_RANGE;
}

API int nsb_occupancy_api(const double *o, double t0, double t1, double a_max, double LD,
                          double *r, int *pieces)
{
    if (!o || !r || !pieces) {
        return NSB_E_NULL;
    }
    for (int k = 0; k < NSB_OBS_ROW; k++) {
        if (!isfinite(o[k])) {
            return NSB_E_RANGE;
        }
    }
    if (!(o[3] > 0.0) || !(o[4] > 0.0) || !(t0 >= 0.0) || !(t1 >= t0) || !isfinite(t1) ||
        !(a_max >= 0.0) || !isfinite(a_max) || !(LD >= 0.0) || !isfinite(LD) ||
        o[6] > o[7] || !(o[11] >= 0.0)) {
        return NSB_E_RANGE;
    }
    const nsb_obstacle ob = obstacle_row(o);
    *pieces = nsb_occupancy_pieces(&ob, t0, t1, a_max, LD, (nsb_pt(*)[4])r);
    return NSB_OK;
}

API int nsb_gain_table_api(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                           const nsb_pose *start, double dt, int steps, const double *K, int m,
                           double *rotation)
{
    if (!g || !lim || !t || !start || !K || !rotation) {
        return NSB_E_NULL;
    }
    if (check_gains(g, lim) || !positive(dt) || steps < 1 || m < 1) {
        return NSB_E_RANGE;
    }
    for (int j = 0; j < m; j++) {
        if (!positive(K[j])) {
            return NSB_E_RANGE;
        }
    }
    nsb_gain_table(g, lim, t, start, dt, steps, K, m, g->K_th, rotation);
    return NSB_OK;
}

/* The border and obstacle arrays of the fail-safe calls as kernel types (an obstacle: x, y,
 * NSB_OBS_ROW row); 0 when bad. */
#define FS_OBS_COLUMNS NSB_OBS_ROW
static int fs_inputs(const double *left, int nl, const double *right, int nr,
                     const double *obstacles, int no, nsb_pt *L, nsb_pt *R, nsb_obstacle *O)
{
    if (nl < 0 || nr < 0 || no < 0 || nl > NSB_MAX_BND || nr > NSB_MAX_BND ||
        no > NSB_MAX_OBS || (nl && !left) || (nr && !right) || (no && !obstacles)) {
        return 0;
    }
    for (int k = 0; k < nl; k++) {
        L[k].x = left[2 * k];
        L[k].y = left[2 * k + 1];
    }
    for (int k = 0; k < nr; k++) {
        R[k].x = right[2 * k];
        R[k].y = right[2 * k + 1];
    }
    for (int k = 0; k < no; k++) {
        const double *o = obstacles + FS_OBS_COLUMNS * k;
        O[k] = obstacle_row(o);
    }
    return 1;
}

API int nsb_failsafe_api(const nsb_fs_spec *spec, const nsb_gains *g, const nsb_waypoint *wp,
                         int n_wp, int cur, const double p[3], const double x0[6], double V,
                         double tg, const double *left, int nl, const double *right, int nr,
                         const double *obstacles, int no, nsb_fs_result *res, nsb_fs_plan *plan)
{
    nsb_pt L[NSB_MAX_BND], R[NSB_MAX_BND];
    nsb_obstacle O[NSB_MAX_OBS];
    if (!spec || !g || !wp || !p || !x0 || !res ||
        !fs_inputs(left, nl, right, nr, obstacles, no, L, R, O)) {
        return NSB_E_NULL;
    }
    if (n_wp < 1 || n_wp > NSB_MAX_WP || cur < 0 || cur > n_wp) {
        return NSB_E_WAYPOINT;
    }
    nsb_fs_plan *pl = plan ? plan : malloc(sizeof *pl);
    if (!pl) {
        return NSB_E_RANGE;
    }
    const nsb_nav nav = {wp, n_wp, *g, spec->lim, cur};
    const nsb_pose c = {p[0], p[1], p[2]};
    const nsb_iv b[3] = {iv(x0[0], x0[1]), iv(x0[2], x0[3]), iv(x0[4], x0[5])};
    int rc = NSB_E_RANGE;
    if (nsb_fs_make(&nav, NULL, &c, V, tg, spec->b, spec->dt, pl) >= 0 &&
        nsb_fs_check(spec, b, &c, pl, 0, L, nl, R, nr, O, no, res) == 0) {
        rc = NSB_OK;
    }
    if (!plan) {
        free(pl);
    }
    return rc;
}

API int nsb_failsafe_decide_api(const nsb_fs_spec *spec, const nsb_gains *g,
                                const nsb_waypoint *wp, int n_wp, int cur, const double p[3],
                                const double x0[6], double V, double tg, double b_emergency,
                                const double *left, int nl, const double *right, int nr,
                                const double *obstacles, int no, nsb_fs_state *st,
                                nsb_fs_decision *d)
{
    nsb_pt L[NSB_MAX_BND], R[NSB_MAX_BND];
    nsb_obstacle O[NSB_MAX_OBS];
    if (!spec || !g || !wp || !p || !x0 || !st || !d ||
        !fs_inputs(left, nl, right, nr, obstacles, no, L, R, O)) {
        return NSB_E_NULL;
    }
    if (n_wp < 1 || n_wp > NSB_MAX_WP || cur < 0 || cur > n_wp) {
        return NSB_E_WAYPOINT;
    }
    nsb_fs_plan *scratch = malloc(sizeof *scratch);
    if (!scratch) {
        return NSB_E_RANGE;
    }
    const nsb_nav nav = {wp, n_wp, *g, spec->lim, cur};
    const nsb_pose c = {p[0], p[1], p[2]};
    const nsb_iv b[3] = {iv(x0[0], x0[1]), iv(x0[2], x0[3]), iv(x0[4], x0[5])};
    const int mode = nsb_fs_decide(spec, &nav, NULL, b, &c, V, tg, b_emergency, L, nl, R, nr, O, no,
                                   scratch, st, d);
    free(scratch);
    return mode < 0 ? NSB_E_RANGE : NSB_OK;
}

API int nsb_policy_acts_api(const double *hull, int n, const double *left, int nl,
                            const double *right, int nr, const double *obs, int no, double LD,
                            nsb_risk *out)
{
    nsb_env *env = malloc(sizeof *env); /* (large for the stack of a caller's thread) */
    if (!env) {
        return NSB_E_RANGE;
    }
    if (!hull || n < 1 || n > NSB_MAX_HULL ||
        !fs_inputs(left, nl, right, nr, obs, no, env->left, env->right, env->obs) ||
        !isfinite(LD) || LD < 0.0) {
        free(env);
        return NSB_E_NULL;
    }
    env->nl = nl, env->nr = nr, env->no = no, env->LD = LD, env->LD_moving = LD;
    for (int j = 0; j < no; j++) {
        env->slot[j] = j;
    }
    nsb_reach_result res;
    memset(&res, 0, sizeof res);
    res.hull_n = n;
    memcpy(res.hull, hull, sizeof(nsb_pt) * (size_t)n);
    const nsb_motion mv = {NULL, 0, 0.02, {4.0, 1.8, 0.7}, 0.0, -1.0};
    nsb_risk rk;
    nsb_policy_check(env, &res, &mv, &rk);
    const int a = nsb_policy_acts(env, &res, &mv, &rk);
    if (out) {
        *out = rk;
    }
    free(env);
    return a;
}

API int nsb_lane_verify_api(const nsb_fs_spec *spec, const nsb_gains *g, const nsb_waypoint *wp,
                            int n_wp, int cur, const double p[3], const double x0[6], double V0,
                            double dist, const double *obstacles, int no, nsb_fs_result *res,
                            int *verified)
{
    nsb_obstacle O[NSB_MAX_OBS];
    if (!spec || !g || !wp || !p || !x0 || !res || !verified ||
        !fs_inputs(NULL, 0, NULL, 0, obstacles, no, NULL, NULL, O)) {
        return NSB_E_NULL;
    }
    if (n_wp < 1 || n_wp > NSB_MAX_WP || cur < 0 || cur > n_wp) {
        return NSB_E_WAYPOINT;
    }
    nsb_fs_plan *pl = malloc(sizeof *pl);
    if (!pl) {
        return NSB_E_RANGE;
    }
    const nsb_nav nav = {wp, n_wp, *g, spec->lim, cur};
    const nsb_pose c = {p[0], p[1], p[2]};
    const nsb_iv b[3] = {iv(x0[0], x0[1]), iv(x0[2], x0[3]), iv(x0[4], x0[5])};
    const int v = nsb_lane_verify(spec, &nav, b, &c, V0, dist, NULL, 0, NULL, 0, O, no, pl, res);
    free(pl);
    if (v < 0) {
        return NSB_E_RANGE;
    }
    *verified = v;
    return NSB_OK;
}
