/* Kernel self-test, built by tests/test_sanitizers.py with AddressSanitizer and
 * UndefinedBehaviorSanitizer (-fno-sanitize-recover): any memory or UB error aborts.
 * It also checks a few facts of SPEC sections 1-4, so it cannot pass vacuously. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>

#include "avoid.h"
#include "nsbswr_capi.h"
#include "reach.h"
#include "risk.h"

#include "check.h"

/* An early stop for the test below: once the reachable space reaches x > 6 m. */
static int stop_past(void *ctx, const nsb_pt *hull, int n, int steps, char *why, size_t nwhy)
{
    int *asked = ctx;
    (*asked)++;
    for (int i = 0; i < n; i++) {
        if (hull[i].x > 6.0) {
            snprintf(why, nwhy, "past x = 6 m after %d steps", steps);
            return 1;
        }
    }
    return 0;
}

/* geo_footprint_hull against the hull of geo_footprint_points: every vertex is one of the
 * points, and every point is inside (or on) the polygon, which turns counter-clockwise. */
static int footprint_hull_ok(const nsb_footprint *fp, nsb_iv x, nsb_iv y, nsb_iv th)
{
    nsb_pt pts[32], h[12];
    const int np = geo_footprint_points(fp, x, y, th, pts);
    const int nh = geo_footprint_hull(fp, x, y, th, h);
    if (np != 32 || nh < 3 || nh > 12) {
        return 0;
    }
    for (int i = 0; i < nh; i++) {
        int found = 0;
        for (int k = 0; k < np && !found; k++) {
            found = pts[k].x == h[i].x && pts[k].y == h[i].y;
        }
        const nsb_pt a = h[i], b = h[(i + 1) % nh];
        for (int k = 0; k < np; k++) {
            const double cr = (b.x - a.x) * (pts[k].y - a.y) - (b.y - a.y) * (pts[k].x - a.x);
            if (cr < -1e-12) {
                return 0;
            }
        }
        if (!found) {
            return 0;
        }
    }
    return 1;
}

/* The shared set-up of the checks: the paper's gains and limits, a target 20 m ahead. */
typedef struct {
    nsb_gains g;
    nsb_limits lim;
    nsb_waypoint t;
    nsb_pose p;
} fixture;

#define D (3.14159265358979323846 / 180.0)

static fixture make_fixture(void)
{
    const fixture f = {{0.1, 1.8, 60.0, 0.4, 0.01, 0.19, 0.05, 0}, {2.5, 20 * D, 3.0},
                       {20.0, 0.0, 0.0, 1.0, 0.0, 1.0, 15 * D}, {0.0, 0.0, 0.0}};
    return f;
}

/* The Section 3.2-like segment's spec (120 steps) and a faster one that verifies. */
static nsb_reach_spec slow_spec(const fixture *f)
{
    const nsb_reach_spec rs = {f->g, f->lim, 0.02, NSB_REACH_ENHANCED, 2, 20, 120,
                               {0.05, 0.05, 0.5 * D}, {0.01, 0.01, 0.1 * D}, {4.0, 1.8, 0.7}, 8,
                               INFINITY, INFINITY, {0.0, 0.0}};
    return rs;
}

static const nsb_limits FAST = {2.5, 20 * D, 10.0};
static const nsb_waypoint TF = {12.0, 1.0, 10 * D, 5.0, 0.0, 1.0, 15 * D};
static const double XF[6] = {-0.1, 0.1, -0.1, 0.1, -0.5 * D, 0.5 * D};
static const nsb_waypoint T32 = {18.0, 3.0, 15 * D, 1.0, 0.0, 1.0, 15 * D};

static nsb_reach_spec fast_spec(const fixture *f)
{
    const nsb_reach_spec rf = {f->g, FAST, 0.02, NSB_REACH_ENHANCED, 2, 20, 400,
                               {0.1, 0.1, 0.5 * D}, {0.0, 0.0, 0.0}, {4.0, 1.8, 0.7}, 8,
                               INFINITY, INFINITY, {0.0, 0.0}};
    return rf;
}

static nsb_sim_spec sim_spec(const fixture *f)
{
    const nsb_sim_spec spec = {f->g, f->lim, 0.02, {0.05, 0.05, 0.5 * D}, {0.05, 0.05, 0.5 * D},
                               {0.01, 0.01, 0.1 * D}, 3000, 0, 42, INFINITY, INFINITY, 0.0};
    return spec;
}

