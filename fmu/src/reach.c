#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 199309L /* clock_gettime: the analysis' own thread CPU time */
#endif
#include "reach.h"

#include <stdio.h>
#include <string.h>
#include <time.h>

#include "plant.h"
#include "reach_law.h"
#include "zonotope.h"

#define HALF_PI 1.5707963267948966

/* one step's image: the kept generators, a fresh one per AD column and 3 box ones */
_Static_assert(NSB_ZONO_CAP >= NSB_MAX_GEN + NSB_AD_N + 3, "zonotope room for one step");
#define SLACK 1e-12 /* per step, covers the double controller's own rounding (~1e-15) */

typedef struct {
    const nsb_reach_spec *sp;
    const nsb_waypoint *t;
    nsb_iv W[3], N[3];
    /* a rate-limited speed command (reach.h): this step's limits [vL], [vH] from the
     * previous command's interval, and where each evaluation of the law over a box of this
     * step hulls its command (the next step's previous command) */
    int vset;
    nsb_iv vL, vH;
    nsb_iv *vnext;
} ctx_t;

/* The law's natural extension over a box of seen poses, the speed command rate-limited
 * when the analysis carries it (its range then hulled into *c->vnext). */
static void law_iv(const ctx_t *c, const nsb_iv seen[3], nsb_law_iv *e)
{
    rl_control_iv(&c->sp->gains, &c->sp->lim, c->t, seen, e);
    if (c->vset) {
        e->V = iv_clip2(e->V, c->vL, c->vH);
        *c->vnext = iv_hull(*c->vnext, e->V);
    }
}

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

static int fail(nsb_reach_result *res, int status, int reason, int step, const char *what)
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

static double mig(nsb_iv a)
{
    if (a.lo <= 0.0 && a.hi >= 0.0) {
        return 0.0;
    }
    return a.lo > 0.0 ? a.lo : -a.hi;
}

/* The inter-sample (a priori) box of the arc from box X with controls V, gamma:
 * theta(t) = theta + t om and x(t) = x + int (V cos theta + w1), for t in [0, h]. */
static void apriori_box(const ctx_t *c, const nsb_iv X[3], nsb_iv V, nsb_iv tg, nsb_iv A[3])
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

/* ---------------------------------------------------------------- enhanced mode */

