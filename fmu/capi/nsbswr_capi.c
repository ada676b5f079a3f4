#include "nsbswr_capi.h"

#include <math.h>
#include <string.h>

#include "assign.h"
#include "controller.h"
#include "plant.h"
#include "rng.h"
#include "sizes.h"

#define API __attribute__((visibility("default")))

API int nsb_api_version(void)
{
    return NSB_API_VERSION;
}

API int nsb_max_waypoints(void)
{
    return NSB_MAX_WP;
}

API int nsb_sizeof(const char *type_name)
{
    static const struct {
        const char *name;
        int size;
    } T[] = {
        {"nsb_pose", (int)sizeof(nsb_pose)},
        {"nsb_limits", (int)sizeof(nsb_limits)},
        {"nsb_gains", (int)sizeof(nsb_gains)},
        {"nsb_waypoint", (int)sizeof(nsb_waypoint)},
        {"nsb_control_out", (int)sizeof(nsb_control_out)},
        {"nsb_sim_spec", (int)sizeof(nsb_sim_spec)},
    };
    for (size_t k = 0; type_name && k < sizeof T / sizeof T[0]; k++) {
        if (strcmp(type_name, T[k].name) == 0) {
            return T[k].size;
        }
    }
    return -1;
}

API const char *nsb_strerror(int code)
{
    switch (code) {
    case NSB_OK: return "ok";
    case NSB_E_NULL: return "a required pointer was NULL";
    case NSB_E_RANGE: return "a parameter is out of range or not finite";
    case NSB_E_WAYPOINT: return "the waypoint list is empty, too long, or two waypoints coincide";
    default: return "unknown error";
    }
}

static int positive(double x)
{
    return isfinite(x) && x > 0.0;
}

static int check_gains(const nsb_gains *g, const nsb_limits *lim)
{
    if (!positive(g->K_d) || !positive(g->K_l) || !positive(g->K_o) || !positive(g->K_x) ||
        !positive(g->K_VT) || !positive(g->K_th) || !isfinite(g->eps) || g->eps < 0.0) {
        return NSB_E_RANGE;
    }
    if (!positive(lim->l_b) || !positive(lim->V_max) || !positive(lim->gamma_max) ||
        lim->gamma_max >= 1.5) {
        return NSB_E_RANGE;
    }
    return NSB_OK;
}

static int finite_pose(const nsb_pose *p)
{
    return isfinite(p->x) && isfinite(p->y) && isfinite(p->th);
}

API int nsb_control_step(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                         const nsb_pose *p, nsb_control_out *out)
{
    if (!g || !lim || !t || !p || !out) {
        return NSB_E_NULL;
    }
    const int rc = check_gains(g, lim);
    if (rc || !finite_pose(p) || !isfinite(t->x) || !isfinite(t->y) || !isfinite(t->th) ||
        !positive(t->V_T)) {
        return rc ? rc : NSB_E_RANGE;
    }
    nsb_control(g, lim, t, p, out);
    return NSB_OK;
}

API int nsb_plant_step_api(const nsb_limits *lim, nsb_pose *p, double V, double gamma,
                           const double w[3], double h)
{
    if (!lim || !p) {
        return NSB_E_NULL;
    }
    if (!positive(lim->l_b) || !finite_pose(p) || !isfinite(V) || !isfinite(gamma) ||
        !positive(h)) {
        return NSB_E_RANGE;
    }
    nsb_plant_step(lim, p, V, gamma, w, h, NULL, NULL);
    return NSB_OK;
}

API int nsb_headings(nsb_waypoint *wp, int n)
{
    if (!wp) {
        return NSB_E_NULL;
    }
    if (n < 1 || n > NSB_MAX_WP) {
        return NSB_E_WAYPOINT;
    }
    return nsb_wp_headings(wp, n, NULL) < 0 ? NSB_E_WAYPOINT : NSB_OK;
}

static void draw3(nsb_rng *r, const double bound[3], double out[3])
{
    for (int j = 0; j < 3; j++) {
        out[j] = nsb_rng_truncnorm(r, bound[j]);
    }
}

API int nsb_simulate(const nsb_sim_spec *spec, const nsb_waypoint *wp, int n_wp,
                     const nsb_pose *start, int n_runs, double *states, int *target, double *vl,
                     int *sat, int *finish)
{
    if (!spec || !wp || !start || !finish) {
        return NSB_E_NULL;
    }
    int rc = check_gains(&spec->gains, &spec->lim);
    if (rc) {
        return rc;
    }
    if (!positive(spec->dt) || spec->max_steps < 0 || n_runs < 0 || !finite_pose(start)) {
        return NSB_E_RANGE;
    }
    for (int j = 0; j < 3; j++) {
        if (!(spec->x0_half[j] >= 0.0) || !(spec->w_bound[j] >= 0.0) ||
            !(spec->n_bound[j] >= 0.0) || !isfinite(spec->x0_half[j] + spec->w_bound[j] +
                                                     spec->n_bound[j])) {
            return NSB_E_RANGE;
        }
    }
    if (n_wp < 1 || n_wp > NSB_MAX_WP) {
        return NSB_E_WAYPOINT;
    }
    nsb_waypoint w[NSB_MAX_WP];
    memcpy(w, wp, (size_t)n_wp * sizeof *w);
    for (int i = 0; i < n_wp; i++) {
        if (!isfinite(w[i].x) || !isfinite(w[i].y) || !isfinite(w[i].th) || !positive(w[i].V_T) ||
            !(w[i].E_d >= 0.0) || !(w[i].E_angle >= 0.0) || !isfinite(w[i].c_T)) {
            return NSB_E_WAYPOINT;
        }
    }
    if (!spec->fixed_headings && n_wp > 1 && nsb_wp_headings(w, n_wp, NULL) < 0) {
        return NSB_E_WAYPOINT;
    }
    const long long stride = (long long)spec->max_steps + 1;
    for (int r = 0; r < n_runs; r++) {
        nsb_rng rng;
        nsb_rng_seed(&rng, spec->seed + (uint64_t)r);
        double e0[3];
        draw3(&rng, spec->x0_half, e0);
        nsb_pose p = {start->x + e0[0], start->y + e0[1], start->th + e0[2]};
        nsb_nav nav = {w, n_wp, spec->gains, spec->lim, 0};
        nsb_control_out out;
        memset(&out, 0, sizeof out);
        finish[r] = -1;
        int done = 0;
        for (long long k = 0; k <= spec->max_steps; k++) {
            const long long at = r * stride + k;
            if (!done) {
                double n[3];
                draw3(&rng, spec->n_bound, n);
                const nsb_pose seen = {p.x + n[0], p.y + n[1], p.th + n[2]};
                done = nsb_nav_sample(&nav, &seen, &out);
                if (done) {
                    finish[r] = (int)k;
                }
            }
            if (states) {
                states[at * 3 + 0] = p.x;
                states[at * 3 + 1] = p.y;
                states[at * 3 + 2] = p.th;
            }
            if (target) {
                target[at] = nav.cur;
            }
            if (vl) {
                vl[at] = out.V_L;
            }
            if (sat) {
                sat[at] = out.steer_sat;
            }
            if (!done && k < spec->max_steps) {
                double dw[3];
                draw3(&rng, spec->w_bound, dw);
                nsb_plant_step(&spec->lim, &p, out.V, out.gamma, dw, spec->dt, NULL, NULL);
            }
        }
    }
    return NSB_OK;
}
