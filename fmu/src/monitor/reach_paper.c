/* One sample of the paper's mode (Algorithm 2): controls from the box, the a priori box by
 * Picard iteration, the Taylor step. */
#include "reach_int.h"

#include <stdio.h>
#include <string.h>
/* ---------------------------------------------------------------- paper mode */

static void field(const ctx_t *c, const nsb_iv X[3], nsb_iv Vc, nsb_iv om, nsb_iv f[3])
{
    f[0] = iv_add(iv_mul(Vc, iv_cos(X[2])), c->W[0]);
    f[1] = iv_add(iv_mul(Vc, iv_sin(X[2])), c->W[1]);
    f[2] = om;
}

/* Taylor coefficient j >= 1 of the solution at box X (constant controls over the step):
 * x_[j] = V om^(j-1) cos(theta + (j-1) pi/2) / j! (+ w1 for j = 1), y likewise with sin,
 * theta_[1] = om, theta_[j >= 2] = 0. */
static void taylor_coeff(const ctx_t *c, const nsb_iv X[3], nsb_iv Vc, nsb_iv om, int j,
                         nsb_iv out[3])
{
    nsb_iv p = Vc;
    double fact = 1.0;
    for (int q = 1; q < j; q++) {
        p = iv_mul(p, om);
    }
    for (int q = 2; q <= j; q++) {
        fact *= q; /* exact for j <= 18 */
    }
    const nsb_iv cs = iv_cos(X[2]), sn = iv_sin(X[2]);
    nsb_iv tx, ty;
    switch ((j - 1) % 4) {
    case 0: tx = cs; ty = sn; break;
    case 1: tx = iv_neg(sn); ty = cs; break;
    case 2: tx = iv_neg(cs); ty = iv_neg(sn); break;
    default: tx = sn; ty = iv_neg(cs); break;
    }
    out[0] = iv_div(iv_mul(p, tx), iv_pt(fact));
    out[1] = iv_div(iv_mul(p, ty), iv_pt(fact));
    out[2] = j == 1 ? om : iv_pt(0.0);
    if (j == 1) {
        out[0] = iv_add(out[0], c->W[0]);
        out[1] = iv_add(out[1], c->W[1]);
    }
}

int rch_step_paper(const ctx_t *c, nsb_iv B[3], nsb_iv A[3])
{
    const nsb_reach_spec *sp = c->sp;
    const nsb_limits *lim = &sp->lim;
    nsb_iv seen[3];
    for (int i = 0; i < 3; i++) {
        seen[i] = iv_add(B[i], c->N[i]);
    }
    nsb_law_iv law;
    rch_law_iv(c, seen, &law); /* Eq. 13: controls from the box */
    const nsb_iv Vc = iv_clip(law.V, 0.0, lim->V_max);
    const nsb_iv gc = iv_tan(iv_clip(law.gamma, -lim->gamma_max, lim->gamma_max));
    const nsb_iv om = iv_add(iv_div(iv_mul(Vc, gc), iv_pt(lim->l_b)), c->W[2]);
    const nsb_iv T = iv(0.0, sp->dt);

    /* Eqs. 17-18: a priori enclosure by Picard iteration with inflation */
    nsb_iv f[3], Xh[3], Xn[3];
    field(c, B, Vc, om, f);
    for (int i = 0; i < 3; i++) {
        Xh[i] = iv_add(B[i], iv_mul(T, f[i]));
    }
    int ok = 0;
    for (int it = 0; it < 30 && !ok; it++) {
        field(c, Xh, Vc, om, f);
        ok = 1;
        for (int i = 0; i < 3; i++) {
            Xn[i] = iv_add(B[i], iv_mul(T, f[i]));
            ok = ok && iv_subset(Xn[i], Xh[i]);
        }
        if (!ok) {
            for (int i = 0; i < 3; i++) {
                const nsb_iv u = iv_hull(Xh[i], Xn[i]);
                const double m = iv_mid(u), r = iv_rad(u) * 1.1 + 1e-12;
                Xh[i] = iv_add(iv_pt(m), iv(-r, r));
            }
        }
    }
    if (!ok) {
        return 0;
    }
    /* Eq. 19 with the powers of h: sum_{j<k} h^j f^[j]([x]) + h^k f^[k]([x^]) */
    const int k = sp->order;
    nsb_iv next[3] = {B[0], B[1], B[2]};
    nsb_iv hj = iv_pt(1.0);
    for (int j = 1; j <= k; j++) {
        hj = iv_mul(hj, iv_pt(sp->dt));
        nsb_iv co[3];
        taylor_coeff(c, j < k ? B : Xh, Vc, om, j, co);
        for (int i = 0; i < 3; i++) {
            next[i] = iv_add(next[i], iv_mul(hj, co[i]));
        }
    }
    memcpy(B, next, sizeof next);
    memcpy(A, Xh, sizeof Xh);
    return 1;
}
