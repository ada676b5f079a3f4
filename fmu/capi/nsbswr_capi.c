#include "nsbswr_capi.h"

#include <math.h>
#include <string.h>

#include <stdlib.h>

#include "assign.h"
#include "zonotope.h"
#include "nsb_math.h"
#include "reach_law.h"
#include "controller.h"
#include "plant.h"
#include "rng.h"
#include "sizes.h"

#define API __attribute__((visibility("default")))

API int nsb_api_version(void)
{
    return NSB_API_VERSION;
}

API int nsb_max_waypoints(void)
{
    return NSB_MAX_WP;
}

API int nsb_sizeof(const char *type_name)
{
    static const struct {
        const char *name;
        int size;
    } T[] = {
        {"nsb_pose", (int)sizeof(nsb_pose)},
        {"nsb_limits", (int)sizeof(nsb_limits)},
        {"nsb_gains", (int)sizeof(nsb_gains)},
        {"nsb_waypoint", (int)sizeof(nsb_waypoint)},
        {"nsb_control_out", (int)sizeof(nsb_control_out)},
        {"nsb_sim_spec", (int)sizeof(nsb_sim_spec)},
        {"nsb_reach_spec", (int)sizeof(nsb_reach_spec)},
        {"nsb_orbit", (int)sizeof(nsb_orbit)},
        {"nsb_reach_result", (int)sizeof(nsb_reach_result)},
        {"nsb_risk", (int)sizeof(nsb_risk)},
        {"nsb_fs_spec", (int)sizeof(nsb_fs_spec)},
        {"nsb_fs_result", (int)sizeof(nsb_fs_result)},
        {"nsb_fs_state", (int)sizeof(nsb_fs_state)},
        {"nsb_fs_decision", (int)sizeof(nsb_fs_decision)},
    };
    for (size_t k = 0; type_name && k < sizeof T / sizeof T[0]; k++) {
        if (strcmp(type_name, T[k].name) == 0) {
            return T[k].size;
        }
    }
    return -1;
}

API const char *nsb_strerror(int code)
{
    switch (code) {
    case NSB_OK: return "ok";
    case NSB_E_NULL: return "a required pointer was NULL";
    case NSB_E_RANGE: return "a parameter is out of range or not finite";
    case NSB_E_WAYPOINT: return "the waypoint list is empty, too long, or two waypoints coincide";
    default: return "unknown error";
    }
}

static int positive(double x)
{
    return isfinite(x) && x > 0.0;
}

static int check_gains(const nsb_gains *g, const nsb_limits *lim)
{
    if (!positive(g->K_d) || !positive(g->K_l) || !positive(g->K_o) || !positive(g->K_x) ||
        !positive(g->K_VT) || !positive(g->K_th) || !isfinite(g->eps) || g->eps < 0.0) {
        return NSB_E_RANGE;
    }
    if (!positive(lim->l_b) || !positive(lim->V_max) || !positive(lim->gamma_max) ||
        lim->gamma_max >= 1.5) {
        return NSB_E_RANGE;
    }
    return NSB_OK;
}

static int finite_pose(const nsb_pose *p)
{
    return isfinite(p->x) && isfinite(p->y) && isfinite(p->th);
}

API int nsb_control_step(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                         const nsb_pose *p, nsb_control_out *out)
{
    if (!g || !lim || !t || !p || !out) {
        return NSB_E_NULL;
    }
    const int rc = check_gains(g, lim);
    if (rc || !finite_pose(p) || !isfinite(t->x) || !isfinite(t->y) || !isfinite(t->th) ||
        !positive(t->V_T)) {
        return rc ? rc : NSB_E_RANGE;
    }
    nsb_control(g, lim, t, p, out);
    return NSB_OK;
}

