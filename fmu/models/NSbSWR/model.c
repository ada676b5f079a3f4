/* NSbSWR.fmu: sequential target assignment, the control law on the measured pose, and the
 * reachability monitor run whenever a waypoint is assigned (and every reach.rerun samples
 * if set): from the measured pose +- the initial-box half-widths of the period (Table 3
 * overrides per waypoint), with the period's disturbance and perception bounds, it
 * outputs the status, t_f and the reachable-space hull.
 *
 * Timing: a sampled-data controller. On leaving initialization mode and at the start of
 * every doStep(t, H) it samples the pose inputs (the pose at time t), applies
 * Algorithm 1 and Eqs. 5-8, and holds V and gamma as its outputs for [t, t + H). With a
 * Gauss-Seidel master (controller first, then the vehicle) the loop has no delay and
 * matches the paper's sampled loop for H = dt; H = m dt samples the pose every H. */

#include "fmu_model.h"

#include <string.h>

#include "assign.h"
#include "avoid.h"
#include "controller.h"
#include "reach.h"
#include "adapt.h"
#include "policy.h"
#include "risk.h"

static void read_parameters(ModelState *s)
{
    ModelData *m = &s->m;
    m->gains.K_d = s->r[R_K_d];
    m->gains.K_l = s->r[R_K_l];
    m->gains.K_o = s->r[R_K_o];
    m->gains.K_x = s->r[R_K_x];
    m->gains.K_VT = s->r[R_K_VT];
    m->gains.K_th = s->r[R_K_theta];
    m->gains.eps = s->r[R_eps];
    m->gains.literal = s->b[B_literal_law] != 0;
    m->lim.l_b = s->r[R_l_b];
    m->lim.V_max = s->r[R_V_max];
    m->lim.gamma_max = s->r[R_gamma_max];
    m->acc.a_max = s->r[R_a_max] > 0.0 ? s->r[R_a_max] : INFINITY;
    m->acc.b_max = s->r[R_b_max] > 0.0 ? s->r[R_b_max] : INFINITY;
    m->acc.b_emergency = s->r[R_b_emergency] > 0.0 ? s->r[R_b_emergency] : INFINITY;
    m->fs_on = s->b[B_failsafe_mode] != 0;
    m->fs_margin = s->r[R_failsafe_margin];
    m->n = s->i[I_wp_count];
    for (int k = 0; k < m->n; k++) {
        nsb_waypoint *w = &m->wp[k];
        w->x = s->r[R_WP_X(k)];
        w->y = s->r[R_WP_Y(k)];
        w->th = s->r[R_WP_TH(k)];
        w->V_T = s->r[R_WP_VT(k)];
        w->c_T = 0.0;
        w->E_d = s->r[R_WP_ED(k)];
        w->E_angle = s->r[R_WP_EA(k)];
    }
}

static void read_monitor(ModelState *s)
{
    ModelData *m = &s->m;
    nsb_reach_spec *r = &m->reach;
    r->gains = m->gains;
    r->lim = m->lim;
    r->dt = s->r[R_dt];
    r->mode = s->i[I_reach_mode];
    r->order = s->i[I_reach_order];
    r->generators = s->i[I_reach_generators];
    r->pieces = s->i[I_reach_pieces];
    r->horizon = s->i[I_reach_horizon];
    r->a_max = m->acc.a_max;
    r->b_max = m->acc.b_max;
    r->v0 = iv_pt(0.0);
    m->rerun = s->i[I_reach_rerun];
    const double x0[3] = {s->r[R_unc_x0_x], s->r[R_unc_x0_y], s->r[R_unc_x0_theta]};
    const double w[3] = {s->r[R_unc_w_x], s->r[R_unc_w_y], s->r[R_unc_w_theta]};
    const double n[3] = {s->r[R_unc_n_x], s->r[R_unc_n_y], s->r[R_unc_n_theta]};
    for (int j = 0; j < 3; j++) {
        m->x0_half[j] = x0[j];
        r->w_bound[j] = w[j];
        r->n_bound[j] = n[j];
    }
    for (int k = 0; k < m->n; k++) {
        m->unc[k][0] = s->r[R_WP_UX(k)];
        m->unc[k][1] = s->r[R_WP_UY(k)];
        m->unc[k][2] = s->r[R_WP_UT(k)];
    }
    m->K_nom = m->gains.K_th;
    m->adapt_mode = s->i[I_adapt_mode];
    m->adapt_margin = s->r[R_adapt_margin];
    m->adapt_tries = s->i[I_adapt_tries];
    m->adapt_early_stop = s->b[B_adapt_early_stop] != 0;
    m->slow_on = s->b[B_slow_mode] != 0;
    m->slow_recheck = s->i[I_slow_recheck];
    m->slow_static = s->b[B_slow_static] != 0;
    m->avoid_on = s->b[B_avoid_mode] != 0;
    m->avoid.mu = s->r[R_avoid_mu];
    m->avoid.margin = s->r[R_avoid_margin];
    m->avoid.activation = s->r[R_avoid_activation];
    m->avoid.K_h = s->r[R_avoid_K_h];
    m->table_n = s->i[I_adapt_table_count];
    for (int j = 0; j < m->table_n; j++) {
        m->table_K[j] = s->r[R_TAB_K(j)];
        m->table_rot[j] = s->r[R_TAB_ROT(j)];
    }
    r->fp.length = s->r[R_veh_length];
    r->fp.width = s->r[R_veh_width];
    r->fp.rear = s->r[R_veh_rear];
}

