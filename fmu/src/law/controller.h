/* NSbSWR control law (SPEC sections 2-3, paper Eqs. 3, 5-8). */
#ifndef NSB_CONTROLLER_H
#define NSB_CONTROLLER_H

#include "types.h"

/* Errors of pose p to target t (SPEC section 2), written into out->d .. out->xP. */
void nsb_errors(const nsb_waypoint *t, const nsb_pose *p, nsb_control_out *out);

/* One evaluation of the control law: errors, V_L, B, c_c, and the saturated V, gamma.
 * Regularised law (eps) unless g->literal; the literal 1/sin(e_th) is guarded so that
 * it never produces NaN. V comes from the closed-form B, never from the clipped c_c. */
void nsb_control(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                 const nsb_pose *p, nsb_control_out *out);

#endif
