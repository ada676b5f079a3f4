/* The fail-safe's plans (failsafe.h): the path-holding braking plan, and the plan through a
 * junction box to a stop beyond it; whether a stand-still ends in the box. */
#include "failsafe.h"

#include <math.h>
#include <stddef.h>

#include "controller.h"
#include "plant.h"

/* The steering of a plan's sample at nominal pose q: tg0 when given (not NaN), else the
 * avoidance law's on the orbit, or the control law's (the navigator nv switches targets as
 * the law would; done: straight on); clipped to the steering limit. *V_law, when asked,
 * gets the law's speed command there. */
static double plan_tg(nsb_nav *nv, const nsb_orbit *orbit, const nsb_pose *q, double tg0,
                      double *V_law)
{
    const double tg_max = tan(nv->lim.gamma_max);
    double tg = tg0;
    nsb_control_out out;
    out.V = 0.0;
    if (isnan(tg0) && orbit) {
        int sat;
        tg = tan(nsb_avoid_steer(orbit, &nv->lim, q, &sat));
        out.V = orbit->V;
    } else if (isnan(tg0) || V_law) {
        nsb_nav_sample(nv, q, &out); /* done: gamma 0, straight on */
        tg = isnan(tg0) ? tan(out.gamma) : tg0;
    }
    if (V_law) {
        *V_law = out.V;
    }
    return tg < -tg_max ? -tg_max : (tg > tg_max ? tg_max : tg);
}

int nsb_fs_make(const nsb_nav *nav, const nsb_orbit *orbit, const nsb_pose *p, double V0,
                double tg0, double b, double dt, nsb_fs_plan *plan)
{
    if (!nav || !p || !plan || !(b > 0.0) || !(dt > 0.0) || !(V0 >= 0.0) ||
        !(V0 <= nav->lim.V_max) || !isfinite(p->x + p->y + p->th)) {
        return -1;
    }
    nsb_nav nv = *nav; /* the plan's own target sequence */
    nsb_pose q = *p;
    double V = V0;
    int n = 0;
    while (V > 0.0) {
        if (n == NSB_FS_MAX) {
            return -1;
        }
        const double tg = plan_tg(&nv, orbit, &q, n == 0 ? tg0 : NAN, NULL);
        plan->V[n] = V;
        plan->tg[n] = tg;
        nsb_plant_step(&nav->lim, &q, V, atan(tg), NULL, dt, NULL, NULL);
        n++;
        V = nsb_speed_follow(V, 0.0, INFINITY, b, nav->lim.V_max, dt);
    }
    plan->n = n;
    return n;
}

/* Whether the footprint at pose q meets the junction box. */
static int meets_box(const nsb_fs_spec *sp, const nsb_pose *q)
{
    nsb_pt fp[4];
    const double c = cos(q->th), s = sin(q->th), f = sp->fp.length - sp->fp.rear;
    const double u[4] = {-sp->fp.rear, f, f, -sp->fp.rear};
    const double w[4] = {-0.5 * sp->fp.width, -0.5 * sp->fp.width, 0.5 * sp->fp.width,
                         0.5 * sp->fp.width};
    for (int i = 0; i < 4; i++) {
        fp[i].x = q->x + c * u[i] - s * w[i];
        fp[i].y = q->y + s * u[i] + c * w[i];
    }
    return geo_convex_intersect(fp, 4, sp->box, sp->box_n);
}

int nsb_fs_make_through(const nsb_fs_spec *sp, const nsb_nav *nav, const nsb_orbit *orbit,
                        const nsb_pose *p, double V0, double tg0, nsb_fs_plan *plan)
{
    if (!sp || !nav || !p || !plan || !(sp->b > 0.0) || !(sp->a > 0.0) || !(sp->dt > 0.0) ||
        !(V0 >= 0.0) || !(V0 <= nav->lim.V_max) || !isfinite(p->x + p->y + p->th) ||
        sp->box_n < 3 || !sp->box) {
        return -1;
    }
    nsb_nav nv = *nav;
    nsb_pose q = *p;
    double V = V0;
    int n = 0, entered = meets_box(sp, &q), left = 0;
    while (V > 0.0 || !left) {
        if (n == NSB_FS_MAX) {
            return -1; /* still in (or not yet through) the box after NSB_FS_MAX samples */
        }
        double V_law = 0.0;
        const double tg = plan_tg(&nv, orbit, &q, n == 0 ? tg0 : NAN, &V_law);
        plan->V[n] = V;
        plan->tg[n] = tg;
        nsb_plant_step(&nav->lim, &q, V, atan(tg), NULL, sp->dt, NULL, NULL);
        n++;
        const int in = meets_box(sp, &q);
        entered |= in;
        left |= entered && !in;
        /* through the box at the law's speed (at least creeping on), then a stop */
        const double want = left ? 0.0 : fmax(V_law, 0.5);
        V = nsb_speed_follow(V, want, sp->a, sp->b, nav->lim.V_max, sp->dt);
    }
    plan->n = n;
    return n;
}

int nsb_fs_make_drive(const nsb_fs_spec *sp, const nsb_nav *nav, const nsb_pose *p, double V0,
                      double dist, nsb_fs_plan *plan)
{
    if (!sp || !nav || !p || !plan || !(sp->b > 0.0) || !(sp->a > 0.0) || !(sp->dt > 0.0) ||
        !(V0 >= 0.0) || !(V0 <= nav->lim.V_max) || !isfinite(p->x + p->y + p->th) ||
        !(dist >= 0.0) || !isfinite(dist)) {
        return -1;
    }
    nsb_nav nv = *nav;
    nsb_pose q = *p;
    double V = V0, s = 0.0;
    int n = 0;
    while (V > 0.0 || s < dist) {
        if (n == NSB_FS_MAX) {
            return -1;
        }
        double V_law = 0.0;
        const double tg = plan_tg(&nv, NULL, &q, NAN, &V_law);
        plan->V[n] = V;
        plan->tg[n] = tg;
        nsb_plant_step(&nav->lim, &q, V, atan(tg), NULL, sp->dt, NULL, NULL);
        n++;
        s += V * sp->dt;
        const double want = s >= dist ? 0.0 : fmax(V_law, 1.0);
        V = nsb_speed_follow(V, want, sp->a, sp->b, nav->lim.V_max, sp->dt);
    }
    plan->n = n;
    return n;
}

int nsb_fs_ends_in_box(const nsb_fs_spec *sp, const nsb_fs_result *r)
{
    if (!sp || !r || sp->box_n < 3 || !sp->box) {
        return 0;
    }
    nsb_pt hull[12];
    const int h = geo_footprint_hull(&sp->fp, r->end[0], r->end[1], r->end[2], hull);
    return h == 0 || geo_convex_intersect(hull, h, sp->box, sp->box_n);
}
