/* Tricycle plant (SPEC section 1): exact circular-arc step under zero-order hold. */
#ifndef NSB_PLANT_H
#define NSB_PLANT_H

#include "types.h"

/* Advance pose p by h seconds with speed V and steering gamma held constant and a
 * constant derivative disturbance w = (w_x [m/s], w_y [m/s], w_th [rad/s]) (NULL = none).
 * V is clipped to [0, V_max] and gamma to [-gamma_max, gamma_max] first; the applied
 * values are written to *V_applied / *gamma_applied when those are not NULL.
 * The heading of the result is wrapped to (-pi, pi]. */
void nsb_plant_step(const nsb_limits *lim, nsb_pose *p, double V, double gamma,
                    const double w[3], double h, double *V_applied, double *gamma_applied);

#endif
