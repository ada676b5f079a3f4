/* What acts on a prediction (policy.h). */
#include "policy.h"

#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <string.h>

#include "adapt.h"
#include "nsb_math.h"

void nsb_policy_check(const nsb_env *e, const nsb_reach_result *res, const nsb_motion *mv,
                      nsb_risk *rk)
{
    nsb_motion m = *mv;
    m.steps = res->steps < NSB_POLICY_HORIZON ? res->steps : NSB_POLICY_HORIZON;
    if (res->hull_n < 1 || nsb_risk_check(res->hull, res->hull_n, e->left, e->nl, e->right,
                                          e->nr, e->obs, e->no, e->LD, &m, rk) != 0) {
        memset(rk, 0, sizeof *rk);
        rk->obstacle = -1;
        for (int k = 0; k < 3; k++) {
            rk->clear[k] = NAN;
        }
    }
}

/* Which predictions act (docs/method.md): a reachable space that enters an obstacle grown
 * by LD, or crosses the road border itself, is a risk the ego must not drive into; one that
 * only enters the road's LD margin is reported (and adapts K_theta, Algorithm 3) but acts
 * no further. Whether rk's prediction acts: rk as reported, and the borders again with no
 * margin when rk entered one. */
int nsb_policy_acts(const nsb_env *e, const nsb_reach_result *res, const nsb_motion *mv,
                    const nsb_risk *rk)
{
    if (!rk->risk) {
        return 0;
    }
    if (rk->kind == NSB_RISK_OBSTACLE) {
        return 1; /* the deepest entry is an obstacle's: grown by LD, it acts */
    }
    nsb_env road = *e; /* the borders themselves; the obstacles on their own */
    road.LD = 0.0;
    road.no = 0;
    nsb_risk r0;
    nsb_policy_check(&road, res, mv, &r0);
    if (r0.risk) {
        return 1;
    }
    if (e->no == 0) {
        return 0;
    }
    nsb_env obs = *e;
    obs.nl = obs.nr = 0;
    nsb_policy_check(&obs, res, mv, &r0);
    return r0.risk;
}

/* The check while avoiding: the one hull of the segment would cover the obstacle it goes
 * around, so the road limits are checked on the hull and every obstacle step by step on the
 * footprints of the inter-sample boxes (a static one as it stands). Returns whether the
 * prediction acts (nsb_policy_acts(): an obstacle grown by LD or a border itself). */
int nsb_policy_check_avoid(const nsb_env *e, const nsb_reach_result *res,
                           const nsb_motion *mv, nsb_risk *rk)
{
    nsb_motion m = *mv;
    m.steps = res->steps < NSB_POLICY_HORIZON ? res->steps : NSB_POLICY_HORIZON;
    nsb_env road = *e; /* the road alone: its obstacles are checked below */
    road.no = 0;
    nsb_policy_check(&road, res, mv, rk);
    const nsb_risk road_rk = *rk;
    int obstacle_hit = 0;
    rk->obstacle = -1;
    for (int j = 0; j < e->no; j++) {
        nsb_obstacle o = e->obs[j];
        nsb_motion mj = m;
        const int moving = NSB_MOVING(&o);
        if (!moving) {
            o.speed = 0.0;
            mj.a_max = 0.0;
        }
        int f, l;
        double cl;
        nsb_pt a, b;
        if (nsb_risk_moving(&mj, &o, moving ? e->LD_moving : e->LD, &f, &l, &cl, &a, &b) > 0) {
            if (!rk->risk || -cl > rk->depth) {
                rk->kind = NSB_RISK_OBSTACLE;
                rk->depth = -cl;
                rk->first_step = moving ? f : -1;
                rk->last_step = moving ? l : -1;
            }
            rk->risk = 1;
        }
        if (rk->obstacle < 0 || cl < rk->clear[2]) {
            rk->obstacle = j;
            rk->clear[2] = cl, rk->a[2] = a, rk->b[2] = b;
        }
        obstacle_hit |= cl <= 0.0;
    }
    if (obstacle_hit) {
        return 1;
    }
    if (!road_rk.risk) {
        return 0;
    }
    nsb_env bare = road; /* the borders themselves */
    bare.LD = 0.0;
    nsb_risk r0;
    nsb_policy_check(&bare, res, mv, &r0);
    return r0.risk;
}

