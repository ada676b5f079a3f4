/* Geometry of distances and polylines (geometry.h): segment and convex-polygon distances,
 * separation and depth, and the road borders' polylines (side, ends, offset, location and
 * windows). Hulls, footprints and the hull accumulator are in geometry.c. */
#include "geometry.h"
#include "sizes.h"

#include <string.h>

static double clamp01(double t)
{
    return t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);
}

static nsb_pt lerp(nsb_pt a, nsb_pt b, double t)
{
    nsb_pt r = {a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)};
    return r;
}

/* The point of segment ab nearest p, and the square of its distance (the distances are
 * compared squared and one hypot is taken of the winner: glibc's hypot was ~8 % of the
 * monitor's time in the risk checks). */
static double pt_seg_sq_t(nsb_pt p, nsb_pt a, nsb_pt b, nsb_pt *q, double *t_out)
{
    const double dx = b.x - a.x, dy = b.y - a.y, L2 = dx * dx + dy * dy;
    const double t = L2 > 0.0 ? clamp01(((p.x - a.x) * dx + (p.y - a.y) * dy) / L2) : 0.0;
    *q = lerp(a, b, t);
    *t_out = t;
    const double ex = p.x - q->x, ey = p.y - q->y;
    return ex * ex + ey * ey;
}

static double pt_seg_sq(nsb_pt p, nsb_pt a, nsb_pt b, nsb_pt *q)
{
    double t;
    return pt_seg_sq_t(p, a, b, q, &t);
}

static int seg_cross(nsb_pt a, nsb_pt b, nsb_pt c, nsb_pt d)
{
    const double d1 = geo_cross(c, d, a), d2 = geo_cross(c, d, b), d3 = geo_cross(a, b, c), d4 = geo_cross(a, b, d);
    return ((d1 > 0.0 && d2 < 0.0) || (d1 < 0.0 && d2 > 0.0)) &&
           ((d3 > 0.0 && d4 < 0.0) || (d3 < 0.0 && d4 > 0.0));
}

double geo_seg_dist(nsb_pt a, nsb_pt b, nsb_pt c, nsb_pt d, nsb_pt *p, nsb_pt *q)
{
    if (seg_cross(a, b, c, d)) {
        /* the crossing point */
        const double den = (b.x - a.x) * (d.y - c.y) - (b.y - a.y) * (d.x - c.x);
        const double t = ((c.x - a.x) * (d.y - c.y) - (c.y - a.y) * (d.x - c.x)) / den;
        const nsb_pt x = lerp(a, b, t);
        if (p) {
            *p = x;
        }
        if (q) {
            *q = x;
        }
        return 0.0;
    }
    nsb_pt r;
    double best = pt_seg_sq(a, c, d, &r);
    nsb_pt bp = a, bq = r;
    double v = pt_seg_sq(b, c, d, &r);
    if (v < best) {
        best = v, bp = b, bq = r;
    }
    v = pt_seg_sq(c, a, b, &r);
    if (v < best) {
        best = v, bp = r, bq = c;
    }
    v = pt_seg_sq(d, a, b, &r);
    if (v < best) {
        best = v, bp = r, bq = d;
    }
    if (p) {
        *p = bp;
    }
    if (q) {
        *q = bq;
    }
    return hypot(bp.x - bq.x, bp.y - bq.y);
}

/* Projection interval of a polygon on axis (ax, ay). */
static void project(const nsb_pt *P, int n, double ax, double ay, double *lo, double *hi)
{
    *lo = INFINITY;
    *hi = -INFINITY;
    for (int i = 0; i < n; i++) {
        const double v = P[i].x * ax + P[i].y * ay;
        *lo = v < *lo ? v : *lo;
        *hi = v > *hi ? v : *hi;
    }
}

