/* The reachability monitor's driver (reach.h): the argument checks, the steps of an
 * analysis in either mode to t_f, the footprints and the result. It calls the steps
 * (reach_guard.c, reach_pieces.c, reach_paper.c, reach_enhanced.c) and the step kit
 * (reach_step.c); none of them calls it. */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 199309L /* clock_gettime: the analysis' own thread CPU time */
#endif
#include "reach_int.h"

#include <stdio.h>
#include <string.h>
#include <time.h>

#include "plant.h"
/* This step's speed limits from the previous command's interval P: [max(0, P - b_max dt),
 * min(V_max, P + a_max dt)], outward rounded (the double controller's own rounding of the
 * same expressions lies inside). */
static void speed_limits(ctx_t *c, nsb_iv P)
{
    const nsb_reach_spec *sp = c->sp;
    const double vmax = sp->lim.V_max;
    const nsb_iv L = iv_sub(P, iv_mul(iv_pt(sp->b_max), iv_pt(sp->dt)));
    const nsb_iv H = iv_add(P, iv_mul(iv_pt(sp->a_max), iv_pt(sp->dt)));
    c->vL = iv(L.lo < 0.0 ? 0.0 : (L.lo > vmax ? vmax : L.lo),
               L.hi < 0.0 ? 0.0 : (L.hi > vmax ? vmax : L.hi));
    c->vH = iv(H.lo > vmax ? vmax : (H.lo < 0.0 ? 0.0 : H.lo),
               H.hi > vmax ? vmax : (H.hi < 0.0 ? 0.0 : H.hi));
}

int rch_fail(nsb_reach_result *res, int status, int reason, int step, const char *what)
{
    res->status = status;
    res->reason = reason;
    res->fail_step = step;
    snprintf(res->message, sizeof res->message, "%s at step %d: %s",
             status == NSB_RS_ERROR ? "ERROR" : "UNVERIFIED", step, what);
    return status;
}

static int box_finite(const nsb_iv b[3])
{
    return iv_is_finite(b[0]) && iv_is_finite(b[1]) && iv_is_finite(b[2]);
}

/* ---------------------------------------------------------------- driver */

int nsb_reach_check(const nsb_reach_spec *sp, const nsb_waypoint *t, char *why, size_t n)
{
    const nsb_gains *g = &sp->gains;
    const double gains[6] = {g->K_d, g->K_l, g->K_o, g->K_x, g->K_VT, g->K_th};
    for (int i = 0; i < 6; i++) {
        if (!(isfinite(gains[i]) && gains[i] > 0.0)) {
            snprintf(why, n, "expected positive finite gains");
            return 0;
        }
    }
    if (!(sp->lim.l_b > 0.0 && sp->lim.V_max > 0.0 && sp->lim.gamma_max > 0.0 &&
          sp->lim.gamma_max < 1.5 && isfinite(sp->lim.l_b + sp->lim.V_max))) {
        snprintf(why, n, "expected positive limits and gamma_max < 1.5 rad");
        return 0;
    }
    if (!(sp->dt > 0.0 && sp->dt <= 1.0)) {
        snprintf(why, n, "expected 0 < dt <= 1 s but was %g", sp->dt);
        return 0;
    }
    if (sp->mode != NSB_REACH_PAPER && sp->mode != NSB_REACH_ENHANCED) {
        snprintf(why, n, "expected mode 1 (paper) or 2 (enhanced) but was %d", sp->mode);
        return 0;
    }
    if (sp->order < 1 || sp->order > 8) {
        snprintf(why, n, "expected Taylor order in [1, 8] but was %d", sp->order);
        return 0;
    }
    if (sp->generators < 4 || sp->generators > NSB_MAX_GEN) {
        snprintf(why, n, "expected generators in [4, %d] but was %d", NSB_MAX_GEN,
                 sp->generators);
        return 0;
    }
    if (sp->pieces < 1 || sp->pieces > NSB_MAX_PIECES) {
        snprintf(why, n, "expected pieces in [1, %d] but was %d", NSB_MAX_PIECES, sp->pieces);
        return 0;
    }
    if (!(sp->a_max > 0.0 && sp->b_max > 0.0)) {
        snprintf(why, n, "expected a_max, b_max > 0 (inf: no limit) but were %g, %g", sp->a_max,
                 sp->b_max);
        return 0;
    }
    if (!(iv_is_finite(sp->v0) && sp->v0.lo >= 0.0 && sp->v0.hi <= sp->lim.V_max)) {
        snprintf(why, n, "expected the previous speed command v0 within [0, V_max] but was "
                 "[%g, %g]", sp->v0.lo, sp->v0.hi);
        return 0;
    }
    if (sp->horizon < 1) {
        snprintf(why, n, "expected a horizon >= 1 step but was %d", sp->horizon);
        return 0;
    }
    for (int i = 0; i < 3; i++) {
        if (!(sp->w_bound[i] >= 0.0 && isfinite(sp->w_bound[i]) && sp->n_bound[i] >= 0.0 &&
              isfinite(sp->n_bound[i]))) {
            snprintf(why, n, "expected finite non-negative w and n bounds");
            return 0;
        }
    }
    if (!(sp->fp.length > 0.0 && sp->fp.width > 0.0 && sp->fp.rear >= 0.0 &&
          sp->fp.rear < sp->fp.length)) {
        snprintf(why, n, "expected a footprint with length, width > 0, 0 <= rear < length");
        return 0;
    }
    if (!(isfinite(t->x) && isfinite(t->y) && isfinite(t->th) && t->V_T > 0.0 &&
          t->E_d >= 0.0 && t->E_angle >= 0.0)) {
        snprintf(why, n, "expected a finite target with V_T > 0");
        return 0;
    }
    return 1;
}

