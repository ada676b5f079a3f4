/* The fail-safe's decision of each sample (failsafe.h nsb_fs_decide): the command with a
 * verified stop after it, the speed held, braking now, the held plan, or emergency
 * braking; and the junction box's rule (no stand-still in it, entered only through it). */
#include "failsafe.h"
#include "failsafe_int.h"

#include <math.h>
#include <string.h>

#include "controller.h"
#include "plant.h"

/* Whether moving obstacle o, turning as its turn bounds allow (given: not both 0), comes to
 * drive within 60 degrees of heading th. */
static int follows_after_turning(const nsb_obstacle *o, double th)
{
    if (o->turn_lo == 0.0 && o->turn_hi == 0.0) {
        return 0;
    }
    const double d = remainder(th - o->th, 2.0 * 3.14159265358979323846); /* the turn asked */
    return cos(d - fmin(fmax(d, o->turn_lo), o->turn_hi)) > 0.5;
}

/* Whether moving obstacle o will follow a vehicle standing at pose e: its centre behind e,
 * driving e's way now or once its lanes turn it (its turn bounds, when given). */
static int follows_lanes(const nsb_pose *e, const nsb_obstacle *o)
{
    const int behind = (o->x - e->x) * cos(e->th) + (o->y - e->y) * sin(e->th) < 0.0;
    return behind && o->speed > 0.0 &&
           (cos(o->th - e->th) > 0.5 || follows_after_turning(o, e->th));
}

/* Whether standing in box end from t0 on for sp->hold seconds is clear (sp->margin) of the
 * occupancy of every moving obstacle that does not follow the vehicle (one driving its way,
 * within 60 degrees of its heading, from behind it). One behind it whose lanes turn it in
 * behind the vehicle (a car on the ring of a roundabout the vehicle enters) counts as far
 * as it goes reacting and stopping (with follow_b; nsb_fs_follower_reach): the vehicle
 * has cut in front of it. When it is not clear, r says so: not verified, held_up, the
 * obstacle met. */
#define HOLD_BLOCKS 8
int nsb_fs_hold_clear(const nsb_fs_spec *sp, double t0, const nsb_obstacle *obs, int no,
                      nsb_fs_result *r)
{
    if (!(sp->hold > 0.0)) {
        return 1;
    }
    nsb_iv E[3]; /* standing, it may still drift with the disturbance */
    for (int i = 0; i < 3; i++) {
        const double w = iv_mul_up(sp->w_bound[i], sp->hold);
        E[i] = iv_add(r->end[i], iv(-w, w));
    }
    nsb_pt hull[12];
    const int h = geo_footprint_hull(&sp->fp, E[0], E[1], E[2], hull);
    if (h == 0) {
        return 0;
    }
    const double th = 0.5 * (E[2].lo + E[2].hi);
    const double cx = 0.5 * (E[0].lo + E[0].hi), cy = 0.5 * (E[1].lo + E[1].hi);
    for (int j = 0; j < no; j++) {
        nsb_obstacle o = obs[j];
        if (!NSB_MOVING(&o)) {
            continue;
        }
        const nsb_pose e = {cx, cy, th};
        if (cos(o.th - th) > 0.5 && (o.x - cx) * cos(th) + (o.y - cy) * sin(th) < 0.0) {
            continue; /* a follower */
        }
        if (sp->follow_b > 0.0 && follows_lanes(&e, &o)) {
            /* its lanes turn it in behind the stand-still: the vehicle will have cut in
             * front of it, so it has room to react and stop (RSS), no more */
            const double reach = nsb_fs_follower_reach(sp, o.speed);
            o.s_max = o.s_max > 0.0 ? fmin(o.s_max, reach) : reach;
        }
        for (int k = 0; k < HOLD_BLOCKS; k++) {
            nsb_pt rect[NSB_OCC_PIECES][4];
            const double ta = t0 + k * sp->hold / HOLD_BLOCKS;
            const int nr = nsb_occupancy_pieces(&o, ta, ta + sp->hold / HOLD_BLOCKS, sp->obs_a_max,
                                                sp->margin, rect);
            int meets = 0;
            for (int p = 0; p < nr && !meets; p++) {
                meets = geo_convex_intersect(hull, h, rect[p], 4);
            }
            if (meets) {
                r->verified = 0;
                r->held_up = 1;
                r->kind = NSB_RISK_OBSTACLE;
                r->obstacle = j;
                return 0;
            }
        }
    }
    return 1;
}

