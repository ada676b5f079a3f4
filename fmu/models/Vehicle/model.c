/* Vehicle.fmu: the tricycle plant with a bounded, seeded derivative disturbance.
 *
 * Each internal sample of dt draws w = (w_x, w_y, w_theta), each a Gaussian with
 * sigma = bound/2 truncated to +-bound (SPEC section 5), holds it and the inputs V, gamma
 * over the sample, and integrates the exact arc. The same seed gives the same run. */

#include "fmu_model.h"

#include <string.h>

#include "nsb_math.h"
#include "plant.h"

static void write_outputs(ModelState *s, double V, double gamma)
{
    s->r[R_pose_x] = s->m.pose.x;
    s->r[R_pose_y] = s->m.pose.y;
    s->r[R_pose_theta] = s->m.pose.th;
    s->r[R_V_applied] = V;
    s->r[R_gamma_applied] = gamma;
}

fmi2Status model_start(Instance *inst, ModelState *s)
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
    nsb_rng_seed(&m->rng, (uint64_t)s->i[I_seed]);
    write_outputs(s, 0.0, 0.0);
    return fmi2OK;
}

fmi2Status model_step(Instance *inst, ModelState *s, int n)
{
    ModelData *m = &s->m;
    const double bound[3] = {s->r[R_w_x], s->r[R_w_y], s->r[R_w_theta]};
    double Va = 0.0, ga = 0.0;
    for (int k = 0; k < n; k++) {
        double w[3];
        for (int j = 0; j < 3; j++) {
            w[j] = nsb_rng_truncnorm(&m->rng, bound[j]);
        }
        nsb_plant_step(&m->lim, &m->pose, s->r[R_V], s->r[R_gamma], w, s->r[R_dt], &Va, &ga);
    }
    if (!isfinite(m->pose.x) || !isfinite(m->pose.y) || !isfinite(m->pose.th)) {
        nsb_log(inst, fmi2Error, "logStatusError", "fmi2DoStep: the pose became non-finite");
        return fmi2Error;
    }
    write_outputs(s, Va, ga);
    return fmi2OK;
}
