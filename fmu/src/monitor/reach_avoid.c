/* The avoidance mode (nsb_reach_avoid): the limit-cycle closed loop, then the nominal law
 * from the states that leave it. */
#include "reach_int.h"

#include <stdio.h>
#include <string.h>

#include "plant.h"
/* ---------------------------------------------------------------- avoidance mode */

/* One sample of the avoidance closed loop, as step_enhanced does it for the nominal law:
 *   F(x, 0, 0) in F(c) + J(c) (x - c) + 1/2 (x - c)' H(X) (x - c),
 *   F(x, w, n) - F(x, 0, 0) in J_wn(X, W, N) (w, n),
 * (the first-order form F(c) + J(X) (x - c) where the steering clip straddles its limit),
 * on the zonotope; the box is intersected with the natural extension. 0 when a derivative
 * is not finite (the heading error may reach pi/2, where the law's atan form no longer
 * holds). */
static int step_avoid(const ctx_t *c, const nsb_orbit *o, nsb_zono *z, nsb_iv B[3],
                      nsb_iv A[3])
{
    const nsb_reach_spec *sp = c->sp;
    nsb_iv X[3];
    rch_step_box(z, B, X);
    nsb_ad F[3], P[3];
    nsb_step_ad2 q;
    nsb_iv tg, tgc;
    rl_avoid_ad(o, &sp->lim, X, c->W, c->N, sp->dt, F, &tg);
    const nsb_iv zero[3] = {iv_pt(0.0), iv_pt(0.0), iv_pt(0.0)};
    const nsb_iv cp[3] = {iv_pt(z->c[0]), iv_pt(z->c[1]), iv_pt(z->c[2])};
    rl_avoid_ad(o, &sp->lim, cp, zero, zero, sp->dt, P, &tgc);
    rl_avoid_ad2(o, &sp->lim, X, sp->dt, &q);
    for (int i = 0; i < 3; i++) {
        int ok = iv_is_finite(F[i].v) && iv_is_finite(P[i].v);
        for (int j = 0; j < NSB_AD_N; j++) {
            ok = ok && iv_is_finite(F[i].d[j]) && iv_is_finite(P[i].d[j]);
        }
        for (int j = 0; j < 6 && !q.kink; j++) {
            ok = ok && iv_is_finite(q.F[i].h[j]);
        }
        if (!ok) {
            return 0;
        }
    }
    double rz[3], bnd[NSB_AD_N] = {0.0};
    zono_radius(z, rz);
    nsb_iv base[3];
    const nsb_iv *lin[3];
    for (int i = 0; i < 3; i++) {
        bnd[NSB_AVD_W + i] = c->W[i].hi;
        bnd[NSB_AVD_N + i] = c->N[i].hi;
        base[i] = q.kink ? P[i].v : iv_add(P[i].v, rch_lagrange(&q.F[i], rz));
        lin[i] = (q.kink ? F[i].d : P[i].d) + NSB_AVD_X;
    }
    rch_zono_image(z, base, lin, F, bnd, sp->generators);
    nsb_iv Z[3];
    zono_hull(z, Z);
    for (int i = 0; i < 3; i++) {
        const nsb_iv m = iv_meet(Z[i], F[i].v);
        B[i] = iv_is_empty(m) ? Z[i] : m;
    }
    rch_apriori_box(c, X, iv_pt(o->V), tg, A);
    return 1;
}

#define EXIT_TOL 1e-9 /* decided only this far from the guard (the controller's rounding) */

/* Where box B stands against the end of avoidance (avoid.h's obstruction test on the poses
 * the controller sees): 2 when every pose is past it, 0 when none is, 1 otherwise. */
