/* The C API's reachability: one segment's analysis (nominal and on the limit cycle), the
 * limit cycle itself, and the monitor's numerics for property tests (interval operations,
 * the second-order AD step, zonotope order reduction). */
#include "capi_int.h"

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
    nsb_obstacle ob;
    memset(&ob, 0, sizeof ob);
    ob.x = obstacle[0], ob.y = obstacle[1], ob.th = obstacle[2];
    ob.length = obstacle[3], ob.width = obstacle[4];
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
