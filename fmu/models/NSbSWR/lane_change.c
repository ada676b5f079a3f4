/* NSbSWR.fmu's verified lane changes (lanes.h): when a static obstacle obstructs the
 * waypoints' lane ahead, the waypoints from the current target on move to an adjacent lane
 * of their direction if the manoeuvre verifies against the traffic there; once past the
 * obstacle, back, as verified. Part of the model's single translation unit (all.c). */
#include "fmu_model.h"

#include <string.h>

#include "lanes.h"

#define LANE_RETRY 10      /* samples between tries */
#define LANE_LOOK 4        /* samples between looks for an obstruction (0.1 s at 50 Hz) */
#define LANE_PLAN 15.0     /* m: the manoeuvre driven before its stop (in the new lane) */
/* m: the first target in the new lane at least this far ahead: the farther first (a
 * gentler move across, less overshoot), the nearer when that one does not clear */
static const double LANE_TARGET[2] = {20.0, 12.0};
#define LANE_ROOM 8.0      /* m: waiting for a gap, stop this far short of the obstacle */
#define LANE_SHY 0.3       /* m: aim this much short of the new lane's centre: the law
                            * overshoots by 0.19-0.33 m as it turns into a lane 3.2 m over
                            * (measured at 3 and 7 m/s), its front corner swinging out more */
#define LANE_PAST 1.0      /* m: the rear this far past the obstacle's end: passed */
#define LANE_BETTER 10.0   /* m: a lane obstructed no nearer than this past the own one's */

/* How close beside the waypoints' path a static obstacle's side may come before it
 * obstructs the lane: half the footprint and the fail-safe's berth of static obstacles (a
 * car parked at the kerb of a wide lane leaves the way free). */
static double lane_half(const ModelState *s)
{
    const double berth = s->r[R_failsafe_static_margin] > s->m.fs_margin
                             ? s->r[R_failsafe_static_margin] : s->m.fs_margin;
    return 0.5 * s->m.reach.fp.width + berth;
}

/* The static obstacle the fail-safe braked for this sample, when it stands on the way
 * ahead (a car parked too close for the berth): its index in env, its distance in *s. */
static int lane_held_by(const ModelState *s, const Env *env, const nsb_pose *p, double *s_obs)
{
    const int slot = s->i[I_failsafe_obstacle];
    if (s->i[I_mode] < 4 || s->i[I_failsafe_kind] != NSB_RISK_OBSTACLE || slot < 0) {
        return -1;
    }
    for (int j = 0; j < env->no; j++) {
        const nsb_obstacle *o = &env->obs[j];
        if (env->slot[j] == slot && !NSB_MOVING(o)) {
            const double along = (o->x - p->x) * cos(p->th) + (o->y - p->y) * sin(p->th);
            if (along > 0.0) {
                *s_obs = along;
                return j;
            }
        }
    }
    return -1;
}

/* Whether waypoint w lies past obstacle o's front, along o's heading (the last one moved:
 * the lane does not end beside the obstacle). */
static int lane_beyond(const nsb_waypoint *w, const nsb_obstacle *o)
{
    const double along = fabs((w->x - o->x) * cos(o->th) + (w->y - o->y) * sin(o->th));
    const double ahead = (w->x - o->x) * cos(w->th) + (w->y - o->y) * sin(w->th);
    return ahead > 0.0 && along > 0.5 * o->length;
}

/* Move the waypoints ahead to lane `side` (0: the own one) if that lane goes on past
 * obstacle o (when given), is freer (no static obstacle obstructs it before s_obs +
 * LANE_BETTER metres) and the manoeuvre there clears the traffic (nsb_lane_verify over
 * dist metres); returns 1 when they moved. */
