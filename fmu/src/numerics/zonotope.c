#include "zonotope.h"

#include <string.h>

void zono_from_box(nsb_zono *z, const nsb_iv box[3])
{
    z->m = 0;
    for (int i = 0; i < 3; i++) {
        z->c[i] = iv_mid(box[i]);
    }
    for (int i = 0; i < 3; i++) {
        double g[3] = {0.0, 0.0, 0.0};
        g[i] = iv_rad(box[i]);
        zono_push(z, g[0], g[1], g[2]);
    }
}

void zono_radius(const nsb_zono *z, double rz[3])
{
    _Static_assert(NSB_ZONO_CAP < 100, "iv_sum_up bounds sums of at most 100 terms");
    double r[3] = {0.0, 0.0, 0.0};
    for (int j = 0; j < z->m; j++) {
        for (int i = 0; i < 3; i++) {
            r[i] += fabs(z->g[j][i]);
        }
    }
    for (int i = 0; i < 3; i++) {
        rz[i] = iv_sum_up(r[i]);
    }
}

void zono_hull(const nsb_zono *z, nsb_iv out[3])
{
    double r[3];
    zono_radius(z, r);
    for (int i = 0; i < 3; i++) {
        out[i] = iv_add(iv_pt(z->c[i]), iv(-r[i], r[i]));
    }
}

int zono_push(nsb_zono *z, double a, double b, double c)
{
    if (a == 0.0 && b == 0.0 && c == 0.0) {
        return 1;
    }
    if (z->m >= NSB_ZONO_CAP) {
        return 0;
    }
    z->g[z->m][0] = a;
    z->g[z->m][1] = b;
    z->g[z->m][2] = c;
    z->m++;
    return 1;
}

static double score(const double g[3])
{
    const double a = fabs(g[0]), b = fabs(g[1]), c = fabs(g[2]);
    const double mx = a > b ? (a > c ? a : c) : (b > c ? b : c);
    return a + b + c - mx;
}

#define MERGE_WINDOW 2 /* merge candidates: the next live generators in direction order */

static double l1(const double g[3])
{
    return fabs(g[0]) + fabs(g[1]) + fabs(g[2]);
}

/* The box a merge of g and s h leaves: |g - s h| per axis, rounded up, plus the rounding of
 * the merged generator g + s h (at most 2^-52 of it per axis). */
static void merge_rest(const double g[3], const double h[3], double s, double rest[3])
{
    for (int i = 0; i < 3; i++) {
        const double d = fabs(g[i] - s * h[i]), m = fabs(g[i] + s * h[i]);
        rest[i] = iv_add_up(iv_add_up(d, d * 0x1p-52), m * 0x1p-51);
    }
}

static double align(const double g[3], const double h[3])
{
    return g[0] * h[0] + g[1] * h[1] + g[2] * h[2] >= 0.0 ? 1.0 : -1.0;
}

/* The cheapest move of the generator at position p of the direction order: boxing it
 * (Girard's cost), or merging the next MERGE_WINDOW live ones into it; costs in units of the
 * axes' hull half-widths (wt). */
static void best_move(const nsb_zono *z, const int *order, const int *alive, int n, int p,
                      const double wt[3], double *cost, int *with)
{
    const double *g = z->g[order[p]];
    const double gw[3] = {g[0] * wt[0], g[1] * wt[1], g[2] * wt[2]};
    *cost = score(gw);
    *with = -1;
    for (int b = p + 1, seen = 0; b < n && seen < MERGE_WINDOW; b++) {
        if (!alive[order[b]]) {
            continue;
        }
        seen++;
        /* the cost only ranks the moves: |g - s h| in round-to-nearest (merge_rest, with
         * its rounding, is what a merge that is made adds to the box) */
        const double *h = z->g[order[b]];
        const double s = align(g, h);
        const double cm = fabs(g[0] - s * h[0]) * wt[0] + fabs(g[1] - s * h[1]) * wt[1] +
                          fabs(g[2] - s * h[2]) * wt[2];
        if (cm < *cost) {
            *cost = cm, *with = b;
        }
    }
}

/* Costs are compared in units of each axis' hull half-width (metres and radians do not
 * compare, and a cost is what it adds relative to the set's extent): wt = 1 / half-width. */
static void axis_weights(const nsb_zono *z, double wt[3])
{
    wt[0] = wt[1] = wt[2] = 0.0;
    for (int j = 0; j < z->m; j++) {
        for (int i = 0; i < 3; i++) {
            wt[i] += fabs(z->g[j][i]);
        }
    }
    for (int i = 0; i < 3; i++) {
        wt[i] = wt[i] > 0.0 ? 1.0 / wt[i] : 0.0;
    }
}

/* The generators in the order of their direction in the (x, y) plane modulo pi (a
 * generator and its negative are the same), by a pseudo-angle that increases with it:
 * y / (x + |y|) of the representative with x > 0 (or x = 0, y >= 0), in (-1, 1]; 0 for no
 * (x, y) part. Every generator starts alive. */