static int separated_by_edges_of(const nsb_pt *A, int n, const nsb_pt *B, int m)
{
    for (int i = 0; i < n; i++) {
        const nsb_pt a = A[i], b = A[(i + 1) % n];
        const double ax = -(b.y - a.y), ay = b.x - a.x;
        if (ax == 0.0 && ay == 0.0) {
            continue;
        }
        double l1, h1, l2, h2;
        project(A, n, ax, ay, &l1, &h1);
        project(B, m, ax, ay, &l2, &h2);
        if (h1 < l2 || h2 < l1) {
            return 1;
        }
    }
    return 0;
}

int geo_convex_intersect(const nsb_pt *P, int n, const nsb_pt *Q, int m)
{
    if (n == 1 && m == 1) {
        return P[0].x == Q[0].x && P[0].y == Q[0].y;
    }
    if (separated_by_edges_of(P, n, Q, m) || separated_by_edges_of(Q, m, P, n)) {
        return 0;
    }
    if (n <= 2 || m <= 2) { /* degenerate: also check point-in / segment crossings */
        for (int i = 0; i < n; i++) {
            for (int j = 0; j < m; j++) {
                if (geo_seg_dist(P[i], P[(i + 1) % n], Q[j], Q[(j + 1) % m], NULL, NULL) == 0.0) {
                    return 1;
                }
            }
        }
        return n > 2 || m > 2; /* a polygon with the separating-axis test passed */
    }
    return 1;
}

double geo_convex_dist(const nsb_pt *P, int n, const nsb_pt *Q, int m, nsb_pt *p, nsb_pt *q)
{
    if (geo_convex_intersect(P, n, Q, m)) {
        if (p) {
            *p = P[0];
        }
        if (q) {
            *q = P[0];
        }
        return 0.0;
    }
    double best = INFINITY;
    for (int i = 0; i < n; i++) {
        for (int j = 0; j < m; j++) {
            nsb_pt a, b;
            const double d = geo_seg_dist(P[i], P[(i + 1) % n], Q[j], Q[(j + 1) % m], &a, &b);
            if (d < best) {
                best = d;
                if (p) {
                    *p = a;
                }
                if (q) {
                    *q = b;
                }
            }
        }
    }
    return best;
}

double geo_convex_depth(const nsb_pt *P, int n, const nsb_pt *Q, int m)
{
    /* min over Q's edges of the deepest P vertex beyond that edge, inward */
    double depth = INFINITY;
    for (int j = 0; j < m; j++) {
        const nsb_pt a = Q[j], b = Q[(j + 1) % m];
        const double L = hypot(b.x - a.x, b.y - a.y);
        if (L == 0.0) {
            continue;
        }
        double deepest = -INFINITY; /* how far some P vertex lies inside this edge */
        for (int i = 0; i < n; i++) {
            const double v = geo_cross(a, b, P[i]) / L; /* > 0: left of the edge = inside */
            deepest = v > deepest ? v : deepest;
        }
        depth = deepest < depth ? deepest : depth;
    }
    return depth;
}

double geo_polyline_side(const nsb_pt *line, int n, nsb_pt p)
{
    /* lim2: a squared distance beyond which a segment changes nothing (d > best + 1e-12;
     * the factor covers the rounding of the square against hypot's) */
    double best = INFINITY, sign = 1.0, lim2 = INFINITY;
    int bi = -1;
    nsb_pt bc = {0.0, 0.0};
    for (int i = 0; i + 1 < n; i++) {
        nsb_pt c;
        if (pt_seg_sq(p, line[i], line[i + 1], &c) > lim2) {
            continue;
        }
        const double d = hypot(p.x - c.x, p.y - c.y);
        const double side = geo_cross(line[i], line[i + 1], p) >= 0.0 ? 1.0 : -1.0;
        if (d < best - 1e-12) {
            best = d, sign = side, bi = i, bc = c;
            lim2 = (best + 1e-12) * (best + 1e-12) * (1.0 + 1e-9);
        } else if (d <= best + 1e-12) {
            const nsb_pt v = line[i];
            if (i == bi + 1 && hypot(bc.x - v.x, bc.y - v.y) <= 1e-12 &&
                hypot(c.x - v.x, c.y - v.y) <= 1e-12) {
                /* nearest to the joint of two adjacent segments: p lies in the joint's
                 * normal cone, on the outer side of the turn (right of a left turn) */
                const double turn = (line[i].x - line[i - 1].x) * (line[i + 1].y - line[i].y) -
                                    (line[i].y - line[i - 1].y) * (line[i + 1].x - line[i].x);
                sign = turn > 0.0 ? -1.0 : (turn < 0.0 ? 1.0 : side);
            } else if (side > 0.0) {
                sign = 1.0; /* two parts of the line equally near: left of either is left */
            }
        }
    }
    return sign * best;
}