#define FIXTURE                                                                           \
    fixture fx_ = make_fixture();                                                         \
    nsb_gains g = fx_.g;                                                                  \
    const nsb_limits lim = fx_.lim;                                                       \
    const nsb_waypoint t = fx_.t;                                                         \
    const nsb_pose p = fx_.p;                                                             \
    (void)g, (void)lim, (void)t, (void)p

/* The literal law at e_th = e_VT = 0 gives no NaN; bad arguments are refused with a code, never a crash. */
static void check_law(void)
{
    FIXTURE;
    nsb_control_out o;
    /* The literal law at e_th = e_VT = 0 must not produce NaN. */
    g.literal = 1;
    CHECK(nsb_control_step(&g, &lim, &t, &p, &o) == NSB_OK);
    CHECK(isfinite(o.V) && isfinite(o.gamma) && isfinite(o.c_c));
    g.literal = 0;
    CHECK(nsb_control_step(&g, &lim, &t, &p, &o) == NSB_OK);
    CHECK(fabs(o.gamma) < 1e-12 && o.V > 0.0);

    /* Bad arguments are refused with a code, never a crash. */
    CHECK(nsb_control_step(NULL, &lim, &t, &p, &o) == NSB_E_NULL);
    nsb_pose bad = {NAN, 0.0, 0.0};
    CHECK(nsb_control_step(&g, &lim, &t, &bad, &o) == NSB_E_RANGE);
    nsb_gains neg = g;
    neg.K_th = -1.0;
    CHECK(nsb_control_step(&neg, &lim, &t, &p, &o) == NSB_E_RANGE);
    CHECK(nsb_sizeof("nsb_pose") == (int)sizeof(nsb_pose));
    CHECK(nsb_sizeof("nope") == -1);
}

/* The footprint hull without sorting equals the hull of the 32 points. */
static void check_footprint_hull(void)
{
    FIXTURE;
    /* The footprint hull without sorting equals the hull of the 32 points, over headings
     * all around, wide and narrow heading ranges and thin and fat boxes. */
    {
        const nsb_footprint fp = {4.0, 1.8, 0.7};
        for (int k = 0; k < 720; k++) {
            const double th0 = -4.0 + 8.0 * k / 720.0, w = (k % 7) * 0.4 + 1e-3 * (k % 3);
            const double bw = (k % 5) * 0.7, bh = (k % 4) * 0.3;
            CHECK(footprint_hull_ok(&fp, iv(1.0, 1.0 + bw), iv(-2.0, -2.0 + bh),
                                    iv(th0, th0 + w)));
        }
        nsb_pt h[12];
        CHECK(geo_footprint_hull(&fp, iv(NAN, 0.0), iv(0.0, 0.0), iv(0.0, 0.0), h) == 0);
        CHECK(geo_footprint_hull(&fp, iv(0.0, 0.0), iv(0.0, 0.0), iv(0.0, 3.5), h) == 0);
    }
}

/* The hull accumulator never drops points. */
static void check_hull_accumulator(void)
{
    FIXTURE;
    /* The hull accumulator never drops points: 5000 points in order around a circle keep
     * every compacted hull at thousands of vertices (more than the buffer holds), and the
     * final 32-vertex hull still encloses all of them. */
    {
        nsb_hull_acc *acc = malloc(sizeof *acc);
        CHECK(acc != NULL);
        geo_acc_reset(acc);
        const int N = 5000;
        for (int k = 0; k < N; k++) {
            const double a = 2.0 * 3.14159265358979323846 * k / N;
            const nsb_pt q = {10.0 * cos(a), 10.0 * sin(a)};
            geo_acc_add_convex(acc, &q, 1);
        }
        nsb_pt h[32];
        const int nh = geo_acc_hull(acc, h, 32);
        CHECK(nh >= 3 && nh <= 32);
        for (int k = 0; k < N; k++) {
            const double a = 2.0 * 3.14159265358979323846 * k / N;
            const nsb_pt q = {10.0 * cos(a), 10.0 * sin(a)};
            for (int i = 0; i < nh; i++) {
                const nsb_pt u = h[i], v = h[(i + 1) % nh];
                CHECK((v.x - u.x) * (q.y - u.y) - (v.y - u.y) * (q.x - u.x) >= -1e-9);
            }
        }
        free(acc);
    }
}

