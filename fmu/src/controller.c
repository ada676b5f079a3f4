#include "controller.h"

#include "nsb_math.h"

/* |sin e_th| below this is treated as this, with its sign, in the literal 1/sin law. */
#define LITERAL_SIN_FLOOR 1e-12
/* |cos e_th| floor: outside Eq. 4 the law is not valid, but it must stay finite. */
#define COS_FLOOR 1e-9

void nsb_errors(const nsb_waypoint *t, const nsb_pose *p, nsb_control_out *out)
{
    const double dx = t->x - p->x;
    const double dy = t->y - p->y;
    const double d = hypot(dx, dy);
    const double ct = cos(p->th), st = sin(p->th);
    out->d = d;
    out->e_VT = d <= 1e-9 ? 0.0 : nsb_wrap(t->th - atan2(dy, dx));
    out->e_th = nsb_wrap(t->th - p->th);
    out->e_x = ct * dx + st * dy;  /* target in the vehicle frame */
    out->e_y = -st * dx + ct * dy;
    out->xP = -(cos(t->th) * dx + sin(t->th) * dy); /* vehicle abscissa in the waypoint frame */
}

void nsb_control(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                 const nsb_pose *p, nsb_control_out *out)
{
    nsb_errors(t, p, out);
    const double d = out->d, d2 = d * d;
    const double s = sin(out->e_th);
    double co = cos(out->e_th);
    const double sv = sin(out->e_VT), cv = cos(out->e_VT);
    const double sv2 = sv * sv;
    const double cT = t->c_T;

    out->V_L = 0.5 * d2 * (g->K_d + g->K_l * sv2) + g->K_o * (1.0 - co);

    if (fabs(co) < COS_FLOOR) {
        co = co < 0.0 ? -COS_FLOOR : COS_FLOOR;
    }
    double gs; /* the regularised (or guarded literal) 1/sin(e_th) */
    if (g->literal) {
        double sf = s;
        if (fabs(sf) < LITERAL_SIN_FLOOR) {
            sf = sf < 0.0 ? -LITERAL_SIN_FLOOR : LITERAL_SIN_FLOOR;
        }
        gs = 1.0 / sf;
    } else {
        gs = s / (s * s + g->eps * g->eps);
    }
    const double sg = s * gs;

    const double c_c = cT / co
                       + g->K_l * d2 * cT * sv * cv * gs / (g->K_o * co)
                       + g->K_th * s / co
                       + (g->K_d * out->e_y - g->K_l * d * sv * co) / (g->K_o * co)
                       + g->K_VT * sv2 * gs / co;
    const double B = (g->K_d * d * cv + g->K_o * g->K_th * s * s + g->K_o * g->K_VT * sv2 * sg
                      + g->K_o * cT * s + g->K_l * cT * d2 * sv * cv * sg) / co;
    out->c_c = c_c;
    out->B = B;

    const double Vraw = t->V_T * co + g->K_x * B;
    out->V = nsb_clip(Vraw, 0.0, lim->V_max);
    out->speed_sat = out->V != Vraw;

    const double c_max = tan(lim->gamma_max) / lim->l_b;
    const double cc = nsb_clip(c_c, -c_max, c_max);
    out->steer_sat = cc != c_c;
    out->gamma = atan(lim->l_b * cc);
}
