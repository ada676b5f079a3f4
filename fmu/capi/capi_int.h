/* The C API's inner header: the kernels it exposes, the export attribute, and the
 * argument checks its files share. Not part of the API (nsbswr_capi.h is). */
#ifndef NSB_CAPI_INT_H
#define NSB_CAPI_INT_H

#include "nsbswr_capi.h"

#include <math.h>
#include <stdlib.h>
#include <string.h>

#include "assign.h"
#include "controller.h"
#include "nsb_math.h"
#include "plant.h"
#include "reach_law.h"
#include "rng.h"
#include "sizes.h"
#include "zonotope.h"

#define API __attribute__((visibility("default")))

static inline int positive(double x)
{
    return isfinite(x) && x > 0.0;
}

/* An obstacle from the API's row of NSB_OBS_ROW doubles (nsbswr_capi.h); path_n is
 * clipped to [0, NSB_OBS_PATH]. */
static inline nsb_obstacle obstacle_row(const double *r)
{
    nsb_obstacle o;
    memset(&o, 0, sizeof o);
    o.x = r[0], o.y = r[1], o.th = r[2], o.length = r[3], o.width = r[4], o.speed = r[5];
    o.kappa_lo = r[6], o.kappa_hi = r[7], o.s_max = r[8], o.turn_lo = r[9], o.turn_hi = r[10];
    o.lat = r[11], o.lat_max = r[12], o.head = r[13];
    const double n = r[14];
    o.path_n = n >= 0.0 && n <= NSB_OBS_PATH ? (int)n : (n > NSB_OBS_PATH ? NSB_OBS_PATH : 0);
    for (int k = 0; k < o.path_n; k++) {
        o.path_x[k] = r[15 + k], o.path_y[k] = r[15 + NSB_OBS_PATH + k];
    }
    return o;
}

static inline int check_gains(const nsb_gains *g, const nsb_limits *lim)
{
    if (!positive(g->K_d) || !positive(g->K_l) || !positive(g->K_o) || !positive(g->K_x) ||
        !positive(g->K_VT) || !positive(g->K_th) || !isfinite(g->eps) || g->eps < 0.0) {
        return NSB_E_RANGE;
    }
    if (!positive(lim->l_b) || !positive(lim->V_max) || !positive(lim->gamma_max) ||
        lim->gamma_max >= 1.5) {
        return NSB_E_RANGE;
    }
    return NSB_OK;
}

static inline int finite_pose(const nsb_pose *p)
{
    return isfinite(p->x) && isfinite(p->y) && isfinite(p->th);
}

#endif
