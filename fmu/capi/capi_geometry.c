/* The C API's geometry: convex hulls, distances and intersections of convex polygons and
 * segments, polylines located, windowed, sided and offset. */
#include "capi_int.h"

API int nsb_geo_hull(const double *pts, int n, double *out)
{
    if (!pts || !out || n < 0) {
        return NSB_E_NULL;
    }
    nsb_pt *p = malloc(sizeof *p * (size_t)(n + 1)), *tmp = malloc(sizeof *tmp * (size_t)(2 * n + 2));
    if (!p || !tmp) {
        free(p), free(tmp);
        return NSB_E_NULL;
    }
    memcpy(p, pts, sizeof *p * (size_t)n);
    const int k = geo_convex_hull(p, n, tmp);
    memcpy(out, p, sizeof *p * (size_t)k);
    free(p), free(tmp);
    return k;
}

API int nsb_geo_hull_enclosing(const double *pts, int n, int max_n, double *out)
{
    if (!pts || !out || n < 0) {
        return NSB_E_NULL;
    }
    if (max_n < 3) {
        return NSB_E_RANGE;
    }
    nsb_pt *p = malloc(sizeof *p * (size_t)(n + 1)), *tmp = malloc(sizeof *tmp * (size_t)(2 * n + 2));
    if (!p || !tmp) {
        free(p), free(tmp);
        return NSB_E_NULL;
    }
    memcpy(p, pts, sizeof *p * (size_t)n);
    int k = geo_convex_hull(p, n, tmp);
    if (k > max_n) {
        k = geo_hull_reduce(p, k, max_n);
    }
    memcpy(out, p, sizeof *p * (size_t)k);
    free(p), free(tmp);
    return k;
}

API int nsb_geo_acc_hull(const double *pts, int n, int chunk, double *out)
{
    if (!pts || !out) {
        return NSB_E_NULL;
    }
    if (n < 0 || chunk < 1 || chunk > 64) {
        return NSB_E_RANGE;
    }
    nsb_hull_acc *acc = malloc(sizeof *acc);
    nsb_pt *h = malloc(sizeof *h * (size_t)(n + 1));
    if (!acc || !h) {
        free(acc), free(h);
        return NSB_E_NULL;
    }
    geo_acc_reset(acc);
    for (int i = 0; i < n; i += chunk) {
        nsb_pt q[64];
        const int k = n - i < chunk ? n - i : chunk;
        memcpy(q, &pts[2 * i], sizeof *q * (size_t)k);
        geo_acc_add_convex(acc, q, k);
    }
    const int k = geo_acc_hull(acc, h, n > 0 ? n : 1);
    if (k > 0) {
        memcpy(out, h, sizeof *h * (size_t)k);
    }
    free(acc), free(h);
    return k;
}

API double nsb_geo_seg_dist(const double s1[4], const double s2[4], double closest[4])
{
    const nsb_pt a = {s1[0], s1[1]}, b = {s1[2], s1[3]}, c = {s2[0], s2[1]}, d = {s2[2], s2[3]};
    nsb_pt p, q;
    const double r = geo_seg_dist(a, b, c, d, &p, &q);
    if (closest) {
        closest[0] = p.x, closest[1] = p.y, closest[2] = q.x, closest[3] = q.y;
    }
    return r;
}

API int nsb_geo_convex_intersect(const double *P, int n, const double *Q, int m)
{
    return geo_convex_intersect((const nsb_pt *)P, n, (const nsb_pt *)Q, m);
}

API double nsb_geo_convex_dist(const double *P, int n, const double *Q, int m, double closest[4])
{
    nsb_pt p, q;
    const double r = geo_convex_dist((const nsb_pt *)P, n, (const nsb_pt *)Q, m, &p, &q);
    if (closest) {
        closest[0] = p.x, closest[1] = p.y, closest[2] = q.x, closest[3] = q.y;
    }
    return r;
}

API int nsb_polyline_locate(const double *line, const double *s, int n, const double *pts, int np,
                            double *out)
{
    if (!line || !s || !pts || !out) {
        return NSB_E_NULL;
    }
    if (n < 2 || np < 0) {
        return NSB_E_RANGE;
    }
    geo_polyline_locate((const nsb_pt *)line, s, n, (const nsb_pt *)pts, np, out);
    return NSB_OK;
}

API int nsb_polyline_window(const double *line, const double *s, int n, double lo, double hi,
                            int m, double inward, double *out)
{
    if (!line || !s || !out) {
        return NSB_E_NULL;
    }
    if (n < 2 || m < 2 || m > NSB_MAX_BND || !(lo <= hi) || !isfinite(lo) || !isfinite(hi)) {
        return NSB_E_RANGE;
    }
    geo_polyline_window((const nsb_pt *)line, s, n, lo, hi, m, inward, (nsb_pt *)out);
    return NSB_OK;
}

API double nsb_geo_polyline_side(const double *line, int n, const double p[2])
{
    const nsb_pt q = {p[0], p[1]};
    return geo_polyline_side((const nsb_pt *)line, n, q);
}

API int nsb_geo_polyline_offset(const double *line, int n, double d, double *out)
{
    if (!line || !out || n < 1 || !isfinite(d)) {
        return NSB_E_NULL;
    }
    geo_polyline_offset((const nsb_pt *)line, n, d, (nsb_pt *)out);
    return NSB_OK;
}
