/* A moving obstacle's predicted occupancy (occupancy.h): where its footprint may be over a
 * time interval, as the rectangle of the kinematic model (its speed within a_max, its path
 * within its curvature and turn bounds) or, given its path ahead, as rectangles along that
 * path. */
#include "occupancy.h"

#include <math.h>

/* How far [s0, s1] it may have travelled along its path over [t0, t1]: accelerating by
 * at most a_max, braking by at most the larger of a_max and NSB_OBS_BRAKE, not reversing
 * (a reversing one: the range either way), and no further than s_max when that is given;
 * NSB_OBS_SLIP less at the near end. */
static void travel(const nsb_obstacle *o, double t0, double t1, double a_max, double *s0p,
                   double *s1p)
{
    const double b = fmax(a_max, NSB_OBS_BRAKE);
    double s0 = o->speed * t0 - 0.5 * b * t0 * t0;
    double s1 = o->speed * t1 + 0.5 * a_max * t1 * t1;
    if (o->speed >= 0.0 && t0 * b > o->speed) {
        s0 = 0.5 * o->speed * o->speed / b; /* stopped by then: it does not reverse */
    }
    s0 -= NSB_OBS_SLIP;
    if (o->speed >= 0.0 && s0 < 0.0) {
        s0 = 0.0;
    }
    if (o->s_max > 0.0 && o->speed >= 0.0) { /* it stops at its stop line: no further */
        s1 = fmin(s1, o->s_max);
        s0 = fmin(s0, s1);
    }
    *s0p = s0, *s1p = s1;
}

/* The lowest x of a path of length s whose heading deviation stays within [-m s', m s']
 * (m > 0): the integral of cos(m s') while m s' <= pi, then cos = -1. */
static double path_x_min(double m, double s)
{
    const double pi = 3.14159265358979323846;
    return m * s <= pi ? sin(m * s) / m : -(s - pi / m);
}

/* path_x_min with the heading deviation also within [-T, T] (0 < T <= pi): past T / m the
 * path goes on at the deviation T at most, so its x grows by at least cos(T) a metre. */
static double path_x_min_turn(double m, double T, double s)
{
    return m * s <= T ? path_x_min(m, s) : sin(T) / m + (s - T / m) * cos(T);
}

/* The furthest lateral offset to one side of a path of length s whose heading deviation
 * towards that side stays within [0, min(b s', T)] (b >= 0, 0 <= T <= pi) and towards the
 * other within [-pi, 0] (so its sines there are <= 0): the integral of sin(min(b s', T,
 * pi / 2)). */
static double path_y_max_turn(double b, double T, double s)
{
    const double c = fmin(T, 0.5 * 3.14159265358979323846);
    if (!(b > 0.0) || !(c > 0.0)) {
        return 0.0;
    }
    const double s_c = c / b;
    return s <= s_c ? (1.0 - cos(b * s)) / b : (1.0 - cos(c)) / b + (s - s_c) * sin(c);
}

/* The furthest lateral offset to one side of a path of length s whose heading deviation
 * stays within [-a s', b s'] (a, b >= 0; b towards that side): the integral of the largest
 * sine, sin(b s') up to pi/2 and 1 beyond, while the other way has not turned past pi
 * (a s' <= pi, where its sines are <= 0); after that, 1. */
static double path_y_max(double b, double a, double s)
{
    const double pi = 3.14159265358979323846, half_pi = 0.5 * pi;
    const double s_turn = a > 0.0 ? fmin(s, pi / a) : s; /* the other way turned past pi */
    double y = s - s_turn;
    if (b > 0.0) {
        y += b * s_turn <= half_pi ? (1.0 - cos(b * s_turn)) / b
                                   : 1.0 / b + (s_turn - half_pi / b);
    }
    return y;
}