/* The values and the first cols derivative columns of F[0..2] are finite. */
static int ad_finite(const nsb_ad F[3], int cols)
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
    int ok = ad_finite(s->F, NSB_AD_N) && ad_finite(p, 3);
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
static nsb_iv lagrange(const nsb_ad2 *F, const double rz[3])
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
static void zono_image(nsb_zono *z, const nsb_iv base[3], const nsb_iv *const lin[3],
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
static nsb_iv widen_slack(nsb_iv v)
{
    const double sl = SLACK * (1.0 + fabs(iv_mid(v)));
    return iv_add(v, iv(-sl, sl));
}

/* An image box met with the natural extension nat, which is widened by the SLACK of the
 * double controller's rounding as the image is (an empty meet keeps the image). */
static nsb_iv meet_natural(nsb_iv img, nsb_iv nat)
{
    const nsb_iv m = iv_meet(img, widen_slack(nat));
    return iv_is_empty(m) ? img : m;
}

/* The box of a step: the zonotope's hull met with the last box, unless that loses the
 * centre (the expansions need it inside). */
static void step_box(nsb_zono *z, const nsb_iv B[3], nsb_iv X[3])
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
static void heading_relax(const ctx_t *c, const nsb_iv X[3], nsb_relax *relax)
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
static void relax_clips(const ctx_t *c, const nsb_iv X[3], nsb_relax *relax, nsb_iv seen[3],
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
        law_iv(c, seen, &pre);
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
static void sigma_input(const ctx_t *c, const nsb_iv seen[3], nsb_relax *relax)
{
    const nsb_iv sv = rl_sin2_vt(c->t, seen);
    relax->sigma_on = 1;
    relax->sigma_mid = iv_mid(sv);
    relax->sigma_rad = iv_rad(sv);
}

/* The bounds of the fresh inputs by AD column (ad.h): w, the relaxation errors, n, sigma. */
static void input_bounds(const ctx_t *c, const nsb_relax *rx, double bnd[NSB_AD_N])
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
static void step_enhanced(const ctx_t *c, nsb_zono *z, nsb_iv B[3], nsb_iv A[3],
                          const nsb_relax *cell_heading, const nsb_law_iv *rule_law,
                          double *reg_err)
{
    const nsb_reach_spec *sp = c->sp;
    nsb_iv X[3];
    step_box(z, B, X);
    /* the regularisation terms relaxed over the seen headings of this step */
    nsb_relax relax;
    if (cell_heading) {
        relax = *cell_heading;
    } else {
        heading_relax(c, X, &relax);
    }
    nsb_relax *rx = &relax;
    /* the switch rule evaluated the law over B's seen poses; the step box X is B (the
     * zonotope's hull contains B, so their meet is B), and when it is not, compute */
    int same = rule_law != NULL;
    for (int i = 0; i < 3 && same; i++) {
        same = X[i].lo == B[i].lo && X[i].hi == B[i].hi;
    }
    nsb_iv seen[3];
    relax_clips(c, X, &relax, seen, same ? rule_law : NULL);
    nsb_step_ad s;
    nsb_step_ad2 q;
    nsb_ad p[3];
    for (int attempt = 0; attempt < 2; attempt++) {
        if (attempt == 1) {
            /* no finite Jacobian: the set is near the target, where a^2 / d^2 has no bounded
             * derivative; take sin^2 e_VT over the set as a bounded pseudo-input instead */
            sigma_input(c, seen, &relax);
        }
        /* natural extension over X, W, N and J_wn; J_x and H over X; F(c) and J(c) (a
         * cell: J_x over X and F(c)) */
        rl_step_ad(&sp->gains, &sp->lim, c->t, X, c->W, c->N, sp->dt, rx, 0, &s);
        if (cell_heading) {
            nsb_ad J[3];
            rl_state_ad(&sp->gains, &sp->lim, c->t, X, sp->dt, rx, 1, J);
            const nsb_iv cp[3] = {iv_pt(z->c[0]), iv_pt(z->c[1]), iv_pt(z->c[2])};
            rl_state_ad(&sp->gains, &sp->lim, c->t, cp, sp->dt, rx, 0, p);
            q.kink = 1;
            for (int i = 0; i < 3; i++) {
                q.F[i] = ad2_const(J[i].v);
                memcpy(q.F[i].d, J[i].d, sizeof q.F[i].d);
            }
        } else {
            rl_step_ad2(&sp->gains, &sp->lim, c->t, X, sp->dt, rx, &q);
            rl_point_jac(&sp->gains, &sp->lim, c->t, z->c, sp->dt, rx, p);
        }
        if (jac_finite(&s, &q, p)) {
            break;
        }
    }
    const int finite = jac_finite(&s, &q, p);
    if (!finite) {
        /* no finite Jacobian over X (the set covers the target, where a^2 / d^2 has no
         * bounded derivative): one step of the natural extension, restarting the zonotope */
        memcpy(B, (nsb_iv[3]){s.F[0].v, s.F[1].v, s.F[2].v}, 3 * sizeof(nsb_iv));
        zono_from_box(z, B);
        apriori_box(c, X, s.V, s.tg, A);
        if (reg_err) {
            *reg_err = 0.0;
        }
        return;
    }

    double rz[3];
    zono_radius(z, rz);
    nsb_iv base[3];
    const nsb_iv *lin[3];
    for (int i = 0; i < 3; i++) {
        base[i] = p[i].v;
        lin[i] = q.kink ? q.F[i].d : p[i].d;
        if (!q.kink) {
            base[i] = iv_add(base[i], lagrange(&q.F[i], rz));
        }
    }
    double bnd[NSB_AD_N]; /* the fresh inputs */
    input_bounds(c, rx, bnd);
    if (reg_err) { /* the heading the two regularisation relaxations' errors add */
        *reg_err = 0.0;
        for (int l = NSB_ADD_RELAX; l < NSB_ADD_RELAX + 2; l++) {
            *reg_err += iv_mag(s.F[2].d[l]) * bnd[l];
        }
    }
    zono_image(z, base, lin, s.F, bnd, sp->generators);

    nsb_iv Z[3];
    zono_hull(z, Z);
    for (int i = 0; i < 3; i++) {
        B[i] = meet_natural(Z[i], s.F[i].v);
    }
    apriori_box(c, X, s.V, s.tg, A);
}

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

static int step_paper(const ctx_t *c, nsb_iv B[3], nsb_iv A[3])
{
    const nsb_reach_spec *sp = c->sp;
    const nsb_limits *lim = &sp->lim;
    nsb_iv seen[3];
    for (int i = 0; i < 3; i++) {
        seen[i] = iv_add(B[i], c->N[i]);
    }
    nsb_law_iv law;
    law_iv(c, seen, &law); /* Eq. 13: controls from the box */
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

/* ---------------------------------------------------------------- switch rule */

/* The switch rule on a box of true states (evaluated on the poses the controller sees). */
static void rule(const ctx_t *c, const nsb_iv B[3], int *all, int *any, nsb_law_iv *e)
{
    nsb_iv seen[3];
    for (int i = 0; i < 3; i++) {
        seen[i] = iv_add(B[i], c->N[i]);
    }
    law_iv(c, seen, e);
    *all = e->xP.lo >= 0.0 || (e->d.hi <= c->t->E_d && iv_mag(e->e_th) <= c->t->E_angle);
    *any = e->xP.hi >= 0.0 || (e->d.lo <= c->t->E_d && mig(e->e_th) <= c->t->E_angle);
}

/* The law's preconditions on a box (as the double controller computes it): 0 if met, else
 * the NSB_RR_ reason. The target inside the set is no obstacle: the law needs e_VT only
 * through sin^2 e_VT = a^2 / d^2, which is enclosed in [0, 1] there. */
static int law_defined(const ctx_t *c, const nsb_law_iv *e)
{
    if (!(iv_cos(e->e_th).lo > 1e-9)) {
        return NSB_RR_HEADING;
    }
    if (c->sp->gains.literal && iv_contains(iv_sin(e->e_th), 0.0)) {
        return NSB_RR_LITERAL;
    }
    return 0;
}

static void add_exit(nsb_reach_result *res, int *have, const nsb_iv B[3])
{
    for (int i = 0; i < 3; i++) {
        res->exit_box[i] = *have ? iv_hull(res->exit_box[i], B[i]) : B[i];
    }
    *have = 1;
}

/* The footprint hull of box A into the hull accumulator; 0 when A is not finite or its
 * heading range too wide (nothing added). */
static int add_footprint(const nsb_reach_spec *sp, const nsb_iv A[3], nsb_hull_acc *acc)
{
    nsb_pt pts[12];
    const int np = geo_footprint_hull(&sp->fp, A[0], A[1], A[2], pts);
    geo_acc_add_convex(acc, pts, np);
    return np > 0;
}

/* The going-on cells of a guard step in the enhanced mode, all at once: with G the hull of
 * the cells (convex, it holds each cell and its centre), for x in cell X_i (centre c_i)
 *   F(x, w, n) in F(c_i) + J_x(G) (x - c_i) + J_wn(G, W, N) (w, n)
 * (the mean-value theorem over G for the state part, over W x N for the noise, as
 * step_enhanced does per cell with the cell for G). The Jacobians, the clip relaxations and
 * the speed/turn ranges of the a priori boxes come from one evaluation over G; each cell
 * costs only F(c_i) (two_bends: 3 in 4 step evaluations were cells, each with its own
 * Jacobians). X[i] becomes the image box of cell i, A[i] its a priori box. Returns 0 when
 * the Jacobians over G are not finite (the caller then takes the cells one by one). */
static int guard_cells(const ctx_t *c, const nsb_iv G[3], const nsb_relax *heading,
                       nsb_iv (*X)[3], nsb_iv (*A)[3], const nsb_iv (*VT)[2], int n)
{
    const nsb_reach_spec *sp = c->sp;
    nsb_relax relax = *heading;
    nsb_iv seen[3];
    relax_clips(c, G, &relax, seen, NULL);
    nsb_step_ad s;
    nsb_ad J[3];
    int finite = 0;
    for (int attempt = 0; attempt < 2 && !finite; attempt++) {
        if (attempt == 1) { /* as in step_enhanced: sin^2 e_VT as a pseudo-input */
            sigma_input(c, seen, &relax);
        }
        rl_step_ad(&sp->gains, &sp->lim, c->t, G, c->W, c->N, sp->dt, &relax, 0, &s);
        rl_state_ad(&sp->gains, &sp->lim, c->t, G, sp->dt, &relax, 1, J);
        finite = ad_finite(s.F, NSB_AD_N) && ad_finite(J, 3);
    }
    if (!finite) {
        return 0;
    }
    double bnd[NSB_AD_N];
    input_bounds(c, &relax, bnd);
    nsb_iv noise[3]; /* J_wn (w, n) */
    for (int i = 0; i < 3; i++) {
        noise[i] = iv_pt(0.0);
        for (int l = 0; l < NSB_AD_N; l++) {
            if (bnd[l] != 0.0) {
                noise[i] = iv_add(noise[i], iv_mul(s.F[i].d[l], iv(-bnd[l], bnd[l])));
            }
        }
    }
    for (int k = 0; k < n; k++) {
        const nsb_iv cp[3] = {iv_pt(iv_mid(X[k][0])), iv_pt(iv_mid(X[k][1])),
                              iv_pt(iv_mid(X[k][2]))};
        nsb_ad p[3];
        rl_state_ad(&sp->gains, &sp->lim, c->t, cp, sp->dt, &relax, 0, p);
        nsb_iv img[3];
        for (int i = 0; i < 3; i++) {
            nsb_iv v = iv_add(p[i].v, noise[i]);
            for (int j = 0; j < 3; j++) {
                v = iv_add(v, iv_mul(J[i].d[j], iv_sub(X[k][j], cp[j])));
            }
            img[i] = widen_slack(v);
        }
        /* met with the cell's natural extension (its controls are the switch rule's): the
         * Jacobians over G are wider than a cell's, and without it 4 of the 11 two_bends
         * segments that verify with per-cell Jacobians still do */
        nsb_iv nat[3] = {X[k][0], X[k][1], X[k][2]};
        rl_arc_iv(&sp->lim, nat, VT[k][0], VT[k][1], c->W, sp->dt);
        for (int i = 0; i < 3; i++) {
            img[i] = meet_natural(img[i], nat[i]);
        }
        apriori_box(c, X[k], VT[k][0], VT[k][1], A[k]);
        memcpy(X[k], img, sizeof img);
    }
    return 1;
}

/* The guard step's cells: GUARD_XY x GUARD_XY in (x, y), times up to GUARD_TH slices of
 * the heading range no wider than half the waypoint's E_angle. A cell switches by the error
 * circle only when its whole heading range is within E_angle of the target's, so with the
 * set's full heading range in every cell (4 x 4 x 1, the earlier cut) the cells near the
 * target that are well aligned could not leave, and the set went on for ~10-15 steps
 * after every Monte Carlo run had switched, its heading enclosure growing (two_bends'
 * first segment: 0.33 -> 1.1 rad while all 3000 runs switched by step 57; t_f 72, now 63).
 * Measured (3 x 3 x up to 4 against 4 x 4 x 1): 200 of 200 random co-simulation segments
 * verify instead of 145 for 3 % more time, 263 of 300 stress segments (sweep.py) instead of
 * 136 (paper mode 169 instead of 61), two_bends' hulls 11 % smaller in area. */
#define GUARD_XY 3
#define GUARD_TH 4

/* The bounds of slice a of n of [lo, hi] (the last one ends at hi exactly). */
static nsb_iv slice(double lo, double hi, int a, int n)
{
    return iv(lo + (hi - lo) * a / n, a == n - 1 ? hi : lo + (hi - lo) * (a + 1) / n);
}

/* One step of a set that straddles the switch guard (SPEC section 6): cut it into cells
 * (GUARD_XY, GUARD_TH); cells that switch as a whole leave (they are in the exit set), the
 * others are propagated (enhanced mode: together, guard_cells) and B becomes the hull of
 * their images. Returns 1 when every cell switched, 0 when some go on, -reason when a
 * going-on cell cannot be propagated (the law undefined on it). */
static int guard_step(const ctx_t *c, nsb_iv B[3], nsb_hull_acc *acc, nsb_iv Aout[3])
{
    enum { NCELL = GUARD_XY * GUARD_XY * GUARD_TH };
    nsb_iv X[NCELL][3], A[NCELL][3], VT[NCELL][2], hull[3];
    const double half_window = 0.5 * c->t->E_angle, w = iv_width(B[2]);
    int nth = GUARD_TH; /* slices of heading: ceil(w / half_window) in [1, GUARD_TH] */
    while (nth > 1 && half_window > 0.0 && w <= (nth - 1) * half_window) {
        nth--;
    }
    int n = 0;
    for (int a = 0; a < GUARD_XY; a++) {
        for (int b = 0; b < GUARD_XY; b++) {
            for (int h = 0; h < nth; h++) {
                const nsb_iv cell[3] = {slice(B[0].lo, B[0].hi, a, GUARD_XY),
                                        slice(B[1].lo, B[1].hi, b, GUARD_XY),
                                        slice(B[2].lo, B[2].hi, h, nth)};
                int all, any;
                nsb_law_iv e;
                rule(c, cell, &all, &any, &e);
                if (all) {
                    continue;
                }
                const int bad = law_defined(c, &e);
                if (bad) {
                    return -bad;
                }
                for (int i = 0; i < 3; i++) {
                    hull[i] = n ? iv_hull(hull[i], cell[i]) : cell[i];
                }
                VT[n][0] = e.V;
                VT[n][1] = e.tg;
                memcpy(X[n++], cell, sizeof cell);
            }
        }
    }
    if (n == 0) {
        return 1;
    }
    if (c->sp->mode == NSB_REACH_ENHANCED) {
        /* every cell has B's headings: one relaxation of the heading terms for all */
        nsb_relax heading;
        heading_relax(c, B, &heading);
        if (!guard_cells(c, hull, &heading, X, A, (const nsb_iv(*)[2])VT, n)) {
            for (int k = 0; k < n; k++) {
                nsb_zono z;
                zono_from_box(&z, X[k]);
                step_enhanced(c, &z, X[k], A[k], &heading, NULL, NULL);
            }
        }
    } else {
        for (int k = 0; k < n; k++) {
            if (!step_paper(c, X[k], A[k])) {
                return -NSB_RR_PICARD;
            }
        }
    }
    nsb_iv nb[3], na[3];
    for (int k = 0; k < n; k++) {
        if (!add_footprint(c->sp, A[k], acc)) {
            return -NSB_RR_NONFINITE;
        }
        for (int i = 0; i < 3; i++) {
            nb[i] = k ? iv_hull(nb[i], X[k][i]) : X[k][i];
            na[i] = k ? iv_hull(na[i], A[k][i]) : A[k][i];
        }
    }
    memcpy(B, nb, sizeof nb);
    memcpy(Aout, na, sizeof na);
    return 0;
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
static void begin(const nsb_reach_spec *sp, const nsb_waypoint *t, const nsb_iv x0[3],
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
    add_footprint(sp, B, acc);
}

/* Every step of a driver starts here: the step's box stored and checked (finite, heading
 * width at most pi/2). Returns 0, or the failure status (what is appended to the reason
 * names the phase, "" for the nominal law). */
static int open_step(nsb_reach_result *res, double *boxes, int k, const nsb_iv B[3],
                     const char *phase)
{
    char why[160];
    store(boxes, k, B);
    memcpy(res->last_box, B, sizeof(nsb_iv) * 3);
    res->steps = k;
    if (!box_finite(B)) {
        snprintf(why, sizeof why, "a bound is not finite%s", phase);
        return fail(res, NSB_RS_UNVERIFIED, NSB_RR_NONFINITE, k, why);
    }
    if (B[2].hi - B[2].lo > HALF_PI) {
        snprintf(why, sizeof why, "heading width %.4g rad exceeds pi/2%s", B[2].hi - B[2].lo,
                 phase);
        return fail(res, NSB_RS_UNVERIFIED, NSB_RR_HEADING, k, why);
    }
    return 0;
}

/* ... and ends here: the inter-sample box stored and its footprint added to the hull.
 * Returns 0, or the failure status. */
static int close_step(const nsb_reach_spec *sp, nsb_reach_result *res, double *apriori, int k,
                      const nsb_iv A[3], nsb_hull_acc *acc, const char *phase)
{
    store(apriori, k, A);
    if (!add_footprint(sp, A, acc)) {
        char why[160];
        snprintf(why, sizeof why, "inter-sample box not finite or too wide%s", phase);
        return fail(res, NSB_RS_UNVERIFIED, NSB_RR_NONFINITE, k + 1, why);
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
    return fail(res, NSB_RS_UNVERIFIED, NSB_RR_STOPPED, steps, why[0] ? why : "stopped");
}

/* ---------------------------------------------------------------- pieces */

/* The enhanced mode's set as the union of up to sp->pieces zonotopes, each with its box.
 * Near the target the law's regularised 1/sin e_theta, s / (s^2 + eps^2), is steep where
 * |e_theta| < eps (slope up to 1/eps^2): where a set's heading range is wider than eps and
 * meets that band, the affine relaxation of the term errs by a good part of its range
 * (two_bends, segment 5: heading 0.07 -> 0.6 rad over 25 steps against a true 0.06 ->
 * 0.035, UNVERIFIED at step 79). Bisecting such a set along its generator with the largest
 * heading part narrows each half's heading range and so its relaxation's error; a piece
 * that stops meeting the band is left alone (the same segment: VERIFIED at step 78 with up
 * to 8 pieces, from 7 on, before the guard step sliced headings; since then it verifies in
 * one piece too, and 8 pieces narrow its heading at step 50 from 0.37 to 0.25 rad). The
 * pieces are stepped one by one; the step box is the hull of theirs, and a guard step
 * (some state may switch) boxes them into one again. */
typedef struct {
    int n;
    nsb_zono z[NSB_MAX_PIECES];
    nsb_iv B[NSB_MAX_PIECES][3];
    double grow[NSB_MAX_PIECES]; /* the relaxations' heading error of the last step over the
                                    piece's heading width */
} pieces_t;

/* A piece is bisected once the regularisation relaxations widen its heading by more than
 * this share per step (two_bends, segment 5: from step ~24, 0.4 % by step 30; the Section
 * 3.2 segment from step ~417, where its 150 steps in up to 8 pieces cost twice the time
 * of the analysis in one and gain little: 1.54 / 1.77 / 3.57 instead of 1.59 / 1.91 / 4.03
 * times the inner bound at step 500; at 0.002 segment 5 no longer verified with the earlier
 * guard cut). */
#define SPLIT_GROWTH 0.0005

/* The set as one piece: the zonotope of box B. */
static void pieces_one(pieces_t *P, const nsb_iv B[3])
{
    P->n = 1;
    P->grow[0] = 0.0;
    zono_from_box(&P->z[0], B);
    memcpy(P->B[0], B, sizeof P->B[0]);
}

/* Piece q is due for a bisection: its heading range is wider than eps, its e_theta range
 * meets the band |e_theta| < eps, and the relaxations widened it by more than SPLIT_GROWTH
 * in its last step. */
static int split_due(const ctx_t *c, const pieces_t *P, int q)
{
    if (c->sp->gains.literal) {
        return 0; /* no regularisation band (the literal law stops at e_theta = 0) */
    }
    const double eps = c->sp->gains.eps;
    const nsb_iv *B = P->B[q];
    const nsb_iv eth = iv_wrap(iv_sub(iv_pt(c->t->th), iv_add(B[2], c->N[2])));
    return iv_width(B[2]) > eps && eth.hi > -eps && eth.lo < eps && P->grow[q] > SPLIT_GROWTH;
}

/* z = z1 u z2 exactly, j the generator with the largest heading part (its factor over
 * [-1, 0] and over [0, 1]): the halves c -+ g_j / 2 with g_j / 2, the centres' rounding in
 * axis generators. Returns 0 (z untouched) when there is no such generator or g_j / 2 is
 * not exact. */
static int bisect(nsb_zono *z, nsb_zono *z2, int max_gen)
{
    int j = 0;
    for (int k = 1; k < z->m; k++) {
        if (fabs(z->g[k][2]) > fabs(z->g[j][2])) {
            j = k;
        }
    }
    if (z->m == 0 || z->g[j][2] == 0.0) {
        return 0;
    }
    double h[3];
    for (int i = 0; i < 3; i++) {
        h[i] = 0.5 * z->g[j][i];
        if (h[i] + h[i] != z->g[j][i]) {
            return 0;
        }
    }
    *z2 = *z;
    nsb_zono *half[2] = {z, z2};
    for (int s = 0; s < 2; s++) {
        nsb_zono *w = half[s];
        double r[3];
        for (int i = 0; i < 3; i++) {
            const nsb_iv ci = iv_add(iv_pt(w->c[i]), iv_pt(s ? -h[i] : h[i]));
            w->c[i] = iv_mid(ci);
            r[i] = iv_rad(ci);
            w->g[j][i] = h[i];
        }
        zono_push(w, r[0], 0.0, 0.0);
        zono_push(w, 0.0, r[1], 0.0);
        zono_push(w, 0.0, 0.0, r[2]);
        zono_reduce(w, max_gen);
    }
    return 1;
}

/* Bisect every piece that is due while there is room; a half's box is its hull met with
 * the piece's box. */
static void pieces_split(const ctx_t *c, pieces_t *P)
{
    const int n0 = P->n;
    for (int q = 0; q < n0 && P->n < c->sp->pieces; q++) {
        if (!split_due(c, P, q) ||
            !bisect(&P->z[q], &P->z[P->n], c->sp->generators)) {
            continue;
        }
        P->grow[P->n] = P->grow[q];
        const int idx[2] = {q, P->n};
        nsb_iv parent[3];
        memcpy(parent, P->B[q], sizeof parent);
        for (int s = 0; s < 2; s++) {
            nsb_iv H[3];
            zono_hull(&P->z[idx[s]], H);
            for (int i = 0; i < 3; i++) {
                const nsb_iv m = iv_meet(H[i], parent[i]);
                P->B[idx[s]][i] = iv_is_empty(m) ? parent[i] : m;
            }
        }
        P->n++;
    }
}

/* One step of every piece; B and A become the hulls of their boxes and a priori boxes.
 * rule_law: the switch rule's law over B, used when the set is one piece (B is its box). */
static void pieces_step(const ctx_t *c, pieces_t *P, nsb_iv B[3], nsb_iv A[3],
                        const nsb_law_iv *rule_law)
{
    pieces_split(c, P);
    for (int q = 0; q < P->n; q++) {
        nsb_iv Aq[3];
        double err;
        step_enhanced(c, &P->z[q], P->B[q], Aq, NULL, P->n == 1 ? rule_law : NULL, &err);
        const double w = iv_width(P->B[q][2]);
        P->grow[q] = w > 0.0 ? err / w : 0.0;
        for (int i = 0; i < 3; i++) {
            B[i] = q ? iv_hull(B[i], P->B[q][i]) : P->B[q][i];
            A[i] = q ? iv_hull(A[i], Aq[i]) : Aq[i];
        }
    }
}

static int analyse(const nsb_reach_spec *sp, const nsb_waypoint *t, const nsb_iv x0[3],
                   nsb_hull_acc *acc, nsb_reach_result *res, double *boxes, double *apriori,
                   const nsb_reach_stop *stop)
{
    ctx_t c;
    nsb_iv B[3], A[3];
    begin(sp, t, x0, acc, &c, B, NULL);
    pieces_t P; /* the enhanced mode's set (the paper mode carries boxes alone) */
    pieces_one(&P, B);
    int have_exit = 0;
    char why[160];
    nsb_iv vprev = sp->v0, vnext; /* the speed command of the previous sample, of this one */
    for (int k = 0;; k++) {
        if (c.vset) {
            speed_limits(&c, vprev);
            vnext = iv(INFINITY, -INFINITY);
            c.vnext = &vnext;
        }
        const int bad = open_step(res, boxes, k, B, "");
        if (bad) {
            return bad;
        }
        /* the switch rule on the poses the controller sees */
        int all, any;
        nsb_law_iv e;
        rule(&c, B, &all, &any, &e);
        if (all) {
            add_exit(res, &have_exit, B);
            res->t_f = k;
            return NSB_RS_VERIFIED;
        }
        if (k >= sp->horizon) {
            snprintf(why, sizeof why, "no switch of the whole set within the horizon of %d steps",
                     sp->horizon);
            return fail(res, NSB_RS_UNVERIFIED, NSB_RR_HORIZON, k, why);
        }
        const int undefined = law_defined(&c, &e);
        if (undefined == NSB_RR_HEADING) {
            return fail(res, NSB_RS_UNVERIFIED, NSB_RR_HEADING, k,
                        "|e_theta| may reach pi/2 (outside Eq. 4)");
        }
        if (undefined == NSB_RR_LITERAL) {
            return fail(res, NSB_RS_UNVERIFIED, NSB_RR_LITERAL, k,
                        "literal 1/sin(e_theta) is unbounded where e_theta may be 0");
        }
        if (any) {
            /* part of the set switches: it leaves, the rest goes on */
            add_exit(res, &have_exit, B);
            const int g = guard_step(&c, B, acc, A);
            if (g == 1) {
                res->t_f = k;
                return NSB_RS_VERIFIED;
            }
            if (g < 0) {
                return fail(res, NSB_RS_UNVERIFIED, -g, k,
                            "a part of the set that goes on past the switch guard could not be "
                            "propagated");
            }
            pieces_one(&P, B);
            store(apriori, k, A);
        } else {
            if (sp->mode == NSB_REACH_ENHANCED) {
                pieces_step(&c, &P, B, A, &e);
                res->pieces = P.n > res->pieces ? P.n : res->pieces;
            } else if (!step_paper(&c, B, A)) {
                return fail(res, NSB_RS_UNVERIFIED, NSB_RR_PICARD, k,
                            "no a priori enclosure (Picard iteration did not converge)");
            }
            const int lost = close_step(sp, res, apriori, k, A, acc, "");
            if (lost) {
                return lost;
            }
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
static int start(const nsb_reach_spec *sp, const nsb_waypoint *t, const nsb_iv x0[3],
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
static double cpu_now(void)
{
#ifdef CLOCK_THREAD_CPUTIME_ID
    struct timespec ts;
    if (clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts) == 0) {
        return 1e6 * (double)ts.tv_sec + 1e-3 * (double)ts.tv_nsec;
    }
#endif
    return 1e6 * (double)clock() / CLOCKS_PER_SEC;
}

static int finish(int st, nsb_hull_acc *acc, nsb_reach_result *res, double c0)
{
    res->status = st;
    if (st == NSB_RS_VERIFIED) {
        res->reason = NSB_RR_OK;
    }
    res->hull_n = geo_acc_hull(acc, res->hull, NSB_MAX_HULL);
    if (res->hull_n < 0) {
        res->hull_n = 0;
        if (st == NSB_RS_VERIFIED) {
            fail(res, NSB_RS_UNVERIFIED, NSB_RR_NONFINITE, res->steps, "hull reduction failed");
        }
    }
    res->cpu_us = cpu_now() - c0;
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
    const double c0 = cpu_now();
    if (!start(sp, t, x0, acc, res)) {
        return res->status;
    }
    geo_acc_reset(acc);
    const int st = analyse(sp, t, x0, acc, res, boxes, apriori, stop);
    if (st == NSB_RS_VERIFIED) {
        snprintf(res->message, sizeof res->message, "VERIFIED: t_f at step %d", res->t_f);
    }
    return finish(st, acc, res, c0);
}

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
    step_box(z, B, X);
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
        base[i] = q.kink ? P[i].v : iv_add(P[i].v, lagrange(&q.F[i], rz));
        lin[i] = (q.kink ? F[i].d : P[i].d) + NSB_AVD_X;
    }
    zono_image(z, base, lin, F, bnd, sp->generators);
    nsb_iv Z[3];
    zono_hull(z, Z);
    for (int i = 0; i < 3; i++) {
        const nsb_iv m = iv_meet(Z[i], F[i].v);
        B[i] = iv_is_empty(m) ? Z[i] : m;
    }
    apriori_box(c, X, iv_pt(o->V), tg, A);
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

int nsb_reach_avoid(const nsb_reach_spec *sp, const nsb_waypoint *t, const nsb_orbit *o,
                    int fixed, const nsb_iv x0[3], nsb_hull_acc *acc, nsb_reach_result *res,
                    double *boxes, double *apriori, double *work)
{
    const double c0 = cpu_now();
    if (!start(sp, t, x0, acc, res)) {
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
    nsb_iv B[3], A[3];
    nsb_zono z;
    begin(sp, t, x0, acc, &c, B, &z);
    /* the orbit's speed is no function of the state: the command reaches it from v0 within
     * the limits as the controller's own doubles do (nsb_speed_follow), one known speed a
     * step (the paper's instantaneous model: the orbit's speed at once) */
    c.vset = 0;
    const int rated = isfinite(sp->a_max) || isfinite(sp->b_max);
    double vprev = sp->v0.hi; /* the command of the sample before (a point in the FMU) */
    if (rated && sp->v0.lo != sp->v0.hi) {
        res->status = NSB_RS_ERROR;
        res->reason = NSB_RR_BAD_INPUT;
        snprintf(res->message, sizeof res->message,
                 "ERROR: avoidance expects the previous speed command v0 as a point, got "
                 "[%g, %g]", sp->v0.lo, sp->v0.hi);
        return finish(res->status, acc, res, c0);
    }
    /* the states that may leave avoidance, in chunks of at most CHUNK consecutive steps
     * (one box over all of them would be too wide for the nominal part) */
    enum { CHUNK = 8, MAX_CHUNKS = 64 };
    struct { nsb_iv E[3]; int k1, k2; double v1, v2; } ch[MAX_CHUNKS];
    int nch = 0, have_exit = 0, k = 0;
    for (;; k++) {
        const int first_leave = nch > 0 ? ch[0].k1 : -1;
        const int bad = open_step(res, boxes, k, B, " (avoidance)");
        if (bad) {
            return finish(cut_rows(res, first_leave, bad), acc, res, c0);
        }
        int all, any;
        nsb_law_iv e;
        rule(&c, B, &all, &any, &e);
        if (any) {
            add_exit(res, &have_exit, B); /* these leave the segment (at the target) */
        }
        if (all) {
            res->t_f = k;
            break;
        }
        if (fixed > 0 && k >= fixed) {
            break; /* the avoidance law alone, over fixed steps */
        }
        const int left = fixed > 0 ? 0 : avoid_left(&c, o, B);
        if (left) {
            const int open = nch > 0 && ch[nch - 1].k2 == k - 1 &&
                             (k - ch[nch - 1].k1 < CHUNK || nch == MAX_CHUNKS);
            if (!open && nch == MAX_CHUNKS) {
                return finish(cut_rows(res, first_leave,
                                       fail(res, NSB_RS_UNVERIFIED, NSB_RR_HORIZON, k,
                                            "leaves avoidance over too many steps")),
                              acc, res, c0);
            }
            if (!open) {
                memcpy(ch[nch].E, B, sizeof B);
                ch[nch].k1 = k;
                ch[nch].v1 = ch[nch].v2 = vprev;
                nch++;
            }
            for (int i = 0; i < 3; i++) {
                ch[nch - 1].E[i] = iv_hull(ch[nch - 1].E[i], B[i]);
            }
            ch[nch - 1].k2 = k;
            ch[nch - 1].v1 = vprev < ch[nch - 1].v1 ? vprev : ch[nch - 1].v1;
            ch[nch - 1].v2 = vprev > ch[nch - 1].v2 ? vprev : ch[nch - 1].v2;
        }
        if (left == 2) {
            break;
        }
        if (k >= sp->horizon) {
            snprintf(why, sizeof why, "still avoiding at the horizon of %d steps", sp->horizon);
            return finish(cut_rows(res, first_leave,
                                   fail(res, NSB_RS_UNVERIFIED, NSB_RR_HORIZON, k, why)),
                          acc, res, c0);
        }
        nsb_orbit ok = *o; /* this step's speed */
        if (rated) {
            ok.V = nsb_speed_follow(vprev, o->V, sp->a_max, sp->b_max, sp->lim.V_max, sp->dt);
            vprev = ok.V;
        }
        if (!(ok.V > 0.0)) {
            return finish(cut_rows(res, first_leave,
                                   fail(res, NSB_RS_UNVERIFIED, NSB_RR_BAD_INPUT, k,
                                        "the orbit's speed command is 0 (avoidance)")),
                          acc, res, c0);
        }
        if (!step_avoid(&c, &ok, &z, B, A)) {
            return finish(cut_rows(res, first_leave,
                                   fail(res, NSB_RS_UNVERIFIED, NSB_RR_HEADING, k,
                                        "the heading error may reach pi/2 (avoidance)")),
                          acc, res, c0);
        }
        const int lost = close_step(sp, res, apriori, k, A, acc, " (avoidance)");
        if (lost) {
            return finish(cut_rows(res, first_leave, lost), acc, res, c0);
        }
    }
    /* the nominal law from every state that left avoidance, chunk by chunk, each entering
     * at any step of its window */
    int nb = k + 1, na = k, t_f = res->t_f;
    double *wb = work, *wa = work ? work + 6 * (sp->horizon + 1) : NULL;
    for (int j = 0; j < nch; j++) {
        nsb_reach_spec s2 = *sp;
        /* the nominal law takes over from the orbit's speed command of the step before */
        s2.v0 = rated ? iv(ch[j].v1, ch[j].v2) : iv_pt(o->V);
        s2.horizon = sp->horizon - ch[j].k2;
        nsb_reach_result r2;
        memset(&r2, 0, sizeof r2);
        r2.t_f = -1;
        int st = NSB_RS_UNVERIFIED;
        if (s2.horizon >= 1) {
            st = analyse(&s2, t, ch[j].E, acc, &r2, boxes ? wb : NULL, apriori ? wa : NULL,
                         NULL);
        } else {
            fail(&r2, NSB_RS_UNVERIFIED, NSB_RR_HORIZON, 0, "no horizon left after avoidance");
        }
        res->pieces = r2.pieces > res->pieces ? r2.pieces : res->pieces;
        merge_rows(boxes, nb, wb, r2.steps + 1, ch[j].k1, ch[j].k2);
        merge_rows(apriori, na, wa, r2.steps, ch[j].k1, ch[j].k2);
        nb = ch[j].k2 + r2.steps + 1 > nb ? ch[j].k2 + r2.steps + 1 : nb;
        na = ch[j].k2 + r2.steps > na ? ch[j].k2 + r2.steps : na;
        res->steps = na;
        memcpy(res->last_box, r2.last_box, sizeof r2.last_box);
        if (st != NSB_RS_VERIFIED) {
            /* the rows hold every state only up to where this chunk's analysis stopped
             * for the states that entered it first, and up to the step at which the next
             * chunk's states leave avoidance (from there they follow the nominal law,
             * which no chunk has analysed) */
            cut_rows(res, ch[j].k1 + r2.steps, 0);
            if (j + 1 < nch) {
                cut_rows(res, ch[j + 1].k1, 0);
            }
            res->status = r2.status;
            res->reason = r2.reason;
            res->fail_step = ch[j].k2 + r2.fail_step;
            snprintf(res->message, sizeof res->message,
                     "UNVERIFIED after avoidance (left at steps %d..%d): %.120s", ch[j].k1,
                     ch[j].k2, r2.message);
            return finish(st, acc, res, c0);
        }
        add_exit(res, &have_exit, r2.exit_box);
        t_f = ch[j].k2 + r2.t_f > t_f ? ch[j].k2 + r2.t_f : t_f;
    }
    res->t_f = t_f;
    if (fixed > 0 && res->t_f < 0) {
        snprintf(res->message, sizeof res->message, "VERIFIED: avoiding over %d steps", k);
    } else if (nch == 0) {
        snprintf(res->message, sizeof res->message,
                 "VERIFIED: t_f at step %d, still avoiding", res->t_f);
    } else {
        snprintf(res->message, sizeof res->message,
                 "VERIFIED: avoidance left at steps %d..%d, t_f at step %d", ch[0].k1,
                 ch[nch - 1].k2, res->t_f);
    }
    return finish(NSB_RS_VERIFIED, acc, res, c0);
}
