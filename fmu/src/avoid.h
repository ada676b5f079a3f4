/* Limit-cycle obstacle avoidance (paper Fig. 1 "Obstacle avoidance", its ref. [43]).
 *
 * An obstacle is enclosed in a circle of centre C and radius R = (obstacle circumradius) +
 * LD + (vehicle footprint circumradius about the reference point) + margin, so a reference
 * point outside the circle keeps the whole footprint outside the LD-grown obstacle. In
 * obstacle-centred coordinates (xs, ys) = P - C the orbit field is
 *     xs' = -dir ys + mu xs (R^2 - r^2),   ys' = dir xs + mu ys (R^2 - r^2),
 * dir = +1 counter-clockwise, -1 clockwise. Its radial part is r' = mu r (R^2 - r^2), so for
 * mu > 0 the circle r = R is the only, globally attracting, limit cycle (r > 0), and the
 * angular part turns at a constant rate dir. The vehicle tracks the field's heading
 * theta_d = atan2(ys', xs') with theta' = K_h wrap(theta_d - theta) (tan gamma = l_b K_h e /
 * V, clipped): with W = e^2 / 2, W' = -K_h e^2 + e theta_d', so the heading error is
 * input-to-state stable with |e| <= max|theta_d'| / K_h ultimately; the margin absorbs it.
 *
 * dir passes the obstacle on the side away from it: an obstacle left of the line from the
 * vehicle to the target is passed on the right (counter-clockwise). The target is obstructed
 * while the segment P -> T comes closer than R to C and distance to C still decreases from
 * P towards T (dot(T - P, P - C) < 0); once it increases, the straight line to the target
 * never comes closer to C than the vehicle is now, and avoidance ends. */
#ifndef NSB_AVOID_H
#define NSB_AVOID_H

#include "types.h"

typedef struct {
    double mu;         /* radial gain of the limit cycle [1/(m^2 s)] */
    double margin;     /* extra clearance added to the radius [m] */
    double activation; /* start avoiding when the circle is this close [m] */
    double K_h;        /* heading-tracking gain [1/s] */
} nsb_avoid_params;

/* 1 when the circle (cx, cy, R) obstructs the way from p to (tx, ty) (see above). */
int nsb_avoid_obstructs(const nsb_pose *p, double tx, double ty, double cx, double cy,
                        double R);

/* Orbit direction: +1 counter-clockwise (obstacle left of the line p -> target), else -1. */
int nsb_avoid_dir(const nsb_pose *p, double tx, double ty, double cx, double cy);

/* The orbit field's heading at p and the steering that tracks it at speed V (> 0). */
double nsb_avoid_heading(const nsb_pose *p, double cx, double cy, double R, double mu, int dir);
double nsb_avoid_steer(const nsb_limits *lim, const nsb_pose *p, double theta_d, double K_h,
                       double V, int *saturated);

#endif