API int nsb_plant_step_api(const nsb_limits *lim, nsb_pose *p, double V, double gamma,
                           const double w[3], double h)
{
    if (!lim || !p) {
        return NSB_E_NULL;
    }
    if (!positive(lim->l_b) || !finite_pose(p) || !isfinite(V) || !isfinite(gamma) ||
        !positive(h)) {
        return NSB_E_RANGE;
    }
    nsb_plant_step(lim, p, V, gamma, w, h, NULL, NULL);
    return NSB_OK;
}

API int nsb_headings(nsb_waypoint *wp, int n)
{
    if (!wp) {
        return NSB_E_NULL;
    }
    if (n < 1 || n > NSB_MAX_WP) {
        return NSB_E_WAYPOINT;
    }
    return nsb_wp_headings(wp, n, NULL) < 0 ? NSB_E_WAYPOINT : NSB_OK;
}

static void draw3(nsb_rng *r, const double bound[3], double out[3])
{
    for (int j = 0; j < 3; j++) {
        out[j] = nsb_rng_truncnorm(r, bound[j]);
    }
}

API int nsb_simulate(const nsb_sim_spec *spec, const nsb_waypoint *wp, int n_wp,
                     const nsb_pose *start, int n_runs, double *states, int *target, double *vl,
                     int *sat, int *finish)
{
    if (!spec || !wp || !start || !finish) {
        return NSB_E_NULL;
    }
    int rc = check_gains(&spec->gains, &spec->lim);
    if (rc) {
        return rc;
    }
    if (!(spec->a_max > 0.0) || !(spec->b_max > 0.0) || !(spec->v0 >= 0.0) ||
        !(spec->v0 <= spec->lim.V_max)) {
        return NSB_E_RANGE;
    }
    if (!positive(spec->dt) || spec->max_steps < 0 || n_runs < 0 || !finite_pose(start)) {
        return NSB_E_RANGE;
    }
    for (int j = 0; j < 3; j++) {
        if (!(spec->x0_half[j] >= 0.0) || !(spec->w_bound[j] >= 0.0) ||
            !(spec->n_bound[j] >= 0.0) || !isfinite(spec->x0_half[j] + spec->w_bound[j] +
                                                     spec->n_bound[j])) {
            return NSB_E_RANGE;
        }
    }
    if (n_wp < 1 || n_wp > NSB_MAX_WP) {
        return NSB_E_WAYPOINT;
    }
    nsb_waypoint w[NSB_MAX_WP];
    memcpy(w, wp, (size_t)n_wp * sizeof *w);
    for (int i = 0; i < n_wp; i++) {
        if (!isfinite(w[i].x) || !isfinite(w[i].y) || !isfinite(w[i].th) || !positive(w[i].V_T) ||
            !(w[i].E_d >= 0.0) || !(w[i].E_angle >= 0.0) || !isfinite(w[i].c_T)) {
            return NSB_E_WAYPOINT;
        }
    }
    if (!spec->fixed_headings && n_wp > 1 && nsb_wp_headings(w, n_wp, NULL) < 0) {
        return NSB_E_WAYPOINT;
    }
    const long long stride = (long long)spec->max_steps + 1;
    for (int r = 0; r < n_runs; r++) {
        nsb_rng rng;
        nsb_rng_seed(&rng, spec->seed + (uint64_t)r);
        double e0[3];
        draw3(&rng, spec->x0_half, e0);
        nsb_pose p = {start->x + e0[0], start->y + e0[1], start->th + e0[2]};
        nsb_nav nav = {w, n_wp, spec->gains, spec->lim, 0};
        nsb_control_out out;
        memset(&out, 0, sizeof out);
        finish[r] = -1;
        int done = 0;
        double Vprev = spec->v0;
        for (long long k = 0; k <= spec->max_steps; k++) {
            const long long at = r * stride + k;
            if (!done) {
                double n[3];
                draw3(&rng, spec->n_bound, n);
                const nsb_pose seen = {p.x + n[0], p.y + n[1], p.th + n[2]};
                done = nsb_nav_sample(&nav, &seen, &out);
                out.V = nsb_speed_follow(Vprev, out.V, spec->a_max, spec->b_max,
                                         spec->lim.V_max, spec->dt);
                Vprev = out.V;
                if (done) {
                    finish[r] = (int)k;
                }
            }
            if (states) {
                states[at * 3 + 0] = p.x;
                states[at * 3 + 1] = p.y;
                states[at * 3 + 2] = p.th;
            }
            if (target) {
                target[at] = nav.cur;
            }
            if (vl) {
                vl[at] = out.V_L;
            }
            if (sat) {
                sat[at] = out.steer_sat;
            }
            if (!done && k < spec->max_steps) {
                double dw[3];
                draw3(&rng, spec->w_bound, dw);
                nsb_plant_step(&spec->lim, &p, out.V, out.gamma, dw, spec->dt, NULL, NULL);
            }
        }
    }
    return NSB_OK;
}