static void store(double *rows, int k, const nsb_iv b[3])
{
    if (rows) {
        for (int i = 0; i < 3; i++) {
            rows[k * 6 + 2 * i] = b[i].lo;
            rows[k * 6 + 2 * i + 1] = b[i].hi;
        }
    }
}

/* The context of an analysis, its first box and (z not NULL) zonotope x0, and the
 * footprint there. */
void rch_begin(const nsb_reach_spec *sp, const nsb_waypoint *t, const nsb_iv x0[3],
                  nsb_hull_acc *acc, ctx_t *c, nsb_iv B[3], nsb_zono *z)
{
    c->sp = sp;
    c->t = t;
    c->vset = isfinite(sp->a_max) || isfinite(sp->b_max);
    c->vL = c->vH = sp->v0;
    c->vnext = NULL;
    for (int i = 0; i < 3; i++) {
        c->W[i] = iv(-sp->w_bound[i], sp->w_bound[i]);
        c->N[i] = iv(-sp->n_bound[i], sp->n_bound[i]);
        B[i] = x0[i];
    }
    if (z) {
        zono_from_box(z, B);
    }
    rch_add_footprint(sp, B, acc);
}

/* Every step of a driver starts here: the step's box stored and checked (finite, heading
 * width at most pi/2). Returns 0, or the failure status (what is appended to the reason
 * names the phase, "" for the nominal law). */
int rch_open_step(nsb_reach_result *res, double *boxes, int k, const nsb_iv B[3],
                     const char *phase)
{
    char why[160];
    store(boxes, k, B);
    memcpy(res->last_box, B, sizeof(nsb_iv) * 3);
    res->steps = k;
    if (!box_finite(B)) {
        snprintf(why, sizeof why, "a bound is not finite%s", phase);
        return rch_fail(res, NSB_RS_UNVERIFIED, NSB_RR_NONFINITE, k, why);
    }
    if (B[2].hi - B[2].lo > HALF_PI) {
        snprintf(why, sizeof why, "heading width %.4g rad exceeds pi/2%s", B[2].hi - B[2].lo,
                 phase);
        return rch_fail(res, NSB_RS_UNVERIFIED, NSB_RR_HEADING, k, why);
    }
    return 0;
}

/* ... and ends here: the inter-sample box stored and its footprint added to the hull.
 * Returns 0, or the failure status. */
int rch_close_step(const nsb_reach_spec *sp, nsb_reach_result *res, double *apriori, int k,
                      const nsb_iv A[3], nsb_hull_acc *acc, const char *phase)
{
    store(apriori, k, A);
    if (!rch_add_footprint(sp, A, acc)) {
        char why[160];
        snprintf(why, sizeof why, "inter-sample box not finite or too wide%s", phase);
        return rch_fail(res, NSB_RS_UNVERIFIED, NSB_RR_NONFINITE, k + 1, why);
    }
    return 0;
}

