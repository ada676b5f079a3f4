/* Geometry of hulls (geometry.h): convex hulls and their reduction, vehicle footprints over
 * interval poses, and the hull accumulator. Distances and polylines are in polyline.c. */
#include "geometry.h"
#include "sizes.h"

#include <string.h>

#define FP_MARGIN 1e-6 /* m: covers the floating-point error of footprint and hull */

/* a before b: by x, then y */
static int pt_less(nsb_pt a, nsb_pt b)
{
    return a.x < b.x || (a.x == b.x && a.y < b.y);
}

static void sort_insertion(nsb_pt *p, int n)
{
    for (int i = 1; i < n; i++) {
        const nsb_pt v = p[i];
        int j = i - 1;
        while (j >= 0 && pt_less(v, p[j])) {
            p[j + 1] = p[j];
            j--;
        }
        p[j + 1] = v;
    }
}

/* Quicksort (median of three, the smaller side first so the stack stays O(log n)), with
 * the comparison inline: ~2x qsort's speed on the hull buffer. */
static void sort_pts(nsb_pt *p, int n)
{
    while (n > 16) {
        const int m = n / 2;
        nsb_pt a = p[0], b = p[m], c = p[n - 1];
        nsb_pt pivot = pt_less(a, b) ? (pt_less(b, c) ? b : (pt_less(a, c) ? c : a))
                                     : (pt_less(a, c) ? a : (pt_less(b, c) ? c : b));
        int i = 0, j = n - 1;
        for (;;) {
            while (pt_less(p[i], pivot)) {
                i++;
            }
            while (pt_less(pivot, p[j])) {
                j--;
            }
            if (i >= j) {
                break;
            }
            const nsb_pt t = p[i];
            p[i] = p[j];
            p[j] = t;
            i++, j--;
        }
        /* p[0..j] <= pivot <= p[j+1..n) */
        const int left = j + 1;
        if (left < n - left) {
            sort_pts(p, left);
            p += left, n -= left;
        } else {
            sort_pts(p + left, n - left);
            n = left;
        }
    }
    sort_insertion(p, n);
}

int geo_convex_hull(nsb_pt *pts, int n, nsb_pt *h)
{
    if (n <= 1) {
        return n;
    }
    sort_pts(pts, n);
    int m = 0;
    for (int i = 1; i < n; i++) { /* drop duplicates */
        if (pts[i].x != pts[m].x || pts[i].y != pts[m].y) {
            pts[++m] = pts[i];
        }
    }
    n = m + 1;
    if (n <= 2) {
        return n;
    }
    int k = 0;
    for (int i = 0; i < n; i++) {
        while (k >= 2 && geo_cross(h[k - 2], h[k - 1], pts[i]) <= 0.0) {
            k--;
        }
        h[k++] = pts[i];
    }
    for (int i = n - 2, t = k + 1; i >= 0; i--) {
        while (k >= t && geo_cross(h[k - 2], h[k - 1], pts[i]) <= 0.0) {
            k--;
        }
        h[k++] = pts[i];
    }
    k--; /* the last point repeats the first */
    if (k < 2) {
        k = 2; /* all collinear: the two extremes */
        h[1] = pts[n - 1];
    }
    memcpy(pts, h, sizeof *h * (size_t)k);
    return k;
}

/* Intersection of lines (p1, p2) and (p3, p4); 0 when parallel. */
static int line_meet(nsb_pt p1, nsb_pt p2, nsb_pt p3, nsb_pt p4, nsb_pt *q)
{
    const double dx1 = p2.x - p1.x, dy1 = p2.y - p1.y;
    const double dx2 = p4.x - p3.x, dy2 = p4.y - p3.y;
    const double den = dx1 * dy2 - dy1 * dx2;
    if (den == 0.0) {
        return 0;
    }
    const double t = ((p3.x - p1.x) * dy2 - (p3.y - p1.y) * dx2) / den;
    q->x = p1.x + t * dx1;
    q->y = p1.y + t * dy1;
    return 1;
}

int geo_hull_reduce(nsb_pt *poly, int n, int max_n)
{
    while (n > max_n && n > 3) {
        int best = -1;
        double best_area = INFINITY;
        nsb_pt best_q = {0.0, 0.0};
        for (int i = 0; i < n; i++) {
            /* edge (i, i+1): extend edges (i-1, i) and (i+1, i+2) to meet at q */
            const nsb_pt a = poly[(i + n - 1) % n], b = poly[i], c = poly[(i + 1) % n],
                         d = poly[(i + 2) % n];
            nsb_pt q;
            if (!line_meet(a, b, d, c, &q)) {
                continue;
            }
            /* q must lie beyond b on ray a->b and beyond c on ray d->c (convergent) */
            if ((q.x - b.x) * (b.x - a.x) + (q.y - b.y) * (b.y - a.y) < 0.0 ||
                (q.x - c.x) * (c.x - d.x) + (q.y - c.y) * (c.y - d.y) < 0.0) {
                continue;
            }
            const double area = 0.5 * fabs(geo_cross(b, q, c));
            if (area < best_area) {
                best_area = area;
                best = i;
                best_q = q;
            }
        }
        if (best < 0) {
            break; /* cannot happen for a convex polygon with n > 4; stay sound */
        }
        poly[best] = best_q;
        const int drop = (best + 1) % n;
        memmove(&poly[drop], &poly[drop + 1], sizeof *poly * (size_t)(n - drop - 1));
        n--;
    }
    return n;
}