/* theta_R of a prediction: the border the deepest entry crossed (LD-offset boundary, or the
 * grown obstacle rectangle), I2 its deepest hull vertex. */
double nsb_policy_theta_R(const nsb_env *e, const nsb_reach_result *res, const nsb_risk *rk,
                          const nsb_pose *p)
{
    nsb_pt border[NSB_MAX_BND];
    int nb = 0, closed = 0;
    if (rk->kind == NSB_RISK_LEFT) {
        geo_polyline_offset(e->left, e->nl, -e->LD, border);
        nb = e->nl;
    } else if (rk->kind == NSB_RISK_RIGHT) {
        geo_polyline_offset(e->right, e->nr, e->LD, border);
        nb = e->nr;
    } else if (rk->kind == NSB_RISK_OBSTACLE && rk->obstacle >= 0) {
        const nsb_obstacle *o = &e->obs[rk->obstacle];
        geo_rect(o->x, o->y, o->th, o->length, o->width, e->LD, border);
        nb = 4, closed = 1;
    }
    if (nb < 2) {
        return 0.0;
    }
    const nsb_pt C0 = {p->x, p->y};
    const nsb_pt Cf = {iv_mid(res->last_box[0]), iv_mid(res->last_box[1])};
    /* I2: the hull vertex deepest beyond that border */
    nsb_pt I2 = rk->a[rk->kind - 1];
    if (rk->kind == NSB_RISK_OBSTACLE) {
        double deepest = -INFINITY;
        for (int i = 0; i < res->hull_n; i++) {
            const nsb_pt q = res->hull[i];
            double d = INFINITY; /* depth inside the rectangle: min over its edges */
            for (int k = 0; k < 4; k++) {
                const nsb_pt a = border[k], b = border[(k + 1) % 4];
                const double v = ((b.x - a.x) * (q.y - a.y) - (b.y - a.y) * (q.x - a.x)) /
                                 hypot(b.x - a.x, b.y - a.y);
                d = v < d ? v : d;
            }
            if (d > deepest) {
                deepest = d, I2 = q;
            }
        }
    }
    return nsb_theta_R(res->hull, res->hull_n, C0, Cf, I2, border, nb, closed);
}




int nsb_policy_stop(void *ctx, const nsb_pt *hull, int n, int steps, char *why, size_t nwhy)
{
    (void)steps;
    const nsb_policy_stop_ctx *c = ctx;
    const nsb_env *e = c->env;
    const double d = nsb_risk_entry_depth(hull, n, e->left, e->nl, e->right, e->nr, e->obs,
                                          e->no, e->LD);
    if (!(d > 0.0 && d >= c->best)) {
        return 0;
    }
    snprintf(why, nwhy, "stopped: the reachable space so far enters %.3f m deep (best %.3f m)",
             d, c->best);
    return 1;
}

const char *nsb_policy_what(int kind)
{
    static const char *const what[] = {"nothing", "the left border", "the right border",
                                       "an obstacle"};
    return kind >= 0 && kind <= 3 ? what[kind] : "something";
}

static void say(nsb_msgs *log, const char *cat, const char *fmt, ...)
{
    if (!log || log->n >= NSB_MSGS) {
        return;
    }
    snprintf(log->cat[log->n], sizeof log->cat[0], "%s", cat);
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(log->text[log->n], sizeof log->text[0], fmt, ap);
    va_end(ap);
    log->n++;
}

/* theta_R's candidates: the K_theta -> rotation table (online: this segment's own) and the
 * candidates nsb_gain_candidates picks; returns their count (Ks, rot, nt filled). */