static int avoid_left(const ctx_t *c, const nsb_orbit *o, const nsb_iv B[3])
{
    const nsb_iv dx = iv_sub(iv_add(B[0], c->N[0]), iv_pt(o->cx));
    const nsb_iv dy = iv_sub(iv_add(B[1], c->N[1]), iv_pt(o->cy));
    const nsb_iv ca = iv_pt(o->cphi), sa = iv_pt(o->sphi);
    const nsb_iv pu = iv_mul(iv_add(iv_mul(ca, dx), iv_mul(sa, dy)), iv_pt(o->ia));
    const nsb_iv pv = iv_mul(iv_sub(iv_mul(ca, dy), iv_mul(sa, dx)), iv_pt(o->ib));
    const nsb_iv tx = iv_sub(iv_pt(c->t->x), iv_pt(o->cx)), ty = iv_sub(iv_pt(c->t->y), iv_pt(o->cy));
    const nsb_iv tu = iv_mul(iv_add(iv_mul(ca, tx), iv_mul(sa, ty)), iv_pt(o->ia));
    const nsb_iv tv = iv_mul(iv_sub(iv_mul(ca, ty), iv_mul(sa, tx)), iv_pt(o->ib));
    const nsb_iv du = iv_sub(tu, pu), dv = iv_sub(tv, pv);
    /* along = (T' - P') . P' = |T'|^2 / 4 - |P' - T'/2|^2: each of pu, pv once */
    const nsb_iv hu = iv_sub(pu, iv_scale(tu, 0.5)), hv = iv_sub(pv, iv_scale(tv, 0.5));
    const nsb_iv along = iv_sub(iv_scale(iv_add(iv_sqr(tu), iv_sqr(tv)), 0.25),
                                iv_add(iv_sqr(hu), iv_sqr(hv)));
    if (along.lo > EXIT_TOL) {
        return 2;
    }
    if (along.hi >= -EXIT_TOL) {
        return 1;
    }
    const nsb_iv sq = iv_clip(iv_div(iv_neg(along), iv_add(iv_sqr(du), iv_sqr(dv))), 0.0, 1.0);
    const nsb_iv qu = iv_add(pu, iv_mul(sq, du)), qv = iv_add(pv, iv_mul(sq, dv));
    const nsb_iv r2 = iv_add(iv_sqr(qu), iv_sqr(qv));
    return r2.lo > 1.0 + EXIT_TOL ? 2 : (r2.hi < 1.0 - EXIT_TOL ? 0 : 1);
}

/* Rows src[0..n) of a phase that starts at any step of [k1, k2] into dst (rows of the whole
 * analysis, have of them already written): row tau gets the hull of src[j] for every start
 * that puts j at tau (and of its own row when it has one). */
static void merge_rows(double *dst, int have, const double *src, int n, int k1, int k2)
{
    if (!dst) {
        return;
    }
    for (int tau = k1; tau < k2 + n; tau++) {
        const int j0 = tau - k2 > 0 ? tau - k2 : 0, j1 = tau - k1 < n - 1 ? tau - k1 : n - 1;
        for (int i = 0; i < 6; i += 2) {
            double lo = tau < have ? dst[6 * tau + i] : INFINITY;
            double hi = tau < have ? dst[6 * tau + i + 1] : -INFINITY;
            for (int j = j0; j <= j1; j++) {
                lo = src[6 * j + i] < lo ? src[6 * j + i] : lo;
                hi = src[6 * j + i + 1] > hi ? src[6 * j + i + 1] : hi;
            }
            dst[6 * tau + i] = lo;
            dst[6 * tau + i + 1] = hi;
        }
    }
}

static int orbit_ok(const nsb_orbit *o, const nsb_limits *lim, char *why, size_t n)
{
    const double v[9] = {o->cx, o->cy, o->phi, o->a, o->b, o->ia, o->ib, o->mu, o->K_h};
    for (int i = 0; i < 9; i++) {
        if (!isfinite(v[i])) {
            snprintf(why, n, "expected a finite orbit");
            return 0;
        }
    }
    if (!(o->a > 0.0 && o->b > 0.0 && o->mu >= 0.0 && o->K_h > 0.0 && o->V > 0.0 &&
          o->V <= lim->V_max && (o->dir == 1 || o->dir == -1))) {
        snprintf(why, n, "expected an orbit with a, b, K_h > 0, mu >= 0, 0 < V <= V_max and "
                         "dir +-1 (V %g, dir %d)", o->V, o->dir);
        return 0;
    }
    return 1;
}