/* What geo_footprint_points' 32 points are made of: the box x * y grown by the bulge and
 * the margin (bx, by) and the 8 corner offsets at the two heading bounds (off[4 a + k]);
 * point (a, k, i, j) is (bx[i] + off.x, by[j] + off.y). 0 when the box is not finite or th
 * too wide. */
static int footprint_parts(const nsb_footprint *fp, nsb_iv x, nsb_iv y, nsb_iv th,
                           double bx[2], double by[2], nsb_pt off[8])
{
    if (!iv_is_finite(x) || !iv_is_finite(y) || !iv_is_finite(th) || th.hi - th.lo >= 3.0) {
        return 0;
    }
    const double u[4] = {-fp->rear, fp->length - fp->rear, fp->length - fp->rear, -fp->rear};
    const double v[4] = {-0.5 * fp->width, -0.5 * fp->width, 0.5 * fp->width, 0.5 * fp->width};
    double r = 0.0;
    for (int k = 0; k < 4; k++) {
        const double rk = hypot(u[k], v[k]);
        r = rk > r ? rk : r;
    }
    const double dth = th.hi - th.lo;
    const double bulge = r * (1.0 - cos(0.5 * dth)) * (1.0 + 1e-9);
    const double e = bulge + FP_MARGIN;
    bx[0] = x.lo - e, bx[1] = x.hi + e;
    by[0] = y.lo - e, by[1] = y.hi + e;
    const double ang[2] = {th.lo, th.hi};
    for (int a = 0; a < 2; a++) {
        const double c = cos(ang[a]), s = sin(ang[a]);
        for (int k = 0; k < 4; k++) {
            off[4 * a + k].x = c * u[k] - s * v[k];
            off[4 * a + k].y = s * u[k] + c * v[k];
        }
    }
    return 1;
}

int geo_footprint_points(const nsb_footprint *fp, nsb_iv x, nsb_iv y, nsb_iv th, nsb_pt *out)
{
    double bx[2], by[2];
    nsb_pt off[8];
    if (!footprint_parts(fp, x, y, th, bx, by, off)) {
        return 0;
    }
    int n = 0;
    for (int m = 0; m < 8; m++) {
        for (int i = 0; i < 2; i++) {
            for (int j = 0; j < 2; j++) {
                out[n].x = bx[i] + off[m].x;
                out[n].y = by[j] + off[m].y;
                n++;
            }
        }
    }
    return n;
}

int geo_footprint_hull(const nsb_footprint *fp, nsb_iv x, nsb_iv y, nsb_iv th, nsb_pt *out)
{
    double bx[2], by[2];
    nsb_pt off[8], tmp[16];
    if (!footprint_parts(fp, x, y, th, bx, by, off)) {
        return 0;
    }
    const int nh = geo_convex_hull(off, 8, tmp); /* counter-clockwise in off[0..nh) */
    if (nh < 3) { /* a degenerate footprint: the hull of the points */
        nsb_pt pts[32], t2[64];
        const int np = geo_footprint_points(fp, x, y, th, pts);
        const int k = geo_convex_hull(pts, np, t2);
        memcpy(out, pts, sizeof *pts * (size_t)k);
        return k;
    }
    /* the Minkowski sum box + hull(offsets) = hull of the points: merge the two polygons'
     * edges by angle from their bottom-most (then leftmost) vertices */
    int i0 = 0;
    for (int i = 1; i < nh; i++) {
        if (off[i].y < off[i0].y || (off[i].y == off[i0].y && off[i].x < off[i0].x)) {
            i0 = i;
        }
    }
    const double qx[5] = {bx[0], bx[1], bx[1], bx[0], bx[0]};
    const double qy[5] = {by[0], by[0], by[1], by[1], by[0]};
    int n = 0;
    for (int i = 0, j = 0; i < nh || j < 4;) {
        const nsb_pt p = off[(i0 + i) % nh], pn = off[(i0 + i + 1) % nh];
        out[n].x = qx[j] + p.x;
        out[n].y = qy[j] + p.y;
        n++;
        if (j >= 4) {
            i++;
            continue;
        }
        if (i >= nh) {
            j++;
            continue;
        }
        const double cr = (pn.x - p.x) * (qy[j + 1] - qy[j]) - (pn.y - p.y) * (qx[j + 1] - qx[j]);
        if (cr > 0.0) {
            i++;
        } else if (cr < 0.0) {
            j++;
        } else {
            i++, j++;
        }
    }
    return n;
}