/* The surroundings from the inputs (policy.h's nsb_env). */
typedef nsb_env Env;

static void gather(const ModelState *s, Env *e)
{
    e->nl = s->i[I_bnd_left_count];
    e->nr = s->i[I_bnd_right_count];
    for (int k = 0; k < e->nl; k++) {
        e->left[k].x = s->r[R_BNDL_X(k)];
        e->left[k].y = s->r[R_BNDL_Y(k)];
    }
    for (int k = 0; k < e->nr; k++) {
        e->right[k].x = s->r[R_BNDR_X(k)];
        e->right[k].y = s->r[R_BNDR_Y(k)];
    }
    e->no = 0;
    for (int j = 0; j < s->i[I_obs_count]; j++) {
        if (!s->b[B_OBS_VALID(j)]) {
            continue; /* a disabled slot is ignored */
        }
        const nsb_obstacle o = {s->r[R_OBS_X(j)],   s->r[R_OBS_Y(j)],   s->r[R_OBS_TH(j)],
                                s->r[R_OBS_L(j)],   s->r[R_OBS_W(j)],   s->r[R_OBS_V(j)],
                                s->r[R_OBS_KLO(j)], s->r[R_OBS_KHI(j)]};
        e->slot[e->no] = j;
        e->obs[e->no++] = o;
    }
    e->LD = s->r[R_LD];
}

static void write_monitor(Instance *inst, ModelState *s, const nsb_reach_result *res,
                          const nsb_risk *rk, const Env *e, double dt)
{
    s->i[I_reach_status] = res->status;
    s->i[I_reach_reason] = res->reason;
    s->i[I_reach_count] = s->m.analyses;
    s->i[I_reach_target] = s->m.cur;
    s->i[I_reach_steps] = res->steps;
    s->r[R_reach_t_f] = res->t_f >= 0 ? res->t_f * dt : -1.0;
    s->r[R_reach_cpu_us] = res->cpu_us;
    s->i[I_reach_pieces_used] = res->pieces;
    s->i[I_hull_count] = res->hull_n;
    for (int k = 0; k < NSB_MAX_HULL; k++) {
        s->r[R_HULL_X(k)] = k < res->hull_n ? res->hull[k].x : 0.0;
        s->r[R_HULL_Y(k)] = k < res->hull_n ? res->hull[k].y : 0.0;
    }
    s->b[B_risk] = rk->risk;
    s->i[I_risk_kind] = rk->kind;
    s->i[I_risk_beyond] = rk->beyond;
    if (rk->beyond) {
        nsb_log(inst, NSB_WARNING, "logStatusWarning",
                "wp[%d]: the reachable-space hull reaches past the end of the %s boundary "
                "input; the border is only extrapolated there", s->m.cur,
                rk->beyond == 3 ? "left and right" : (rk->beyond == 1 ? "left" : "right"));
    }
    s->i[I_risk_obstacle] = rk->obstacle >= 0 ? e->slot[rk->obstacle] : -1;
    s->r[R_risk_depth] = rk->depth;
    const int cr[3][5] = {
        {R_clear_left, R_clear_left_ax, R_clear_left_ay, R_clear_left_bx, R_clear_left_by},
        {R_clear_right, R_clear_right_ax, R_clear_right_ay, R_clear_right_bx, R_clear_right_by},
        {R_clear_obs, R_clear_obs_ax, R_clear_obs_ay, R_clear_obs_bx, R_clear_obs_by}};
    for (int k = 0; k < 3; k++) {
        const int given = isfinite(rk->clear[k]); /* NaN: not given; inf: nothing met */
        const double v[5] = {given ? rk->clear[k] : 1e9, rk->a[k].x, rk->a[k].y, rk->b[k].x,
                             rk->b[k].y};
        for (int q = 0; q < 5; q++) {
            s->r[cr[k][q]] = q == 0 || given ? v[q] : 0.0;
        }
    }
}