/* The kinematic model's rectangle (counter-clockwise). */
static void kinematic(const nsb_obstacle *o, double t0, double t1, double a_max, double LD,
                      nsb_pt r[4])
{
    const double c = cos(o->th), s = sin(o->th);
    double s0, s1;
    travel(o, t0, t1, a_max, &s0, &s1);
    const double lo = fmin(o->kappa_lo, 0.0), hi = fmax(o->kappa_hi, 0.0);
    const double pi = 3.14159265358979323846;
    /* the heading's turn bounds, when given: [-T_r, T_l] (its lanes ahead turn it no further) */
    const int turns = !(o->turn_lo == 0.0 && o->turn_hi == 0.0);
    const double T_r = turns ? fmin(fmax(-o->turn_lo, 0.0), pi) : INFINITY;
    const double T_l = turns ? fmin(fmax(o->turn_hi, 0.0), pi) : INFINITY;
    if (lo == 0.0 && hi == 0.0) { /* its footprint swept along its heading */
        const double mid = 0.5 * (s0 + s1), ext = s1 - s0;
        geo_rect(o->x + c * mid, o->y + s * mid, o->th, o->length + ext, o->width, LD, r);
        return;
    }
    const double half_pi = 0.5 * pi;
    const double L2 = 0.5 * o->length, W2 = 0.5 * o->width, R = hypot(L2, W2);
    if (o->speed >= 0.0 && s0 >= 0.0 && (o->kappa_lo > 0.0 || o->kappa_hi < 0.0) &&
        fmax(fabs(o->kappa_lo), fabs(o->kappa_hi)) * s1 <= half_pi &&
        (o->kappa_lo > 0.0 ? o->kappa_hi * s1 <= T_l : -o->kappa_lo * s1 <= T_r)) {
        /* (the turn bounds do not bind on the way it turns) */
        /* a path that turns one way only (curvature within [a, b], 0 < a <= b, mirrored
         * for a right turn), by less than pi/2: its heading deviation phi(s') lies in
         * [a s', b s'] within [0, pi/2], where cos falls and sin rises with phi, so each
         * coordinate of its centre lies between those of the two arcs of curvature a and b
         * (both increase with s there) */
        const double sg = o->kappa_lo > 0.0 ? 1.0 : -1.0;
        const double a = sg > 0.0 ? o->kappa_lo : -o->kappa_hi;
        const double b = sg > 0.0 ? o->kappa_hi : -o->kappa_lo;
        const double x_lo = sin(b * s0) / b, x_hi = sin(a * s1) / a;
        const double y_lo = (1.0 - cos(a * s0)) / a, y_hi = (1.0 - cos(b * s1)) / b;
        const double p0 = a * s0, p1 = b * s1; /* the footprint's heading deviations */
        const double tx = atan2(W2, L2), ty = atan2(L2, W2);
        const double hx = (p0 <= tx && tx <= p1) ? R
                          : fmax(L2 * cos(p0) + W2 * sin(p0), L2 * cos(p1) + W2 * sin(p1));
        const double hy = (p0 <= ty && ty <= p1) ? R
                          : fmax(L2 * sin(p0) + W2 * cos(p0), L2 * sin(p1) + W2 * cos(p1));
        const double mx = 0.5 * (x_lo + x_hi), my = sg * 0.5 * (y_lo + y_hi);
        const double len = (x_hi - x_lo) + 2.0 * hx, wid = (y_hi - y_lo) + 2.0 * hy;
        geo_rect(o->x + c * mx - s * my, o->y + s * mx + c * my, o->th,
                 len * (1.0 + 1e-12) + 1e-9, wid * (1.0 + 1e-12) + 1e-9, LD, r);
        return;
    }
    /* in the obstacle's frame: where its centre can be (x along its heading, y to its
     * left), then its footprint turned by up to the largest heading deviation */
    const double m = fmax(-lo, hi), T = fmax(T_r, T_l);
    double x_lo, x_hi, S;
    if (o->speed < 0.0 || s0 < 0.0) { /* reversing: either way */
        S = fmax(fabs(s0), fabs(s1));
        x_lo = -S, x_hi = S;
    } else if (turns) {
        S = s1;
        x_lo = fmin(path_x_min_turn(m, T, s0), path_x_min_turn(m, T, s1)), x_hi = s1;
    } else {
        S = s1;
        x_lo = fmin(path_x_min(m, s0), path_x_min(m, s1)), x_hi = s1;
    }
    double y_hi = path_y_max(hi, -lo, S), y_lo = -path_y_max(-lo, hi, S);
    if (turns) { /* reversing, a deviation to one side moves it to the other: both ways */
        const double l = path_y_max_turn(hi, T_l, S), r = path_y_max_turn(-lo, T_r, S);
        const int back = o->speed < 0.0 || s0 < 0.0;
        y_hi = back ? fmax(l, r) : l;
        y_lo = back ? -fmax(l, r) : -r;
    }
    const double phi = fmin(m * S, T); /* the largest heading deviation */
    double hx = R, hy = R;
    if (phi < half_pi) {
        hx = phi >= atan2(W2, L2) ? R : L2 * cos(phi) + W2 * sin(phi);
        hy = phi >= atan2(L2, W2) ? R : L2 * sin(phi) + W2 * cos(phi);
    }
    const double mx = 0.5 * (x_lo + x_hi), my = 0.5 * (y_lo + y_hi);
    /* a hair more than the exact extent covers the rounding of the terms above */
    const double len = (x_hi - x_lo) + 2.0 * hx, wid = (y_hi - y_lo) + 2.0 * hy;
    geo_rect(o->x + c * mx - s * my, o->y + s * mx + c * my, o->th, len * (1.0 + 1e-12) + 1e-9,
             wid * (1.0 + 1e-12) + 1e-9, LD, r);
}