/* The caller's early stop after `steps` steps, when it is due: 0, or the failure status. */
static int stop_due(const nsb_reach_stop *stop, nsb_hull_acc *acc, nsb_reach_result *res,
                    int steps)
{
    if (!stop || !stop->fn || stop->every < 1 || steps % stop->every != 0) {
        return 0;
    }
    geo_acc_compact(acc);
    char why[160] = "";
    if (!stop->fn(stop->ctx, acc->pts, acc->n, steps, why, sizeof why)) {
        return 0;
    }
    return rch_fail(res, NSB_RS_UNVERIFIED, NSB_RR_STOPPED, steps, why[0] ? why : "stopped");
}

/* Step k past the switch rule (some state may switch: any): the law's preconditions on
 * the set; the part that switches leaves through the guard step, or the whole set steps
 * in its mode. Returns 0 to go on, else the status the analysis ends with (VERIFIED when
 * every state has switched). */
static int step_set(const nsb_reach_spec *sp, ctx_t *c, pieces_t *P, nsb_iv B[3], nsb_iv A[3],
                    int any, const nsb_law_iv *e, nsb_hull_acc *acc, nsb_reach_result *res,
                    double *apriori, int *have_exit, int k)
{
    const int undefined = rch_law_defined(c, e);
    if (undefined == NSB_RR_HEADING) {
        return rch_fail(res, NSB_RS_UNVERIFIED, NSB_RR_HEADING, k,
                        "|e_theta| may reach pi/2 (outside Eq. 4)");
    }
    if (undefined == NSB_RR_LITERAL) {
        return rch_fail(res, NSB_RS_UNVERIFIED, NSB_RR_LITERAL, k,
                        "literal 1/sin(e_theta) is unbounded where e_theta may be 0");
    }
    if (any) {
        /* part of the set switches: it leaves, the rest goes on */
        rch_add_exit(res, have_exit, B);
        const int g = rch_guard_step(c, B, acc, A);
        if (g == 1) {
            res->t_f = k;
            return NSB_RS_VERIFIED;
        }
        if (g < 0) {
            return rch_fail(res, NSB_RS_UNVERIFIED, -g, k,
                            "a part of the set that goes on past the switch guard could not be "
                            "propagated");
        }
        rch_pieces_one(P, B);
        store(apriori, k, A);
        return 0;
    }
    if (sp->mode == NSB_REACH_ENHANCED) {
        rch_pieces_step(c, P, B, A, e);
        res->pieces = P->n > res->pieces ? P->n : res->pieces;
    } else if (!rch_step_paper(c, B, A)) {
        return rch_fail(res, NSB_RS_UNVERIFIED, NSB_RR_PICARD, k,
                        "no a priori enclosure (Picard iteration did not converge)");
    }
    return rch_close_step(sp, res, apriori, k, A, acc, "");
}

int rch_analyse(const nsb_reach_spec *sp, const nsb_waypoint *t, const nsb_iv x0[3],
                   nsb_hull_acc *acc, nsb_reach_result *res, double *boxes, double *apriori,
                   const nsb_reach_stop *stop)
{
    ctx_t c;
    nsb_iv B[3], A[3];
    rch_begin(sp, t, x0, acc, &c, B, NULL);
    pieces_t P; /* the enhanced mode's set (the paper mode carries boxes alone) */
    rch_pieces_one(&P, B);
    int have_exit = 0;
    char why[160];
    nsb_iv vprev = sp->v0, vnext; /* the speed command of the previous sample, of this one */
    for (int k = 0;; k++) {
        if (c.vset) {
            speed_limits(&c, vprev);
            vnext = iv(INFINITY, -INFINITY);
            c.vnext = &vnext;
        }
        const int bad = rch_open_step(res, boxes, k, B, "");
        if (bad) {
            return bad;
        }
        /* the switch rule on the poses the controller sees */
        int all, any;
        nsb_law_iv e;
        rch_rule(&c, B, &all, &any, &e);
        if (all) {
            rch_add_exit(res, &have_exit, B);
            res->t_f = k;
            return NSB_RS_VERIFIED;
        }
        if (k >= sp->horizon) {
            snprintf(why, sizeof why, "no switch of the whole set within the horizon of %d steps",
                     sp->horizon);
            return rch_fail(res, NSB_RS_UNVERIFIED, NSB_RR_HORIZON, k, why);
        }
        const int ended = step_set(sp, &c, &P, B, A, any, &e, acc, res, apriori, &have_exit, k);
        if (ended) {
            return ended;
        }
        const int stopped = stop_due(stop, acc, res, k + 1);
        if (stopped) {
            return stopped;
        }
        if (c.vset) { /* every command of the step was hulled in; none: keep all speeds */
            vprev = iv_is_empty(vnext) ? iv(0.0, sp->lim.V_max) : vnext;
        }
    }
}

