/* The guard step: the set straddling the switch rule cut into cells, the switched ones
 * leaving, the rest going on. */
#include "reach_int.h"

#include <stdio.h>
#include <string.h>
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
    rch_relax_clips(c, G, &relax, seen, NULL);
    nsb_step_ad s;
    nsb_ad J[3];
    int finite = 0;
    for (int attempt = 0; attempt < 2 && !finite; attempt++) {
        if (attempt == 1) { /* as in step_enhanced: sin^2 e_VT as a pseudo-input */
            rch_sigma_input(c, seen, &relax);
        }
        rl_step_ad(&sp->gains, &sp->lim, c->t, G, c->W, c->N, sp->dt, &relax, 0, &s);
        rl_state_ad(&sp->gains, &sp->lim, c->t, G, sp->dt, &relax, 1, J);
        finite = rch_ad_finite(s.F, NSB_AD_N) && rch_ad_finite(J, 3);
    }
    if (!finite) {
        return 0;
    }
    double bnd[NSB_AD_N];
    rch_input_bounds(c, &relax, bnd);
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
            img[i] = rch_widen_slack(v);
        }
        /* met with the cell's natural extension (its controls are the switch rule's): the
         * Jacobians over G are wider than a cell's, and without it 4 of the 11 two_bends
         * segments that verify with per-cell Jacobians still do */
        nsb_iv nat[3] = {X[k][0], X[k][1], X[k][2]};
        rl_arc_iv(&sp->lim, nat, VT[k][0], VT[k][1], c->W, sp->dt);
        for (int i = 0; i < 3; i++) {
            img[i] = rch_meet_natural(img[i], nat[i]);
        }
        rch_apriori_box(c, X[k], VT[k][0], VT[k][1], A[k]);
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
int rch_guard_step(const ctx_t *c, nsb_iv B[3], nsb_hull_acc *acc, nsb_iv Aout[3])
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
                rch_rule(c, cell, &all, &any, &e);
                if (all) {
                    continue;
                }
                const int bad = rch_law_defined(c, &e);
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
        rch_heading_relax(c, B, &heading);
        if (!guard_cells(c, hull, &heading, X, A, (const nsb_iv(*)[2])VT, n)) {
            for (int k = 0; k < n; k++) {
                nsb_zono z;
                zono_from_box(&z, X[k]);
                rch_step_enhanced(c, &z, X[k], A[k], &heading, NULL, NULL);
            }
        }
    } else {
        for (int k = 0; k < n; k++) {
            if (!rch_step_paper(c, X[k], A[k])) {
                return -NSB_RR_PICARD;
            }
        }
    }
    nsb_iv nb[3], na[3];
    for (int k = 0; k < n; k++) {
        if (!rch_add_footprint(c->sp, A[k], acc)) {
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