static int lane_try(Instance *inst, ModelState *s, const nsb_pose *p, const Env *env, int side,
                    const nsb_obstacle *o, double s_obs, double dist, nsb_fs_result *res)
{
    ModelData *m = &s->m;
    int fixed[NSB_MAX_WP];
    nsb_waypoint moved[NSB_MAX_WP];
    wp_fixed(s, fixed);
    /* there: the lane's offsets less the overshoot; back: the overshoot's worth short of
     * the own lane's centre, on the side it comes from (no more than the lane moved) */
    double shy_back[NSB_MAX_WP];
    for (int j = 0; j < m->n && side == 0; j++) {
        shy_back[j] = fmin(LANE_SHY, 0.5 * m->lane_off[m->lane > 0 ? 0 : 1][j]);
    }
    const int k = side != 0 ? nsb_lane_shift(m->base, m->n, m->cur, side, m->lane_off[0],
                                             m->lane_off[1], LANE_SHY, fixed, moved)
                            : nsb_lane_shift(m->base, m->n, m->cur, m->lane, shy_back,
                                             shy_back, 0.0, fixed, moved);
    nsb_fs_not_verified(res); /* (kind: nothing met) */
    if (k < 0 || (side != 0 && k == 0)) {
        return 0; /* no lane there (back: none moved, the own lane's centre) */
    }
    if (o && m->cur + k < m->n && !lane_beyond(&moved[m->cur + k - 1], o)) {
        return 0; /* the lane ends (or a junction comes) before the obstacle is passed */
    }
    double s_new;
    if (side != 0 && nsb_lane_obstructed(moved, m->n, m->cur, p, env->obs, env->no,
                                         lane_half(s), m->lane_ahead, &s_new) >= 0 &&
        s_new < s_obs + LANE_BETTER) {
        return 0; /* no freer there (res: nothing met) */
    }
    nsb_fs_spec fs;
    nsb_iv x0[3];
    nsb_pt box[NSB_MAX_BOX];
    fs_setup(s, p, &fs, x0, box);
    fs.box_n = 0; /* the junction box's rule stays with each command's own check */
    int cur = m->cur, ok = 0;
    for (int c = 0; c < 2 && !ok; c++) {
        /* the first target far enough ahead (the nearer ones are passed beside) */
        cur = m->cur;
        while (cur + 1 < m->n && (moved[cur].x - p->x) * cos(p->th) +
                                         (moved[cur].y - p->y) * sin(p->th) < LANE_TARGET[c]) {
            cur++;
        }
        const nsb_nav nav = {moved, m->n, m->gains, m->lim, cur};
        nsb_nav probe = nav;
        nsb_control_out out;
        nsb_nav_sample(&probe, p, &out);
        const double V0 = nsb_speed_follow(m->fs.V_prev, out.V, m->acc.a_max, m->acc.b_max,
                                           m->lim.V_max, s->r[R_dt]);
        ok = nsb_lane_verify(&fs, &nav, x0, p, V0, dist, env->left, env->nl, env->right,
                             env->nr, env->obs, env->no, &nsb_scratch(inst)->plan, res) == 1;
    }
    if (!ok) {
        return 0;
    }
    memcpy(m->wp, moved, sizeof(nsb_waypoint) * (size_t)m->n);
    m->cur = cur;
    m->lane_room = 0.0;
    m->lane_wants = 0;
    static const char *const WHERE[3] = {"the lane on its right", "its own lane",
                                         "the lane on its left"};
    nsb_log(inst, NSB_OK, "logEvents", "t = %.3f s: lane change from wp[%d] on to %s: "
            "its manoeuvre over %.1f m and a stop clears the traffic (clearance %.3g m)",
            s->t_start + (double)s->steps * s->r[R_dt], m->cur, WHERE[side + 1], dist,
            res->clearance);
    m->lane_back = side == 0;
    m->gains.K_th = m->K_nom; /* the move across with the nominal gain (the monitor's next) */
    m->lane = side;
    m->lane_changes++;
    return 1;
}

/* A change that waits for its gap: the first time (returns 1), the room the fail-safe keeps
 * short of obstacle o (s_obs ahead) so that the vehicle can still pull out, as much of
 * LANE_ROOM as a comfortable stop from the speed now leaves (never a sudden stop). */
static int lane_hold_back(ModelState *s, const nsb_obstacle *o, double s_obs)
{
    ModelData *m = &s->m;
    if (m->lane_wants && hypot(o->x - m->lane_ox, o->y - m->lane_oy) < 0.5) {
        return 0; /* the same obstacle: the room chosen stays */
    }
    m->lane_wants = 1;
    const double b = isfinite(m->acc.b_max) ? m->acc.b_max : 1e12;
    const double V = m->fs.V_prev;
    const double gap = s_obs - 0.5 * o->length - (m->reach.fp.length - m->reach.fp.rear);
    const double room = gap - V * V / (2.0 * b) - 2.0 * V * s->r[R_dt] - 1.0;
    m->lane_room = room > LANE_ROOM ? LANE_ROOM : (room > 0.0 ? room : 0.0);
    m->lane_ox = o->x;
    m->lane_oy = o->y;
    m->lane_olen = o->length;
    return 1;
}

/* The obstacles the fail-safe checks, with the room kept short of the one a change waits
 * to pass: its rectangle longer by lane_room on the vehicle's side. */
