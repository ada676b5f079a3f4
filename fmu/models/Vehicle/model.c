/* Vehicle.fmu: the tricycle plant with a bounded, seeded derivative disturbance.
 *
 * Each internal sample of dt draws w = (w_x, w_y, w_theta), each a Gaussian with
 * sigma = bound/2 truncated to +-bound (SPEC section 5), holds it and the inputs V, gamma
 * over the sample, and integrates the exact arc. The same seed gives the same run. The speed
 * is a state: it follows the command V within a_max (accelerating) and b_emergency (the
 * hardest braking), 0 meaning no limit (the paper's instantaneous speed). */

#include "fmu_model.h"

#include <string.h>

#include "nsb_math.h"
#include "plant.h"

static void write_outputs(ModelState *s, double V, double gamma, double accel)
{
    s->r[R_accel] = accel;
    s->r[R_pose_x] = s->m.pose.x;
    s->r[R_pose_y] = s->m.pose.y;
    s->r[R_pose_theta] = s->m.pose.th;
    s->r[R_V_applied] = V;
    s->r[R_gamma_applied] = gamma;
}

nsb_status model_start(Instance *inst, ModelState *s)
{
    (void)inst;
    ModelData *m = &s->m;
    memset(m, 0, sizeof *m);
    m->lim.l_b = s->r[R_l_b];
    m->lim.V_max = s->r[R_V_max];
    m->lim.gamma_max = s->r[R_gamma_max];
    m->pose.x = s->r[R_x0];
    m->pose.y = s->r[R_y0];
    m->pose.th = nsb_wrap(s->r[R_theta0]);
    m->a_max = s->r[R_a_max] > 0.0 ? s->r[R_a_max] : INFINITY;
    m->b_emergency = s->r[R_b_emergency] > 0.0 ? s->r[R_b_emergency] : INFINITY;
    m->V = nsb_clip(s->r[R_V0], 0.0, m->lim.V_max);
    nsb_rng_seed(&m->rng, (uint64_t)s->i[I_seed]);
    write_outputs(s, m->V, 0.0, 0.0);
    return NSB_OK;
}

nsb_status model_step(Instance *inst, ModelState *s, int n)
{
    ModelData *m = &s->m;
    const double bound[3] = {s->r[R_w_x], s->r[R_w_y], s->r[R_w_theta]};
    const double dt = s->r[R_dt], V_start = m->V;
    double ga = 0.0;
    for (int k = 0; k < n; k++) {
        double w[3];
        for (int j = 0; j < 3; j++) {
            w[j] = nsb_rng_truncnorm(&m->rng, bound[j]);
        }
        /* the speed follows the command within the acceleration and emergency-braking
         * limits, then is held over the sample */
        m->V = nsb_speed_follow(m->V, s->r[R_V], m->a_max, m->b_emergency, m->lim.V_max, dt);
        nsb_plant_step(&m->lim, &m->pose, m->V, s->r[R_gamma], w, dt, NULL, &ga);
    }
    const double Va = m->V;
    if (!isfinite(m->pose.x) || !isfinite(m->pose.y) || !isfinite(m->pose.th)) {
        nsb_log(inst, NSB_ERROR, "logStatusError", NSB_FN_DO_STEP ": the pose became non-finite");
        return NSB_ERROR;
    }
    write_outputs(s, Va, ga, n > 0 ? (Va - V_start) / (n * dt) : 0.0);
    return NSB_OK;
}

const char *model_state_check(const ModelState *s)
{
    const ModelData *m = &s->m;
    if (!isfinite(m->pose.x) || !isfinite(m->pose.y) || !isfinite(m->pose.th)) {
        return "the pose is not finite";
    }
    if (!(m->V >= 0.0) || !isfinite(m->V)) {
        return "the speed is not a finite value >= 0";
    }
    if (!(m->a_max > 0.0) || !(m->b_emergency > 0.0)) { /* INFINITY: none */
        return "the longitudinal limits are not > 0";
    }
    if (!isfinite(m->lim.l_b) || !isfinite(m->lim.V_max) || !isfinite(m->lim.gamma_max)) {
        return "the vehicle limits are not finite";
    }
    return NULL;
}
