/* Risk management (SPEC section 7, Algorithm 3): turn the reachable space away from a
 * predicted intersection by adapting K_theta for the current segment.
 *
 * theta_R (Fig. 13): C0 is the centre of the initial box, C_f the centre of the last box;
 * I2 the hull vertex deepest in the forbidden region, I1 the crossing of the hull boundary
 * and the border nearest the line C0 C_f; theta_R is the signed angle from C0->I2 to
 * C0->I1: the rotation of the reachable space about C0 that would bring I2 back to the
 * border. The K_theta -> rotation table is built online for the segment's start errors
 * from nominal point runs (the effect depends strongly on them). */
#ifndef NSB_ADAPT_H
#define NSB_ADAPT_H

#include "geometry.h"
#include "types.h"

#define NSB_GAIN_TABLE 34 /* K_theta values of the online table */

/* Signed theta_R [rad]; border is a polyline (closed when closed != 0) of nb points. */
double nsb_theta_R(const nsb_pt *hull, int n, nsb_pt C0, nsb_pt Cf, nsb_pt I2,
                   const nsb_pt *border, int nb, int closed);

/* The rotation [rad] of the nominal path's direction from the start pose, after at most
 * steps samples, for each K_theta in K[0..m-1] relative to K_nom (others gains g). */
void nsb_gain_table(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                    const nsb_pose *start, double dt, int steps, const double *K, int m,
                    double K_nom, double *rotation);

/* The K_theta grid of the online table: geometric between 0.1 K_nom and 10 K_nom. */
void nsb_gain_grid(double K_nom, double *K, int m);

/* Candidates for theta_R: indices into the table (rotation with the sign of theta_R and
 * magnitude >= |theta_R| + margin) ordered by |K - K_nom|; returns their count (<= max). */
int nsb_gain_candidates(const double *K, const double *rotation, int m, double K_nom,
                        double theta_R, double margin, int *idx, int max);

#endif
