#include "risk.h"

#include <math.h>
#include <string.h>

/* Clearance of convex polygon P (np vertices) to rectangle r: the gap, or minus the
 * penetration depth where they meet (closest points in a, b). */
static double rect_clearance(const nsb_pt *P, int np, const nsb_pt r[4], nsb_pt *a, nsb_pt *b)
{
    const double d = geo_convex_dist(P, np, r, 4, a, b);
    if (d != 0.0) {
        return d;
    }
    const double pen = geo_convex_depth(P, np, r, 4);
    return -(pen > 0.0 ? pen : 0.0);
}

static int obstacle_valid(const nsb_obstacle *o)
{
    return isfinite(o->x) && isfinite(o->y) && isfinite(o->th) && o->length > 0.0 &&
           o->width > 0.0;
}

/* The largest signed distance of the hull's vertices beyond the border (its index in
 * *deepest); the border is line offset inward by LD, into border. */
static double vertex_depth(const nsb_pt *hull, int n, const nsb_pt *line, int nl, double LD,
                           double sign, nsb_pt *border, int *deepest)
{
    geo_polyline_offset(line, nl, -sign * LD, border);
    double depth = -INFINITY;
    *deepest = 0;
    for (int i = 0; i < n; i++) {
        const double s = sign * geo_polyline_side(border, nl, hull[i]);
        if (s > depth) {
            depth = s, *deepest = i;
        }
    }
    return depth;
}

/* One side: the border is the boundary offset inward (towards the road) by LD; forbidden
 * is beyond it. sign = +1 for the left boundary (forbidden on its left), -1 for the right. */
static void side(const nsb_pt *hull, int n, const nsb_pt *line, int nl, double LD, double sign,
                 nsb_pt *border, double *clear, nsb_pt *pa, nsb_pt *pb, int *hit)
{
    int deepest;
    const double depth = vertex_depth(hull, n, line, nl, LD, sign, border, &deepest);
    /* the hull's bounding box: what is outside it is outside the hull */
    double bx0 = hull[0].x, bx1 = hull[0].x, by0 = hull[0].y, by1 = hull[0].y;
    for (int i = 1; i < n; i++) {
        bx0 = fmin(bx0, hull[i].x), bx1 = fmax(bx1, hull[i].x);
        by0 = fmin(by0, hull[i].y), by1 = fmax(by1, hull[i].y);
    }
    /* a border vertex inside the hull also means entry (the border bulges into it) */
    int inside = 0;
    for (int k = 0; k < nl && n >= 3 && !inside; k++) {
        const nsb_pt q = border[k];
        if (q.x >= bx0 && q.x <= bx1 && q.y >= by0 && q.y <= by1) {
            inside = geo_convex_intersect(hull, n, &q, 1);
        }
    }
    *hit = depth >= 0.0 || inside;
    if (*hit) {
        *clear = -(depth > 0.0 ? depth : 0.0);
        *pa = hull[deepest];
        *pb = hull[deepest];
        return;
    }
    /* the clearance: the closest pair of hull edge and border segment (a pair at distance
     * 0 is a crossing). A border segment whose bounding box is no closer to the hull's than
     * the best pair so far is skipped (the box gap is a lower bound of every pair's
     * distance; the factor covers the rounding of both): most of a 70 m window is far. */
    double best = INFINITY;
    for (int k = 0; k + 1 < nl; k++) {
        const nsb_pt c = border[k], d = border[k + 1];
        const double gx = fmax(fmax(fmin(c.x, d.x) - bx1, bx0 - fmax(c.x, d.x)), 0.0);
        const double gy = fmax(fmax(fmin(c.y, d.y) - by1, by0 - fmax(c.y, d.y)), 0.0);
        if (hypot(gx, gy) * (1.0 - 1e-9) >= best) {
            continue;
        }
        for (int i = 0; i < n; i++) {
            nsb_pt a, b;
            const double dd = geo_seg_dist(hull[i], hull[(i + 1) % n], c, d, &a, &b);
            if (dd < best) {
                best = dd, *pa = a, *pb = b;
            }
        }
    }
    if (best == 0.0) { /* a crossing */
        *hit = 1;
        *clear = -0.0;
        *pa = hull[deepest];
        *pb = hull[deepest];
        return;
    }
    *clear = best;
}