int geo_polyline_past_ends(const nsb_pt *line, int n, const nsb_pt *pts, int np)
{
    for (int i = 0; i < np; i++) {
        double best = INFINITY;
        int kb = 0;
        for (int k = 0; k + 1 < n; k++) {
            nsb_pt c;
            const double d = pt_seg_sq(pts[i], line[k], line[k + 1], &c);
            if (d < best) {
                best = d, kb = k;
            }
        }
        const nsb_pt a = line[kb], b = line[kb + 1], p = pts[i];
        const double t = (p.x - a.x) * (b.x - a.x) + (p.y - a.y) * (b.y - a.y);
        const double u = (p.x - b.x) * (b.x - a.x) + (p.y - b.y) * (b.y - a.y);
        if ((kb == 0 && t < 0.0) || (kb == n - 2 && u > 0.0)) {
            return 1;
        }
    }
    return 0;
}

void geo_polyline_offset(const nsb_pt *line, int n, double d, nsb_pt *out)
{
    for (int i = 0; i < n; i++) {
        /* normals of the segments before and after vertex i */
        double nx = 0.0, ny = 0.0;
        int k = 0;
        double n1x = 0.0, n1y = 0.0, n2x = 0.0, n2y = 0.0;
        if (i > 0) {
            const double dx = line[i].x - line[i - 1].x, dy = line[i].y - line[i - 1].y;
            const double L = hypot(dx, dy);
            if (L > 0.0) {
                n1x = -dy / L, n1y = dx / L, k |= 1;
            }
        }
        if (i + 1 < n) {
            const double dx = line[i + 1].x - line[i].x, dy = line[i + 1].y - line[i].y;
            const double L = hypot(dx, dy);
            if (L > 0.0) {
                n2x = -dy / L, n2y = dx / L, k |= 2;
            }
        }
        if (k == 3) {
            nx = n1x + n2x, ny = n1y + n2y;
            const double c = 1.0 + n1x * n2x + n1y * n2y; /* 2 cos^2(half angle) */
            const double s = c > 0.2 ? 2.0 / c : 10.0;    /* mitre, limited */
            nx *= 0.5 * s, ny *= 0.5 * s;
        } else {
            nx = k == 1 ? n1x : n2x, ny = k == 1 ? n1y : n2y;
        }
        out[i].x = line[i].x + d * nx;
        out[i].y = line[i].y + d * ny;
    }
}

void geo_rect(double x, double y, double th, double length, double width, double margin,
              nsb_pt out[4])
{
    const double c = cos(th), s = sin(th);
    const double hl = 0.5 * length + margin, hw = 0.5 * width + margin;
    const double u[4] = {-hl, hl, hl, -hl}, v[4] = {-hw, -hw, hw, hw};
    for (int k = 0; k < 4; k++) {
        out[k].x = x + c * u[k] - s * v[k];
        out[k].y = y + s * u[k] + c * v[k];
    }
}