/* The analysis settings of the current period and the initial box about pose p (Table 3
 * overrides per waypoint). */
static void monitor_setup(const ModelData *m, const nsb_pose *p, nsb_reach_spec *sp,
                          nsb_iv x0[3])
{
    *sp = m->reach;
    sp->gains = m->gains;
    sp->v0 = iv_pt(m->fs.V_prev); /* the command of the last sample */
    const double c[3] = {p->x, p->y, p->th};
    for (int j = 0; j < 3; j++) {
        const double u = m->unc[m->cur][j];
        const double half = u >= 0.0 ? u : m->x0_half[j];
        sp->w_bound[j] = u >= 0.0 ? u : m->reach.w_bound[j];
        x0[j] = iv(c[j] - half, c[j] + half);
    }
}

/* The monitor while avoiding. First the nominal law from here: when it is verified clear,
 * avoidance is not needed (any more) and ends. Else the orbit over the next 3 slow.recheck
 * samples (re-checked every slow.recheck samples, so a verified stretch is always ahead):
 * when avoidance starts or the vehicle is stopped, in the direction avoid_update chose and
 * else in the other one, otherwise in the current one. When none is clear of the road
 * limits and the obstacles, stop (and re-check). */
static void monitor_avoid(Instance *inst, ModelState *s, const nsb_reach_spec *sp,
                          const nsb_iv x0[3], const Env *env, double t)
{
    ModelData *m = &s->m;
    ModelScratch *scr = nsb_scratch(inst);
    m->last_analysis = s->steps;
    const int fixed = 3 * m->slow_recheck < sp->horizon ? 3 * m->slow_recheck : sp->horizon;
    const double V_full = m->wp[m->cur].V_T < m->lim.V_max ? m->wp[m->cur].V_T : m->lim.V_max;
    nsb_msgs log;
    log.n = 0;
    nsb_policy_avoid_out o;
    nsb_policy_avoid(sp, &m->wp[m->cur], &m->orbit, fixed, m->avoid_new || !m->avoid_ok,
                     V_full, x0, env, &scr->acc, scr->apriori, scr->work, s->r[R_obs_a_max], t,
                     m->cur, m->avoid_slot, &log, &o);
    for (int k = 0; k < log.n; k++) {
        nsb_log(inst, NSB_OK, log.cat[k], "%s", log.text[k]);
    }
    m->analyses += o.analyses;
    if (o.clear) {
        nsb_log(inst, NSB_OK, "logEvents",
                "t = %.3f s: wp[%d]: the nominal law is verified clear (%s): %s obstacle slot %d",
                t, m->cur, o.res.message,
                m->avoid_new ? "no need to avoid" : "leaving the orbit of", m->avoid_slot);
        m->avoid_cleared = 1;
        m->cleared_x = m->orbit.cx;
        m->cleared_y = m->orbit.cy;
        m->avoid_dir = 0;
        m->avoid_slot = -1;
        m->avoid_new = 0;
        m->speed_factor = 1.0;
        write_monitor(inst, s, &o.res, &o.rk, env, sp->dt);
        return;
    }
    if (o.ok) {
        m->avoid_dir = m->orbit.dir;
    }
    if (o.ok && !m->avoid_ok && !m->avoid_new) {
        nsb_log(inst, NSB_OK, "logRisk",
                "t = %.3f s: wp[%d]: a way around obstacle slot %d is verified: on the orbit "
                "(%s)", t, m->cur, m->avoid_slot, m->avoid_dir > 0 ? "counter-clockwise"
                                                                    : "clockwise");
    }
    m->avoid_new = 0;
    m->avoid_ok = o.ok;
    /* no verified way round: with the fail-safe, the nominal law goes on (the fail-safe
     * stops the ego before the obstacle, not wherever this check happens to fail, e.g. in
     * a junction), and the orbit is tried again every slow.recheck samples; without it,
     * stop */
    m->speed_factor = o.ok || m->fs_on ? 1.0 : 0.0;
    if (!o.ok) {
        s->i[I_risk_unmitigated]++;
        nsb_log(inst, NSB_OK, "logRisk",
                "t = %.3f s: wp[%d]: no verified way around obstacle slot %d: %s (re-check "
                "every %d samples)", t, m->cur, m->avoid_slot,
                m->fs_on ? "the nominal law under the fail-safe" : "stop", m->slow_recheck);
    }
    if (o.rk.risk) {
        s->i[I_risk_count]++;
    }
    s->r[R_risk_theta_R] = 0.0;
    s->i[I_risk_first] = o.rk.first_step;
    s->i[I_risk_last] = o.rk.last_step;
    s->b[B_risk_mitigated] = o.ok && o.tried > 1; /* the other direction cleared it */
    s->i[I_adapt_tried] = o.tried;
    write_monitor(inst, s, &o.res, &o.rk, env, sp->dt);
}

