/* 3-D zonotopes c + G xi, xi in [-1, 1]^m, for the enhanced reachability mode. */
#ifndef NSB_ZONOTOPE_H
#define NSB_ZONOTOPE_H

#include "interval.h"
#include "sizes.h"


typedef struct {
    double c[3];
    double g[NSB_MAX_GEN + 12][3]; /* room for one step's new generators before reduction */
    int m;
} nsb_zono;

/* The zonotope of a box: centre mid, axis generators rad. */
void zono_from_box(nsb_zono *z, const nsb_iv box[3]);
/* Interval hull, rounded outward. */
void zono_hull(const nsb_zono *z, nsb_iv out[3]);
/* Append a generator (ignored if all zero). Returns 0 when there is no room. */
int zono_push(nsb_zono *z, double a, double b, double c);
/* Girard's reduction to at most max_gen generators (max_gen >= 4): keep the largest by
 * |g|_1 - |g|_inf, enclose the rest in an axis-aligned box (3 generators). */
void zono_reduce(nsb_zono *z, int max_gen);

#endif