/* A partial avoidance result claims its rows only up to step last (-1: no cut): an analysis
 * that stops before the states leaving avoidance were analysed under the nominal law holds
 * every state only up to the first step at which some of those may leave. Returns st. */
static int cut_rows(nsb_reach_result *res, int last, int st)
{
    if (last >= 0 && last < res->steps) {
        res->steps = last;
    }
    return st;
}

/* The states that may leave avoidance, in chunks of at most CHUNK consecutive steps (one
 * box over all of them would be too wide for the nominal part): each chunk's hull E, its
 * steps k1..k2 and the orbit's speed commands v1..v2 of the steps before. */
enum { CHUNK = 8, MAX_CHUNKS = 64 };
typedef struct {
    struct {
        nsb_iv E[3];
        int k1, k2;
        double v1, v2;
    } ch[MAX_CHUNKS];
    int n;
} leaving_t;

/* Box B of step k (speed command vprev before it) into the chunks of leaving states; 0 when
 * there is no room for another chunk. */
static int add_leaving(leaving_t *lv, int k, const nsb_iv B[3], double vprev)
{
    const int open = lv->n > 0 && lv->ch[lv->n - 1].k2 == k - 1 &&
                     (k - lv->ch[lv->n - 1].k1 < CHUNK || lv->n == MAX_CHUNKS);
    if (!open && lv->n == MAX_CHUNKS) {
        return 0;
    }
    if (!open) {
        memcpy(lv->ch[lv->n].E, B, 3 * sizeof *B);
        lv->ch[lv->n].k1 = k;
        lv->ch[lv->n].v1 = lv->ch[lv->n].v2 = vprev;
        lv->n++;
    }
    for (int i = 0; i < 3; i++) {
        lv->ch[lv->n - 1].E[i] = iv_hull(lv->ch[lv->n - 1].E[i], B[i]);
    }
    lv->ch[lv->n - 1].k2 = k;
    lv->ch[lv->n - 1].v1 = vprev < lv->ch[lv->n - 1].v1 ? vprev : lv->ch[lv->n - 1].v1;
    lv->ch[lv->n - 1].v2 = vprev > lv->ch[lv->n - 1].v2 ? vprev : lv->ch[lv->n - 1].v2;
    return 1;
}

/* The orbit, step by step from box B, until every state is at the target, the fixed
 * steps are done, or every state has left avoidance (into lv); *k gets the last step.
 * Returns 0 to go on with the nominal part, else the status to finish with (the rows cut
 * back to the first leaving step). */
