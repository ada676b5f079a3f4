#include "plant.h"

#include "nsb_math.h"

void nsb_plant_step(const nsb_limits *lim, nsb_pose *p, double V, double gamma,
                    const double w[3], double h, double *V_applied, double *gamma_applied)
{
    const double Vc = nsb_clip(V, 0.0, lim->V_max);
    const double gc = nsb_clip(gamma, -lim->gamma_max, lim->gamma_max);
    const double w1 = w ? w[0] : 0.0;
    const double w2 = w ? w[1] : 0.0;
    const double w3 = w ? w[2] : 0.0;
    /* With V, gamma and w constant the heading rate is constant, so the motion of the
     * V-part is an exact arc: int_0^h cos(th0 + om t) dt = h cos(th0 + om h/2) sinc(om h/2). */
    const double om = Vc * tan(gc) / lim->l_b + w3;
    const double half = 0.5 * om * h;
    const double s = nsb_sinc(half);
    const double thm = p->th + half;
    p->x += h * (Vc * cos(thm) * s + w1);
    p->y += h * (Vc * sin(thm) * s + w2);
    p->th = nsb_wrap(p->th + om * h);
    if (V_applied) {
        *V_applied = Vc;
    }
    if (gamma_applied) {
        *gamma_applied = gc;
    }
}