API int nsb_reach_segment(const nsb_reach_spec *spec, const nsb_waypoint *t, const double x0[6],
                          nsb_reach_result *res, double *boxes, double *apriori)
{
    if (!res) {
        return NSB_E_NULL;
    }
    nsb_hull_acc *acc = malloc(sizeof *acc);
    if (!acc) {
        return NSB_E_NULL;
    }
    nsb_iv box[3] = {{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}};
    if (x0) {
        for (int i = 0; i < 3; i++) {
            box[i] = iv(x0[2 * i], x0[2 * i + 1]);
        }
    }
    nsb_reach(spec, t, x0 ? box : NULL, acc, res, boxes, apriori);
    free(acc);
    return NSB_OK;
}

API int nsb_reach_avoid_segment(const nsb_reach_spec *spec, const nsb_waypoint *t,
                                const nsb_orbit *o, int fixed, const double x0[6],
                                nsb_reach_result *res,
                                double *boxes, double *apriori)
{
    if (!res || !spec) {
        return NSB_E_NULL;
    }
    nsb_hull_acc *acc = malloc(sizeof *acc);
    const int h = spec->horizon > 0 && spec->horizon <= 1000000 ? spec->horizon : 1;
    double *work = malloc(sizeof(double) * 6 * (2 * (size_t)h + 1));
    if (!acc || !work) {
        free(acc);
        free(work);
        return NSB_E_NULL;
    }
    nsb_iv box[3] = {{0.0, 0.0}, {0.0, 0.0}, {0.0, 0.0}};
    if (x0) {
        for (int i = 0; i < 3; i++) {
            box[i] = iv(x0[2 * i], x0[2 * i + 1]);
        }
    }
    nsb_reach_avoid(spec, t, o, fixed, x0 ? box : NULL, acc, res, boxes, apriori, work);
    free(acc);
    free(work);
    return NSB_OK;
}

API int nsb_orbit_api(const double obstacle[5], double q, double mu, double K_h, double V,
                      int dir, nsb_orbit *o)
{
    if (!obstacle || !o) {
        return NSB_E_NULL;
    }
    const nsb_obstacle ob = {obstacle[0], obstacle[1], obstacle[2], obstacle[3], obstacle[4],
                             0.0,         0.0,         0.0};
    nsb_orbit_make(o, &ob, q, mu, K_h, V);
    o->dir = dir;
    return NSB_OK;
}

API int nsb_avoid_api(const nsb_orbit *o, const nsb_limits *lim, const nsb_pose *p, double tx,
                      double ty, double *gamma, int *obstructs)
{
    if (!o || !lim || !p || !gamma || !obstructs) {
        return NSB_E_NULL;
    }
    int sat = 0;
    *gamma = nsb_avoid_steer(o, lim, p, &sat);
    *obstructs = nsb_avoid_obstructs(o, p, tx, ty);
    return NSB_OK;
}