/* The extent of a footprint (half length L2, half width W2) turned by up to phi from an
 * axis: along it (hx) and across (hy). */
static void turned_extent(double L2, double W2, double phi, double *hx, double *hy)
{
    const double R = hypot(L2, W2);
    if (phi >= 0.5 * 3.14159265358979323846) {
        *hx = *hy = R;
        return;
    }
    *hx = phi >= atan2(W2, L2) ? R : L2 * cos(phi) + W2 * sin(phi);
    *hy = phi >= atan2(L2, W2) ? R : L2 * sin(phi) + W2 * cos(phi);
}

/* The point at arc length u of the path (its first segment from index 0), u within it. */
static nsb_pt path_at(const nsb_obstacle *o, const double *cum, double u, int *seg)
{
    int i = 0;
    while (i + 2 < o->path_n && cum[i + 1] < u) {
        i++;
    }
    const double len = cum[i + 1] - cum[i];
    const double f = len > 0.0 ? fmin(fmax((u - cum[i]) / len, 0.0), 1.0) : 0.0;
    *seg = i;
    const nsb_pt p = {o->path_x[i] + f * (o->path_x[i + 1] - o->path_x[i]),
                      o->path_y[i] + f * (o->path_y[i + 1] - o->path_y[i])};
    return p;
}

/* The rectangle about the points q[0..n-1] of a stretch of the path: along its chord,
 * across it as far as its points stray from the chord, grown by the footprint turned by up
 * to the stretch's own turn from the chord plus the heading's own bound (phi), by lat (and
 * lat sin(phi) along it), and by LD. */
static void stretch(const nsb_obstacle *o, const nsb_pt *q, int n, double lat, double LD,
                    nsb_pt r[4])
{
    double dx = q[n - 1].x - q[0].x, dy = q[n - 1].y - q[0].y;
    double len = hypot(dx, dy);
    if (!(len > 1e-9)) { /* a point: along the first segment's direction, or the heading */
        dx = cos(o->th), dy = sin(o->th), len = 1.0;
        for (int i = 1; i < n; i++) {
            const double ex = q[i].x - q[i - 1].x, ey = q[i].y - q[i - 1].y;
            if (hypot(ex, ey) > 1e-9) {
                dx = ex, dy = ey, len = hypot(ex, ey);
                break;
            }
        }
    }
    const double ux = dx / len, uy = dy / len;
    double a_lo = INFINITY, a_hi = -INFINITY, c_lo = INFINITY, c_hi = -INFINITY, turn = 0.0;
    for (int i = 0; i < n; i++) {
        const double px = q[i].x - q[0].x, py = q[i].y - q[0].y;
        const double a = px * ux + py * uy, c = -px * uy + py * ux;
        a_lo = fmin(a_lo, a), a_hi = fmax(a_hi, a), c_lo = fmin(c_lo, c), c_hi = fmax(c_hi, c);
        if (i > 0) {
            const double ex = q[i].x - q[i - 1].x, ey = q[i].y - q[i - 1].y;
            if (hypot(ex, ey) > 1e-9) {
                turn = fmax(turn, fabs(atan2(-ex * uy + ey * ux, ex * ux + ey * uy)));
            }
        }
    }
    double hx, hy;
    const double phi = fmin(turn + o->head, 0.5 * 3.14159265358979323846);
    turned_extent(0.5 * o->length, 0.5 * o->width, phi, &hx, &hy);
    /* the centre strays across its lane, whose direction is within phi of the chord's: up
     * to lat sin(phi) along the chord too */
    const double am = 0.5 * (a_lo + a_hi), cm = 0.5 * (c_lo + c_hi);
    const double L = (a_hi - a_lo) + 2.0 * (hx + lat * sin(phi));
    const double W = (c_hi - c_lo) + 2.0 * (hy + lat);
    geo_rect(q[0].x + am * ux - cm * uy, q[0].y + am * uy + cm * ux, atan2(uy, ux),
             L * (1.0 + 1e-12) + 1e-9, W * (1.0 + 1e-12) + 1e-9, LD, r);
}

