/* 3-D zonotopes c + G xi, xi in [-1, 1]^m, for the enhanced reachability mode. */
#ifndef NSB_ZONOTOPE_H
#define NSB_ZONOTOPE_H

#include "interval.h"
#include "sizes.h"


/* Room for the kept generators plus one step's new ones before reduction: a fresh input
 * per AD column (at most 11: w, the 4 relaxation errors, n, sigma; reach.c checks the
 * bound against NSB_AD_N) and the 3 box generators. */
#define NSB_ZONO_CAP (NSB_MAX_GEN + 14)

typedef struct {
    double c[3];
    double g[NSB_ZONO_CAP][3];
    int m;
} nsb_zono;

/* The zonotope of a box: centre mid, axis generators rad. */
void zono_from_box(nsb_zono *z, const nsb_iv box[3]);
/* Z - c lies in [-rz, rz]: the sums of |g| per axis, bounded up. */
void zono_radius(const nsb_zono *z, double rz[3]);
/* Interval hull, rounded outward. */
void zono_hull(const nsb_zono *z, nsb_iv out[3]);
/* Append a generator (ignored if all zero). Returns 0 when there is no room. */
int zono_push(nsb_zono *z, double a, double b, double c);
/* Girard's reduction to at most max_gen generators (max_gen >= 4): keep the largest by
 * |g|_1 - |g|_inf, enclose the rest in an axis-aligned box (3 generators). */
void zono_reduce(nsb_zono *z, int max_gen);

#endif