/* One sample of the closed loop at a point, with its Jacobians (mid of the point AD). */
static void point_step(const nsb_sim_spec *sp, const nsb_waypoint *t, const double x[3],
                       const double w[3], const double n[3], double out[3], double J[3][9])
{
    nsb_iv X[3], W[3], N[3];
    for (int i = 0; i < 3; i++) {
        X[i] = iv_pt(x[i]);
        W[i] = iv_pt(w[i]);
        N[i] = iv_pt(n[i]);
    }
    nsb_step_ad s;
    rl_step_ad(&sp->gains, &sp->lim, t, X, W, N, sp->dt, NULL, 1, &s);
    nsb_step_ad2 q;
    rl_step_ad2(&sp->gains, &sp->lim, t, X, sp->dt, NULL, &q);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            J[i][j] = iv_mid(q.F[i].d[j]);
        }
        for (int j = 0; j < 3; j++) {
            J[i][3 + j] = iv_mid(s.F[i].d[NSB_ADD_W + j]); /* w */
            J[i][6 + j] = iv_mid(s.F[i].d[NSB_ADD_N + j]); /* n */
        }
    }
    /* the state itself from the double law, exactly as the controller and plant run */
    nsb_pose p = {x[0], x[1], x[2]};
    const nsb_pose seen = {x[0] + n[0], x[1] + n[1], x[2] + n[2]};
    nsb_control_out o;
    nsb_control(&sp->gains, &sp->lim, t, &seen, &o);
    nsb_plant_step(&sp->lim, &p, o.V, o.gamma, w, sp->dt, NULL, NULL);
    out[0] = p.x;
    out[1] = p.y;
    out[2] = x[2] + nsb_wrap(p.th - x[2]); /* heading kept continuous */
}

static double sgn(double v)
{
    return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0);
}

API int nsb_adversarial(const nsb_sim_spec *spec, const nsb_waypoint *t, const nsb_pose *start,
                        int K, const double dir[3], int max_iter, double *traj, double *value)
{
    if (!spec || !t || !start || !dir || !value) {
        return NSB_E_NULL;
    }
    if (K < 1 || max_iter < 1 || check_gains(&spec->gains, &spec->lim) || !positive(spec->dt)) {
        return NSB_E_RANGE;
    }
    double *x = malloc(sizeof *x * 3 * (size_t)(K + 1));
    double *w = calloc(3 * (size_t)K, sizeof *w);
    double *n = calloc(3 * (size_t)K, sizeof *n);
    double (*J)[3][9] = malloc(sizeof *J * (size_t)K);
    if (!x || !w || !n || !J) {
        free(x), free(w), free(n), free(J);
        return NSB_E_NULL;
    }
    double e0[3];
    for (int i = 0; i < 3; i++) {
        e0[i] = spec->x0_half[i] * sgn(dir[i]);
    }
    double best = -INFINITY;
    int it = 0;
    for (; it < max_iter; it++) {
        x[0] = start->x + e0[0];
        x[1] = start->y + e0[1];
        x[2] = start->th + e0[2];
        for (int k = 0; k < K; k++) {
            point_step(spec, t, &x[3 * k], &w[3 * k], &n[3 * k], &x[3 * (k + 1)], J[k]);
        }
        const double v = dir[0] * x[3 * K] + dir[1] * x[3 * K + 1] + dir[2] * x[3 * K + 2];
        if (v > best) {
            best = v;
            if (traj) {
                memcpy(traj, x, sizeof *x * 3 * (size_t)(K + 1));
            }
        }
        /* costate backwards; bang-bang choices where the costate gradient points */
        double p[3] = {dir[0], dir[1], dir[2]};
        int changed = 0;
        for (int k = K - 1; k >= 0; k--) {
            for (int l = 0; l < 3; l++) {
                double gw = 0.0, gn = 0.0;
                for (int i = 0; i < 3; i++) {
                    gw += J[k][i][3 + l] * p[i];
                    gn += J[k][i][6 + l] * p[i];
                }
                const double nw = spec->w_bound[l] * sgn(gw), nn = spec->n_bound[l] * sgn(gn);
                changed |= nw != w[3 * k + l] || nn != n[3 * k + l];
                w[3 * k + l] = nw;
                n[3 * k + l] = nn;
            }
            double q[3];
            for (int j = 0; j < 3; j++) {
                q[j] = J[k][0][j] * p[0] + J[k][1][j] * p[1] + J[k][2][j] * p[2];
            }
            memcpy(p, q, sizeof p);
        }
        for (int i = 0; i < 3; i++) {
            const double ne = spec->x0_half[i] * sgn(p[i]);
            changed |= ne != e0[i];
            e0[i] = ne;
        }
        if (!changed) {
            it++;
            break;
        }
    }
    *value = best;
    free(x), free(w), free(n), free(J);
    return it;
}

