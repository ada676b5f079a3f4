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

/* Longitudinal limits [m/s^2]: a_max accelerating, b_max the comfortable braking the
 * controller uses, b_emergency the hardest braking (the plant's limit, and the fail-safe's
 * when nothing else verifies). INFINITY: no limit (the paper's instantaneous speed). */
typedef struct {
    double a_max, b_max, b_emergency;
} nsb_accel;

/* The speed a command reaches over one sample of h seconds from V_prev:
 * clip(V_cmd, V_prev - b h, V_prev + a h), the limits kept within [0, V_max] (V_cmd itself
 * clipped to [0, V_max] first). The controller sends this (a = a_max, b = b_max, or the
 * fail-safe's braking), so that the plant, which applies the same with b = b_emergency,
 * follows it exactly; the reachability analysis encloses the same expressions (reach.h). */
double nsb_speed_follow(double V_prev, double V_cmd, double a, double b, double V_max,
                        double h);

#endif