/* Exact arc: a full circle at constant curvature comes back to the start. */
static void check_arc(void)
{
    FIXTURE;
    /* Exact arc: a full circle at constant curvature comes back to the start. */
    nsb_pose c = {0.0, 0.0, 0.0};
    const double gam = 10 * D, V = 2.0;
    const double period = 2.0 * 3.14159265358979323846 * lim.l_b / tan(gam) / V;
    const int n = 1000;
    for (int k = 0; k < n; k++) {
        CHECK(nsb_plant_step_api(&lim, &c, V, gam, NULL, period / n) == NSB_OK);
    }
    CHECK(hypot(c.x, c.y) < 1e-9);
}

/* Closed loop over several runs with every kind of noise; outputs all filled. */
static void check_simulate(void)
{
    FIXTURE;
    /* Closed loop over several runs with every kind of noise; outputs all filled. */
    nsb_waypoint wp[3] = {{10, 0, 0, 1, 0, 1, 15 * D}, {20, 5, 0, 1, 0, 1, 15 * D},
                          {30, 5, 0, 1, 0, 1, 15 * D}};
    nsb_sim_spec spec = sim_spec(&fx_);
    enum { RUNS = 4 };
    const size_t per = (size_t)spec.max_steps + 1;
    double *states = calloc(RUNS * per * 3, sizeof *states);
    double *vl = calloc(RUNS * per, sizeof *vl);
    int *target = calloc(RUNS * per, sizeof *target);
    int *sat = calloc(RUNS * per, sizeof *sat);
    int finish[RUNS];
    CHECK(states && vl && target && sat);
    CHECK(nsb_simulate(&spec, wp, 3, &p, RUNS, states, target, vl, sat, finish) == NSB_OK);
    for (int r = 0; r < RUNS; r++) {
        CHECK(finish[r] > 0);
        CHECK(target[r * per + per - 1] == 3);
    }
    /* NULL per-step arrays are allowed; a NULL finish array is not. */
    CHECK(nsb_simulate(&spec, wp, 3, &p, RUNS, NULL, NULL, NULL, NULL, finish) == NSB_OK);
    CHECK(nsb_simulate(&spec, wp, 3, &p, RUNS, NULL, NULL, NULL, NULL, NULL) == NSB_E_NULL);
    CHECK(nsb_simulate(&spec, wp, 0, &p, RUNS, NULL, NULL, NULL, NULL, finish) == NSB_E_WAYPOINT);
    nsb_waypoint dup[2] = {wp[0], wp[0]};
    CHECK(nsb_simulate(&spec, dup, 2, &p, 1, NULL, NULL, NULL, NULL, finish) == NSB_E_WAYPOINT);
    free(states);
    free(vl);
    free(target);
    free(sat);
}

/* Reachability in both modes, a straddled guard, and bad input. */
static void check_reach_modes(void)
{
    FIXTURE;
    /* Reachability in both modes, a straddled guard (two_bends-like speed) and bad input. */
    nsb_waypoint t32 = T32;
    nsb_reach_spec rs = slow_spec(&fx_);
    const double x0[6] = {-0.05, 0.05, -0.05, 0.05, -0.5 * D, 0.5 * D};
    nsb_reach_result rr;
    double *boxes = malloc(sizeof *boxes * 6 * 121), *apri = malloc(sizeof *apri * 6 * 120);
    CHECK(boxes && apri);
    CHECK(nsb_reach_segment(&rs, &t32, x0, &rr, boxes, apri) == NSB_OK);
    CHECK(rr.status == NSB_RS_UNVERIFIED && rr.reason == NSB_RR_HORIZON && rr.hull_n >= 3);
    rs.mode = NSB_REACH_PAPER;
    CHECK(nsb_reach_segment(&rs, &t32, x0, &rr, boxes, apri) == NSB_OK);
    CHECK(rr.status == NSB_RS_UNVERIFIED);
    nsb_reach_spec rf = fast_spec(&fx_);
    const nsb_waypoint tf = TF;
    const double *xf = XF;
    CHECK(nsb_reach_segment(&rf, &tf, xf, &rr, NULL, NULL) == NSB_OK);
    CHECK(rr.status == NSB_RS_VERIFIED && rr.t_f > 0);
    const double nan_box[6] = {NAN, 0.0, 0.0, 0.0, 0.0, 0.0};
    CHECK(nsb_reach_segment(&rf, &tf, nan_box, &rr, NULL, NULL) == NSB_OK);
    CHECK(rr.status == NSB_RS_ERROR);
    rf.generators = 1000;
    CHECK(nsb_reach_segment(&rf, &tf, xf, &rr, NULL, NULL) == NSB_OK);
    CHECK(rr.status == NSB_RS_ERROR);
    free(boxes);
    free(apri);
}