API int nsb_iv_eval(int op, const double a[2], const double b[2], double out[2])
{
    if (!a || !out) {
        return NSB_E_NULL;
    }
    const nsb_iv A = iv(a[0], a[1]);
    const nsb_iv Bv = b ? iv(b[0], b[1]) : iv_pt(0.0);
    nsb_iv r;
    switch (op) {
    case NSB_OP_ADD: r = iv_add(A, Bv); break;
    case NSB_OP_SUB: r = iv_sub(A, Bv); break;
    case NSB_OP_MUL: r = iv_mul(A, Bv); break;
    case NSB_OP_DIV: r = iv_div(A, Bv); break;
    case NSB_OP_SQR: r = iv_sqr(A); break;
    case NSB_OP_SQRT: r = iv_sqrt(A); break;
    case NSB_OP_SIN: r = iv_sin(A); break;
    case NSB_OP_COS: r = iv_cos(A); break;
    case NSB_OP_TAN: r = iv_tan(A); break;
    case NSB_OP_ATAN: r = iv_atan(A); break;
    case NSB_OP_ATAN2: r = iv_atan2(A, Bv); break; /* atan2(y = a, x = b) */
    case NSB_OP_SINC: r = iv_sinc(A); break;
    case NSB_OP_DSINC: r = iv_dsinc(A); break;
    case NSB_OP_WRAP: r = iv_wrap(A); break;
    default: return NSB_E_RANGE;
    }
    out[0] = r.lo;
    out[1] = r.hi;
    return NSB_OK;
}

API int nsb_step_ad2_api(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                         const double box[6], double h, double out[60])
{
    if (!g || !lim || !t || !box || !out) {
        return NSB_E_NULL;
    }
    const int rc = check_gains(g, lim);
    if (rc) {
        return rc;
    }
    nsb_iv x[3];
    for (int i = 0; i < 3; i++) {
        x[i] = iv(box[2 * i], box[2 * i + 1]);
        if (!iv_is_finite(x[i]) || iv_is_empty(x[i])) {
            return NSB_E_RANGE;
        }
    }
    if (!positive(h) || !isfinite(t->x) || !isfinite(t->y) || !isfinite(t->th)) {
        return NSB_E_RANGE;
    }
    nsb_step_ad2 q;
    rl_step_ad2(g, lim, t, x, h, NULL, &q);
    for (int i = 0; i < 3; i++) {
        const nsb_ad2 *F = &q.F[i];
        out[2 * i] = F->v.lo, out[2 * i + 1] = F->v.hi;
        for (int j = 0; j < 3; j++) {
            out[6 + 6 * i + 2 * j] = F->d[j].lo, out[6 + 6 * i + 2 * j + 1] = F->d[j].hi;
        }
        for (int k = 0; k < 6; k++) {
            out[24 + 12 * i + 2 * k] = F->h[k].lo, out[24 + 12 * i + 2 * k + 1] = F->h[k].hi;
        }
    }
    return q.kink ? 1 : 0;
}