static int candidates(const nsb_policy *pol, const nsb_waypoint *t, const nsb_pose *p,
                      double dt, const nsb_reach_result *res, double th_R, double *Ks,
                      double *rot, int *nt, int *idx)
{
    const double K_nom = pol->gains.K_th;
    *nt = NSB_GAIN_TABLE;
    if (pol->adapt_mode == 2) {
        nsb_gain_grid(K_nom, Ks, NSB_GAIN_TABLE);
        const int steps = res->t_f > 0 ? (res->t_f < 100 ? res->t_f : 100) : 100;
        nsb_gain_table(&pol->gains, &pol->lim, t, p, dt, steps, Ks, NSB_GAIN_TABLE, K_nom, rot);
    } else {
        *nt = pol->table_n;
        for (int j = 0; j < *nt; j++) {
            Ks[j] = pol->table_K[j];
            rot[j] = pol->table_rot[j];
        }
    }
    return nsb_gain_candidates(Ks, rot, *nt, K_nom, th_R, pol->adapt_margin, idx,
                               pol->adapt_tries);
}

/* What one assessment carries from lever to lever: its inputs, the spec with the K_theta
 * being tried, the last analysis and the best so far, and the decision taken. */
typedef struct {
    const nsb_policy *pol;
    const nsb_waypoint *t;
    const nsb_pose *p;
    const nsb_iv *x0;
    const nsb_env *env;
    nsb_hull_acc *acc;
    double *apriori;
    nsb_motion mv;
    double time;
    int cur;
    nsb_msgs *log;
    nsb_reach_spec sp;
    nsb_reach_result res, best_res;
    nsb_risk rk, best_rk;
    double K, th_R;
    int tried, mitigated;
    nsb_policy_out *out;
} assess_t;

/* The nominal analysis' prediction into the log (and its theta_R). */
static void report_nominal(assess_t *a)
{
    const nsb_risk *rk = &a->rk;
    if (!rk->risk) {
        say(a->log, "logRisk", "t = %.3f s: wp[%d]: clear (left %.3f m, right %.3f m, obstacle "
            "%.3f m)", a->time, a->cur, isnan(rk->clear[0]) ? 1e9 : rk->clear[0],
            isnan(rk->clear[1]) ? 1e9 : rk->clear[1], isnan(rk->clear[2]) ? 1e9 : rk->clear[2]);
        return;
    }
    a->th_R = nsb_policy_theta_R(a->env, &a->res, rk, a->p);
    say(a->log, "logRisk", "t = %.3f s: wp[%d]: predicted intersection with %s (slot %d), "
        "depth %.3f m, theta_R %.2f deg%s", a->time, a->cur, nsb_policy_what(rk->kind),
        rk->kind == NSB_RISK_OBSTACLE ? a->env->slot[rk->obstacle] : -1, rk->depth,
        a->th_R * 180.0 / NSB_PI, rk->first_step >= 0 ? " (moving obstacle)" : "");
    if (rk->first_step >= 0) {
        say(a->log, "logRisk", "t = %.3f s: wp[%d]: occupancies overlap in samples %d..%d "
            "(t + %.2f .. %.2f s)", a->time, a->cur, rk->first_step, rk->last_step,
            rk->first_step * a->sp.dt, (rk->last_step + 1) * a->sp.dt);
    }
}

/* Algorithm 3: the K_theta candidates that turn the reachable space by theta_R,
 * re-verified in order (with the early stop), the first clear one kept, else the least
 * deep verified one. */
