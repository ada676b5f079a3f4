#include "geometry.h"

#include <stdlib.h>
#include <string.h>

#define FP_MARGIN 1e-6 /* m: covers the floating-point error of footprint and hull */

static double cross(nsb_pt o, nsb_pt a, nsb_pt b)
{
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

static int cmp_pt(const void *pa, const void *pb)
{
    const nsb_pt *a = pa, *b = pb;
    if (a->x != b->x) {
        return a->x < b->x ? -1 : 1;
    }
    return a->y < b->y ? -1 : (a->y > b->y);
}

int geo_convex_hull(nsb_pt *pts, int n, nsb_pt *h)
{
    if (n <= 1) {
        return n;
    }
    if (n <= 64) { /* insertion sort: small batches come every step */
        for (int i = 1; i < n; i++) {
            const nsb_pt v = pts[i];
            int j = i - 1;
            while (j >= 0 && cmp_pt(&pts[j], &v) > 0) {
                pts[j + 1] = pts[j];
                j--;
            }
            pts[j + 1] = v;
        }
    } else {
        qsort(pts, (size_t)n, sizeof *pts, cmp_pt);
    }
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
        while (k >= 2 && cross(h[k - 2], h[k - 1], pts[i]) <= 0.0) {
            k--;
        }
        h[k++] = pts[i];
    }
    for (int i = n - 2, t = k + 1; i >= 0; i--) {
        while (k >= t && cross(h[k - 2], h[k - 1], pts[i]) <= 0.0) {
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
            const double area = 0.5 * fabs(cross(b, q, c));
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

int geo_footprint_points(const nsb_footprint *fp, nsb_iv x, nsb_iv y, nsb_iv th, nsb_pt *out)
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
    const double bx[2] = {x.lo - e, x.hi + e}, by[2] = {y.lo - e, y.hi + e};
    const double ang[2] = {th.lo, th.hi};
    int n = 0;
    for (int a = 0; a < 2; a++) {
        const double c = cos(ang[a]), s = sin(ang[a]);
        for (int k = 0; k < 4; k++) {
            const double px = c * u[k] - s * v[k], py = s * u[k] + c * v[k];
            for (int i = 0; i < 2; i++) {
                for (int j = 0; j < 2; j++) {
                    out[n].x = bx[i] + px;
                    out[n].y = by[j] + py;
                    n++;
                }
            }
        }
    }
    return n;
}

void geo_acc_reset(nsb_hull_acc *acc)
{
    acc->n = 0;
}

void geo_acc_add(nsb_hull_acc *acc, const nsb_pt *p, int k)
{
    nsb_pt small[64], tmp[128];
    if (k > 4 && k <= 64) { /* keep only the hull of the batch (most points are inside) */
        memcpy(small, p, sizeof *p * (size_t)k);
        k = geo_convex_hull(small, k, tmp);
        p = small;
    }
    if (acc->n + k > NSB_HULL_BUF) {
        acc->n = geo_convex_hull(acc->pts, acc->n, acc->tmp);
    }
    if (acc->n + k > NSB_HULL_BUF) {
        return; /* unreachable: a hull of buffered points is far smaller */
    }
    memcpy(&acc->pts[acc->n], p, sizeof *p * (size_t)k);
    acc->n += k;
}

int geo_acc_hull(nsb_hull_acc *acc, nsb_pt *out, int max_n)
{
    acc->n = geo_convex_hull(acc->pts, acc->n, acc->tmp);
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