API int nsb_zono_reduce_api(double centre[3], double *gens, int m, int max_gen)
{
    if (!centre || !gens || m < 0 || m > NSB_ZONO_CAP || max_gen < 4 ||
        max_gen > NSB_MAX_GEN) {
        return NSB_E_RANGE;
    }
    nsb_zono z;
    memcpy(z.c, centre, sizeof z.c);
    z.m = 0;
    for (int j = 0; j < m; j++) {
        zono_push(&z, gens[3 * j], gens[3 * j + 1], gens[3 * j + 2]);
    }
    zono_reduce(&z, max_gen);
    for (int j = 0; j < z.m; j++) {
        memcpy(&gens[3 * j], z.g[j], sizeof z.g[j]);
    }
    return z.m;
}

API int nsb_geo_hull(const double *pts, int n, double *out)
{
    if (!pts || !out || n < 0) {
        return NSB_E_NULL;
    }
    nsb_pt *p = malloc(sizeof *p * (size_t)(n + 1)), *tmp = malloc(sizeof *tmp * (size_t)(2 * n + 2));
    if (!p || !tmp) {
        free(p), free(tmp);
        return NSB_E_NULL;
    }
    memcpy(p, pts, sizeof *p * (size_t)n);
    const int k = geo_convex_hull(p, n, tmp);
    memcpy(out, p, sizeof *p * (size_t)k);
    free(p), free(tmp);
    return k;
}

API int nsb_geo_acc_hull(const double *pts, int n, int chunk, double *out)
{
    if (!pts || !out) {
        return NSB_E_NULL;
    }
    if (n < 0 || chunk < 1 || chunk > 64) {
        return NSB_E_RANGE;
    }
    nsb_hull_acc *acc = malloc(sizeof *acc);
    nsb_pt *h = malloc(sizeof *h * (size_t)(n + 1));
    if (!acc || !h) {
        free(acc), free(h);
        return NSB_E_NULL;
    }
    geo_acc_reset(acc);
    for (int i = 0; i < n; i += chunk) {
        nsb_pt q[64];
        const int k = n - i < chunk ? n - i : chunk;
        memcpy(q, &pts[2 * i], sizeof *q * (size_t)k);
        geo_acc_add_convex(acc, q, k);
    }
    const int k = geo_acc_hull(acc, h, n > 0 ? n : 1);
    if (k > 0) {
        memcpy(out, h, sizeof *h * (size_t)k);
    }
    free(acc), free(h);
    return k;
}

API double nsb_geo_seg_dist(const double s1[4], const double s2[4], double closest[4])
{
    const nsb_pt a = {s1[0], s1[1]}, b = {s1[2], s1[3]}, c = {s2[0], s2[1]}, d = {s2[2], s2[3]};
    nsb_pt p, q;
    const double r = geo_seg_dist(a, b, c, d, &p, &q);
    if (closest) {
        closest[0] = p.x, closest[1] = p.y, closest[2] = q.x, closest[3] = q.y;
    }
    return r;
}

API int nsb_geo_convex_intersect(const double *P, int n, const double *Q, int m)
{
    return geo_convex_intersect((const nsb_pt *)P, n, (const nsb_pt *)Q, m);
}

API double nsb_geo_convex_dist(const double *P, int n, const double *Q, int m, double closest[4])
{
    nsb_pt p, q;
    const double r = geo_convex_dist((const nsb_pt *)P, n, (const nsb_pt *)Q, m, &p, &q);
    if (closest) {
        closest[0] = p.x, closest[1] = p.y, closest[2] = q.x, closest[3] = q.y;
    }
    return r;
}

