/* One sample of the enhanced mode (reach.h): the mean-value form of the closed-loop map on
 * the zonotope, with the relaxations of the law's steep parts. */
#include "reach_int.h"

#include <stdio.h>
#include <string.h>
/* ---------------------------------------------------------------- enhanced mode */

/* The values and the first cols derivative columns of F[0..2] are finite. */
int rch_ad_finite(const nsb_ad F[3], int cols)
{
    int ok = 1;
    for (int i = 0; i < 3; i++) {
        ok = ok && iv_is_finite(F[i].v);
        for (int j = 0; j < cols; j++) {
            ok = ok && iv_is_finite(F[i].d[j]);
        }
    }
    return ok;
}

static int jac_finite(const nsb_step_ad *s, const nsb_step_ad2 *q, const nsb_ad p[3])
{
    int ok = rch_ad_finite(s->F, NSB_AD_N) && rch_ad_finite(p, 3);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            ok = ok && iv_is_finite(q->F[i].d[j]);
        }
        for (int j = 0; j < 6; j++) {
            ok = ok && iv_is_finite(q->F[i].h[j]);
        }
    }
    return ok;
}

/* The Lagrange remainder 1/2 (x - c)' H(X) (x - c) of one component over x - c in
 * [-rz, rz]: the diagonal terms over [0, rz_j^2], the cross terms orthant by orthant. In
 * an orthant every product d_j d_k has one sign (d_j d_k in [0, P] or [-P, 0], P = rz_j
 * rz_k), and the three signs multiply to +1, so only 4 sign patterns occur; the hull of
 * the 4 sums is inside the plain interval sum (each cross term over [-P, P]) and tighter
 * when the terms' worst signs do not go together. */
nsb_iv rch_lagrange(const nsb_ad2 *F, const double rz[3])
{
    nsb_iv D = iv_pt(0.0);
    for (int j = 0; j < 3; j++) {
        const nsb_iv sq = iv(0.0, iv_mul_up(rz[j], rz[j]));
        D = iv_add(D, iv_mul(iv_scale(F->h[AD2_H[j][j]], 0.5), sq));
    }
    static const int PAIR[3][2] = {{0, 1}, {0, 2}, {1, 2}};
    static const int SIGN[4][3] = {{1, 1, 1}, {1, -1, -1}, {-1, 1, -1}, {-1, -1, 1}};
    nsb_iv pos[3], neg[3]; /* the cross term over d_j d_k >= 0 and <= 0 */
    for (int q = 0; q < 3; q++) {
        const int j = PAIR[q][0], k = PAIR[q][1];
        const double P = iv_mul_up(rz[j], rz[k]);
        pos[q] = iv_mul(F->h[AD2_H[j][k]], iv(0.0, P));
        neg[q] = iv_mul(F->h[AD2_H[j][k]], iv(-P, 0.0));
    }
    nsb_iv R = iv_pt(0.0);
    for (int o = 0; o < 4; o++) {
        nsb_iv S = D;
        for (int q = 0; q < 3; q++) {
            S = iv_add(S, SIGN[o][q] > 0 ? pos[q] : neg[q]);
        }
        R = o ? iv_hull(R, S) : S;
    }
    return R;
}

/* The image of zonotope z under a map enclosed, for x in z and inputs |v_l| <= bnd[l], by
 *     base + L (x - c) + sum_l D_l v_l      (L row i: lin[i][0..2]; D_l column l of F[].d)
 * as a zonotope: the generators through mid(L), fresh inputs as new generators mid(D_l)
 * bnd_l, and the width of base, rad(L) |g|, rad(D_l) bnd_l and the rounding of the products
 * in an axis box; then reduced to at most max_gen generators.
 * The box terms are sums of non-negative products, summed in round-to-nearest and bounded
 * once per axis by iv_sum_up (at most 1 + 2 + NSB_ZONO_CAP < 100 roundings on any path of
 * such a sum). (One outward rounding per operation cost ~40 per generator.) */