static void adapt_gain(assess_t *a)
{
    const nsb_policy *pol = a->pol;
    double Ks[NSB_GAIN_TABLE], rot[NSB_GAIN_TABLE];
    int idx[10], nt;
    const int nc = candidates(pol, a->t, a->p, a->sp.dt, &a->res, a->th_R, Ks, rot, &nt, idx);
    for (int c = 0; c < nc && !a->mitigated; c++) {
        a->sp.gains.K_th = Ks[idx[c]];
        nsb_policy_stop_ctx sc = {a->env, NSB_LESS_DEEP * a->best_rk.depth};
        const nsb_reach_stop stop = {nsb_policy_stop, &sc, NSB_STOP_EVERY};
        nsb_reach_until(&a->sp, a->t, a->x0, a->acc, &a->res, NULL, a->apriori,
                        pol->early_stop ? &stop : NULL);
        a->tried++;
        a->out->analyses++;
        if (a->res.reason == NSB_RR_STOPPED) { /* neither clear nor better than the best */
            say(a->log, "logRisk", "t = %.3f s: wp[%d]: K_theta %.4g (rotation %.2f deg): %s",
                a->time, a->cur, Ks[idx[c]], rot[idx[c]] * 180.0 / NSB_PI, a->res.message);
            continue;
        }
        nsb_policy_check(a->env, &a->res, &a->mv, &a->rk);
        say(a->log, "logRisk", "t = %.3f s: wp[%d]: K_theta %.4g (rotation %.2f deg): %s, %s%s",
            a->time, a->cur, Ks[idx[c]], rot[idx[c]] * 180.0 / NSB_PI, a->res.message,
            a->rk.risk ? "still enters " : "clear", a->rk.risk ? nsb_policy_what(a->rk.kind) : "");
        if (!a->rk.risk && a->res.status == NSB_RS_VERIFIED) {
            a->mitigated = 1;
            a->K = Ks[idx[c]];
            a->best_res = a->res, a->best_rk = a->rk;
        } else if (a->rk.risk && a->res.status == NSB_RS_VERIFIED &&
                   a->rk.depth < NSB_LESS_DEEP * a->best_rk.depth) {
            a->K = Ks[idx[c]];
            a->best_res = a->res, a->best_rk = a->rk;
        }
    }
    if (nc == 0) {
        say(a->log, "logRisk", "t = %.3f s: wp[%d]: unmitigated: no K_theta in [%.3g, %.3g] of "
            "the %s table turns the reachable space by %.2f deg%s", a->time, a->cur, Ks[0],
            Ks[nt - 1], pol->adapt_mode == 2 ? "segment's" : "offline",
            a->th_R * 180.0 / NSB_PI, pol->adapt_mode == 2 ? " (saturated steering?)"
                                      : " (the offline table ignores the start errors)");
    } else if (!a->mitigated) {
        say(a->log, "logRisk", "t = %.3f s: wp[%d]: unmitigated after %d re-verifications; "
            "keeping K_theta %.4g (depth %.3f m)", a->time, a->cur, a->tried, a->K,
            a->best_rk.depth);
    }
}

/* Waiting for a moving obstacle that no speed clears: the footprint of the current box
 * against the occupancy over the recheck interval (and twice that, for margin). */
static void stop_for_moving(assess_t *a)
{
    const int n = 2 * a->pol->slow_recheck < NSB_POLICY_HORIZON ? 2 * a->pol->slow_recheck
                                                                 : NSB_POLICY_HORIZON;
    for (int k = 0; k < n; k++) {
        for (int j = 0; j < 3; j++) {
            a->apriori[6 * k + 2 * j] = a->x0[j].lo;
            a->apriori[6 * k + 2 * j + 1] = a->x0[j].hi;
        }
    }
    nsb_motion stopped = a->mv;
    stopped.steps = n;
    int f = -1, l = -1;
    double cl;
    nsb_pt pa, pb;
    const nsb_obstacle *o = &a->env->obs[a->best_rk.obstacle];
    const int overl = nsb_risk_moving(&stopped, o, a->env->LD_moving, &f, &l, &cl, &pa, &pb);
    a->out->speed_factor = 0.0;
    a->mitigated = overl == 0;
    say(a->log, "logRisk", "t = %.3f s: wp[%d]: stop for obstacle slot %d: %s (clearance "
        "%.3f m over the next %.2f s)", a->time, a->cur, a->env->slot[a->best_rk.obstacle],
        overl ? "still overlaps, stopping is the least risk" : "clear", cl, n * a->sp.dt);
}

