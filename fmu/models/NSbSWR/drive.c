/* NSbSWR.fmu's driving glue: whether the limit-cycle avoidance starts or ends, and the
 * verified fail-safe on each command. Part of the model's single translation unit (all.c). */
#include "fmu_model.h"

#include <string.h>

#include "assign.h"
#include "avoid.h"
#include "controller.h"
#include "reach.h"
#include "adapt.h"
#include "policy.h"
#include "risk.h"

/* lane_change.c: the room a lane change that waits for its gap keeps short of the
 * obstacle, in the obstacles the fail-safe checks. */
static void lane_room_apply(const ModelData *m, const nsb_pose *p, Env *env);

/* Where avoidance looks: the first waypoint from the current one at least avoid.activation
 * from p (else the last), so that an obstacle past a near waypoint still obstructs the way
 * (with waypoints a few metres apart the current one is often short of it). */
static const nsb_waypoint *lookahead(const ModelData *m, const nsb_pose *p)
{
    int j = m->cur;
    while (j + 1 < m->n && hypot(m->wp[j].x - p->x, m->wp[j].y - p->y) < m->avoid.activation) {
        j++;
    }
    return &m->wp[j];
}

/* The same static obstacle as the one at (cx, cy): input slots are in distance order, so a
 * parked car is known by where it stands. */
static int same_obstacle(const nsb_obstacle *o, double cx, double cy)
{
    return !NSB_MOVING(o) && hypot(o->x - cx, o->y - cy) < 0.5;
}

/* Limit-cycle avoidance (avoid.h), decided before the monitor: it starts when a static
 * obstacle's orbit obstructs the way to the target within avoid.activation and ends when it
 * no longer does (or the obstacle leaves the inputs, or the target changes). Returns +1 when
 * it starts (the monitor then verifies the orbit), -1 when it ends, 0 otherwise. */
static int avoid_update(Instance *inst, ModelState *s, const nsb_pose *p)
{
    ModelData *m = &s->m;
    const double t = s->t_start + (double)s->steps * s->r[R_dt];
    if (!m->avoid_on || m->cur >= m->n) {
        const int was = m->avoid_dir != 0;
        m->avoid_dir = 0;
        return was ? -1 : 0;
    }
    Env env;
    gather(s, &env);
    const nsb_waypoint *w = lookahead(m, p);
    if (m->avoid_dir != 0) {
        /* keep the obstacle being avoided while it is in the inputs and, with the monitor
         * on, until the monitor verifies the nominal law clear (monitor_avoid); without
         * the monitor, while it obstructs */
        for (int j = 0; j < env.no; j++) {
            if (same_obstacle(&env.obs[j], m->orbit.cx, m->orbit.cy) &&
                (m->reach.mode != NSB_REACH_OFF || nsb_avoid_obstructs(&m->orbit, p, w->x, w->y))) {
                m->avoid_slot = env.slot[j]; /* slots follow the distance order: it may move */
                return 0;
            }
        }
        nsb_log(inst, NSB_OK, "logEvents",
                "t = %.3f s: wp[%d] no longer obstructed by obstacle slot %d: back to the "
                "nominal law", t, m->cur, m->avoid_slot);
        m->avoid_dir = 0;
        m->avoid_slot = -1;
        return -1;
    }
    /* the nearest static obstacle that obstructs within the activation distance */
    const double q = env.LD + 0.5 * m->reach.fp.width + m->avoid.margin;
    const double V = w->V_T < m->lim.V_max ? w->V_T : m->lim.V_max;
    double best = INFINITY;
    int found = -1;
    nsb_orbit ob;
    for (int j = 0; j < env.no; j++) {
        if (NSB_MOVING(&env.obs[j]) ||
            (m->avoid_cleared && same_obstacle(&env.obs[j], m->cleared_x, m->cleared_y))) {
            continue; /* moving obstacles are left to the monitor and the speed fallback; one
                       * the monitor verified the nominal law clear of stays so until the
                       * next target */
        }
        nsb_orbit_make(&ob, &env.obs[j], q, m->avoid.mu, m->avoid.K_h, V);
        const double gap = nsb_orbit_gap(&ob, p->x, p->y);
        /* only from outside the ellipse: inside it the field points away from the obstacle
         * and may point backwards (the orbit does not fit where the vehicle is) */
        if (gap > 0.0 && gap < m->avoid.activation && gap < best &&
            nsb_avoid_obstructs(&ob, p, w->x, w->y)) {
            best = gap, found = j;
            m->orbit = ob;
        }
    }
    if (found < 0) {
        return 0;
    }
    m->orbit.dir = nsb_avoid_dir(&m->orbit, p, w->x, w->y);
    m->avoid_dir = m->orbit.dir;
    m->avoid_new = 1;
    m->avoid_ok = 0;
    m->avoid_slot = env.slot[found];
    nsb_log(inst, NSB_OK, "logEvents",
            "t = %.3f s: obstacle slot %d obstructs the way to wp[%d]: limit-cycle avoidance "
            "around an ellipse of semi-axes %.3f x %.3f m", t, m->avoid_slot, m->cur, m->orbit.a,
            m->orbit.b);
    return 1;
}