/* The monitor for the current target from pose p: the policy kernel decides (Algorithm 3
 * and the speed lever, nsb_policy_assess), its messages go to the log and its results to
 * the outputs. While avoiding, monitor_avoid. */
static void monitor_run(Instance *inst, ModelState *s, const nsb_pose *p)
{
    ModelData *m = &s->m;
    m->gains.K_th = m->K_nom; /* reset to nominal at every assignment */
    s->r[R_K_theta_used] = m->K_nom;
    if (m->reach.mode == NSB_REACH_OFF || m->cur >= m->n) {
        return;
    }
    nsb_reach_spec sp;
    nsb_iv x0[3];
    monitor_setup(m, p, &sp, x0);
    const double t = s->t_start + (double)s->steps * s->r[R_dt];
    Env env;
    gather(s, &env);
    ModelScratch *scr = nsb_scratch(inst);
    if (m->avoid_dir != 0) {
        monitor_avoid(inst, s, &sp, x0, &env, t);
        return;
    }
    const nsb_policy pol = {m->gains, m->lim, m->adapt_mode, m->adapt_margin, m->adapt_tries,
                            m->adapt_early_stop, m->slow_on, m->slow_static, m->slow_recheck,
                            m->table_n, m->table_K, m->table_rot};
    nsb_msgs log;
    log.n = 0;
    nsb_policy_out o;
    nsb_policy_assess(&pol, &sp, &m->wp[m->cur], p, x0, &env, &scr->acc, scr->apriori,
                      s->r[R_obs_a_max], t, m->cur, &log, &o);
    for (int k = 0; k < log.n; k++) {
        nsb_log(inst, NSB_OK, log.cat[k], "%s", log.text[k]);
    }
    m->analyses += o.analyses;
    m->last_analysis = s->steps;
    m->speed_factor = o.speed_factor;
    s->i[I_risk_count] += o.risk;
    s->i[I_risk_unmitigated] += o.unmitigated;
    s->i[I_speed_changes] += o.speed_changed;
    s->i[I_mode] = o.speed_factor == 1.0 ? 0 : (o.speed_factor > 0.0 ? 2 : 3);
    m->gains.K_th = o.K;
    s->r[R_K_theta_used] = o.K;
    if (o.K != m->K_nom) {
        s->i[I_gain_changes]++;
    }
    s->r[R_risk_theta_R] = o.th_R;
    s->i[I_risk_first] = o.rk.first_step;
    s->i[I_risk_last] = o.rk.last_step;
    s->b[B_risk_mitigated] = o.mitigated;
    s->i[I_adapt_tried] = o.tried;
    write_monitor(inst, s, &o.res, &o.rk, &env, sp.dt);
    nsb_log(inst, o.last_status == NSB_RS_ERROR ? NSB_WARNING : NSB_OK,
            o.last_status == NSB_RS_ERROR ? "logStatusWarning" : "logEvents",
            "t = %.3f s: reachability for wp[%d]: %s (%d samples, %.0f us), K_theta %.4g", t,
            m->cur, o.res.message, o.res.steps, o.res.cpu_us, o.K);
}

