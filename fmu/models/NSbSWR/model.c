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
        m->lane_off[0][k] = s->r[R_WP_LL(k)];
        m->lane_off[1][k] = s->r[R_WP_LR(k)];
    }
    m->lane_on = s->b[B_lane_change_mode] != 0;
    m->lane_ahead = s->r[R_lane_change_lookahead];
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
    s->i[I_lane] = m->lane;
    s->i[I_lane_changes] = m->lane_changes;
}

/* The law's command for this sample (or the verified orbit's, or a stop), at the set-point
 * speed; the speed set-point and mode outputs. Returns 1 while the orbit is driven. */
static int law_command(ModelState *s, const nsb_pose *p, nsb_control_out *out)
{
    ModelData *m = &s->m;
    nsb_waypoint wp_now[NSB_MAX_WP];
    memcpy(wp_now, m->wp, sizeof(nsb_waypoint) * (size_t)m->n);
    nsb_limits lim_now = m->lim;
    const double f = m->speed_factor;
    if (m->cur < m->n && f > 0.0 && f < 1.0) {
        wp_now[m->cur].V_T *= f;
    }
    nsb_nav nav = {wp_now, m->n, m->gains, lim_now, m->cur};
    nsb_nav_sample(&nav, p, out);
    const int avoiding = m->avoid_dir != 0 && (m->avoid_ok || m->reach.mode == NSB_REACH_OFF) &&
                         f > 0.0 && m->cur < m->n; /* (no monitor: the orbit unverified) */
    if (avoiding) { /* the orbit the monitor verified, at its speed */
        int sat = 0;
        out->gamma = nsb_avoid_steer(&m->orbit, &m->lim, p, &sat);
        out->V = m->orbit.V;
        out->steer_sat = sat;
    }
    if (f == 0.0 && m->cur < m->n) {
        out->V = 0.0; /* stopped: hold still until a re-check clears */
        out->gamma = 0.0;
    }
    s->r[R_speed_setpoint] = m->cur < m->n && f > 0.0 ? (avoiding ? m->orbit.V : wp_now[m->cur].V_T) : 0.0;
    s->i[I_mode] = f == 0.0 ? 3 : (avoiding ? 1 : (f == 1.0 ? 0 : 2));
    return avoiding;
}

/* The command within the acceleration limits, then only if a verified stop follows (the
 * fail-safe may change it and the mode). */
static void limit_command(Instance *inst, ModelState *s, const nsb_pose *p, int avoiding,
                          nsb_control_out *out)
{
    ModelData *m = &s->m;
    const double dt = s->r[R_dt];
    double V_cmd = nsb_speed_follow(m->fs.V_prev, out->V, m->acc.a_max, m->acc.b_max,
                                    m->lim.V_max, dt);
    double tg = tan(out->gamma);
    if (m->fs_on && m->cur < m->n) {
        const nsb_nav fnav = {m->wp, m->n, m->gains, m->lim, m->cur};
        const int fm = failsafe(inst, s, p, &fnav, avoiding ? &m->orbit : NULL, &V_cmd, &tg);
        if (fm) {
            s->i[I_mode] = fm;
        }
    } else {
        s->b[B_failsafe_verified] = 0;
    }
    out->V = V_cmd;
    out->gamma = atan(tg);
    m->fs.V_prev = V_cmd; /* (nsb_fs_decide keeps them too: the same values) */
    m->fs.tg_prev = tg;
}