/* The rate-limited speed command; the fail-safe. */
static void check_rate_limit_and_failsafe(void)
{
    FIXTURE;
    const nsb_reach_spec rf = fast_spec(&fx_);
    const nsb_waypoint tf = TF;
    const double *xf = XF;
    const nsb_limits fast = FAST;
    nsb_reach_result rr;
    {
        /* the rate-limited speed command (interval clip limits) from a lower speed, and a
         * v0 outside [0, V_max] refused */
        nsb_reach_spec ra = rf;
        ra.a_max = 2.6;
        ra.b_max = 4.5;
        ra.v0 = iv(2.0, 2.5);
        CHECK(nsb_reach_segment(&ra, &tf, xf, &rr, NULL, NULL) == NSB_OK);
        CHECK(rr.status == NSB_RS_VERIFIED && rr.t_f > 0);
        ra.v0 = iv(-1.0, 2.0);
        CHECK(nsb_reach_segment(&ra, &tf, xf, &rr, NULL, NULL) == NSB_OK);
        CHECK(rr.status == NSB_RS_ERROR);
        /* the fail-safe: clear on an empty road, not verified with a car just ahead */
        const nsb_fs_spec fs = {fast, {4.0, 1.8, 0.7}, 0.02, {0.05, 0.05, 0.01}, 4.5, 0.2, 3.0, 0.0,
                                0.0, INFINITY, NULL, 0, 0.0, 0.0};
        const double p0[3] = {0.0, 0.0, 0.0};
        const double bx[6] = {-0.1, 0.1, -0.1, 0.1, -0.01, 0.01};
        const nsb_waypoint far = {60.0, 0.0, 0.0, 8.0, 0.0, 1.0, 15 * D};
        nsb_fs_result fr;
        static nsb_fs_plan plan;
        CHECK(nsb_failsafe_api(&fs, &g, &far, 1, 0, p0, bx, 8.0, NAN, NULL, 0, NULL, 0, NULL,
                               0, &fr, &plan) == NSB_OK);
        CHECK(fr.verified == 1 && fr.samples > 80 && fr.dist > 7.0 && plan.n == fr.samples);
        const double car[NSB_OBS_ROW] = {12.0, 0.0, 0.0, 4.5, 1.8}; /* an API row, 0 after */
        CHECK(nsb_failsafe_api(&fs, &g, &far, 1, 0, p0, bx, 8.0, NAN, NULL, 0, NULL, 0, car, 1,
                               &fr, NULL) == NSB_OK);
        CHECK(fr.verified == 0 && fr.obstacle == 0);
    }
}

/* two_bends' fifth segment splits into pieces. */
static void check_pieces(void)
{
    FIXTURE;
    const nsb_reach_spec rf = fast_spec(&fx_);
    nsb_reach_result rr;
    {
        /* two_bends' fifth segment: its set splits into pieces (the splitting under the
         * sanitizers); since the guard step slices headings it verifies in one piece too */
        nsb_reach_spec r5 = rf;
        r5.w_bound[0] = r5.w_bound[1] = 0.15;
        const nsb_waypoint t5 = {29.59, 7.591, 0.5304108376332216, 5.0, 0.0, 1.0, 15 * D};
        const double x5[6] = {24.426589, 24.726589, 4.000168, 4.300168, 0.32294 - 0.5 * D,
                              0.32294 + 0.5 * D};
        double *b5 = malloc(sizeof *b5 * 6 * 401), *a5 = malloc(sizeof *a5 * 6 * 400);
        CHECK(b5 && a5);
        CHECK(nsb_reach_segment(&r5, &t5, x5, &rr, b5, a5) == NSB_OK);
        CHECK(rr.status == NSB_RS_VERIFIED && rr.pieces > 1);
        r5.pieces = 1;
        CHECK(nsb_reach_segment(&r5, &t5, x5, &rr, b5, a5) == NSB_OK);
        CHECK(rr.status == NSB_RS_VERIFIED && rr.pieces == 1);
        r5.pieces = NSB_MAX_PIECES + 1;
        CHECK(nsb_reach_segment(&r5, &t5, x5, &rr, NULL, NULL) == NSB_OK);
        CHECK(rr.status == NSB_RS_ERROR);
        free(b5);
        free(a5);
    }
}