int nsb_risk_moving(const nsb_motion *mv, const nsb_obstacle *o, double LD, int *first,
                    int *last, double *clear, nsb_pt *pa, nsb_pt *pb)
{
    int count = 0;
    *first = *last = -1;
    *clear = INFINITY;
    for (int k = 0; k < mv->steps; k++) {
        const double *A = mv->apriori + 6 * k;
        nsb_pt pts[12];
        const int np = geo_footprint_hull(&mv->fp, iv(A[0], A[1]), iv(A[2], A[3]),
                                          iv(A[4], A[5]), pts);
        if (np == 0) {
            continue;
        }
        /* the obstacle's occupancy over [t0, t1] with |acceleration| <= a_max */
        nsb_pt r[NSB_OCC_PIECES][4], a = {0.0, 0.0}, b = {0.0, 0.0};
        const int nr = nsb_occupancy_pieces(o, k * mv->dt, (k + 1) * mv->dt, mv->a_max, LD, r);
        double d = INFINITY;
        for (int p = 0; p < nr; p++) {
            nsb_pt pa, pb;
            const double dp = rect_clearance(pts, np, r[p], &pa, &pb);
            if (dp < d) {
                d = dp, a = pa, b = pb;
            }
        }
        if (d <= 0.0) {
            count++;
            *first = *first < 0 ? k : *first;
            *last = k;
        }
        if (d < *clear) {
            *clear = d, *pa = a, *pb = b;
        }
    }
    return count;
}

int nsb_risk_check(const nsb_pt *hull, int n, const nsb_pt *left, int nl, const nsb_pt *right,
                   int nr, const nsb_obstacle *obs, int no, double LD, const nsb_motion *mv,
                   nsb_risk *out)
{
    memset(out, 0, sizeof *out);
    out->obstacle = -1;
    out->first_step = out->last_step = -1;
    for (int k = 0; k < 3; k++) {
        out->clear[k] = NAN;
    }
    if (!hull || n < 1 || n > 4096 || !(LD >= 0.0) || !isfinite(LD) || nl > NSB_MAX_BND ||
        nr > NSB_MAX_BND || no > NSB_MAX_OBS || no < 0 || (no > 0 && !obs) ||
        (nl > 0 && !left) || (nr > 0 && !right)) {
        return -1;
    }
    nsb_pt border[NSB_MAX_BND];
    if (nl >= 2) {
        side(hull, n, left, nl, LD, 1.0, border, &out->clear[0], &out->a[0], &out->b[0],
             &out->hit[0]);
        out->beyond |= geo_polyline_past_ends(border, nl, hull, n);
    }
    if (nr >= 2) {
        side(hull, n, right, nr, LD, -1.0, border, &out->clear[1], &out->a[1], &out->b[1],
             &out->hit[1]);
        out->beyond |= geo_polyline_past_ends(border, nr, hull, n) << 1;
    }
    double best = INFINITY;
    for (int j = 0; j < no; j++) {
        const nsb_obstacle *o = &obs[j];
        if (!obstacle_valid(o)) {
            continue;
        }
        nsb_pt r[4], a, b;
        double d;
        int f = -1, l = -1;
        if (mv && mv->apriori && NSB_MOVING(o)) {
            nsb_risk_moving(mv, o, mv->LD >= 0.0 ? mv->LD : LD, &f, &l, &d, &a, &b);
        } else {
            geo_rect(o->x, o->y, o->th, o->length, o->width, LD, r);
            d = rect_clearance(hull, n, r, &a, &b);
        }
        if (d < best) {
            best = d, out->a[2] = a, out->b[2] = b, out->obstacle = j;
            out->first_step = f, out->last_step = l;
        }
    }
    if (no > 0 && isfinite(best)) {
        out->clear[2] = best;
        out->hit[2] = best <= 0.0;
    }
    double worst = INFINITY;
    for (int k = 0; k < 3; k++) {
        if (out->hit[k] && out->clear[k] < worst) {
            worst = out->clear[k];
            out->kind = k + 1;
        }
    }
    out->risk = out->kind != NSB_RISK_NONE;
    out->depth = out->risk ? -worst : 0.0;
    return 0;
}

double nsb_risk_entry_depth(const nsb_pt *hull, int n, const nsb_pt *left, int nl,
                            const nsb_pt *right, int nr, const nsb_obstacle *obs, int no,
                            double LD)
{
    if (!hull || n < 1 || nl > NSB_MAX_BND || nr > NSB_MAX_BND || no > NSB_MAX_OBS) {
        return 0.0;
    }
    nsb_pt border[NSB_MAX_BND];
    double depth = 0.0;
    int deepest;
    if (nl >= 2) {
        const double d = vertex_depth(hull, n, left, nl, LD, 1.0, border, &deepest);
        depth = d > depth ? d : depth;
    }
    if (nr >= 2) {
        const double d = vertex_depth(hull, n, right, nr, LD, -1.0, border, &deepest);
        depth = d > depth ? d : depth;
    }
    for (int j = 0; j < no; j++) {
        const nsb_obstacle *o = &obs[j];
        if (!obstacle_valid(o) || NSB_MOVING(o)) {
            continue;
        }
        nsb_pt r[4], a, b;
        geo_rect(o->x, o->y, o->th, o->length, o->width, LD, r);
        const double pen = -rect_clearance(hull, n, r, &a, &b);
        depth = pen > depth ? pen : depth;
    }
    return depth;
}
