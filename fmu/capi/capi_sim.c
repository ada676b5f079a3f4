/* The C API's ground truth for the monitor: seeded Monte Carlo runs of the closed loop and
 * the adversarial inner bound. */
#include "capi_int.h"

static void draw3(nsb_rng *r, const double bound[3], double out[3])
{
    for (int j = 0; j < 3; j++) {
        out[j] = nsb_rng_truncnorm(r, bound[j]);
    }
}

/* The Monte Carlo spec's own checks (the gains and limits aside). */
static int check_sim_spec(const nsb_sim_spec *spec, const nsb_pose *start, int n_runs)
{
    if (!(spec->a_max > 0.0) || !(spec->b_max > 0.0) || !(spec->v0 >= 0.0) ||
        !(spec->v0 <= spec->lim.V_max)) {
        return NSB_E_RANGE;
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
    return NSB_OK;
}

/* The waypoints checked into w, their Eq. 9 headings filled unless fixed. */
static int sim_waypoints(const nsb_sim_spec *spec, const nsb_waypoint *wp, int n_wp,
                         nsb_waypoint w[NSB_MAX_WP])
{
    if (n_wp < 1 || n_wp > NSB_MAX_WP) {
        return NSB_E_WAYPOINT;
    }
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
    return NSB_OK;
}

/* Run r of the Monte Carlo simulation: its own seed, rows r * (max_steps + 1) + k. */
static void simulate_run(const nsb_sim_spec *spec, const nsb_waypoint *w, int n_wp,
                         const nsb_pose *start, int r, double *states, int *target, double *vl,
                         int *sat, int *finish)
{
    const long long stride = (long long)spec->max_steps + 1;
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
    double Vprev = spec->v0;
    for (long long k = 0; k <= spec->max_steps; k++) {
        const long long at = r * stride + k;
        if (!done) {
            double n[3];
            draw3(&rng, spec->n_bound, n);
            const nsb_pose seen = {p.x + n[0], p.y + n[1], p.th + n[2]};
            done = nsb_nav_sample(&nav, &seen, &out);
            out.V = nsb_speed_follow(Vprev, out.V, spec->a_max, spec->b_max,
                                     spec->lim.V_max, spec->dt);
            Vprev = out.V;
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

API int nsb_simulate(const nsb_sim_spec *spec, const nsb_waypoint *wp, int n_wp,
                     const nsb_pose *start, int n_runs, double *states, int *target, double *vl,
                     int *sat, int *finish)
{
    if (!spec || !wp || !start || !finish) {
        return NSB_E_NULL;
    }
    int rc = check_gains(&spec->gains, &spec->lim);
    if (!rc) {
        rc = check_sim_spec(spec, start, n_runs);
    }
    nsb_waypoint w[NSB_MAX_WP];
    if (!rc) {
        rc = sim_waypoints(spec, wp, n_wp, w);
    }
    if (rc) {
        return rc;
    }
    for (int r = 0; r < n_runs; r++) {
        simulate_run(spec, w, n_wp, start, r, states, target, vl, sat, finish);
    }
    return NSB_OK;
}

/* One sample of the closed loop at a point, with its Jacobians (mid of the point AD). */
static void point_step(const nsb_sim_spec *sp, const nsb_waypoint *t, const double x[3],
                       const double w[3], const double n[3], double out[3], double J[3][9])
{
    nsb_iv X[3], W[3], N[3];
    for (int i = 0; i < 3; i++) {
        X[i] = iv_pt(x[i]);
        W[i] = iv_pt(w[i]);
        N[i] = iv_pt(n[i]);
    }
    nsb_step_ad s;
    rl_step_ad(&sp->gains, &sp->lim, t, X, W, N, sp->dt, NULL, 1, &s);
    nsb_step_ad2 q;
    rl_step_ad2(&sp->gains, &sp->lim, t, X, sp->dt, NULL, &q);
    for (int i = 0; i < 3; i++) {
        for (int j = 0; j < 3; j++) {
            J[i][j] = iv_mid(q.F[i].d[j]);
        }
        for (int j = 0; j < 3; j++) {
            J[i][3 + j] = iv_mid(s.F[i].d[NSB_ADD_W + j]); /* w */
            J[i][6 + j] = iv_mid(s.F[i].d[NSB_ADD_N + j]); /* n */
        }
    }
    /* the state itself from the double law, exactly as the controller and plant run */
    nsb_pose p = {x[0], x[1], x[2]};
    const nsb_pose seen = {x[0] + n[0], x[1] + n[1], x[2] + n[2]};
    nsb_control_out o;
    nsb_control(&sp->gains, &sp->lim, t, &seen, &o);
    nsb_plant_step(&sp->lim, &p, o.V, o.gamma, w, sp->dt, NULL, NULL);
    out[0] = p.x;
    out[1] = p.y;
    out[2] = x[2] + nsb_wrap(p.th - x[2]); /* heading kept continuous */
}

static double sgn(double v)
{
    return v > 0.0 ? 1.0 : (v < 0.0 ? -1.0 : 0.0);
}

API int nsb_adversarial(const nsb_sim_spec *spec, const nsb_waypoint *t, const nsb_pose *start,
                        int K, const double dir[3], int max_iter, double *traj, double *value)
{
    if (!spec || !t || !start || !dir || !value) {
        return NSB_E_NULL;
    }
    if (K < 1 || max_iter < 1 || check_gains(&spec->gains, &spec->lim) || !positive(spec->dt)) {
        return NSB_E_RANGE;
    }
    double *x = malloc(sizeof *x * 3 * (size_t)(K + 1));
    double *w = calloc(3 * (size_t)K, sizeof *w);
    double *n = calloc(3 * (size_t)K, sizeof *n);
    double (*J)[3][9] = malloc(sizeof *J * (size_t)K);
    if (!x || !w || !n || !J) {
        free(x), free(w), free(n), free(J);
        return NSB_E_NULL;
    }
    double e0[3];
    for (int i = 0; i < 3; i++) {
        e0[i] = spec->x0_half[i] * sgn(dir[i]);
    }
    double best = -INFINITY;
    int it = 0;
    for (; it < max_iter; it++) {
        x[0] = start->x + e0[0];
        x[1] = start->y + e0[1];
        x[2] = start->th + e0[2];
        for (int k = 0; k < K; k++) {
            point_step(spec, t, &x[3 * k], &w[3 * k], &n[3 * k], &x[3 * (k + 1)], J[k]);
        }
        const double v = dir[0] * x[3 * K] + dir[1] * x[3 * K + 1] + dir[2] * x[3 * K + 2];
        if (v > best) {
            best = v;
            if (traj) {
                memcpy(traj, x, sizeof *x * 3 * (size_t)(K + 1));
            }
        }
        /* costate backwards; bang-bang choices where the costate gradient points */
        double p[3] = {dir[0], dir[1], dir[2]};
        int changed = 0;
        for (int k = K - 1; k >= 0; k--) {
            for (int l = 0; l < 3; l++) {
                double gw = 0.0, gn = 0.0;
                for (int i = 0; i < 3; i++) {
                    gw += J[k][i][3 + l] * p[i];
                    gn += J[k][i][6 + l] * p[i];
                }
                const double nw = spec->w_bound[l] * sgn(gw), nn = spec->n_bound[l] * sgn(gn);
                changed |= nw != w[3 * k + l] || nn != n[3 * k + l];
                w[3 * k + l] = nw;
                n[3 * k + l] = nn;
            }
            double q[3];
            for (int j = 0; j < 3; j++) {
                q[j] = J[k][0][j] * p[0] + J[k][1][j] * p[1] + J[k][2][j] * p[2];
            }
            memcpy(p, q, sizeof p);
        }
        for (int i = 0; i < 3; i++) {
            const double ne = spec->x0_half[i] * sgn(p[i]);
            changed |= ne != e0[i];
            e0[i] = ne;
        }
        if (!changed) {
            it++;
            break;
        }
    }
    *value = best;
    free(x), free(w), free(n), free(J);
    return it;
}
