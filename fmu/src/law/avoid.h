/* Limit-cycle obstacle avoidance (paper Fig. 1 "Obstacle avoidance", its ref. [43], with
 * the elliptic limit cycles of that line of work).
 *
 * Orbit. An obstacle rectangle (centre C, heading phi, length L, width W) grown by the
 * clearance q = LD + (half the ego footprint width) + margin is enclosed in the ellipse
 * aligned with it, semi-axes b = 1.1 (W/2 + q) across and a through the grown rectangle's
 * corners, a = (L/2 + q) / sqrt(1 - 1/1.1^2) (about 2.4 (L/2 + q): a long ellipse, so a car
 * with a 20 deg steering limit can follow it into the next lane). Alongside the obstacle, a reference point
 * on the ellipse heading along it keeps the footprint's inner side at least margin outside
 * the LD-grown obstacle; the ellipse fits a car where a circle (radius = circumradius +
 * clearance) would leave the lane. In the obstacle frame normalised by the semi-axes, (un, vn) =
 * (u / a, v / b), the field
 *     un' = -dir vn + mu un (1 - r^2),   vn' = dir un + mu vn (1 - r^2),   r^2 = un^2 + vn^2
 * has r' = mu r (1 - r^2): for mu > 0 the ellipse r = 1 is the only, globally attracting,
 * limit cycle (r > 0), run counter-clockwise for dir = +1. Back in the plane, the field's
 * vector is (a un', b vn') rotated by phi.
 *
 * Tracking. The vehicle holds the orbit speed V and steers to the field's heading with
 * theta' = K_h e, e = the angle from the heading to the field vector (tan gamma = l_b K_h e
 * / V, clipped to the steering limit). With W = e^2 / 2, W' = -K_h e^2 + e theta_d', so e is
 * input-to-state stable, |e| <= max |theta_d'| / K_h ultimately (unsaturated). This is an
 * argument for the nominal behaviour only; what is claimed for a run is what the
 * reachability monitor proves (reach.h nsb_reach_avoid, the same equations on intervals):
 * NSbSWR.fmu encloses this closed loop over the next stretch of the orbit before driving
 * it, re-checks every few samples, leaves the orbit once the nominal law from the current
 * pose is verified clear, and checks every stretch against the road and every obstacle.
 *
 * Obstruction. In the normalised frame the ellipse is the unit circle; the target is
 * obstructed while the segment P -> T comes closer than 1 to the centre and the distance
 * to the centre still decreases from P towards T (dot(T' - P', P') < 0); once it increases
 * the line to the target never comes closer than now, and avoidance ends. dir passes on the
 * side away from the obstacle: an obstacle left of the line P -> T is orbited
 * counter-clockwise (passed on its right), else clockwise. The FMU tries the other
 * direction when the monitor cannot verify this one (the road may leave no room). */
#ifndef NSB_AVOID_H
#define NSB_AVOID_H

#include "types.h"

typedef struct {
    double mu;         /* radial gain of the limit cycle [1/s] */
    double margin;     /* extra clearance added to the grown rectangle [m] */
    double activation; /* start avoiding when the ellipse is this close [m] */
    double K_h;        /* heading-tracking gain [1/s] */
} nsb_avoid_params;

typedef struct {
    double cx, cy, phi; /* centre and major-axis direction [m, m, rad] */
    double a, b;        /* semi-axes along and across phi [m] */
    /* cos phi, sin phi, 1/a, 1/b: the one set of constants every evaluation of the law uses
     * (the controller's doubles and the monitor's intervals) */
    double cphi, sphi, ia, ib;
    double mu, K_h, V; /* radial gain [1/s], heading gain [1/s], orbit speed [m/s] */
    int dir;           /* +1 counter-clockwise, -1 clockwise */
} nsb_orbit;

/* The orbit around obstacle ob for clearance q (see above); dir is set later. */
void nsb_orbit_make(nsb_orbit *o, const nsb_obstacle *ob, double q, double mu, double K_h,
                    double V);

/* Distance from p to the ellipse, along the ray from its centre (<= 0 inside) [m]. */
double nsb_orbit_gap(const nsb_orbit *o, double px, double py);

/* 1 when the orbit obstructs the way from p to (tx, ty) (see above). */
int nsb_avoid_obstructs(const nsb_orbit *o, const nsb_pose *p, double tx, double ty);

/* Orbit direction: +1 counter-clockwise (obstacle left of the line p -> target), else -1. */
int nsb_avoid_dir(const nsb_orbit *o, const nsb_pose *p, double tx, double ty);

/* The steering that tracks the orbit field at p (speed o->V); *saturated when clipped. */
double nsb_avoid_steer(const nsb_orbit *o, const nsb_limits *lim, const nsb_pose *p,
                       int *saturated);

#endif