static int orbit_phase(const nsb_reach_spec *sp, const nsb_orbit *o, int fixed, int rated,
                       ctx_t *c, nsb_zono *z, nsb_iv B[3], nsb_hull_acc *acc,
                       nsb_reach_result *res, double *boxes, double *apriori, leaving_t *lv,
                       int *have_exit, int *k)
{
    char why[160];
    nsb_iv A[3];
    double vprev = sp->v0.hi; /* the command of the sample before (a point in the FMU) */
    for (*k = 0;; (*k)++) {
        const int first_leave = lv->n > 0 ? lv->ch[0].k1 : -1;
        const int bad = rch_open_step(res, boxes, *k, B, " (avoidance)");
        if (bad) {
            return cut_rows(res, first_leave, bad);
        }
        int all, any;
        nsb_law_iv e;
        rch_rule(c, B, &all, &any, &e);
        if (any) {
            rch_add_exit(res, have_exit, B); /* these leave the segment (at the target) */
        }
        if (all) {
            res->t_f = *k;
            return 0;
        }
        if (fixed > 0 && *k >= fixed) {
            return 0; /* the avoidance law alone, over fixed steps */
        }
        const int left = fixed > 0 ? 0 : avoid_left(c, o, B);
        if (left && !add_leaving(lv, *k, B, vprev)) {
            return cut_rows(res, first_leave, rch_fail(res, NSB_RS_UNVERIFIED, NSB_RR_HORIZON,
                                                       *k, "leaves avoidance over too many "
                                                       "steps"));
        }
        if (left == 2) {
            return 0;
        }
        if (*k >= sp->horizon) {
            snprintf(why, sizeof why, "still avoiding at the horizon of %d steps", sp->horizon);
            return cut_rows(res, first_leave,
                            rch_fail(res, NSB_RS_UNVERIFIED, NSB_RR_HORIZON, *k, why));
        }
        nsb_orbit ok = *o; /* this step's speed */
        if (rated) {
            ok.V = nsb_speed_follow(vprev, o->V, sp->a_max, sp->b_max, sp->lim.V_max, sp->dt);
            vprev = ok.V;
        }
        if (!(ok.V > 0.0)) {
            return cut_rows(res, first_leave,
                            rch_fail(res, NSB_RS_UNVERIFIED, NSB_RR_BAD_INPUT, *k,
                                     "the orbit's speed command is 0 (avoidance)"));
        }
        if (!step_avoid(c, &ok, z, B, A)) {
            return cut_rows(res, first_leave,
                            rch_fail(res, NSB_RS_UNVERIFIED, NSB_RR_HEADING, *k,
                                     "the heading error may reach pi/2 (avoidance)"));
        }
        const int lost = rch_close_step(sp, res, apriori, *k, A, acc, " (avoidance)");
        if (lost) {
            return cut_rows(res, first_leave, lost);
        }
    }
}

/* The nominal law from every state that left avoidance (the orbit ended at step k), chunk
 * by chunk, each entering at any step of its window; the rows merged. Returns the status:
 * VERIFIED with res->t_f the latest arrival, else the first chunk's failure. */
static int nominal_phase(const nsb_reach_spec *sp, const nsb_waypoint *t, const nsb_orbit *o,
                         int rated, const leaving_t *lv, int k, nsb_hull_acc *acc,
                         nsb_reach_result *res, double *boxes, double *apriori, double *work,
                         int *have_exit)
{
    int nb = k + 1, na = k, t_f = res->t_f;
    double *wb = work, *wa = work ? work + 6 * (sp->horizon + 1) : NULL;
    for (int j = 0; j < lv->n; j++) {
        nsb_reach_spec s2 = *sp;
        /* the nominal law takes over from the orbit's speed command of the step before */
        s2.v0 = rated ? iv(lv->ch[j].v1, lv->ch[j].v2) : iv_pt(o->V);
        s2.horizon = sp->horizon - lv->ch[j].k2;
        nsb_reach_result r2;
        memset(&r2, 0, sizeof r2);
        r2.t_f = -1;
        int st = NSB_RS_UNVERIFIED;
        if (s2.horizon >= 1) {
            st = rch_analyse(&s2, t, lv->ch[j].E, acc, &r2, boxes ? wb : NULL,
                             apriori ? wa : NULL, NULL);
        } else {
            rch_fail(&r2, NSB_RS_UNVERIFIED, NSB_RR_HORIZON, 0, "no horizon left after avoidance");
        }
        res->pieces = r2.pieces > res->pieces ? r2.pieces : res->pieces;
        merge_rows(boxes, nb, wb, r2.steps + 1, lv->ch[j].k1, lv->ch[j].k2);
        merge_rows(apriori, na, wa, r2.steps, lv->ch[j].k1, lv->ch[j].k2);
        nb = lv->ch[j].k2 + r2.steps + 1 > nb ? lv->ch[j].k2 + r2.steps + 1 : nb;
        na = lv->ch[j].k2 + r2.steps > na ? lv->ch[j].k2 + r2.steps : na;
        res->steps = na;
        memcpy(res->last_box, r2.last_box, sizeof r2.last_box);
        if (st != NSB_RS_VERIFIED) {
            /* the rows hold every state only up to where this chunk's analysis stopped
             * for the states that entered it first, and up to the step at which the next
             * chunk's states leave avoidance (from there they follow the nominal law,
             * which no chunk has analysed) */
            cut_rows(res, lv->ch[j].k1 + r2.steps, 0);
            if (j + 1 < lv->n) {
                cut_rows(res, lv->ch[j + 1].k1, 0);
            }
            res->status = r2.status;
            res->reason = r2.reason;
            res->fail_step = lv->ch[j].k2 + r2.fail_step;
            snprintf(res->message, sizeof res->message,
                     "UNVERIFIED after avoidance (left at steps %d..%d): %.120s", lv->ch[j].k1,
                     lv->ch[j].k2, r2.message);
            return st;
        }
        rch_add_exit(res, have_exit, r2.exit_box);
        t_f = lv->ch[j].k2 + r2.t_f > t_f ? lv->ch[j].k2 + r2.t_f : t_f;
    }
    res->t_f = t_f;
    return NSB_RS_VERIFIED;
}

