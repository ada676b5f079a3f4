/* NSbSWR.fmu: sequential target assignment and the control law on the measured pose.
 *
 * Timing: a sampled-data controller. At fmi2ExitInitializationMode and at the start of
 * every fmi2DoStep(t, H) it samples the pose inputs (the pose at time t), applies
 * Algorithm 1 and Eqs. 5-8, and holds V and gamma as its outputs for [t, t + H). With a
 * Gauss-Seidel master (controller first, then the vehicle) the loop has no delay and
 * matches the paper's sampled loop for H = dt; H = m dt samples the pose every H. */

#include "fmu_model.h"

#include <string.h>

#include "assign.h"
#include "controller.h"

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

static void sample(Instance *inst, ModelState *s)
{
    ModelData *m = &s->m;
    const nsb_pose p = {s->r[R_pose_x], s->r[R_pose_y], s->r[R_pose_theta]};
    nsb_nav nav = {m->wp, m->n, m->gains, m->lim, m->cur};
    nsb_control_out out;
    const int before = m->cur;
    nsb_nav_sample(&nav, &p, &out);
    m->cur = nav.cur;
    if (m->cur != before) {
        m->switches += m->cur - before;
        const double t = s->t_start + (double)s->steps * s->r[R_dt];
        if (m->cur >= m->n) {
            nsb_log(inst, fmi2OK, "logEvents", "t = %.3f s: wp[%d] switched, mission complete",
                    t, m->n - 1);
        } else {
            nsb_log(inst, fmi2OK, "logEvents", "t = %.3f s: switched from wp[%d] to wp[%d]", t,
                    before, m->cur);
        }
    }
    write_outputs(s, &out);
}

fmi2Status model_start(Instance *inst, ModelState *s)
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
        nsb_log(inst, fmi2Error, "logStatusError",
                "fmi2ExitInitializationMode: wp[%d] and wp[%d] coincide at (%g, %g), so the "
                "Eq. 9 heading is undefined; expected distinct waypoints or wp[%d].fixed_theta",
                k, k + 1, m->wp[k].x, m->wp[k].y, k);
        return fmi2Error;
    }
    if (m->gains.literal) {
        nsb_log(inst, fmi2Warning, "logStatusWarning",
                "literal_law is on: the original 1/sin(e_theta) chatters and can pass a "
                "waypoint to the side (SPEC section 3); use it for comparison only");
    }
    sample(inst, s);
    return m->gains.literal ? fmi2Warning : fmi2OK;
}

fmi2Status model_step(Instance *inst, ModelState *s, int n)
{
    (void)n; /* sample-and-hold over the whole communication step */
    sample(inst, s);
    return fmi2OK;
}