void geo_polyline_locate(const nsb_pt *line, const double *s, int n, const nsb_pt *pts, int np,
                         double *out)
{
    for (int i = 0; i < np; i++) {
        double best = INFINITY, at = 0.0;
        for (int k = 0; k + 1 < n; k++) {
            nsb_pt q;
            double t;
            const double d2 = pt_seg_sq_t(pts[i], line[k], line[k + 1], &q, &t);
            if (d2 < best) {
                best = d2, at = s[k] + t * (s[k + 1] - s[k]);
            }
        }
        out[i] = at;
    }
}

/* The point at arc length u along the polyline (u clamped to its ends); *k: the segment to
 * start the search from (arc lengths are asked in increasing order). */
static nsb_pt at_arc(const nsb_pt *line, const double *s, int n, double u, int *k)
{
    if (u <= s[0]) {
        return line[0];
    }
    if (u >= s[n - 1]) {
        return line[n - 1];
    }
    while (*k + 2 < n && s[*k + 1] <= u) {
        (*k)++;
    }
    const double L = s[*k + 1] - s[*k];
    return L > 0.0 ? lerp(line[*k], line[*k + 1], (u - s[*k]) / L) : line[*k];
}

/* The window as the polyline's own vertices strictly inside (lo, hi) between its two end
 * points, the longest pieces halved until there are m points: exact (every chord lies on
 * the polyline) where it has few enough vertices there. 0 when it has too many. */
static int window_exact(const nsb_pt *line, const double *s, int n, double lo, double hi, int m,
                        nsb_pt *out)
{
    int inside = 0;
    for (int v = 0; v < n; v++) {
        inside += s[v] > lo && s[v] < hi;
    }
    if (inside + 2 > m) {
        return 0;
    }
    double sv[NSB_MAX_BND];
    int c = 0, k = 0;
    sv[c] = lo;
    out[c++] = at_arc(line, s, n, lo, &k);
    for (int v = 0; v < n; v++) {
        if (s[v] > lo && s[v] < hi) {
            sv[c] = s[v];
            out[c++] = line[v];
        }
    }
    sv[c] = hi;
    out[c++] = at_arc(line, s, n, hi, &k);
    while (c < m) {
        int j = 0;
        for (int i = 1; i + 1 < c; i++) {
            j = sv[i + 1] - sv[i] > sv[j + 1] - sv[j] ? i : j;
        }
        memmove(out + j + 2, out + j + 1, sizeof *out * (size_t)(c - j - 1));
        memmove(sv + j + 2, sv + j + 1, sizeof *sv * (size_t)(c - j - 1));
        sv[j + 1] = 0.5 * (sv[j] + sv[j + 2]);
        out[j + 1].x = 0.5 * (out[j].x + out[j + 2].x);
        out[j + 1].y = 0.5 * (out[j].y + out[j + 2].y);
        c++;
    }
    return 1;
}

void geo_polyline_window(const nsb_pt *line, const double *s, int n, double lo, double hi,
                         int m, double inward, nsb_pt *out)
{
    if (m <= NSB_MAX_BND && window_exact(line, s, n, lo, hi, m, out)) {
        return;
    }
    const double step = (hi - lo) / (m - 1);
    int k = 0;
    for (int i = 0; i < m; i++) {
        out[i] = at_arc(line, s, n, i == m - 1 ? hi : lo + i * step, &k);
    }
    if (inward == 0.0) {
        return;
    }
    /* the original vertices within [lo, hi] against the chords that span them */
    double dev = 0.0;
    for (int v = 0, j = 0; v < n; v++) {
        if (s[v] < lo || s[v] > hi) {
            continue;
        }
        while (j + 2 < m && lo + (j + 1) * step <= s[v]) {
            j++;
        }
        nsb_pt q;
        const double d = sqrt(pt_seg_sq(line[v], out[j], out[j + 1], &q));
        dev = d > dev ? d : dev;
    }
    if (dev > 0.0) {
        nsb_pt tmp[NSB_MAX_BND];
        memcpy(tmp, out, sizeof *out * (size_t)m);
        geo_polyline_offset(tmp, m, (inward > 0.0 ? 1.0 : -1.0) * (dev + 1e-9), out);
    }
}