/* An early stop; the cheap entry depth. */
static void check_early_stop(void)
{
    FIXTURE;
    const nsb_reach_spec rf = fast_spec(&fx_);
    const nsb_waypoint tf = TF;
    {
        /* an early stop, asked every 16 steps with the exact partial hull: ~5 m at step 16,
         * past 6 m at step 32 (5 m/s) */
        nsb_hull_acc *acc = malloc(sizeof *acc);
        CHECK(acc != NULL);
        int asked = 0;
        const nsb_reach_stop stop = {stop_past, &asked, 16};
        const nsb_iv xb[3] = {iv(-0.1, 0.1), iv(-0.1, 0.1), iv(-0.5 * D, 0.5 * D)};
        nsb_reach_result r2;
        CHECK(nsb_reach_until(&rf, &tf, xb, acc, &r2, NULL, NULL, &stop) == NSB_RS_UNVERIFIED);
        CHECK(r2.reason == NSB_RR_STOPPED && r2.fail_step == 32 && asked == 2 && r2.hull_n >= 3);
        free(acc);
        /* the cheap entry depth: a 2 m square 0.5 m into the right border's forbidden side,
         * and over a 1 m car it must move 1.5 m to leave */
        const nsb_pt sq[4] = {{0.0, 0.0}, {2.0, 0.0}, {2.0, 2.0}, {0.0, 2.0}};
        const nsb_pt right[2] = {{-5.0, 0.5}, {5.0, 0.5}};
        CHECK(fabs(nsb_risk_entry_depth(sq, 4, NULL, 0, right, 2, NULL, 0, 0.0) - 0.5) < 1e-12);
        const nsb_obstacle car = {.x = 1.0, .y = 1.0, .length = 1.0, .width = 1.0};
        CHECK(fabs(nsb_risk_entry_depth(sq, 4, NULL, 0, NULL, 0, &car, 1, 0.0) - 1.5) < 1e-12);
    }
}

/* The adversarial inner bound finds a spread. */
static void check_adversarial(void)
{
    FIXTURE;
    nsb_sim_spec as = sim_spec(&fx_);
    const nsb_waypoint t32 = T32;
    double value = 0.0, traj[21 * 3];
    const double dir[3] = {0.0, 1.0, 0.0};
    CHECK(nsb_adversarial(&as, &t32, &p, 20, dir, 10, traj, &value) >= 1 && value > 0.0);
}

/* The risk check, hulls, offsets, boundary windows, an interval operation. */
static void check_risk_and_polylines(void)
{
    FIXTURE;
    /* Risk check on a hull between two borders and beside an obstacle; hull of points. */
    const double hull[8] = {-1, -1, 1, -1, 1, 1, -1, 1};
    const double left[4] = {-20, 3, 20, 3}, right[4] = {-20, -3, 20, -3};
    const double car[6] = {3.2, 0.0, 0.0, 4.0, 1.8, 0.0};
    nsb_risk rk;
    CHECK(nsb_risk_api(hull, 4, left, 2, right, 2, car, 1, 1.0, NULL, 0, 0.02, NULL, 3.0, &rk) == NSB_OK);
    CHECK(rk.risk && rk.kind == NSB_RISK_OBSTACLE && rk.obstacle == 0);
    CHECK(nsb_risk_api(hull, 4, left, 2, right, 2, NULL, 0, 1.0, NULL, 0, 0.02, NULL, 3.0, &rk) == NSB_OK && !rk.risk);
    CHECK(nsb_risk_api(hull, 4, left, 2, right, 2, NULL, 0, -1.0, NULL, 0, 0.02, NULL, 3.0, &rk) == NSB_E_RANGE);
    double hpts[12] = {0, 0, 1, 0, 1, 1, 0, 1, 0.5, 0.5, 0, 0}, hout[14];
    CHECK(nsb_geo_hull(hpts, 6, hout) == 4);
    double off[4];
    CHECK(nsb_geo_polyline_offset(left, 2, 1.0, off) == NSB_OK && fabs(off[1] - 4.0) < 1e-12);
    /* Boundary window of a quarter circle (radius 10, 41 vertices): 32 points from arc
     * length 2 to 14: its chords cut inside the left turn, so shifted right (inward = -1)
     * by their deviation no original vertex is right of it. */
    double arcv[82], sarc[41], win[64], at[2];
    for (int k = 0; k < 41; k++) {
        const double a = 1.5707963267948966 * k / 40.0;
        arcv[2 * k] = 10.0 * sin(a), arcv[2 * k + 1] = 10.0 - 10.0 * cos(a);
        sarc[k] = 10.0 * 1.5707963267948966 * k / 40.0;
    }
    CHECK(nsb_polyline_window(arcv, sarc, 41, 2.0, 14.0, 32, -1.0, win) == NSB_OK);
    for (int k = 0; k < 41; k++) {
        if (sarc[k] >= 2.0 && sarc[k] <= 14.0) {
            CHECK(nsb_geo_polyline_side(win, 32, &arcv[2 * k]) >= 0.0);
        }
    }
    CHECK(nsb_polyline_locate(arcv, sarc, 41, (const double[]){10.0, 10.0}, 1, at) == NSB_OK);
    CHECK(fabs(at[0] - sarc[40]) < 1e-9);
    CHECK(nsb_polyline_window(arcv, sarc, 41, 2.0, 14.0, 33, 1.0, win) == NSB_E_RANGE);
    double o2[2];
    CHECK(nsb_iv_eval(NSB_OP_SIN, (const double[]){0.1, 0.2}, NULL, o2) == NSB_OK && o2[0] < o2[1]);
}