/* Common argument checks of the drivers; 0 (and res an ERROR) when they fail. */
int rch_start(const nsb_reach_spec *sp, const nsb_waypoint *t, const nsb_iv x0[3],
                 const nsb_hull_acc *acc, nsb_reach_result *res)
{
    memset(res, 0, sizeof *res);
    res->t_f = -1;
    res->fail_step = -1;
    res->pieces = 1;
    char why[160] = "";
    if (!sp || !t || !x0 || !acc) {
        res->status = NSB_RS_ERROR;
        res->reason = NSB_RR_BAD_INPUT;
        snprintf(res->message, sizeof res->message, "ERROR: a required pointer was NULL");
        return 0;
    }
    for (int i = 0; i < 3 && !why[0]; i++) {
        if (!iv_is_finite(x0[i])) {
            snprintf(why, sizeof why, "expected a finite, non-empty initial box (axis %d: [%g, %g])",
                     i, x0[i].lo, x0[i].hi);
        }
    }
    if (why[0] || !nsb_reach_check(sp, t, why, sizeof why)) {
        res->status = NSB_RS_ERROR;
        res->reason = NSB_RR_BAD_INPUT;
        snprintf(res->message, sizeof res->message, "ERROR: %s", why);
        return 0;
    }
    return 1;
}

/* The hull of the footprints accumulated, the final status and the CPU time. */
/* CPU time of the calling thread [us] (process CPU time where there is no thread clock):
 * what an analysis costs, not counting other threads of the importer (an idle BLAS pool
 * spinning on the other core doubled clock()'s figure). */
double rch_cpu_now(void)
{
#ifdef CLOCK_THREAD_CPUTIME_ID
    struct timespec ts;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) == 0) {
        return 1e6 * (double)ts.tv_sec + 1e-3 * (double)ts.tv_nsec;
    }
#endif
    return 1e6 * (double)clock() / CLOCKS_PER_SEC;
}

int rch_finish(int st, nsb_hull_acc *acc, nsb_reach_result *res, double c0)
{
    res->status = st;
    if (st == NSB_RS_VERIFIED) {
        res->reason = NSB_RR_OK;
    }
    res->hull_n = geo_acc_hull(acc, res->hull, NSB_MAX_HULL);
    if (res->hull_n < 0) {
        res->hull_n = 0;
        if (st == NSB_RS_VERIFIED) {
            rch_fail(res, NSB_RS_UNVERIFIED, NSB_RR_NONFINITE, res->steps, "hull reduction failed");
        }
    }
    res->cpu_us = rch_cpu_now() - c0;
    return res->status;
}

int nsb_reach(const nsb_reach_spec *sp, const nsb_waypoint *t, const nsb_iv x0[3],
              nsb_hull_acc *acc, nsb_reach_result *res, double *boxes, double *apriori)
{
    return nsb_reach_until(sp, t, x0, acc, res, boxes, apriori, NULL);
}

int nsb_reach_until(const nsb_reach_spec *sp, const nsb_waypoint *t, const nsb_iv x0[3],
                    nsb_hull_acc *acc, nsb_reach_result *res, double *boxes, double *apriori,
                    const nsb_reach_stop *stop)
{
    const double c0 = rch_cpu_now();
    if (!rch_start(sp, t, x0, acc, res)) {
        return res->status;
    }
    geo_acc_reset(acc);
    const int st = rch_analyse(sp, t, x0, acc, res, boxes, apriori, stop);
    if (st == NSB_RS_VERIFIED) {
        snprintf(res->message, sizeof res->message, "VERIFIED: t_f at step %d", res->t_f);
    }
    return rch_finish(st, acc, res, c0);
}