static void direction_order(const nsb_zono *z, int order[], int alive[])
{
    const int n = z->m;
    double key[NSB_ZONO_CAP];
    for (int j = 0; j < n; j++) {
        const double *g = z->g[j];
        const int flip = g[0] < 0.0 || (g[0] == 0.0 && g[1] < 0.0);
        const double x = flip ? -g[0] : g[0], y = flip ? -g[1] : g[1];
        const double den = x + fabs(y);
        key[j] = den > 0.0 ? y / den : 0.0;
        order[j] = j;
        alive[j] = 1;
    }
    for (int a = 1; a < n; a++) { /* insertion sort by key (n <= NSB_ZONO_CAP) */
        const int v = order[a];
        int b = a - 1;
        while (b >= 0 && key[order[b]] > key[v]) {
            order[b + 1] = order[b];
            b--;
        }
        order[b + 1] = v;
    }
}

/* The cheapest move of every live position: at most one call per step of the removal
 * loop re-ranks a position; this is that loop's state. */
typedef struct {
    int order[NSB_ZONO_CAP], alive[NSB_ZONO_CAP];
    double cost[NSB_ZONO_CAP];
    int with[NSB_ZONO_CAP]; /* -1: box; else the position to merge into this one */
    double wt[3];
    int n;
} moves_t;

/* Make the cheapest move (box the generator at position bi, or merge position with[bi]
 * into it), its loss into box; the moves of the positions it touches re-ranked (its own
 * and the MERGE_WINDOW live ones before each changed one). */
static void make_move(nsb_zono *z, moves_t *mv, int bi, double box[3])
{
    const int bj = mv->with[bi];
    double *g = z->g[mv->order[bi]];
    if (bj < 0) {
        for (int i = 0; i < 3; i++) {
            box[i] = iv_add_up(box[i], fabs(g[i]));
        }
        mv->alive[mv->order[bi]] = 0;
    } else {
        const double *h = z->g[mv->order[bj]];
        const double sg = align(g, h);
        double rest[3];
        merge_rest(g, h, sg, rest);
        for (int i = 0; i < 3; i++) {
            box[i] = iv_add_up(box[i], rest[i]);
            g[i] = g[i] + sg * h[i];
        }
        mv->alive[mv->order[bj]] = 0;
        best_move(z, mv->order, mv->alive, mv->n, bi, mv->wt, &mv->cost[bi], &mv->with[bi]);
    }
    const int changed[2] = {bi, bj};
    for (int c = 0; c < 2; c++) {
        for (int p = changed[c] - 1, seen = 0; changed[c] >= 0 && p >= 0 && seen < MERGE_WINDOW;
             p--) {
            if (mv->alive[mv->order[p]]) {
                best_move(z, mv->order, mv->alive, mv->n, p, mv->wt, &mv->cost[p],
                          &mv->with[p]);
                seen++;
            }
        }
    }
}

void zono_reduce(nsb_zono *z, int max_gen)
{
    if (z->m <= max_gen) {
        return;
    }
    /* Remove m - (max_gen - 3) generators (the box takes 3 slots), cheapest first, by two
     * moves: box a generator (Girard: costs |g|_1 - |g|_inf, nothing for an axis-aligned
     * one), or merge two nearly parallel generators g, h into g + s h (s = +-1):
     *   g a + h b = (g + s h) (a + s b)/2 + (g - s h) (a - s b)/2,  both factors in [-1, 1],
     * so the set is inside (g + s h) e1 + box(|g - s h|), which costs |g - s h|_1. Generators
     * made by the same noise at neighbouring samples have gone through nearly the same maps
     * and are nearly parallel: merging them loses far less than boxing them (on the
     * Section 3.2 segment the y width at step 250 over the inner bound: 1.35 with boxing
     * alone). Candidates for a merge are neighbours in the order of their direction in the
     * (x, y) plane. */
    const int n = z->m;
    moves_t mv;
    mv.n = n;
    axis_weights(z, mv.wt);
    direction_order(z, mv.order, mv.alive);
    for (int p = 0; p < n; p++) {
        best_move(z, mv.order, mv.alive, n, p, mv.wt, &mv.cost[p], &mv.with[p]);
    }
    double box[3] = {0.0, 0.0, 0.0};
    for (int left = n - (max_gen - 3); left > 0; left--) {
        double best = INFINITY;
        int bi = -1;
        for (int p = 0; p < n; p++) {
            if (mv.alive[mv.order[p]] && mv.cost[p] < best) {
                best = mv.cost[p], bi = p;
            }
        }
        make_move(z, &mv, bi, box);
    }
    int m = 0;
    for (int j = 0; j < n; j++) {
        if (mv.alive[j] && l1(z->g[j]) > 0.0) {
            memmove(z->g[m], z->g[j], sizeof z->g[j]);
            m++;
        }
    }
    z->m = m;
    zono_push(z, box[0], 0.0, 0.0);
    zono_push(z, 0.0, box[1], 0.0);
    zono_push(z, 0.0, 0.0, box[2]);
}
