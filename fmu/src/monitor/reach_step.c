/* The reachability monitor's step kit (reach_int.h): what every step of either mode uses
 * (the law over a box of seen poses, the a priori box of an arc, the switch rule, the law's
 * preconditions, the exit box and the footprint hull). The bottom of the monitor: it calls
 * no other file of it. */
#include "reach_int.h"

/* The law's natural extension over a box of seen poses, the speed command rate-limited
 * when the analysis carries it (its range then hulled into *c->vnext). */
void rch_law_iv(const ctx_t *c, const nsb_iv seen[3], nsb_law_iv *e)
{
    rl_control_iv(&c->sp->gains, &c->sp->lim, c->t, seen, e);
    if (c->vset) {
        e->V = iv_clip2(e->V, c->vL, c->vH);
        *c->vnext = iv_hull(*c->vnext, e->V);
    }
}

/* The inter-sample (a priori) box of the arc from box X with controls V, gamma:
 * theta(t) = theta + t om and x(t) = x + int (V cos theta + w1), for t in [0, h]. */
void rch_apriori_box(const ctx_t *c, const nsb_iv X[3], nsb_iv V, nsb_iv tg, nsb_iv A[3])
{
    const nsb_limits *lim = &c->sp->lim;
    const nsb_iv T = iv(0.0, c->sp->dt);
    const nsb_iv Vc = iv_clip(V, 0.0, lim->V_max);
    const double tg_max = tan(lim->gamma_max);
    const nsb_iv gc = iv_clip(tg, -tg_max, tg_max);
    const nsb_iv om = iv_add(iv_div(iv_mul(Vc, gc), iv_pt(lim->l_b)), c->W[2]);
    A[2] = iv_add(X[2], iv_mul(T, om));
    A[0] = iv_add(X[0], iv_mul(T, iv_add(iv_mul(Vc, iv_cos(A[2])), c->W[0])));
    A[1] = iv_add(X[1], iv_mul(T, iv_add(iv_mul(Vc, iv_sin(A[2])), c->W[1])));
}

static double mig(nsb_iv a)
{
    if (a.lo <= 0.0 && a.hi >= 0.0) {
        return 0.0;
    }
    return a.lo > 0.0 ? a.lo : -a.hi;
}

/* ---------------------------------------------------------------- switch rule */

/* The switch rule on a box of true states (evaluated on the poses the controller sees). */
void rch_rule(const ctx_t *c, const nsb_iv B[3], int *all, int *any, nsb_law_iv *e)
{
    nsb_iv seen[3];
    for (int i = 0; i < 3; i++) {
        seen[i] = iv_add(B[i], c->N[i]);
    }
    rch_law_iv(c, seen, e);
    *all = e->xP.lo >= 0.0 || (e->d.hi <= c->t->E_d && iv_mag(e->e_th) <= c->t->E_angle);
    *any = e->xP.hi >= 0.0 || (e->d.lo <= c->t->E_d && mig(e->e_th) <= c->t->E_angle);
}

/* The law's preconditions on a box (as the double controller computes it): 0 if met, else
 * the NSB_RR_ reason. The target inside the set is no obstacle: the law needs e_VT only
 * through sin^2 e_VT = a^2 / d^2, which is enclosed in [0, 1] there. */
int rch_law_defined(const ctx_t *c, const nsb_law_iv *e)
{
    if (!(iv_cos(e->e_th).lo > 1e-9)) {
        return NSB_RR_HEADING;
    }
    if (c->sp->gains.literal && iv_contains(iv_sin(e->e_th), 0.0)) {
        return NSB_RR_LITERAL;
    }
    return 0;
}

void rch_add_exit(nsb_reach_result *res, int *have, const nsb_iv B[3])
{
    for (int i = 0; i < 3; i++) {
        res->exit_box[i] = *have ? iv_hull(res->exit_box[i], B[i]) : B[i];
    }
    *have = 1;
}

/* The footprint hull of box A into the hull accumulator; 0 when A is not finite or its
 * heading range too wide (nothing added). */
int rch_add_footprint(const nsb_reach_spec *sp, const nsb_iv A[3], nsb_hull_acc *acc)
{
    nsb_pt pts[12];
    const int np = geo_footprint_hull(&sp->fp, A[0], A[1], A[2], pts);
    geo_acc_add_convex(acc, pts, np);
    return np > 0;
}