/* A change of mode into the log; leaving the fail-safe re-runs the segment's analysis. */
static void mode_change(Instance *inst, ModelState *s, int prev_mode)
{
    ModelData *m = &s->m;
    if (s->i[I_mode] == prev_mode || m->cur >= m->n) {
        return;
    }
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

/* A waypoint switch counted and logged. */
static void switched(Instance *inst, ModelState *s, int before)
{
    ModelData *m = &s->m;
    if (m->cur == before) {
        return;
    }
    m->switches += m->cur - before;
    const double t = s->t_start + (double)s->steps * s->r[R_dt];
    if (m->cur >= m->n) {
        nsb_log(inst, NSB_OK, "logEvents", "t = %.3f s: wp[%d] switched, mission complete", t,
                m->n - 1);
    } else {
        nsb_log(inst, NSB_OK, "logEvents", "t = %.3f s: switched from wp[%d] to wp[%d]", t,
                before, m->cur);
    }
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
    const int lane_event = lane_update(inst, s, &p);
    if (lane_event) {
        m->avoid_dir = 0; /* the way ahead changed: the orbit too */
    }
    const int avoid_event = avoid_update(inst, s, &p);
    if (m->cur != before || m->analyses == 0 || avoid_event != 0 || m->fs_resumed ||
        lane_event ||
        (m->rerun > 0 && s->steps - m->last_analysis >= m->rerun) ||
        ((m->speed_factor < 1.0 || m->avoid_dir != 0) &&
         s->steps - m->last_analysis >= m->slow_recheck)) {
        m->fs_resumed = 0;
        monitor_run(inst, s, &p);
    }
    const int avoiding = law_command(s, &p, &out);
    limit_command(inst, s, &p, avoiding, &out);
    mode_change(inst, s, prev_mode);
    s->i[I_avoid_dir] = avoiding ? m->avoid_dir : 0;
    s->i[I_avoid_obstacle] = m->avoid_dir != 0 ? m->avoid_slot : -1;
    s->r[R_avoid_radius] = m->avoid_dir != 0 ? m->orbit.b : 0.0;
    switched(inst, s, before);
    write_outputs(s, &out);
}

nsb_status model_start(Instance *inst, ModelState *s)
{
    ModelData *m = &s->m;
    memset(m, 0, sizeof *m);
    read_parameters(s);
    int fixed[NSB_MAX_WP];
    wp_fixed(s, fixed);
    const int rc = nsb_wp_headings(m->wp, m->n, fixed);
    if (rc < 0) {
        const int k = -1 - rc;
        nsb_log(inst, NSB_ERROR, "logStatusError",
                NSB_FN_EXIT_INIT ": wp[%d] and wp[%d] coincide at (%g, %g), so the "
                "Eq. 9 heading is undefined; expected distinct waypoints or wp[%d].fixed_theta",
                k, k + 1, m->wp[k].x, m->wp[k].y, k);
        return NSB_ERROR;
    }
    memcpy(m->base, m->wp, sizeof(nsb_waypoint) * (size_t)m->n);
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
        !isfinite(m->fs.tg_prev) || (m->fs.through != 0 && m->fs.through != 1)) {
        return "the fail-safe's held plan is outside its array or not finite";
    }
    if (s->i[I_mode] < 0 || s->i[I_mode] > 5) {
        return "the driving mode is not one of its values (0 to 5)";
    }
    if (m->avoid_dir < -1 || m->avoid_dir > 1 || m->avoid_slot < -1 ||
        m->avoid_slot >= NSB_MAX_OBS) {
        return "the avoidance direction or obstacle slot is not one of its values";
    }
    if (m->lane < -1 || m->lane > 1 || m->lane_changes < 0 || m->lane_wait < 0 ||
        (m->lane_wants != 0 && m->lane_wants != 1) ||
        (m->lane_back != 0 && m->lane_back != 1) ||
        !isfinite(m->lane_ahead + m->lane_ox + m->lane_oy + m->lane_olen) ||
        !(m->lane_room >= 0.0 && m->lane_room <= 100.0)) {
        return "the lane-change state is not one of its values or not finite";
    }
    if (!(m->speed_factor >= 0.0 && m->speed_factor <= 1.0)) {
        return "the speed factor is outside [0, 1]";
    }
    for (int k = 0; k < m->n; k++) {
        const nsb_waypoint *w = &m->wp[k];
        const nsb_waypoint *b = &m->base[k];
        if (!isfinite(w->x + w->y + w->th + w->V_T + w->E_d + w->E_angle) ||
            !isfinite(b->x + b->y + b->th + b->V_T + b->E_d + b->E_angle) ||
            !(m->lane_off[0][k] >= 0.0) || !(m->lane_off[1][k] >= 0.0) ||
            !isfinite(m->lane_off[0][k] + m->lane_off[1][k])) {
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