static void lane_room_apply(const ModelData *m, const nsb_pose *p, Env *env)
{
    if (!m->lane_wants || !(m->lane_room > 0.0) || m->lane != 0) {
        return;
    }
    for (int j = 0; j < env->no; j++) {
        nsb_obstacle *o = &env->obs[j];
        if (!NSB_MOVING(o) && hypot(o->x - m->lane_ox, o->y - m->lane_oy) < 0.5) {
            const double c = cos(o->th), sn = sin(o->th);
            const double toward = (p->x - o->x) * c + (p->y - o->y) * sn < 0.0 ? -1.0 : 1.0;
            o->x += toward * 0.5 * m->lane_room * c;
            o->y += toward * 0.5 * m->lane_room * sn;
            o->length += m->lane_room;
            return;
        }
    }
}

/* Whether the static obstacle a change passes is behind the vehicle's rear. */
static int lane_passed(const ModelData *m, const nsb_pose *p)
{
    const double along = (m->lane_ox - p->x) * cos(p->th) + (m->lane_oy - p->y) * sin(p->th);
    return along < -(m->reach.fp.rear + 0.5 * m->lane_olen + LANE_PAST);
}

/* The lane decision of this sample, before avoidance and the monitor: returns 1 when the
 * waypoints moved (the monitor then analyses the new segment). */
static int lane_update(Instance *inst, ModelState *s, const nsb_pose *p)
{
    ModelData *m = &s->m;
    if (!m->lane_on || !m->fs_on || m->cur >= m->n || m->avoid_dir != 0 ||
        (m->lane == 0 && s->i[I_obs_count] == 0)) {
        return 0;
    }
    if (m->lane != 0 && m->wp[m->cur].x == m->base[m->cur].x &&
        m->wp[m->cur].y == m->base[m->cur].y) {
        m->lane = 0; /* the lane ended (or a junction came): the waypoints are back */
        memcpy(m->wp, m->base, sizeof(nsb_waypoint) * (size_t)m->n);
        return 0;
    }
    if (m->lane_wait > 0) {
        m->lane_wait--;
        return 0;
    }
    if (m->lane != 0 && !lane_passed(m, p)) {
        return 0; /* in the other lane until past the obstacle (no inputs needed) */
    }
    Env env;
    gather(s, &env);
    const double half = lane_half(s);
    double s_obs;
    if (m->lane == 0) {
        int j = nsb_lane_obstructed(m->wp, m->n, m->cur, p, env.obs, env.no, half,
                                    m->lane_ahead, &s_obs);
        if (j < 0) {
            j = lane_held_by(s, &env, p, &s_obs);
        }
        if (j < 0 || !(m->lane_off[0][m->cur] > 0.0 || m->lane_off[1][m->cur] > 0.0)) {
            m->lane_room = 0.0; /* nothing in the way, or no lane to change to here */
            m->lane_wants = 0;
            m->lane_wait = LANE_LOOK; /* look again in a while */
            return 0;
        }
        m->lane_wait = LANE_RETRY;
        nsb_fs_result res[2];
        for (int side = 1; side >= -1; side -= 2) {
            if (lane_try(inst, s, p, &env, side, &env.obs[j], s_obs, LANE_PLAN, &res[side > 0])) {
                m->lane_ox = env.obs[j].x;
                m->lane_oy = env.obs[j].y;
                m->lane_olen = env.obs[j].length;
                return 1;
            }
        }
        if (!m->avoid_on && lane_hold_back(s, &env.obs[j], s_obs)) {
            nsb_log(inst, NSB_OK, "logEvents", "t = %.3f s: obstacle slot %d obstructs the lane "
                    "%.1f m ahead; no lane change verifies yet (left: %s %d, right: %s %d): "
                    "waiting for a gap %.1f m short of it", s->t_start + (double)s->steps *
                    s->r[R_dt], env.slot[j], s_obs, nsb_policy_what(res[1].kind),
                    res[1].obstacle >= 0 ? env.slot[res[1].obstacle] : -1,
                    nsb_policy_what(res[0].kind),
                    res[0].obstacle >= 0 ? env.slot[res[0].obstacle] : -1, m->lane_room);
        }
        return 0;
    }
    /* in the other lane, past the obstacle: back if the own lane is free ahead */
    if (nsb_lane_obstructed(m->base, m->n, m->cur, p, env.obs, env.no, half, m->lane_ahead,
                            &s_obs) >= 0) {
        return 0;
    }
    m->lane_wait = LANE_RETRY;
    nsb_fs_result res;
    return lane_try(inst, s, p, &env, 0, NULL, INFINITY, LANE_PLAN, &res);
}