int nsb_reach_avoid(const nsb_reach_spec *sp, const nsb_waypoint *t, const nsb_orbit *o,
                    int fixed, const nsb_iv x0[3], nsb_hull_acc *acc, nsb_reach_result *res,
                    double *boxes, double *apriori, double *work)
{
    const double c0 = rch_cpu_now();
    if (!rch_start(sp, t, x0, acc, res)) {
        return res->status;
    }
    char why[160];
    if (!o || !orbit_ok(o, &sp->lim, why, sizeof why) || ((boxes || apriori) && !work)) {
        res->status = NSB_RS_ERROR;
        res->reason = NSB_RR_BAD_INPUT;
        snprintf(res->message, sizeof res->message, "ERROR: %s",
                 !o ? "the orbit was NULL" : ((boxes || apriori) && !work) ? "rows need work"
                                                                          : why);
        return res->status;
    }
    geo_acc_reset(acc);
    ctx_t c;
    nsb_iv B[3];
    nsb_zono z;
    rch_begin(sp, t, x0, acc, &c, B, &z);
    /* the orbit's speed is no function of the state: the command reaches it from v0 within
     * the limits as the controller's own doubles do (nsb_speed_follow), one known speed a
     * step (the paper's instantaneous model: the orbit's speed at once) */
    c.vset = 0;
    const int rated = isfinite(sp->a_max) || isfinite(sp->b_max);
    if (rated && sp->v0.lo != sp->v0.hi) {
        res->status = NSB_RS_ERROR;
        res->reason = NSB_RR_BAD_INPUT;
        snprintf(res->message, sizeof res->message,
                 "ERROR: avoidance expects the previous speed command v0 as a point, got "
                 "[%g, %g]", sp->v0.lo, sp->v0.hi);
        return rch_finish(res->status, acc, res, c0);
    }
    leaving_t lv;
    lv.n = 0;
    int have_exit = 0, k = 0;
    const int stopped = orbit_phase(sp, o, fixed, rated, &c, &z, B, acc, res, boxes, apriori,
                                    &lv, &have_exit, &k);
    if (stopped) {
        return rch_finish(stopped, acc, res, c0);
    }
    const int st = nominal_phase(sp, t, o, rated, &lv, k, acc, res, boxes, apriori, work,
                                 &have_exit);
    if (st != NSB_RS_VERIFIED) {
        return rch_finish(st, acc, res, c0);
    }
    if (fixed > 0 && res->t_f < 0) {
        snprintf(res->message, sizeof res->message, "VERIFIED: avoiding over %d steps", k);
    } else if (lv.n == 0) {
        snprintf(res->message, sizeof res->message,
                 "VERIFIED: t_f at step %d, still avoiding", res->t_f);
    } else {
        snprintf(res->message, sizeof res->message,
                 "VERIFIED: avoidance left at steps %d..%d, t_f at step %d", lv.ch[0].k1,
                 lv.ch[lv.n - 1].k2, res->t_f);
    }
    return rch_finish(NSB_RS_VERIFIED, acc, res, c0);
}
