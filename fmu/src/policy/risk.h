/* Risk assessment (SPEC section 7): does the reachable-space hull of a segment enter a
 * forbidden region: beyond a road boundary offset inward by LD, or an obstacle footprint
 * grown by LD? Per side, the shortest distance between hull and border (Fig. 14's green
 * segments) or the penetration depth (the red ones). */
#ifndef NSB_RISK_H
#define NSB_RISK_H

#include <math.h>

#include "geometry.h"
#include "occupancy.h"
#include "sizes.h"
#include "types.h"

enum { NSB_RISK_NONE = 0, NSB_RISK_LEFT = 1, NSB_RISK_RIGHT = 2, NSB_RISK_OBSTACLE = 3 };

/* The one rule for what moves: an obstacle faster than 0.1 m/s either way; a slower one
 * stands (static: compared as it stands, with the static obstacles' berth). */
#define NSB_STATIC_SPEED 0.1 /* m/s */
#define NSB_MOVING(o) (fabs((o)->speed) > NSB_STATIC_SPEED)

typedef struct {
    int risk;     /* 1 when any forbidden region is entered */
    int kind;     /* NSB_RISK_...: the deepest entry */
    int obstacle; /* the nearest (or deepest-entered) obstacle's index, -1 if none */
    double depth; /* penetration of the deepest entry [m] (0: none) */
    /* clearance to each region [m]: > 0 the gap, <= 0 minus the penetration; NaN if the
     * region is not given; with the closest points (a on the hull, b on the region) */
    double clear[3]; /* left, right, nearest obstacle */
    nsb_pt a[3], b[3];
    int hit[3];
    int first_step, last_step; /* moving obstacle entered: the overlapping steps (else -1) */
    int beyond; /* bit 0 (left), bit 1 (right): a hull vertex lies past an end of that
                 * border polyline, where the border is only extrapolated */
} nsb_risk;

/* For moving obstacles: the analysis' inter-sample boxes ([x_lo, x_hi, y_lo, y_hi, th_lo,
 * th_hi] per step k, covering [k dt, (k + 1) dt]) and the footprint; an obstacle whose
 * |speed| exceeds 0.1 m/s is compared step by step with its predicted occupancy over the
 * same interval (its rectangle moved along its heading by v t +- a_max t^2 / 2, grown by
 * LD), not as a whole sweep against the whole hull. */
typedef struct {
    const double *apriori;
    int steps;
    double dt;
    nsb_footprint fp;
    double a_max;
    double LD; /* the margin to the moving obstacles in nsb_risk_check (< 0: its LD) */
} nsb_motion;

/* Check a counter-clockwise hull (n >= 1) against the left and right boundary polylines
 * (in driving order; fewer than 2 points: not given) and the obstacles, with the safety
 * distance LD. Returns 0, or -1 on bad arguments (then *out says no risk, NaN clears). */
int nsb_risk_check(const nsb_pt *hull, int n, const nsb_pt *left, int nl, const nsb_pt *right,
                   int nr, const nsb_obstacle *obs, int no, double LD, const nsb_motion *mv,
                   nsb_risk *out);

/* One moving obstacle against the per-step footprints: the number of overlapping steps,
 * the first and last of them (-1 if none), the smallest clearance (<= 0: minus the
 * deepest penetration) and its closest points. */
int nsb_risk_moving(const nsb_motion *mv, const nsb_obstacle *o, double LD, int *first,
                    int *last, double *clear, nsb_pt *a, nsb_pt *b);

/* The depth of the deepest entry the check above would find for this hull into the borders
 * (the vertex furthest beyond one) and the static obstacles (|speed| <= 0.1 m/s), without
 * the clearances and crossing tests: 0 when none is found this way (a hull that only
 * crosses a border between its vertices is an entry of depth 0 there too). Cheap enough to
 * ask while an analysis runs. */
double nsb_risk_entry_depth(const nsb_pt *hull, int n, const nsb_pt *left, int nl,
                            const nsb_pt *right, int nr, const nsb_obstacle *obs, int no,
                            double LD);

#endif
