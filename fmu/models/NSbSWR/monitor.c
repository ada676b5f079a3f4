/* NSbSWR.fmu's monitor glue: its parameters read, the analysis set up from the inputs,
 * run (nominal and on the orbit) through the policy kernel, and its outputs written. Part of
 * the model's single translation unit (all.c). */
#include "fmu_model.h"

#include <string.h>

#include "assign.h"
#include "avoid.h"
#include "controller.h"
#include "reach.h"
#include "adapt.h"
#include "policy.h"
#include "risk.h"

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

/* The fixed-heading flags of the waypoints (nsb_wp_headings): the parameter, or a single
 * waypoint's own heading. */
static void wp_fixed(const ModelState *s, int *fixed)
{
    for (int k = 0; k < s->m.n; k++) {
        fixed[k] = s->b[B_WP_FIXED(k)] != 0 || s->m.n == 1;
    }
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
        nsb_obstacle *o = &e->obs[e->no];
        o->x = s->r[R_OBS_X(j)], o->y = s->r[R_OBS_Y(j)], o->th = s->r[R_OBS_TH(j)];
        o->length = s->r[R_OBS_L(j)], o->width = s->r[R_OBS_W(j)], o->speed = s->r[R_OBS_V(j)];
        o->kappa_lo = s->r[R_OBS_KLO(j)], o->kappa_hi = s->r[R_OBS_KHI(j)];
        o->s_max = s->r[R_OBS_SMAX(j)];
        o->turn_lo = s->r[R_OBS_TLO(j)], o->turn_hi = s->r[R_OBS_THI(j)];
        o->lat = s->r[R_OBS_LAT(j)], o->lat_max = s->r[R_OBS_LATMAX(j)];
        o->head = s->r[R_OBS_HEAD(j)];
        o->path_n = s->i[I_OBS_PATHN(j)];
        _Static_assert(R_OBS_PX1(0) == R_OBS_PX0(0) + NSB_MAX_OBS &&
                           R_OBS_PY1(0) == R_OBS_PY0(0) + NSB_MAX_OBS,
                       "a path point's field is the block of slots after the one before");
        for (int k = 0; k < o->path_n; k++) { /* each point's field is a block of the slots */
            o->path_x[k] = s->r[R_OBS_PX0(j) + k * NSB_MAX_OBS];
            o->path_y[k] = s->r[R_OBS_PY0(j) + k * NSB_MAX_OBS];
        }
        e->slot[e->no++] = j;
    }
    e->LD = s->r[R_LD];
    e->LD_moving = s->r[R_LD_moving];
}

/* The followers as the monitor predicts them, their part left to them as the fail-safe
 * does (failsafe.h follow_b): one behind the vehicle at pose p, driving its way, where it
 * stands (a prediction of it closing in would slow the vehicle down, the wrong answer). */
static void followers_stand(const ModelState *s, const nsb_pose *p, Env *e)
{
    if (!(s->r[R_failsafe_follower_braking] > 0.0)) {
        return;
    }
    for (int j = 0; j < e->no; j++) {
        if (NSB_MOVING(&e->obs[j]) && nsb_fs_follows(p, &e->obs[j])) {
            e->obs[j].s_max = NSB_FS_STANDS;
        }
    }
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
    followers_stand(s, p, &env);
    ModelScratch *scr = nsb_scratch(inst);
    if (m->avoid_dir != 0) {
        monitor_avoid(inst, s, &sp, x0, &env, t);
        return;
    }
    /* in another lane (a verified lane change) the nominal K_theta: adapted for a border's
     * LD band, it turned the move across so slowly that the ego stayed beside the car */
    const int adapt = m->lane != 0 || m->lane_back ? 0 : m->adapt_mode;
    m->lane_back = 0;
    const nsb_policy pol = {m->gains, m->lim, adapt, m->adapt_margin, m->adapt_tries,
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
