/* Planar geometry of the monitor: convex hulls, their enclosing simplification, and the
 * vehicle footprint swept over a pose box (SPEC section 6, space domain). */
#ifndef NSB_GEOMETRY_H
#define NSB_GEOMETRY_H

#include "interval.h"

#define NSB_HULL_BUF 4096 /* points held before an intermediate hull is taken */

typedef struct {
    double x, y;
} nsb_pt;

/* The cross product (a - o) x (b - o): > 0 when o, a, b turn counter-clockwise. */
static inline double geo_cross(nsb_pt o, nsb_pt a, nsb_pt b)
{
    return (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x);
}

/* Andrew's monotone chain: the convex hull of n points, counter-clockwise, written over
 * pts (first n entries); returns its vertex count (collinear points dropped; 1 or 2 for
 * degenerate input). tmp must hold 2 n points. */
int geo_convex_hull(nsb_pt *pts, int n, nsb_pt *tmp);

/* Reduce a counter-clockwise convex polygon to at most max_n vertices (>= 3) by removing
 * the edge whose removal (extending its neighbours to meet) adds the least area: the
 * result encloses the input. Returns the new count. */
int geo_hull_reduce(nsb_pt *poly, int n, int max_n);

/* Vehicle rectangle relative to the reference point: [-rear, length - rear] x
 * [-width/2, width/2]. */
typedef struct {
    double length, width, rear;
} nsb_footprint;

/* Points whose convex hull encloses every placement of the footprint with the reference
 * point in box x * y and heading in th (width < pi): both heading bounds, the corner-arc
 * bulge r (1 - cos(dth/2)) and a 1e-6 m margin. Writes 32 points; returns 32, or 0 when
 * the box is not finite or th is too wide. */
int geo_footprint_points(const nsb_footprint *fp, nsb_iv x, nsb_iv y, nsb_iv th, nsb_pt *out);
/* The convex hull of those points, counter-clockwise (at most 12; 0 as above), without
 * sorting them: the Minkowski sum of the grown box and the hull of the 8 rotated corners,
 * whose vertices are points of geo_footprint_points (the same float sums). */
int geo_footprint_hull(const nsb_footprint *fp, nsb_iv x, nsb_iv y, nsb_iv th, nsb_pt *out);

/* Shortest distance between segments ab and cd; the closest points go to *p (on ab) and
 * *q (on cd) when not NULL. */
double geo_seg_dist(nsb_pt a, nsb_pt b, nsb_pt c, nsb_pt d, nsb_pt *p, nsb_pt *q);

/* Do two convex polygons (counter-clockwise, n, m >= 1) intersect? (separating axes;
 * touching counts as intersecting). */
int geo_convex_intersect(const nsb_pt *P, int n, const nsb_pt *Q, int m);

/* Shortest distance between two convex polygons (0 when they intersect), closest points
 * in *p (on P) and *q (on Q). */
double geo_convex_dist(const nsb_pt *P, int n, const nsb_pt *Q, int m, nsb_pt *p, nsb_pt *q);

/* Largest penetration of convex P into convex Q along Q's edge normals (the depth of the
 * deepest vertex of P inside Q's supporting half-planes); <= 0 when they are apart. */
double geo_convex_depth(const nsb_pt *P, int n, const nsb_pt *Q, int m);

/* Signed distance from p to a polyline (n >= 2): positive on its left (driving
 * direction), by the nearest segment; where p is nearest to the joint of two adjacent
 * segments, by the joint's normal cone (the outer side of the turn: right of a left turn),
 * which is where such points lie. */
double geo_polyline_side(const nsb_pt *line, int n, nsb_pt p);
/* Whether one of pts lies past an end of the polyline (n >= 2): its nearest segment is the
 * first (last) one and it projects before that segment's start (after its end). */
int geo_polyline_past_ends(const nsb_pt *line, int n, const nsb_pt *pts, int np);

/* The polyline offset by d to its left (d < 0: right), each segment moved along its
 * normal, joints mitred (so the result covers the exact offset band: conservative). */
void geo_polyline_offset(const nsb_pt *line, int n, double d, nsb_pt *out);

/* Arc lengths along a polyline (n >= 2 points; s[k] the arc length of vertex k) of the
 * points nearest each of pts: the projection on the nearest segment (the first of equals). */
void geo_polyline_locate(const nsb_pt *line, const double *s, int n, const nsb_pt *pts, int np,
                         double *out);

/* A boundary window: the polyline (n >= 2 points, arc lengths s) between arc lengths lo and
 * hi, resampled at m >= 2 evenly spaced arc lengths (vertices interpolated linearly), then
 * with inward = +1 (-1) offset to its left (right) by the largest distance of the original
 * vertices within [lo, hi] from the chord spanning them (+1e-9), so that the side it bounds
 * still contains the original polyline's (chords of a bend cut into it otherwise); inward =
 * 0: no offset. Where the polyline has at most m - 2 vertices strictly inside (lo, hi),
 * those vertices between the two end points instead, its longest pieces halved to make m
 * points: exact, no offset (a corner of a junction is kept as it is, not cut by a chord
 * and made up for by shifting the whole window inward). Writes m points (2 <= m <=
 * NSB_MAX_BND) into out. */
void geo_polyline_window(const nsb_pt *line, const double *s, int n, double lo, double hi,
                         int m, double inward, nsb_pt *out);

/* The rectangle of an obstacle centred at (x, y) with heading th, grown by margin on every
 * side, counter-clockwise (4 points). */
void geo_rect(double x, double y, double th, double length, double width, double margin,
              nsb_pt out[4]);

/* Streaming convex hull of many points in a fixed buffer. */
typedef struct {
    nsb_pt pts[NSB_HULL_BUF];
    nsb_pt tmp[2 * NSB_HULL_BUF];
    int n;
} nsb_hull_acc;

void geo_acc_reset(nsb_hull_acc *acc);
/* Add a convex polygon's k vertices (k <= 64) as they are. */
void geo_acc_add_convex(nsb_hull_acc *acc, const nsb_pt *p, int k);
/* Replace the buffered points by their exact convex hull (counter-clockwise in pts[0..n));
 * the final hull is the same. */
void geo_acc_compact(nsb_hull_acc *acc);
/* Final hull of everything added, reduced to at most max_n vertices, into out (room for
 * max_n points). */
int geo_acc_hull(nsb_hull_acc *acc, nsb_pt *out, int max_n);

#endif