void geo_acc_reset(nsb_hull_acc *acc)
{
    acc->n = 0;
}

void geo_acc_add_convex(nsb_hull_acc *acc, const nsb_pt *p, int k)
{
    if (acc->n + k > NSB_HULL_BUF) {
        geo_acc_compact(acc);
    }
    if (acc->n + k > NSB_HULL_BUF) {
        /* a hull of more than NSB_HULL_BUF - k vertices (never met: hulls here have tens):
         * replace it by an enclosing one of half the size, so nothing is dropped */
        acc->n = geo_hull_reduce(acc->pts, acc->n, NSB_HULL_BUF / 2);
    }
    if (acc->n + k > NSB_HULL_BUF) { /* the reduction could not: the points' bounding box */
        double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
        for (int i = 0; i < acc->n; i++) {
            x0 = fmin(x0, acc->pts[i].x), x1 = fmax(x1, acc->pts[i].x);
            y0 = fmin(y0, acc->pts[i].y), y1 = fmax(y1, acc->pts[i].y);
        }
        const nsb_pt box[4] = {{x0, y0}, {x1, y0}, {x1, y1}, {x0, y1}};
        memcpy(acc->pts, box, sizeof box);
        acc->n = 4;
    }
    if (k > NSB_HULL_BUF - acc->n) {
        return; /* only for k > NSB_HULL_BUF - 4, which no caller passes (k <= 64) */
    }
    memcpy(&acc->pts[acc->n], p, sizeof *p * (size_t)k);
    acc->n += k;
}

/* Drop the points that lie well inside the octagon of the extreme points (least and most
 * x, y, x + y and x - y; Akl and Toussaint): no such point is a hull vertex, so the hull
 * is the same, from fewer points to sort. "Well": farther inside every edge than a
 * 1e-9 share of the points' extent, plus a floor over the rounding of the test, so that
 * rounding never drops a vertex (the octagon's own vertices are on its edges and stay).
 * A buffer of footprints along a path loses most of its points here. Returns the count. */
static int octagon_filter(nsb_pt *p, int n)
{
    if (n < 64) {
        return n;
    }
    /* support points in the directions k * 45 deg, counter-clockwise */
    int ext[8] = {0, 0, 0, 0, 0, 0, 0, 0};
    double best[8];
    for (int i = 0; i < n; i++) {
        const double x = p[i].x, y = p[i].y;
        const double key[8] = {x, x + y, y, y - x, -x, -x - y, -y, x - y};
        for (int k = 0; k < 8; k++) {
            if (i == 0 || key[k] > best[k]) {
                best[k] = key[k];
                ext[k] = i;
            }
        }
    }
    nsb_pt v[8];
    int m = 0;
    for (int k = 0; k < 8; k++) {
        const nsb_pt q = p[ext[k]];
        if (m == 0 || q.x != v[m - 1].x || q.y != v[m - 1].y) {
            v[m++] = q;
        }
    }
    if (m > 1 && v[m - 1].x == v[0].x && v[m - 1].y == v[0].y) {
        m--;
    }
    if (m < 3) {
        return n;
    }
    const double extent = (best[0] + best[4]) + (best[2] + best[6]); /* x and y ranges */
    const double share = 1e-9 * extent, floor = 1e-12 * extent * extent + 1e-300;
    double ex[8], ey[8], lim[8];
    for (int k = 0; k < m; k++) {
        const nsb_pt a = v[k], b = v[(k + 1) % m];
        ex[k] = b.x - a.x;
        ey[k] = b.y - a.y;
        lim[k] = (fabs(ex[k]) + fabs(ey[k])) * share + floor;
    }
    int kept = 0;
    for (int i = 0; i < n; i++) {
        int inside = 1;
        for (int k = 0; k < m && inside; k++) {
            inside = ex[k] * (p[i].y - v[k].y) - ey[k] * (p[i].x - v[k].x) > lim[k];
        }
        if (!inside) {
            p[kept++] = p[i];
        }
    }
    return kept;
}

void geo_acc_compact(nsb_hull_acc *acc)
{
    acc->n = geo_convex_hull(acc->pts, octagon_filter(acc->pts, acc->n), acc->tmp);
}

int geo_acc_hull(nsb_hull_acc *acc, nsb_pt *out, int max_n)
{
    geo_acc_compact(acc);
    int n = acc->n;
    if (n > max_n) {
        n = geo_hull_reduce(acc->pts, n, max_n);
        if (n > max_n) {
            return -1;
        }
    }
    memcpy(out, acc->pts, sizeof *out * (size_t)n);
    return n;
}