static int checked(const nsb_fs_spec *sp, const nsb_iv x0[3], const nsb_pose *c,
                   const nsb_fs_plan *plan, int from, const nsb_pt *left, int nl,
                   const nsb_pt *right, int nr, const nsb_obstacle *obs, int no,
                   nsb_fs_result *r)
{
    return nsb_fs_check_plan(sp, x0, c, plan, from, left, nl, right, nr, obs, no, r) == 0 &&
           r->verified;
}

/* A plan that fails the margin only because the vehicle is inside it already: its swept
 * space comes no closer to anything than the box where it stands (and that is still clear
 * of the obstacles and borders themselves by NO_CLOSER_KEEP), so it may move on, out of
 * the margin or along it, instead of standing still there for ever. */
#define NO_CLOSER_KEEP 0.02 /* m */
#define NO_CLOSER_TOL 1e-5  /* m: the enclosure's own slack (1e-6 footprint margin, rounding) */
static int no_closer(const nsb_fs_spec *sp, const nsb_iv x0[3], const nsb_pose *c,
                     const nsb_pt *left, int nl, const nsb_pt *right, int nr,
                     const nsb_obstacle *obs, int no, const nsb_fs_result *moved)
{
    if (moved->verified || !(moved->clearance > -sp->margin + NO_CLOSER_KEEP)) {
        return 0;
    }
    nsb_fs_plan standing;
    standing.n = 0;
    nsb_fs_result here;
    return nsb_fs_check_plan(sp, x0, c, &standing, 0, left, nl, right, nr, obs, no, &here) == 0 &&
           !here.verified && moved->clearance >= here.clearance - NO_CLOSER_TOL;
}

/* The surroundings of one decision, checked against: the borders and the obstacles. */
typedef struct {
    const nsb_pt *left, *right;
    int nl, nr;
    const nsb_obstacle *obs;
    int no;
} fs_world;

/* The plan in scratch from here verifies (or, inside the margin already, comes no closer to
 * anything), r its check. */
static int plan_ok(const nsb_fs_spec *sp, const nsb_iv x0[3], const nsb_pose *c,
                   const nsb_fs_plan *plan, const fs_world *w, nsb_fs_result *r)
{
    return checked(sp, x0, c, plan, 0, w->left, w->nl, w->right, w->nr, w->obs, w->no, r) ||
           no_closer(sp, x0, c, w->left, w->nl, w->right, w->nr, w->obs, w->no, r);
}

/* The nominal pose where a plan from c ends (its commands driven by the plant). */
static nsb_pose plan_end(const nsb_pose *c, const nsb_fs_plan *plan, const nsb_limits *lim,
                         double dt)
{
    nsb_pose p = *c;
    for (int j = 0; j < plan->n; j++) {
        nsb_plant_step(lim, &p, plan->V[j], atan(plan->tg[j]), NULL, dt, NULL, NULL);
    }
    return p;
}

/* The obstacles for a plan through the junction box that merges into a stream (a
 * roundabout's ring, a priority road): a moving one that the plan's end leaves behind the
 * vehicle, driving its way there (now, or once its lanes turn it: follows_after_turning),
 * and that is not following it already, has the vehicle cut in front of it: it is checked
 * as far as it goes reacting and stopping (nsb_fs_follower_reach, as a lane change's
 * follower is), no further. The others as given. In buf when any changes. */
static const nsb_obstacle *cut_in_at_end(const nsb_fs_spec *sp, const nsb_pose *c,
                                         const nsb_fs_plan *plan, const nsb_limits *lim,
                                         const nsb_obstacle *obs, int no, nsb_obstacle *buf)
{
    if (!(sp->follow_b > 0.0) || no <= 0) {
        return obs;
    }
    const nsb_pose e = plan_end(c, plan, lim, sp->dt);
    int changed = 0;
    for (int j = 0; j < no; j++) {
        buf[j] = obs[j];
        const nsb_obstacle *o = &obs[j];
        if (!NSB_MOVING(o) || nsb_fs_follows(c, o) || !follows_lanes(&e, o)) {
            continue;
        }
        const double reach = nsb_fs_follower_reach(sp, o->speed);
        buf[j].s_max = o->s_max > 0.0 ? fmin(o->s_max, reach) : reach;
        changed = 1;
    }
    return changed ? buf : obs;
}

/* A plan through the junction box from the command (V0, tg0) to a stop beyond it, clear of
 * the obstacles (moving ones by their occupancy) with the stand-still after it clear for
 * sp->hold: the way out is free of the traffic. Not of the road borders: an open-loop
 * enclosure over the tens of metres through a junction grows by the heading disturbance
 * times the distance (1.3 m a side over 21 m at 0.5 deg/s), while the law that drives
 * there keeps the vehicle on its path and the monitor verifies its reachable space against
 * the borders; the command's own stop is still checked against them. */
