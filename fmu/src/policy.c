/* What acts on a prediction (policy.h). */
#include "policy.h"

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "adapt.h"

void nsb_policy_check(const nsb_env *e, const nsb_reach_result *res, const nsb_motion *mv,
                      nsb_risk *rk)
{
    nsb_motion m = *mv;
    m.steps = res->steps < NSB_POLICY_HORIZON ? res->steps : NSB_POLICY_HORIZON;
    if (res->hull_n < 1 || nsb_risk_check(res->hull, res->hull_n, e->left, e->nl, e->right,
                                          e->nr, e->obs, e->no, e->LD, &m, rk) != 0) {
        memset(rk, 0, sizeof *rk);
        rk->obstacle = -1;
        for (int k = 0; k < 3; k++) {
            rk->clear[k] = NAN;
        }
    }
}

/* Which predictions act (docs/method.md): a reachable space that enters an obstacle grown
 * by LD, or crosses the road border itself, is a risk the ego must not drive into; one that
 * only enters the road's LD margin is reported (and adapts K_theta, Algorithm 3) but acts
 * no further. Whether rk's prediction acts: rk as reported, and the borders again with no
 * margin when rk entered one. */
int nsb_policy_acts(const nsb_env *e, const nsb_reach_result *res, const nsb_motion *mv,
                    const nsb_risk *rk)
{
    if (!rk->risk) {
        return 0;
    }
    if (rk->kind == NSB_RISK_OBSTACLE) {
        return 1; /* the deepest entry is an obstacle's: grown by LD, it acts */
    }
    nsb_env road = *e; /* the borders themselves; the obstacles on their own */
    road.LD = 0.0;
    road.no = 0;
    nsb_risk r0;
    nsb_policy_check(&road, res, mv, &r0);
    if (r0.risk) {
        return 1;
    }
    if (e->no == 0) {
        return 0;
    }
    nsb_env obs = *e;
    obs.nl = obs.nr = 0;
    nsb_policy_check(&obs, res, mv, &r0);
    return r0.risk;
}

/* The check while avoiding: the one hull of the segment would cover the obstacle it goes
 * around, so the road limits are checked on the hull and every obstacle step by step on the
 * footprints of the inter-sample boxes (a static one as it stands). Returns whether the
 * prediction acts (nsb_policy_acts(): an obstacle grown by LD or a border itself). */
int nsb_policy_check_avoid(const nsb_env *e, const nsb_reach_result *res,
                           const nsb_motion *mv, nsb_risk *rk)
{
    nsb_motion m = *mv;
    m.steps = res->steps < NSB_POLICY_HORIZON ? res->steps : NSB_POLICY_HORIZON;
    nsb_env road = *e; /* the road alone: its obstacles are checked below */
    road.no = 0;
    nsb_policy_check(&road, res, mv, rk);
    const nsb_risk road_rk = *rk;
    int obstacle_hit = 0;
    rk->obstacle = -1;
    for (int j = 0; j < e->no; j++) {
        nsb_obstacle o = e->obs[j];
        nsb_motion mj = m;
        const int moving = fabs(o.speed) > 0.1;
        if (!moving) {
            o.speed = 0.0;
            mj.a_max = 0.0;
        }
        int f, l;
        double cl;
        nsb_pt a, b;
        if (nsb_risk_moving(&mj, &o, e->LD, &f, &l, &cl, &a, &b) > 0) {
            if (!rk->risk || -cl > rk->depth) {
                rk->kind = NSB_RISK_OBSTACLE;
                rk->depth = -cl;
                rk->first_step = moving ? f : -1;
                rk->last_step = moving ? l : -1;
            }
            rk->risk = 1;
        }
        if (rk->obstacle < 0 || cl < rk->clear[2]) {
            rk->obstacle = j;
            rk->clear[2] = cl, rk->a[2] = a, rk->b[2] = b;
        }
        obstacle_hit |= cl <= 0.0;
    }
    if (obstacle_hit) {
        return 1;
    }
    if (!road_rk.risk) {
        return 0;
    }
    nsb_env bare = road; /* the borders themselves */
    bare.LD = 0.0;
    nsb_risk r0;
    nsb_policy_check(&bare, res, mv, &r0);
    return r0.risk;
}

/* theta_R of a prediction: the border the deepest entry crossed (LD-offset boundary, or the
 * grown obstacle rectangle), I2 its deepest hull vertex. */
double nsb_policy_theta_R(const nsb_env *e, const nsb_reach_result *res, const nsb_risk *rk,
                          const nsb_pose *p)
{
    nsb_pt border[NSB_MAX_BND];
    int nb = 0, closed = 0;
    if (rk->kind == NSB_RISK_LEFT) {
        geo_polyline_offset(e->left, e->nl, -e->LD, border);
        nb = e->nl;
    } else if (rk->kind == NSB_RISK_RIGHT) {
        geo_polyline_offset(e->right, e->nr, e->LD, border);
        nb = e->nr;
    } else if (rk->kind == NSB_RISK_OBSTACLE && rk->obstacle >= 0) {
        const nsb_obstacle *o = &e->obs[rk->obstacle];
        geo_rect(o->x, o->y, o->th, o->length, o->width, e->LD, border);
        nb = 4, closed = 1;
    }
    if (nb < 2) {
        return 0.0;
    }
    const nsb_pt C0 = {p->x, p->y};
    const nsb_pt Cf = {iv_mid(res->last_box[0]), iv_mid(res->last_box[1])};
    /* I2: the hull vertex deepest beyond that border */
    nsb_pt I2 = rk->a[rk->kind - 1];
    if (rk->kind == NSB_RISK_OBSTACLE) {
        double deepest = -INFINITY;
        for (int i = 0; i < res->hull_n; i++) {
            const nsb_pt q = res->hull[i];
            double d = INFINITY; /* depth inside the rectangle: min over its edges */
            for (int k = 0; k < 4; k++) {
                const nsb_pt a = border[k], b = border[(k + 1) % 4];
                const double v = ((b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x)) /
                                 hypot(b.x - a.x, b.y - a.y);
                d = v < d ? v : d;
            }
            if (d > deepest) {
                deepest = d, I2 = q;
            }
        }
    }
    return nsb_theta_R(res->hull, res->hull_n, C0, Cf, I2, border, nb, closed);
}




int nsb_policy_stop(void *ctx, const nsb_pt *hull, int n, int steps, char *why, size_t nwhy)
{
    (void)steps;
    const nsb_policy_stop_ctx *c = ctx;
    const nsb_env *e = c->env;
    const double d = nsb_risk_entry_depth(hull, n, e->left, e->nl, e->right, e->nr, e->obs,
                                          e->no, e->LD);
    if (!(d > 0.0 && d >= c->best)) {
        return 0;
    }
    snprintf(why, nwhy, "stopped: the reachable space so far enters %.3f m deep (best %.3f m)",
             d, c->best);
    return 1;
}
