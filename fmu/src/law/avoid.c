/* Limit-cycle avoidance: the orbit, the obstruction test and the double instantiation of
 * the tracking law (avoid.h, avoid.inc). */
#include "avoid.h"

#include <math.h>

#include "nsb_math.h"

#define ASPECT 1.1 /* b over the grown half-width (avoid.h) */

void nsb_orbit_make(nsb_orbit *o, const nsb_obstacle *ob, double q, double mu, double K_h,
                    double V)
{
    o->cx = ob->x;
    o->cy = ob->y;
    o->phi = ob->th;
    o->b = ASPECT * (0.5 * ob->width + q);
    o->a = (0.5 * ob->length + q) / sqrt(1.0 - 1.0 / (ASPECT * ASPECT));
    o->cphi = cos(o->phi);
    o->sphi = sin(o->phi);
    o->ia = 1.0 / o->a;
    o->ib = 1.0 / o->b;
    o->mu = mu;
    o->K_h = K_h;
    o->V = V;
    o->dir = 1;
}

/* p in the normalised obstacle frame (the ellipse is the unit circle there). */
static void normalise(const nsb_orbit *o, double px, double py, double *un, double *vn)
{
    const double dx = px - o->cx, dy = py - o->cy;
    *un = (o->cphi * dx + o->sphi * dy) * o->ia;
    *vn = (o->cphi * dy - o->sphi * dx) * o->ib;
}

double nsb_orbit_gap(const nsb_orbit *o, double px, double py)
{
    double un, vn;
    normalise(o, px, py, &un, &vn);
    const double r = hypot(un, vn);
    const double d = hypot(px - o->cx, py - o->cy);
    return r > 0.0 ? d * (1.0 - 1.0 / r) : -o->b;
}

int nsb_avoid_obstructs(const nsb_orbit *o, const nsb_pose *p, double tx, double ty)
{
    double px, py, qx, qy;
    normalise(o, p->x, p->y, &px, &py);
    normalise(o, tx, ty, &qx, &qy);
    const double dx = qx - px, dy = qy - py;
    const double along = dx * px + dy * py; /* d/ds |P' + s (T' - P')|^2 / 2 at s = 0 */
    if (along >= 0.0) {
        return 0;
    }
    const double L2 = dx * dx + dy * dy;
    double s = L2 > 0.0 ? -along / L2 : 0.0;
    s = s > 1.0 ? 1.0 : s;
    const double cx = px + s * dx, cy = py + s * dy;
    return cx * cx + cy * cy < 1.0;
}

int nsb_avoid_dir(const nsb_orbit *o, const nsb_pose *p, double tx, double ty)
{
    const double cross = (tx - p->x) * (o->cy - p->y) - (ty - p->y) * (o->cx - p->x);
    return cross > 0.0 ? 1 : -1;
}

#define NUM double
#define LAW(name) law_##name##_d
#define ADD(a, b) ((a) + (b))
#define SUB(a, b) ((a) - (b))
#define MUL(a, b) ((a) * (b))
#define SQR(a) ((a) * (a))
#define SIN(a) sin(a)
#define COS(a) cos(a)
#define KON(c) (c)
#define CLIP(a, lo, hi) nsb_clip((a), (lo), (hi))
#define HEADING_ERR(cross, dot) atan2((cross), (dot))
#include "avoid.inc"
#include "law_undef.inc"

double nsb_avoid_steer(const nsb_orbit *o, const nsb_limits *lim, const nsb_pose *p,
                       int *saturated)
{
    const double tg = law_avoid_tg_d(o, lim, p->x, p->y, p->th);
    *saturated = fabs(tg) >= tan(lim->gamma_max);
    return atan(tg);
}