API int nsb_polyline_locate(const double *line, const double *s, int n, const double *pts, int np,
                            double *out)
{
    if (!line || !s || !pts || !out) {
        return NSB_E_NULL;
    }
    if (n < 2 || np < 0) {
        return NSB_E_RANGE;
    }
    geo_polyline_locate((const nsb_pt *)line, s, n, (const nsb_pt *)pts, np, out);
    return NSB_OK;
}

API int nsb_polyline_window(const double *line, const double *s, int n, double lo, double hi,
                            int m, double inward, double *out)
{
    if (!line || !s || !out) {
        return NSB_E_NULL;
    }
    if (n < 2 || m < 2 || m > NSB_MAX_BND || !(lo <= hi) || !isfinite(lo) || !isfinite(hi)) {
        return NSB_E_RANGE;
    }
    geo_polyline_window((const nsb_pt *)line, s, n, lo, hi, m, inward, (nsb_pt *)out);
    return NSB_OK;
}

API double nsb_geo_polyline_side(const double *line, int n, const double p[2])
{
    const nsb_pt q = {p[0], p[1]};
    return geo_polyline_side((const nsb_pt *)line, n, q);
}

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
        const nsb_obstacle v = {r[0], r[1], r[2], r[3], r[4], r[5], 0.0, 0.0};
        o[j] = v;
    }
    nsb_motion mv = {apriori, steps, dt, {4.0, 1.8, 0.7}, a_max};
    if (fp) {
        mv.fp.length = fp[0], mv.fp.width = fp[1], mv.fp.rear = fp[2];
    }
    return nsb_risk_check((const nsb_pt *)hull, n, (const nsb_pt *)left, nl, (const nsb_pt *)right,
                          nr, o, no, LD, apriori ? &mv : NULL, out) == 0 ? NSB_OK : NSB_E_RANGE;
}

API int nsb_occupancy_api(const double o[8], double t0, double t1, double a_max, double LD,
                          double r[8])
{
    if (!o || !r) {
        return NSB_E_NULL;
    }
    for (int k = 0; k < 8; k++) {
        if (!isfinite(o[k])) {
            return NSB_E_RANGE;
        }
    }
    if (!(o[3] > 0.0) || !(o[4] > 0.0) || !(t0 >= 0.0) || !(t1 >= t0) || !isfinite(t1) ||
        !(a_max >= 0.0) || !isfinite(a_max) || !(LD >= 0.0) || !isfinite(LD) ||
        o[6] > o[7]) {
        return NSB_E_RANGE;
    }
    const nsb_obstacle ob = {o[0], o[1], o[2], o[3], o[4], o[5], o[6], o[7]};
    nsb_occupancy(&ob, t0, t1, a_max, LD, (nsb_pt *)r);
    return NSB_OK;
}

API int nsb_geo_polyline_offset(const double *line, int n, double d, double *out)
{
    if (!line || !out || n < 1 || !isfinite(d)) {
        return NSB_E_NULL;
    }
    geo_polyline_offset((const nsb_pt *)line, n, d, (nsb_pt *)out);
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

/* The border and obstacle arrays of the fail-safe calls as kernel types; 0 when bad. */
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
        const double *o = obstacles + 6 * k;
        const nsb_obstacle ob = {o[0], o[1], o[2], o[3], o[4], o[5], 0.0, 0.0};
        O[k] = ob;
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
    env->nl = nl, env->nr = nr, env->no = no, env->LD = LD;
    for (int j = 0; j < no; j++) {
        env->slot[j] = j;
    }
    nsb_reach_result res;
    memset(&res, 0, sizeof res);
    res.hull_n = n;
    memcpy(res.hull, hull, sizeof(nsb_pt) * (size_t)n);
    const nsb_motion mv = {NULL, 0, 0.02, {4.0, 1.8, 0.7}, 0.0};
    nsb_risk rk;
    nsb_policy_check(env, &res, &mv, &rk);
    const int a = nsb_policy_acts(env, &res, &mv, &rk);
    if (out) {
        *out = rk;
    }
    free(env);
    return a;
}