/* Limit-cycle avoidance: the ellipse, obstruction, side, clipped steering, the monitor's avoidance analysis. */
static void check_avoidance(void)
{
    FIXTURE;
    /* Limit-cycle avoidance (avoid.h): the ellipse, obstruction, side, the steering is
     * clipped, and the monitor's avoidance analysis runs (fixed horizon) and rejects a bad
     * orbit. */
    const nsb_pose q0 = {0.0, 0.0, 0.0};
    const nsb_obstacle parked = {.x = 30.0, .y = 0.4, .length = 4.5, .width = 1.8};
    nsb_orbit ob;
    nsb_orbit_make(&ob, &parked, 2.2, 0.5, 2.0, 4.0);
    CHECK(ob.a > ob.b && fabs(ob.b - 1.1 * 3.1) < 1e-12);
    CHECK(fabs(nsb_orbit_gap(&ob, 30.0, 0.4 - ob.b)) < 1e-9);
    CHECK(nsb_avoid_obstructs(&ob, &q0, 60.0, 0.0));
    CHECK(!nsb_avoid_obstructs(&ob, &(nsb_pose){0.0, 9.0, 0.0}, 60.0, 9.0));
    CHECK(!nsb_avoid_obstructs(&ob, &(nsb_pose){50.0, 0.0, 0.0}, 60.0, 0.0)); /* behind */
    CHECK(nsb_avoid_dir(&ob, &q0, 60.0, 0.0) == 1);
    int clipped = 0;
    const double gs = nsb_avoid_steer(&ob, &lim, &(nsb_pose){20.0, 0.0, 1.5}, &clipped);
    CHECK(clipped && fabs(fabs(gs) - lim.gamma_max) < 1e-12);
    {
        nsb_reach_spec ra = slow_spec(&fx_);
        ra.lim.V_max = 10.0;
        ra.horizon = 100;
        nsb_waypoint ta = {45.0, 0.0, 0.0, 4.0, 0.0, 1.0, 0.26};
        const nsb_iv xa[3] = {iv(11.95, 12.05), iv(-1.05, -0.95), iv(-0.26, -0.24)};
        nsb_hull_acc *acc = malloc(sizeof *acc);
        double *work = malloc(sizeof(double) * 6 * (2 * 100 + 1));
        nsb_reach_result ar;
        double ap[6 * 100];
        CHECK(acc && work);
        if (acc && work) {
            CHECK(nsb_reach_avoid(&ra, &ta, &ob, 75, xa, acc, &ar, NULL, ap, work) ==
                  NSB_RS_VERIFIED && ar.steps == 75 && ar.hull_n >= 3);
            nsb_orbit bad = ob;
            bad.V = -1.0;
            CHECK(nsb_reach_avoid(&ra, &ta, &bad, 75, xa, acc, &ar, NULL, NULL, NULL) ==
                  NSB_RS_ERROR);
            CHECK(nsb_reach_avoid(&ra, &ta, NULL, 75, xa, acc, &ar, NULL, NULL, NULL) ==
                  NSB_RS_ERROR);
        }
        free(acc);
        free(work);
    }
}

int main(void)
{
    check_law();
    check_footprint_hull();
    check_hull_accumulator();
    check_arc();
    check_simulate();
    check_reach_modes();
    check_rate_limit_and_failsafe();
    check_pieces();
    check_early_stop();
    check_adversarial();
    check_risk_and_polylines();
    check_avoidance();

    if (failures) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("selftest_kernels: all checks passed\n");
    return 0;
}