void rch_zono_image(nsb_zono *z, const nsb_iv base[3], const nsb_iv *const lin[3],
                       const nsb_ad F[3], const double bnd[NSB_AD_N], int max_gen)
{
    double Jm[3][3], Jr[3][3], Ja[3][3], r[3];
    nsb_zono out;
    out.m = 0;
    for (int i = 0; i < 3; i++) {
        out.c[i] = iv_mid(base[i]);
        const double a = iv_add_up(base[i].hi, -out.c[i]), b = iv_add_up(out.c[i], -base[i].lo);
        r[i] = iv_add_up(a > b ? a : b, SLACK * (1.0 + fabs(out.c[i])));
        for (int j = 0; j < 3; j++) {
            Jm[i][j] = iv_mid(lin[i][j]);
            Jr[i][j] = iv_rad(lin[i][j]);
            Ja[i][j] = fabs(Jm[i][j]);
        }
    }
    /* e: sum rad(L) |g| (the interval part of L); a: sum |mid L| |g| (for the rounding of
     * the new generators, at most 4e-15 of it) */
    double e[3] = {0.0, 0.0, 0.0}, a[3] = {0.0, 0.0, 0.0};
    for (int j = 0; j < z->m; j++) {
        const double *g = z->g[j];
        const double g0 = fabs(g[0]), g1 = fabs(g[1]), g2 = fabs(g[2]);
        double ng[3];
        for (int i = 0; i < 3; i++) {
            ng[i] = Jm[i][0] * g[0] + Jm[i][1] * g[1] + Jm[i][2] * g[2];
            e[i] += Jr[i][0] * g0 + Jr[i][1] * g1 + Jr[i][2] * g2;
            a[i] += Ja[i][0] * g0 + Ja[i][1] * g1 + Ja[i][2] * g2;
        }
        zono_push(&out, ng[0], ng[1], ng[2]);
    }
    for (int l = 0; l < NSB_AD_N; l++) {
        if (bnd[l] == 0.0) {
            continue;
        }
        double ng[3];
        for (int i = 0; i < 3; i++) {
            ng[i] = iv_mid(F[i].d[l]) * bnd[l];
            e[i] += iv_rad(F[i].d[l]) * bnd[l];
            a[i] += fabs(ng[i]);
        }
        zono_push(&out, ng[0], ng[1], ng[2]);
    }
    for (int i = 0; i < 3; i++) {
        r[i] = iv_add_up(r[i], iv_add_up(iv_sum_up(e[i]), iv_mul_up(iv_sum_up(a[i]), 4e-15)));
    }
    zono_push(&out, r[0], 0.0, 0.0);
    zono_push(&out, 0.0, r[1], 0.0);
    zono_push(&out, 0.0, 0.0, r[2]);
    zono_reduce(&out, max_gen);
    *z = out;
}

/* v widened by the SLACK of the double controller's own rounding. */
nsb_iv rch_widen_slack(nsb_iv v)
{
    const double sl = SLACK * (1.0 + fabs(iv_mid(v)));
    return iv_add(v, iv(-sl, sl));
}

/* An image box met with the natural extension nat, which is widened by the SLACK of the
 * double controller's rounding as the image is (an empty meet keeps the image). */
nsb_iv rch_meet_natural(nsb_iv img, nsb_iv nat)
{
    const nsb_iv m = iv_meet(img, rch_widen_slack(nat));
    return iv_is_empty(m) ? img : m;
}

/* The box of a step: the zonotope's hull met with the last box, unless that loses the
 * centre (the expansions need it inside). */
void rch_step_box(nsb_zono *z, const nsb_iv B[3], nsb_iv X[3])
{
    nsb_iv H[3];
    zono_hull(z, H);
    int centre_in = 1;
    for (int i = 0; i < 3; i++) {
        X[i] = iv_meet(H[i], B[i]);
        centre_in = centre_in && iv_contains(X[i], z->c[i]);
    }
    if (!centre_in) {
        /* the natural extension cut the zonotope so much that its centre is outside the
         * box: B encloses the states too and is far smaller, so restart from it (the
         * zonotope's hull would blow the next step up) */
        zono_from_box(z, B);
        memcpy(X, B, sizeof(nsb_iv) * 3);
    }
}

/* The regularisation terms relaxed over the seen headings of box X (clips off). */
void rch_heading_relax(const ctx_t *c, const nsb_iv X[3], nsb_relax *relax)
{
    memset(relax, 0, sizeof *relax);
    if (!c->sp->gains.literal) {
        const nsb_iv u = iv_sin(iv_wrap(iv_sub(iv_pt(c->t->th), iv_add(X[2], c->N[2]))));
        rl_relax(&u, c->sp->gains.eps * c->sp->gains.eps, relax);
    }
}

/* The controller's clips, relaxed where they straddle a limit over box X (their argument
 * ranges from the natural extension over the seen poses X + N, returned in seen; the AD
 * falls back to the exact clip should its own range leave the fitted domain). known: that
 * natural extension when the caller has it (the switch rule's, over the same box), else
 * NULL. */
