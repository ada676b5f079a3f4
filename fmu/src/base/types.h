/* Plain data types shared by the kernels. No FMI types here. */
#ifndef NSB_TYPES_H
#define NSB_TYPES_H

#include "sizes.h"

/* Vehicle pose: rear-axle midpoint [m], heading [rad] counter-clockwise from +x. */
typedef struct {
    double x, y, th;
} nsb_pose;

/* Vehicle limits (SPEC section 1). */
typedef struct {
    double l_b;       /* wheelbase [m] */
    double gamma_max; /* steering limit [rad] */
    double V_max;     /* speed limit [m/s] */
} nsb_limits;

/* Control-law gains (SPEC section 3). literal != 0 selects the original 1/sin(e_th). */
typedef struct {
    double K_d, K_l, K_o, K_x, K_VT, K_th;
    double eps; /* regularisation of 1/sin(e_th) */
    int literal;
} nsb_gains;

/* A waypoint (static target): pose, set-point speed, path curvature, error circle. */
typedef struct {
    double x, y, th; /* th: Eq. 9 heading, filled by nsb_wp_headings unless fixed */
    double V_T;      /* set-point speed [m/s], > 0 */
    double c_T;      /* path curvature [1/m], 0 for NSbSWR waypoints */
    double E_d;      /* error-circle radius [m] */
    double E_angle;  /* heading tolerance [rad] */
} nsb_waypoint;

/* An obstacle: footprint centre [m], heading [rad], size [m], speed along its heading
 * [m/s]; a moving one's path curvature bounds [1/m] (kappa_lo <= kappa_hi; 0, 0: it keeps
 * its heading): along its path its heading turns by between kappa_lo s and kappa_hi s after
 * s metres. */
typedef struct {
    double x, y, th, length, width, speed;
    double kappa_lo, kappa_hi;
    double s_max; /* > 0: the furthest it may travel along its path [m] (its stop line where
                   * it must yield to the vehicle); <= 0: no bound */
    double turn_lo, turn_hi; /* bounds of how far its heading turns from now along its path
                              * [rad] (-pi <= turn_lo <= 0 <= turn_hi <= pi: its lanes ahead
                              * turn it no further); 0, 0: not given (the curvature alone) */
    int path_n; /* points of its path ahead (fewer than 2: none): the centre line of the
                 * lanes it may use, from its footprint centre on [m] */
    double path_x[NSB_OBS_PATH], path_y[NSB_OBS_PATH];
    double lat;     /* how far its centre may stray from that path now [m] */
    double lat_max; /* how far it may stray at the most [m] (>= lat: the lanes beside it it
                     * may change to; it strays further at NSB_LAT_RATE at the most) */
    double head;    /* how far its heading may stray from its path's [rad], in [0, pi/2] */
} nsb_obstacle;

/* Everything one evaluation of the control law computes. */
typedef struct {
    double d, e_VT, e_th, e_x, e_y, xP; /* errors to the target (SPEC section 2) */
    double V_L;                         /* Lyapunov function (Eq. 3) */
    double B;                           /* closed-form v_b / K_x (Eq. 7) */
    double c_c;                         /* unsaturated curvature command (Eq. 8) */
    double V, gamma;                    /* saturated controls (Eqs. 5-6) */
    int steer_sat, speed_sat;           /* 1 when the clip was active */
} nsb_control_out;

#endif