/* The fail-safe's settings for this sample (the junction box in box when its rule is on)
 * and the box x0 of the true state about the measured pose p (the monitor's initial box
 * and the perception error). */
static void fs_setup(ModelState *s, const nsb_pose *p, nsb_fs_spec *fs, nsb_iv x0[3],
                     nsb_pt box[NSB_MAX_BOX])
{
    ModelData *m = &s->m;
    nsb_reach_spec sp;
    monitor_setup(m, p, &sp, x0);
    for (int j = 0; j < 3; j++) { /* the true state: within the initial box and n */
        x0[j] = iv_add(x0[j], iv(-sp.n_bound[j], sp.n_bound[j]));
    }
    const int box_n = s->b[B_failsafe_junction_box] ? s->i[I_box_count] : 0;
    for (int k = 0; k < box_n; k++) {
        box[k].x = s->r[R_BOX_X(k)];
        box[k].y = s->r[R_BOX_Y(k)];
    }
    const nsb_fs_spec f = {m->lim, sp.fp, s->r[R_dt],
                           {sp.w_bound[0], sp.w_bound[1], sp.w_bound[2]},
                           isfinite(m->acc.b_max) ? m->acc.b_max : 1e12, m->fs_margin,
                           s->r[R_obs_a_max], s->r[R_failsafe_hold],
                           s->r[R_failsafe_static_margin], m->acc.a_max, box, box_n,
                           s->r[R_failsafe_follower_reaction], s->r[R_failsafe_follower_braking]};
    *fs = f;
}

/* The verified fail-safe before a command (*V, *tg) is sent from pose p (nsb_fs_decide:
 * the command with a verified stop after it, else a verified stop now, else the held one,
 * else emergency braking, reported). Returns the mode it imposes (4, 5) or 0. */
static int failsafe(Instance *inst, ModelState *s, const nsb_pose *p, const nsb_nav *nav,
                    const nsb_orbit *orbit, double *V, double *tg)
{
    ModelData *m = &s->m;
    const double dt = s->r[R_dt], t = s->t_start + (double)s->steps * dt;
    nsb_fs_spec fs;
    nsb_iv x0[3];
    nsb_pt box[NSB_MAX_BOX];
    fs_setup(s, p, &fs, x0, box);
    Env env;
    gather(s, &env);
    lane_room_apply(m, p, &env);
    const int was = m->fs.mode;
    nsb_fs_decision d;
    const int mode = nsb_fs_decide(&fs, nav, orbit, x0, p, *V, *tg, m->acc.b_emergency, env.left,
                                   env.nl, env.right, env.nr, env.obs, env.no,
                                   &nsb_scratch(inst)->plan, &m->fs, &d);
    s->r[R_failsafe_clearance] = d.first.clearance;
    s->r[R_failsafe_t_stop] = d.first.t_stop;
    s->b[B_failsafe_verified] = mode == NSB_FS_NOMINAL;
    s->i[I_failsafe_kind] = mode == NSB_FS_NOMINAL ? 0 : d.first.kind;
    s->i[I_failsafe_obstacle] = mode != NSB_FS_NOMINAL && d.first.obstacle >= 0
                                    ? env.slot[d.first.obstacle] : -1;
    *V = d.V;
    *tg = d.tg;
    if (mode != NSB_FS_NOMINAL) {
        s->i[I_failsafe_count]++;
    }
    if (mode == NSB_FS_BRAKE && was == NSB_FS_NOMINAL && d.first.held_up) {
        nsb_log(inst, NSB_OK, "logEvents", "t = %.3f s: fail-safe braking: where the command's "
                "stop ends, %s (slot %d) may come within %.3g s", t,
                nsb_policy_what(d.first.kind), s->i[I_failsafe_obstacle], fs.hold);
    } else if (mode == NSB_FS_BRAKE && was == NSB_FS_NOMINAL) {
        nsb_log(inst, NSB_OK, "logEvents", "t = %.3f s: fail-safe braking: the command's stop "
                "meets %s (slot %d, clearance %.3f m)", t, nsb_policy_what(d.first.kind),
                s->i[I_failsafe_obstacle], d.first.clearance);
    }
    if (mode == NSB_FS_EMERGENCY) {
        s->i[I_emergency_count]++;
        if (was != NSB_FS_EMERGENCY) {
            nsb_log(inst, NSB_OK, "logEvents",
                    "t = %.3f s: emergency braking at %.3g m/s^2: no fail-safe stop verifies "
                    "(it meets %s, slot %d, depth %.3f m)", t, m->acc.b_emergency,
                    nsb_policy_what(d.last.kind), d.last.obstacle >= 0 ? env.slot[d.last.obstacle] : -1,
                    d.last.depth);
        }
    }
    return mode < 0 ? NSB_FS_EMERGENCY : mode;
}
