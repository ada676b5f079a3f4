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