static int through_ok(const nsb_fs_spec *sp, const nsb_nav *nav, const nsb_orbit *orbit,
                      const nsb_iv x0[3], const nsb_pose *c, double V0, double tg0,
                      const fs_world *w, nsb_fs_plan *scratch, nsb_fs_result *r)
{
    if (nsb_fs_make_through(sp, nav, orbit, c, V0, tg0, scratch) < 0) {
        return 0;
    }
    nsb_obstacle buf[NSB_MAX_OBS];
    const nsb_obstacle *obs = cut_in_at_end(sp, c, scratch, &nav->lim, w->obs, w->no, buf);
    const fs_world traffic = {NULL, NULL, 0, 0, obs, w->no};
    return plan_ok(sp, x0, c, scratch, &traffic, r) &&
           nsb_fs_hold_clear(sp, r->t_stop, obs, w->no, r) && !nsb_fs_ends_in_box(sp, r);
}

/* The command (V0, tg0) followed by a verified stop that the moving obstacles leave alone
 * for sp->hold (A); a stop that would end in the junction box, or one that traffic may come
 * to while it stands there, does not count: then, with a junction box ahead, the command
 * goes only if a plan through the box verifies (the way out clear). */
static int command_ok(const nsb_fs_spec *sp, const nsb_nav *nav, const nsb_orbit *orbit,
                      const nsb_iv x0[3], const nsb_pose *c, double V0, double tg0,
                      const fs_world *w, nsb_fs_plan *scratch, nsb_fs_result *r, int *through)
{
    *through = 0;
    if (nsb_fs_make(nav, orbit, c, V0, tg0, sp->b, sp->dt, scratch) < 0 ||
        !plan_ok(sp, x0, c, scratch, w, r)) {
        return 0;
    }
    const int clear = nsb_fs_hold_clear(sp, r->t_stop, w->obs, w->no, r);
    if (clear && !nsb_fs_ends_in_box(sp, r)) {
        return 1;
    }
    if (!clear && !(sp->box && sp->box_n >= 3)) {
        return 0;
    }
    /* a stop in the junction box, or one where crossing traffic may come (at a
     * roundabout's entry): the command goes if a plan through the box verifies */
    const nsb_fs_result stopped = *r;
    if (through_ok(sp, nav, orbit, x0, c, V0, tg0, w, scratch, r)) {
        return *through = 1;
    }
    if (!clear) {
        *r = stopped; /* what held it up: the stop's */
    }
    return 0;
}

/* B: braking now along the law's path from speed Vb, when it verifies and does not end in
 * the junction box, or else a plan through the box from Vb (*through set). A verified stop
 * that ends in the box is left in scratch and r with *in_box set (B', the last resort
 * before standing or emergency braking). */
static int stop_ok(const nsb_fs_spec *sp, const nsb_nav *nav, const nsb_orbit *orbit,
                   const nsb_iv x0[3], const nsb_pose *c, double Vb, const fs_world *w,
                   nsb_fs_plan *scratch, nsb_fs_result *r, int *through, int *in_box)
{
    *through = *in_box = 0;
    if (nsb_fs_make(nav, orbit, c, Vb, NAN, sp->b, sp->dt, scratch) < 0 ||
        !plan_ok(sp, x0, c, scratch, w, r)) {
        return 0;
    }
    if (!nsb_fs_ends_in_box(sp, r)) {
        return 1;
    }
    nsb_fs_plan stop = *scratch;
    const nsb_fs_result braked = *r;
    if (through_ok(sp, nav, orbit, x0, c, Vb, NAN, w, scratch, r)) {
        *through = 1;
        return 1;
    }
    *scratch = stop, *r = braked, *in_box = 1;
    return 0;
}

/* C: the held plan's next sample goes on while the vehicle follows it (its last sample was
 * the command sent) and the rest keeps 2 cm from the things themselves (a plan through the
 * junction box: verified against the traffic, as when it was made). */
static int held_ok(const nsb_fs_spec *sp, const nsb_iv x0[3], const nsb_pose *c,
                   const nsb_fs_state *st, const fs_world *w, nsb_fs_result *r)
{
    const int hf = st->from;
    if (!(hf >= 1 && hf < st->held.n && st->held.V[hf - 1] == st->V_prev)) {
        return 0;
    }
    const fs_world traffic = {NULL, NULL, 0, 0, w->obs, w->no};
    const fs_world *ww = st->through ? &traffic : w;
    return checked(sp, x0, c, &st->held, hf, ww->left, ww->nl, ww->right, ww->nr, ww->obs,
                   ww->no, r) ||
           (!st->through && r->clearance > -sp->margin + NO_CLOSER_KEEP);
}

