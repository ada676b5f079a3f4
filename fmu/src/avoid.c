/* Limit-cycle obstacle avoidance: the orbit field and its heading tracking (avoid.h). */
#include "avoid.h"

#include <math.h>

#include "nsb_math.h"

int nsb_avoid_obstructs(const nsb_pose *p, double tx, double ty, double cx, double cy,
                        double R)
{
    const double dx = tx - p->x, dy = ty - p->y;
    const double px = p->x - cx, py = p->y - cy;
    const double along = dx * px + dy * py; /* d/ds |P + s (T - P) - C|^2 / 2 at s = 0 */
    if (along >= 0.0) {
        return 0;
    }
    const double L2 = dx * dx + dy * dy;
    double s = L2 > 0.0 ? -along / L2 : 0.0;
    s = s > 1.0 ? 1.0 : s;
    const double qx = px + s * dx, qy = py + s * dy;
    return qx * qx + qy * qy < R * R;
}

int nsb_avoid_dir(const nsb_pose *p, double tx, double ty, double cx, double cy)
{
    const double cross = (tx - p->x) * (cy - p->y) - (ty - p->y) * (cx - p->x);
    return cross > 0.0 ? 1 : -1;
}

double nsb_avoid_heading(const nsb_pose *p, double cx, double cy, double R, double mu, int dir)
{
    const double xs = p->x - cx, ys = p->y - cy;
    const double g = mu * (R * R - xs * xs - ys * ys);
    return atan2(dir * xs + g * ys, -dir * ys + g * xs);
}

double nsb_avoid_steer(const nsb_limits *lim, const nsb_pose *p, double theta_d, double K_h,
                       double V, int *saturated)
{
    const double e = nsb_wrap(theta_d - p->th);
    double g = atan(lim->l_b * K_h * e / (V > 1e-3 ? V : 1e-3));
    *saturated = fabs(g) > lim->gamma_max;
    if (*saturated) {
        g = g > 0.0 ? lim->gamma_max : -lim->gamma_max;
    }
    return g;
}
