/* A moving obstacle's predicted occupancy: where its footprint may be over a time interval
 * [t0, t1] s from now, grown by LD.
 *
 * The kinematic model: a rectangle holding its footprint at every speed
 * profile accelerating by at most a_max and braking by at most max(a_max, NSB_OBS_BRAKE)
 * that does not reverse (a reversing one: either way
 * along the path) and every path whose heading stays within the curvature bounds (and the
 * turn bounds, when given), no further along its path than s_max when that is given (a
 * vehicle that must yield stops at its stop line). Straight (both bounds 0): its footprint
 * swept along its heading.
 *
 * The lane model (nsb_occupancy_pieces, given its path: the centre line of the lanes it
 * may use from its footprint centre on): its centre stays within lat + NSB_LAT_RATE t (at
 * most lat_max) of that path, its
 * heading within head of the path's, and it travels along it as far as the
 * kinematic model says (a centre off a curve travels a little more or less than the path's
 * arc length: counted). The stretch of the path it may be on goes into rectangles along
 * the path, at most NSB_OCC_PIECES; beyond the path given, or for a reversing vehicle, the
 * kinematic model's one rectangle. */
#ifndef NSB_OCCUPANCY_H
#define NSB_OCCUPANCY_H

#include "geometry.h"
#include "types.h"

#define NSB_OCC_PIECES 6       /* rectangles of one lane-model occupancy at the most */
#define NSB_LAT_RATE 1.0       /* m/s: how fast a vehicle strays sideways (a lane change) */
#define NSB_OBS_BRAKE 9.0      /* m/s^2: how hard a vehicle may brake (an emergency stop),
                                * when the acceleration bound a_max given is less */
#define NSB_OBS_SLIP 0.005     /* m: how much less it may travel than braking at that (a
                                * simulator's step that stops it: SUMO's Euler update) */

/* The lane model's rectangles when the obstacle has a path, else the kinematic one: their
 * number (>= 1) into r. Their union holds the footprint over [t0, t1]. */
int nsb_occupancy_pieces(const nsb_obstacle *o, double t0, double t1, double a_max, double LD,
                         nsb_pt r[][4]);

#endif