/* Speed as a lever (after K_theta): a moving obstacle's occupancy that still overlaps, or
 * a prediction that acts (an LD-grown obstacle, a border itself), is re-verified at lower
 * set-point speeds, the first clear one kept; a moving obstacle that none clears is
 * waited for (stop), anything else is left to the fail-safe, which stops the ego before
 * it if the risk is real. */
static void speed_lever(assess_t *a, int moving)
{
    static const double F[3] = {0.75, 0.5, 0.25};
    for (int c = 0; c < 3 && !a->mitigated; c++) {
        nsb_reach_spec ss = a->sp;
        nsb_waypoint ts = *a->t;
        ss.gains.K_th = a->K;
        ts.V_T *= F[c]; /* (V_max stays: the command may not drop faster than b_max) */
        nsb_reach(&ss, &ts, a->x0, a->acc, &a->res, NULL, a->apriori);
        nsb_policy_check(a->env, &a->res, &a->mv, &a->rk);
        a->out->analyses++;
        a->tried++;
        const int still = moving ? a->rk.risk : nsb_policy_acts(a->env, &a->res, &a->mv, &a->rk);
        say(a->log, "logRisk", "t = %.3f s: wp[%d]: speed x%.2f (V_T %.2f m/s): %s, %s",
            a->time, a->cur, F[c], ts.V_T, a->res.message, still ? "still overlaps" : "clear");
        if (!still && a->res.status == NSB_RS_VERIFIED) {
            a->mitigated = 1;
            a->out->speed_factor = F[c];
            a->best_res = a->res, a->best_rk = a->rk;
            a->out->speed_changed = 1;
        }
    }
    if (!a->mitigated && !moving) {
        say(a->log, "logRisk", "t = %.3f s: wp[%d]: unmitigated at every speed: driving on "
            "under the verified fail-safe", a->time, a->cur);
    }
    if (!a->mitigated && moving) {
        stop_for_moving(a);
    }
}

int nsb_policy_assess(const nsb_policy *pol, const nsb_reach_spec *spec, const nsb_waypoint *t,
                      const nsb_pose *p, const nsb_iv x0[3], const nsb_env *env,
                      nsb_hull_acc *acc, double *apriori, double obs_a_max, double time,
                      int cur, nsb_msgs *log, nsb_policy_out *out)
{
    if (!pol || !spec || !t || !p || !x0 || !env || !acc || !apriori || !out ||
        pol->adapt_tries < 0 || pol->adapt_tries > 10 || pol->table_n < 0 ||
        pol->table_n > NSB_GAIN_TABLE || (pol->table_n > 0 && !(pol->table_K && pol->table_rot))) {
        return -1;
    }
    memset(out, 0, sizeof *out);
    assess_t a = {.pol = pol, .t = t, .p = p, .x0 = x0, .env = env, .acc = acc,
                  .apriori = apriori, .time = time, .cur = cur, .log = log, .sp = *spec,
                  .out = out};
    const double K_nom = pol->gains.K_th;
    a.sp.gains.K_th = K_nom;
    a.mv = (nsb_motion){apriori, 0, a.sp.dt, a.sp.fp, obs_a_max, env->LD_moving};
    nsb_reach(&a.sp, t, x0, acc, &a.res, NULL, apriori);
    nsb_policy_check(env, &a.res, &a.mv, &a.rk);
    out->analyses = 1;
    a.best_res = a.res;
    a.best_rk = a.rk;
    a.K = K_nom;
    a.th_R = 0.0;
    out->risk = a.rk.risk;
    report_nominal(&a);
    if (a.rk.risk && pol->adapt_mode != 0 && a.th_R != 0.0) {
        adapt_gain(&a);
    }
    out->speed_factor = 1.0;
    const int moving = a.best_rk.kind == NSB_RISK_OBSTACLE && a.best_rk.first_step >= 0;
    if (a.best_rk.risk && !a.mitigated && pol->slow_on &&
        (moving || (pol->slow_static && nsb_policy_acts(env, &a.best_res, &a.mv, &a.best_rk)))) {
        speed_lever(&a, moving);
    }
    out->K = a.K;
    out->th_R = a.th_R;
    out->mitigated = a.mitigated;
    out->unmitigated = a.best_rk.risk && !a.mitigated;
    out->tried = a.tried;
    out->last_status = a.res.status;
    out->res = a.best_res;
    out->rk = a.best_rk;
    return 0;
}

