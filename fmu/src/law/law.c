/* The double-precision instantiation of law.inc: the controller and the plant that the
 * FMUs and the C API simulation run (declared in controller.h and plant.h). */
#include "controller.h"
#include "plant.h"

#include <stddef.h>

#include "nsb_math.h"

/* |sin e_th| below this is taken as this, with its sign, by the literal 1/sin law. */
#define LITERAL_SIN_FLOOR 1e-12
/* |cos e_th| floor: outside Eq. 4 the law is not valid, but it must stay finite. */
#define COS_FLOOR 1e-9

typedef struct {
    double d, e_VT, e_th, e_x, e_y, xP, V_L, B, c_c, V_raw, V, tg, gamma;
} law_out_d;

static inline double floor_cos(double c)
{
    return fabs(c) >= COS_FLOOR ? c : (c < 0.0 ? -COS_FLOOR : COS_FLOOR);
}

static inline double recip_sin(double s)
{
    return fabs(s) >= LITERAL_SIN_FLOOR ? 1.0 / s
                                         : (s < 0.0 ? -1.0 : 1.0) / LITERAL_SIN_FLOOR;
}

static inline double e_vt(double thT, double dy, double dx, double d)
{
    return d <= 1e-9 ? 0.0 : nsb_wrap(thT - atan2(dy, dx));
}

static inline double sin2_vt(double a, double d2)
{
    return d2 <= 1e-18 ? 0.0 : a * a / d2;
}

#define NUM double
#define LAW(name) law_##name##_d
#define LAW_OUT law_out_d
#define ADD(a, b) ((a) + (b))
#define SUB(a, b) ((a) - (b))
#define MUL(a, b) ((a) * (b))
#define DIV(a, b) ((a) / (b))
#define RECIP(a) 0.0
#define DIVR(a, b, rb) ((void)(rb), (a) / (b))
#define NEG(a) (-(a))
#define SQR(a) ((a) * (a))
#define SQRT(a) sqrt(a)
#define SIN(a) sin(a)
#define COS(a) cos(a)
#define TAN(a) tan(a)
#define ATAN(a) atan(a)
#define KON(c) (c)
#define KSIN(c) sin(c)
#define KCOS(c) cos(c)
#define E_VT(thT, dy, dx, d) e_vt((thT), (dy), (dx), (d))
#define WRAP(a) nsb_wrap(a)
#define CLIP(a, lo, hi) nsb_clip((a), (lo), (hi))
#define CLIPR(a, lo, hi, k) nsb_clip((a), (lo), (hi))
#define CLIP_IN(a, lo, hi) nsb_clip((a), (lo), (hi))
#define SINC(a) nsb_sinc(a)
#define FLOOR_COS(a) floor_cos(a)
#define RECIP_SIN(s) recip_sin(s)
#define REG(s, e2, k) ((k) == 0 ? (s) / ((s) * (s) + (e2)) : (s) * (s) / ((s) * (s) + (e2)))
#define SIN2_VT(a, d2) sin2_vt((a), (d2))
#include "law.inc"
#include "law_undef.inc"

void nsb_control(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                 const nsb_pose *p, nsb_control_out *out)
{
    law_out_d o;
    law_control_d(g, lim, t, p->x, p->y, p->th, &o, NULL);
    out->d = o.d;
    out->e_VT = o.e_VT;
    out->e_th = o.e_th;
    out->e_x = o.e_x;
    out->e_y = o.e_y;
    out->xP = o.xP;
    out->V_L = o.V_L;
    out->B = o.B;
    out->c_c = o.c_c;
    out->V = o.V;
    out->gamma = o.gamma;
    out->speed_sat = o.V != o.V_raw;
    const double c_max = tan(lim->gamma_max) / lim->l_b;
    out->steer_sat = o.c_c < -c_max || o.c_c > c_max;
}

void nsb_errors(const nsb_waypoint *t, const nsb_pose *p, nsb_control_out *out)
{
    const double dx = t->x - p->x;
    const double dy = t->y - p->y;
    const double ct = cos(p->th), st = sin(p->th);
    out->d = sqrt(dx * dx + dy * dy);
    out->e_VT = e_vt(t->th, dy, dx, out->d);
    out->e_th = nsb_wrap(t->th - p->th);
    out->e_x = ct * dx + st * dy;
    out->e_y = ct * dy - st * dx;
    out->xP = -(cos(t->th) * dx + sin(t->th) * dy);
}

double nsb_speed_follow(double V_prev, double V_cmd, double a, double b, double V_max,
                        double h)
{
    const double lo = nsb_clip(V_prev - b * h, 0.0, V_max);
    const double hi = nsb_clip(V_prev + a * h, 0.0, V_max);
    return nsb_clip(nsb_clip(V_cmd, 0.0, V_max), lo, hi);
}

void nsb_plant_step(const nsb_limits *lim, nsb_pose *p, double V, double gamma,
                    const double w[3], double h, double *V_applied, double *gamma_applied)
{
    const double w1 = w ? w[0] : 0.0, w2 = w ? w[1] : 0.0, w3 = w ? w[2] : 0.0;
    const double gc = nsb_clip(gamma, -lim->gamma_max, lim->gamma_max);
    law_arc_d(lim, &p->x, &p->y, &p->th, V, tan(gc), w1, w2, w3, h);
    p->th = nsb_wrap(p->th);
    if (V_applied) {
        *V_applied = nsb_clip(V, 0.0, lim->V_max);
    }
    if (gamma_applied) {
        *gamma_applied = nsb_clip(gamma, -lim->gamma_max, lim->gamma_max);
    }
}