static void write_outputs(ModelState *s, const nsb_control_out *o)
{
    const ModelData *m = &s->m;
    const int last = m->cur < m->n ? m->cur : m->n - 1;
    s->r[R_V] = o->V;
    s->r[R_gamma] = o->gamma;
    s->i[I_target] = m->cur;
    s->i[I_switches] = m->switches;
    s->b[B_done] = m->cur >= m->n;
    s->r[R_target_x] = m->wp[last].x;
    s->r[R_target_y] = m->wp[last].y;
    s->r[R_target_theta] = m->wp[last].th;
    s->r[R_V_L] = o->V_L;
    s->r[R_e_d] = o->d;
    s->r[R_e_theta] = o->e_th;
    s->r[R_e_VT] = o->e_VT;
    s->b[B_steer_saturated] = o->steer_sat;
}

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

/* The verified fail-safe before a command (*V, *tg) is sent from pose p (nsb_fs_decide:
 * the command with a verified stop after it, else a verified stop now, else the held one,
 * else emergency braking, reported). Returns the mode it imposes (4, 5) or 0. */
static int failsafe(Instance *inst, ModelState *s, const nsb_pose *p, const nsb_nav *nav,
                    const nsb_orbit *orbit, double *V, double *tg)
{
    ModelData *m = &s->m;
    const double dt = s->r[R_dt], t = s->t_start + (double)s->steps * dt;
    nsb_reach_spec sp;
    nsb_iv x0[3];
    monitor_setup(m, p, &sp, x0);
    for (int j = 0; j < 3; j++) { /* the true state: within the initial box and n */
        x0[j] = iv_add(x0[j], iv(-sp.n_bound[j], sp.n_bound[j]));
    }
    const nsb_fs_spec fs = {m->lim, sp.fp, dt, {sp.w_bound[0], sp.w_bound[1], sp.w_bound[2]},
                            isfinite(m->acc.b_max) ? m->acc.b_max : 1e12, m->fs_margin,
                            s->r[R_obs_a_max], s->r[R_failsafe_hold],
                            s->r[R_failsafe_static_margin]};
    Env env;
    gather(s, &env);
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

static void sample(Instance *inst, ModelState *s)
{
    ModelData *m = &s->m;
    const nsb_pose p = {s->r[R_pose_x], s->r[R_pose_y], s->r[R_pose_theta]};
    nsb_control_out out;
    /* Algorithm 1 first; then whether avoidance starts or ends; then the monitor (at an
     * assignment, when avoidance starts or ends, every reach.rerun samples, or every
     * slow.recheck samples while the speed is reduced), which may adapt K_theta, the orbit
     * direction and the set-point speed; then the control law with them, in this sample */
    const int before = m->cur, prev_mode = s->i[I_mode];
    m->cur = nsb_assign(m->wp, m->n, m->cur, &p);
    if (m->cur != before) {
        m->avoid_dir = 0; /* a new target: choose the obstacle and the orbit afresh */
        m->avoid_cleared = 0;
    }
    const int avoid_event = avoid_update(inst, s, &p);
    if (m->cur != before || m->analyses == 0 || avoid_event != 0 || m->fs_resumed ||
        (m->rerun > 0 && s->steps - m->last_analysis >= m->rerun) ||
        ((m->speed_factor < 1.0 || m->avoid_dir != 0) &&
         s->steps - m->last_analysis >= m->slow_recheck)) {
        m->fs_resumed = 0;
        monitor_run(inst, s, &p);
    }
    nsb_waypoint wp_now[NSB_MAX_WP];
    memcpy(wp_now, m->wp, sizeof(nsb_waypoint) * (size_t)m->n);
    nsb_limits lim_now = m->lim;
    const double f = m->speed_factor;
    if (m->cur < m->n && f > 0.0 && f < 1.0) {
        wp_now[m->cur].V_T *= f;
    }
    nsb_nav nav = {wp_now, m->n, m->gains, lim_now, m->cur};
    nsb_nav_sample(&nav, &p, &out);
    const int avoiding = m->avoid_dir != 0 && (m->avoid_ok || m->reach.mode == NSB_REACH_OFF) &&
                         f > 0.0 && m->cur < m->n; /* (no monitor: the orbit unverified) */
    if (avoiding) { /* the orbit the monitor verified, at its speed */
        int sat = 0;
        out.gamma = nsb_avoid_steer(&m->orbit, &m->lim, &p, &sat);
        out.V = m->orbit.V;
        out.steer_sat = sat;
    }
    if (f == 0.0 && m->cur < m->n) {
        out.V = 0.0; /* stopped: hold still until a re-check clears */
        out.gamma = 0.0;
    }
    s->r[R_speed_setpoint] = m->cur < m->n && f > 0.0 ? (avoiding ? m->orbit.V : wp_now[m->cur].V_T) : 0.0;
    s->i[I_mode] = f == 0.0 ? 3 : (avoiding ? 1 : (f == 1.0 ? 0 : 2));
    /* the command within the acceleration limits, then only if a verified stop follows */
    const double dt = s->r[R_dt];
    double V_cmd = nsb_speed_follow(m->fs.V_prev, out.V, m->acc.a_max, m->acc.b_max,
                                    m->lim.V_max, dt);
    double tg = tan(out.gamma);
    if (m->fs_on && m->cur < m->n) {
        const nsb_nav fnav = {m->wp, m->n, m->gains, m->lim, m->cur};
        const int fm = failsafe(inst, s, &p, &fnav, avoiding ? &m->orbit : NULL, &V_cmd, &tg);
        if (fm) {
            s->i[I_mode] = fm;
        }
    } else {
        s->b[B_failsafe_verified] = 0;
    }
    out.V = V_cmd;
    out.gamma = atan(tg);
    m->fs.V_prev = V_cmd; /* (nsb_fs_decide keeps them too: the same values) */
    m->fs.tg_prev = tg;
    if (s->i[I_mode] != prev_mode && m->cur < m->n) {
        static const char *const MODE[6] = {"nominal", "avoid", "slow", "stop", "failsafe",
                                            "emergency"};
        nsb_log(inst, NSB_OK, "logEvents", "t = %.3f s: mode %s -> %s (speed set-point %.2f m/s)",
                s->t_start + (double)s->steps * s->r[R_dt], MODE[prev_mode % 6],
                MODE[s->i[I_mode]], s->r[R_speed_setpoint]);
        if (prev_mode >= 4 && s->i[I_mode] < 4) {
            m->fs_resumed = 1; /* the segment's analysis assumed no braking: run it again */
            m->avoid_dir = 0;  /* and an orbit starts afresh at the speed there is */
        }
    }
    s->i[I_avoid_dir] = avoiding ? m->avoid_dir : 0;
    s->i[I_avoid_obstacle] = m->avoid_dir != 0 ? m->avoid_slot : -1;
    s->r[R_avoid_radius] = m->avoid_dir != 0 ? m->orbit.b : 0.0;
    if (m->cur != before) {
        m->switches += m->cur - before;
        const double t = s->t_start + (double)s->steps * s->r[R_dt];
        if (m->cur >= m->n) {
            nsb_log(inst, NSB_OK, "logEvents", "t = %.3f s: wp[%d] switched, mission complete",
                    t, m->n - 1);
        } else {
            nsb_log(inst, NSB_OK, "logEvents", "t = %.3f s: switched from wp[%d] to wp[%d]", t,
                    before, m->cur);
        }
    }
    write_outputs(s, &out);
}

nsb_status model_start(Instance *inst, ModelState *s)
{
    ModelData *m = &s->m;
    memset(m, 0, sizeof *m);
    read_parameters(s);
    int fixed[NSB_MAX_WP];
    for (int k = 0; k < m->n; k++) {
        fixed[k] = s->b[B_WP_FIXED(k)] != 0 || m->n == 1;
    }
    const int rc = nsb_wp_headings(m->wp, m->n, fixed);
    if (rc < 0) {
        const int k = -1 - rc;
        nsb_log(inst, NSB_ERROR, "logStatusError",
                NSB_FN_EXIT_INIT ": wp[%d] and wp[%d] coincide at (%g, %g), so the "
                "Eq. 9 heading is undefined; expected distinct waypoints or wp[%d].fixed_theta",
                k, k + 1, m->wp[k].x, m->wp[k].y, k);
        return NSB_ERROR;
    }
    read_monitor(s);
    if (m->reach.mode != NSB_REACH_OFF) {
        char why[160];
        if (!nsb_reach_check(&m->reach, &m->wp[0], why, sizeof why)) {
            nsb_log(inst, NSB_ERROR, "logStatusError", NSB_FN_EXIT_INIT ": monitor: %s",
                    why);
            return NSB_ERROR;
        }
    }
    if (m->adapt_mode == 1 && m->table_n < 1) {
        nsb_log(inst, NSB_ERROR, "logStatusError",
                NSB_FN_EXIT_INIT ": adapt.mode 1 (the offline K_theta table) expected "
                "adapt.table.count >= 1 entries but was %d", m->table_n);
        return NSB_ERROR;
    }
    m->analyses = 0;
    m->speed_factor = 1.0;
    m->avoid_dir = 0;
    m->avoid_slot = -1;
    m->avoid_cleared = 0;
    s->i[I_risk_count] = s->i[I_risk_unmitigated] = s->i[I_gain_changes] = 0;
    s->i[I_speed_changes] = 0;
    if (m->gains.literal) {
        nsb_log(inst, NSB_WARNING, "logStatusWarning",
                "literal_law is on: the original 1/sin(e_theta) chatters and can pass a "
                "waypoint to the side (the paper's Eq. 6 near e_theta = 0); use it for "
                "comparison only");
    }
    sample(inst, s);
    return m->gains.literal ? NSB_WARNING : NSB_OK;
}

nsb_status model_step(Instance *inst, ModelState *s, int n)
{
    (void)n; /* sample-and-hold over the whole communication step */
    sample(inst, s);
    return NSB_OK;
}

static int all_finite(const double *x, int n)
{
    for (int k = 0; k < n; k++) {
        if (!isfinite(x[k])) {
            return 0;
        }
    }
    return 1;
}

const char *model_state_check(const ModelState *s)
{
    const ModelData *m = &s->m;
    if (m->n < 0 || m->n > NSB_MAX_WP || m->cur < 0 || m->cur > m->n) {
        return "the waypoint count or the current target is outside the waypoint array";
    }
    if (m->switches < 0 || m->analyses < 0 || m->rerun < 0 || m->last_analysis < 0 ||
        m->adapt_tries < 0 || m->slow_recheck < 0) {
        return "a counter is negative";
    }
    if (m->table_n < 0 || m->table_n > 34 || !all_finite(m->table_K, m->table_n) ||
        !all_finite(m->table_rot, m->table_n)) {
        return "the offline gain table is outside its array or not finite";
    }
    if (m->fs.held.n < 0 || m->fs.held.n > NSB_FS_MAX || m->fs.from < 0 ||
        m->fs.from > NSB_FS_MAX || !all_finite(m->fs.held.V, m->fs.held.n) ||
        !all_finite(m->fs.held.tg, m->fs.held.n) || !isfinite(m->fs.V_prev) ||
        !isfinite(m->fs.tg_prev)) {
        return "the fail-safe's held plan is outside its array or not finite";
    }
    if (m->avoid_dir < -1 || m->avoid_dir > 1 || m->avoid_slot < -1 ||
        m->avoid_slot >= NSB_MAX_OBS) {
        return "the avoidance direction or obstacle slot is not one of its values";
    }
    if (!(m->speed_factor >= 0.0 && m->speed_factor <= 1.0)) {
        return "the speed factor is outside [0, 1]";
    }
    for (int k = 0; k < m->n; k++) {
        const nsb_waypoint *w = &m->wp[k];
        if (!isfinite(w->x + w->y + w->th + w->V_T + w->E_d + w->E_angle)) {
            return "a waypoint is not finite";
        }
    }
    const double g[] = {m->gains.K_d, m->gains.K_l, m->gains.K_o, m->gains.K_x,
                        m->gains.K_VT, m->gains.K_th, m->lim.l_b, m->lim.V_max,
                        m->lim.gamma_max, m->K_nom};
    if (!all_finite(g, (int)(sizeof g / sizeof g[0]))) {
        return "a gain or a vehicle limit is not finite";
    }
    if (m->reach.mode != 0 && m->n > 0) {
        char why[200];
        if (!nsb_reach_check(&m->reach, &m->wp[m->cur < m->n ? m->cur : m->n - 1], why,
                             sizeof why)) {
            return "the monitor's settings are not usable";
        }
    }
    return NULL;
}