void rch_relax_clips(const ctx_t *c, const nsb_iv X[3], nsb_relax *relax, nsb_iv seen[3],
                        const nsb_law_iv *known)
{
    const nsb_reach_spec *sp = c->sp;
    for (int i = 0; i < 3; i++) {
        seen[i] = iv_add(X[i], c->N[i]);
    }
    nsb_law_iv pre;
    if (known) {
        pre = *known;
    } else {
        rch_law_iv(c, seen, &pre);
    }
    const double c_max = tan(sp->lim.gamma_max) / sp->lim.l_b;
    relax->vset = c->vset;
    if (c->vset) {
        relax->vL = c->vL;
        relax->vH = c->vH;
        rl_relax_vclip(relax, pre.V_raw);
    } else {
        rl_relax_clip(relax, 2, pre.V_raw, 0.0, sp->lim.V_max);
    }
    rl_relax_clip(relax, 3, pre.c_c, -c_max, c_max);
}

/* sin^2 e_VT over the seen poses as the pseudo-input sigma (AD column 10) of relax. */
void rch_sigma_input(const ctx_t *c, const nsb_iv seen[3], nsb_relax *relax)
{
    const nsb_iv sv = rl_sin2_vt(c->t, seen);
    relax->sigma_on = 1;
    relax->sigma_mid = iv_mid(sv);
    relax->sigma_rad = iv_rad(sv);
}

/* The bounds of the fresh inputs by AD column (ad.h): w, the relaxation errors, n, sigma. */
void rch_input_bounds(const ctx_t *c, const nsb_relax *rx, double bnd[NSB_AD_N])
{
    for (int i = 0; i < 3; i++) {
        bnd[NSB_ADD_W + i] = c->W[i].hi;
        bnd[NSB_ADD_N + i] = c->N[i].hi;
    }
    for (int k = 0; k < NSB_NRELAX; k++) {
        bnd[NSB_ADD_RELAX + k] = rx->f[k].on && rx->f[k].delta > 0.0 ? rx->f[k].delta : 0.0;
    }
    bnd[NSB_ADD_SIGMA] = rx->sigma_on ? rx->sigma_rad : 0.0;
}

/* One sample of the enhanced mode. With X the box of the zonotope Z (centre c),
 *   F(x, w, n) = F(x, 0, 0) + [F(x, w, n) - F(x, 0, 0)]
 *   F(x, 0, 0) in F(c) + J(c) (x - c) + 1/2 (x - c)' H(X) (x - c)   (Lagrange remainder)
 *   [...] in J_wn(X, W, N) (w, n)                                   (mean value)
 * so the state generators go through the point Jacobian J(c), the fresh noise enters as
 * new generators, and every interval radius and the remainder go into an axis box. When a
 * clip straddles a limit over X (no second derivative), the first-order mean-value form
 * F(c) + J(X) (x - c) is used instead. The box is intersected with the natural extension.
 * cell_heading: NULL for a step of the set; for a guard-step cell taken on its own (when
 * guard_cells' shared Jacobians are not finite), the heading_relax of the set's box (every
 * cell has its headings); a cell takes the first-order form F(c) + J(X) (x - c) (as for a
 * kink): its box is a small part of the set's, so the second order adds little there.
 * rule_law: the switch rule's natural extension of the law over B's seen poses, or NULL. */
/* The step's expansions over X: the natural extension s, the second-order form q (a
 * cell's: the first-order one, q->kink) and the Jacobian p at the set's centre; the second
 * attempt, when the first has no finite Jacobian (the set is near the target, where
 * a^2 / d^2 has no bounded derivative), takes sin^2 e_VT over the set as a bounded
 * pseudo-input instead. Returns whether they are finite. */