int nsb_fs_decide(const nsb_fs_spec *sp, const nsb_nav *nav, const nsb_orbit *orbit,
                  const nsb_iv x0[3],
                  const nsb_pose *c, double V, double tg, double b_emergency,
                  const nsb_pt *left, int nl, const nsb_pt *right, int nr,
                  const nsb_obstacle *obs, int no, nsb_fs_plan *scratch, nsb_fs_state *st,
                  nsb_fs_decision *d)
{
    if (!d) {
        return -1;
    }
    memset(d, 0, sizeof *d);
    nsb_fs_not_verified(&d->first);
    nsb_fs_not_verified(&d->last);
    d->mode = NSB_FS_EMERGENCY;
    if (!sp || !nav || !x0 || !c || !scratch || !st || !nsb_fs_spec_ok(sp) || !isfinite(V + tg) ||
        !(b_emergency > 0.0) || st->from < 0 || st->held.n < 0 || st->held.n > NSB_FS_MAX) {
        return -1;
    }
    nsb_obstacle buf[NSB_MAX_OBS]; /* static ones with their wider berth, if asked */
    obs = nsb_fs_widened(sp, c, obs, no, 0, buf);
    if (!obs && no != 0) {
        return -1;
    }
    const fs_world w = {left, right, nl, nr, obs, no};
    const double dt = sp->dt;
    int hold = 0, through = 0, in_box = 0; /* the plan in scratch becomes the held one */
    const int hf = st->from;
    const double Vb = nsb_speed_follow(st->V_prev, 0.0, INFINITY, sp->b, sp->lim.V_max, dt);
    if (command_ok(sp, nav, orbit, x0, c, V, tg, &w, scratch, &d->first, &through)) {
        /* A: the command, then a verified stop (or, already inside the margin, one that
         * comes no closer to anything than standing where it is), or a plan through the
         * junction box */
        d->mode = NSB_FS_NOMINAL, d->V = V, d->tg = tg, d->last = d->first, hold = 1;
    } else if (V > st->V_prev && st->V_prev > 0.0 &&
               command_ok(sp, nav, orbit, x0, c, st->V_prev, tg, &w, scratch, &d->last,
                          &through)) {
        /* A': the law asks for more speed than verifies; its steering at the speed already
         * reached, then a verified stop (the speed is held, not sawn between accelerating
         * and braking) */
        d->mode = NSB_FS_NOMINAL, d->V = st->V_prev, d->tg = tg, d->first = d->last, hold = 1;
    } else if (stop_ok(sp, nav, orbit, x0, c, Vb, &w, scratch, &d->last, &through, &in_box)) {
        /* B: a stop from here along the law's path (or through the junction box) */
        d->mode = NSB_FS_BRAKE, hold = 1;
        d->V = scratch->n > 0 ? scratch->V[0] : 0.0;
        d->tg = scratch->n > 0 ? scratch->tg[0] : st->tg_prev;
    } else if (held_ok(sp, x0, c, st, &w, &d->last)) {
        /* C: the held plan goes on while it keeps clear of the things themselves (its margin
         * may be eaten into: braking harder for a millimetre of margin is the worse risk) */
        d->mode = NSB_FS_BRAKE, d->V = st->held.V[hf], d->tg = st->held.tg[hf];
        st->from++;
    } else if (in_box) {
        /* B': a verified stop, although it ends in the junction box */
        d->mode = NSB_FS_BRAKE, hold = 1;
        d->V = scratch->n > 0 ? scratch->V[0] : 0.0;
        d->tg = scratch->n > 0 ? scratch->tg[0] : st->tg_prev;
    } else if (st->V_prev == 0.0) {
        /* standing: nothing to brake, stay */
        d->mode = NSB_FS_BRAKE, d->V = 0.0, d->tg = st->tg_prev;
    } else {
        /* D: nothing verifies */
        const double be = isfinite(b_emergency) ? b_emergency : 1e12;
        d->mode = NSB_FS_EMERGENCY;
        d->V = nsb_speed_follow(st->V_prev, 0.0, INFINITY, be, sp->lim.V_max, dt);
        d->tg = hf < st->held.n ? st->held.tg[hf] : st->tg_prev;
        st->from = st->held.n; /* the held plan no longer holds */
    }
    if (hold) {
        st->held = *scratch;
        st->from = 1;
        st->through = through;
    }
    st->V_prev = d->V;
    st->tg_prev = d->tg;
    st->mode = d->mode;
    return d->mode;
}
