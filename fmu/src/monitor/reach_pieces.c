/* The enhanced mode's set as up to NSB_MAX_PIECES zonotopes: when to split and how. */
#include "reach_int.h"

#include <stdio.h>
#include <string.h>
/* A piece is bisected once the regularisation relaxations widen its heading by more than
 * this share per step (two_bends, segment 5: from step ~24, 0.4 % by step 30; the Section
 * 3.2 segment from step ~417, where its 150 steps in up to 8 pieces cost twice the time
 * of the analysis in one and gain little: 1.54 / 1.77 / 3.57 instead of 1.59 / 1.91 / 4.03
 * times the inner bound at step 500; at 0.002 segment 5 no longer verified with the earlier
 * guard cut). */
#define SPLIT_GROWTH 0.0005

/* The set as one piece: the zonotope of box B. */
void rch_pieces_one(pieces_t *P, const nsb_iv B[3])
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
void rch_pieces_step(const ctx_t *c, pieces_t *P, nsb_iv B[3], nsb_iv A[3],
                        const nsb_law_iv *rule_law)
{
    pieces_split(c, P);
    for (int q = 0; q < P->n; q++) {
        nsb_iv Aq[3];
        double err;
        rch_step_enhanced(c, &P->z[q], P->B[q], Aq, NULL, P->n == 1 ? rule_law : NULL, &err);
        const double w = iv_width(P->B[q][2]);
        P->grow[q] = w > 0.0 ? err / w : 0.0;
        for (int i = 0; i < 3; i++) {
            B[i] = q ? iv_hull(B[i], P->B[q][i]) : P->B[q][i];
            A[i] = q ? iv_hull(A[i], Aq[i]) : Aq[i];
        }
    }
}