int nsb_policy_avoid(const nsb_reach_spec *sp, const nsb_waypoint *t, nsb_orbit *orb, int fixed,
                     int both, double V_full, const nsb_iv x0[3], const nsb_env *env,
                     nsb_hull_acc *acc, double *apriori, double *work, double obs_a_max,
                     double time, int cur, int slot, nsb_msgs *log, nsb_policy_avoid_out *out)
{
    if (!sp || !t || !orb || !x0 || !env || !acc || !apriori || !work || !out) {
        return -1;
    }
    memset(out, 0, sizeof *out);
    const nsb_motion mv = {apriori, 0, sp->dt, sp->fp, obs_a_max, env->LD_moving};
    nsb_reach_result res;
    nsb_risk rk;
    nsb_reach(sp, t, x0, acc, &res, NULL, apriori);
    nsb_policy_check(env, &res, &mv, &rk);
    out->analyses = 1;
    /* clear of it up to the current target says the way is clear only when the obstacle
     * lies before that target (else the law has yet to pass it, in a later segment) */
    const nsb_pose here = {iv_mid(x0[0]), iv_mid(x0[1]), iv_mid(x0[2])};
    const int passes = (orb->cx - t->x) * (t->x - here.x) + (orb->cy - t->y) * (t->y - here.y)
                       <= 0.0;
    if (res.status == NSB_RS_VERIFIED && passes && !nsb_policy_acts(env, &res, &mv, &rk)) {
        out->clear = 1;
        out->res = res, out->rk = rk;
        return 0;
    }
    out->res = res, out->rk = rk;
    /* the orbit at its speed, then (a new or a stopped avoidance) slower: a narrow way
     * round may verify at half or a quarter of it (never below 1 m/s) */
    static const double SLOWER[3] = {1.0, 0.5, 0.25};
    for (int c = 0; c < (both ? 6 : 1) && !out->ok; c++) {
        nsb_orbit o = *orb;
        o.dir = c % 2 == 0 ? orb->dir : -orb->dir;
        if (both) {
            o.V = V_full * SLOWER[c / 2];
            if (o.V < 1.0 && c >= 2) {
                break;
            }
        }
        nsb_reach_avoid(sp, t, &o, fixed, x0, acc, &res, NULL, apriori, work);
        const int act = nsb_policy_check_avoid(env, &res, &mv, &rk);
        out->analyses++;
        out->tried++;
        const int clear = !act && res.status == NSB_RS_VERIFIED;
        say(log, "logRisk", "t = %.3f s: wp[%d]: avoiding obstacle slot %d %s at %.2f m/s: %s, "
            "%s%s", time, cur, slot, o.dir > 0 ? "counter-clockwise" : "clockwise", o.V,
            res.message, act ? "enters " : (clear ? (rk.risk ? "clear of the borders "
            "themselves and of the LD-grown obstacles (within the road's LD margin)" :
            "clear") : "not verified"), act ? nsb_policy_what(rk.kind) : "");
        if (clear || c == 0) {
            out->res = res, out->rk = rk;
        }
        if (clear) {
            out->ok = 1;
            *orb = o;
        }
    }
    return 0;
}