/* The lane model's rectangles into r, their number; 0 where it does not hold (no path, a
 * reversing vehicle, a path too tight for its lateral bound, a stretch past its end). */
static int along_path(const nsb_obstacle *o, double t0, double t1, double a_max, double LD,
                      nsb_pt r[][4])
{
    double s0, s1;
    travel(o, t0, t1, a_max, &s0, &s1);
    const int n = o->path_n;
    const double lat = fmin(o->lat + NSB_LAT_RATE * t1, fmax(o->lat_max, o->lat));
    if (n < 2 || n > NSB_OBS_PATH || o->speed < 0.0 || s0 < 0.0 || !(o->lat >= 0.0) ||
        !isfinite(lat) || !(o->head >= 0.0 && o->head <= 1.5707963267948966)) {
        return 0;
    }
    /* arc lengths of the path's points; a centre up to lat off a curve of curvature k
     * travels up to 1 / (1 - lat k) times farther or nearer than the path's arc length */
    double cum[NSB_OBS_PATH], kmax = 0.0;
    cum[0] = 0.0;
    for (int i = 1; i < n; i++) {
        const double ex = o->path_x[i] - o->path_x[i - 1], ey = o->path_y[i] - o->path_y[i - 1];
        cum[i] = cum[i - 1] + hypot(ex, ey);
        if (i + 1 < n) {
            const double fx = o->path_x[i + 1] - o->path_x[i];
            const double fy = o->path_y[i + 1] - o->path_y[i];
            const double l = 0.5 * (hypot(ex, ey) + hypot(fx, fy));
            if (l > 1e-9) {
                kmax = fmax(kmax, fabs(atan2(ex * fy - ey * fx, ex * fx + ey * fy)) / l);
            }
        }
    }
    const double shrink = lat * kmax;
    if (!(shrink < 0.5)) { /* a path too tight for its lateral bound */
        return 0;
    }
    const double u0 = s0 * (1.0 - shrink), u1 = s1 / (1.0 - shrink);
    if (u1 > cum[n - 1]) { /* past the path given */
        return 0;
    }
    /* the stretch [u0, u1] of the path: its end points and the vertices between, cut into
     * at most NSB_OCC_PIECES runs of consecutive vertices */
    nsb_pt q[NSB_OBS_PATH + 2];
    int i0, i1;
    q[0] = path_at(o, cum, u0, &i0);
    const nsb_pt last = path_at(o, cum, u1, &i1);
    int m = 1;
    for (int i = i0 + 1; i <= i1; i++) {
        q[m].x = o->path_x[i], q[m].y = o->path_y[i], m++;
    }
    q[m++] = last;
    const int pieces = m - 1 < NSB_OCC_PIECES ? m - 1 : NSB_OCC_PIECES;
    for (int p = 0; p < pieces; p++) {
        const int a = p * (m - 1) / pieces, b = (p + 1) * (m - 1) / pieces;
        stretch(o, q + a, b - a + 1, lat, LD, r[p]);
    }
    return pieces;
}

int nsb_occupancy_pieces(const nsb_obstacle *o, double t0, double t1, double a_max, double LD,
                         nsb_pt r[][4])
{
    const int n = along_path(o, t0, t1, a_max, LD, r);
    if (n > 0) {
        return n;
    }
    kinematic(o, t0, t1, a_max, LD, r[0]);
    return 1;
}