static int expand_step(const ctx_t *c, const nsb_zono *z, const nsb_iv X[3],
                       const nsb_iv seen[3], nsb_relax *rx, int cell, nsb_step_ad *s,
                       nsb_step_ad2 *q, nsb_ad p[3])
{
    const nsb_reach_spec *sp = c->sp;
    for (int attempt = 0; attempt < 2; attempt++) {
        if (attempt == 1) {
            rch_sigma_input(c, seen, rx);
        }
        /* natural extension over X, W, N and J_wn; J_x and H over X; F(c) and J(c) (a
         * cell: J_x over X and F(c)) */
        rl_step_ad(&sp->gains, &sp->lim, c->t, X, c->W, c->N, sp->dt, rx, 0, s);
        if (cell) {
            nsb_ad J[3];
            rl_state_ad(&sp->gains, &sp->lim, c->t, X, sp->dt, rx, 1, J);
            const nsb_iv cp[3] = {iv_pt(z->c[0]), iv_pt(z->c[1]), iv_pt(z->c[2])};
            rl_state_ad(&sp->gains, &sp->lim, c->t, cp, sp->dt, rx, 0, p);
            q->kink = 1;
            for (int i = 0; i < 3; i++) {
                q->F[i] = ad2_const(J[i].v);
                memcpy(q->F[i].d, J[i].d, sizeof q->F[i].d);
            }
        } else {
            rl_step_ad2(&sp->gains, &sp->lim, c->t, X, sp->dt, rx, q);
            rl_point_jac(&sp->gains, &sp->lim, c->t, z->c, sp->dt, rx, p);
        }
        if (jac_finite(s, q, p)) {
            break;
        }
    }
    return jac_finite(s, q, p);
}

/* The zonotope's image through the step's mean-value form (plus the Lagrange remainder
 * over the set's radius, unless a cell's first-order form), its hull met with the natural
 * extension into B; *reg_err: the heading the two regularisation relaxations' errors
 * add. */
static void image_step(const ctx_t *c, nsb_zono *z, const nsb_relax *rx,
                       const nsb_step_ad *s, const nsb_step_ad2 *q, const nsb_ad p[3],
                       nsb_iv B[3], double *reg_err)
{
    double rz[3];
    zono_radius(z, rz);
    nsb_iv base[3];
    const nsb_iv *lin[3];
    for (int i = 0; i < 3; i++) {
        base[i] = p[i].v;
        lin[i] = q->kink ? q->F[i].d : p[i].d;
        if (!q->kink) {
            base[i] = iv_add(base[i], rch_lagrange(&q->F[i], rz));
        }
    }
    double bnd[NSB_AD_N]; /* the fresh inputs */
    rch_input_bounds(c, rx, bnd);
    if (reg_err) {
        *reg_err = 0.0;
        for (int l = NSB_ADD_RELAX; l < NSB_ADD_RELAX + 2; l++) {
            *reg_err += iv_mag(s->F[2].d[l]) * bnd[l];
        }
    }
    rch_zono_image(z, base, lin, s->F, bnd, c->sp->generators);
    nsb_iv Z[3];
    zono_hull(z, Z);
    for (int i = 0; i < 3; i++) {
        B[i] = rch_meet_natural(Z[i], s->F[i].v);
    }
}

void rch_step_enhanced(const ctx_t *c, nsb_zono *z, nsb_iv B[3], nsb_iv A[3],
                          const nsb_relax *cell_heading, const nsb_law_iv *rule_law,
                          double *reg_err)
{
    nsb_iv X[3];
    rch_step_box(z, B, X);
    /* the regularisation terms relaxed over the seen headings of this step */
    nsb_relax relax;
    if (cell_heading) {
        relax = *cell_heading;
    } else {
        rch_heading_relax(c, X, &relax);
    }
    /* the switch rule evaluated the law over B's seen poses; the step box X is B (the
     * zonotope's hull contains B, so their meet is B), and when it is not, compute */
    int same = rule_law != NULL;
    for (int i = 0; i < 3 && same; i++) {
        same = X[i].lo == B[i].lo && X[i].hi == B[i].hi;
    }
    nsb_iv seen[3];
    rch_relax_clips(c, X, &relax, seen, same ? rule_law : NULL);
    nsb_step_ad s;
    nsb_step_ad2 q;
    nsb_ad p[3];
    if (!expand_step(c, z, X, seen, &relax, cell_heading != NULL, &s, &q, p)) {
        /* no finite Jacobian over X (the set covers the target, where a^2 / d^2 has no
         * bounded derivative): one step of the natural extension, restarting the zonotope */
        memcpy(B, (nsb_iv[3]){s.F[0].v, s.F[1].v, s.F[2].v}, 3 * sizeof(nsb_iv));
        zono_from_box(z, B);
        rch_apriori_box(c, X, s.V, s.tg, A);
        if (reg_err) {
            *reg_err = 0.0;
        }
        return;
    }
    image_step(c, z, &relax, &s, &q, p, B, reg_err);
    rch_apriori_box(c, X, s.V, s.tg, A);
}
