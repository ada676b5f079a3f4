/* The verified fail-safe: a path-holding braking plan and its enclosure (failsafe.h). */
#include "failsafe.h"
#include "failsafe_int.h"

#include <math.h>
#include <string.h>

#include "controller.h"
#include "nsb_math.h"
#include "plant.h"

#define FS_SLACK 1e-9 /* m or rad: covers the double nominal path's own rounding */

int nsb_fs_spec_ok(const nsb_fs_spec *sp)
{
    int ok = sp->dt > 0.0 && isfinite(sp->dt) && sp->b > 0.0 && isfinite(sp->b) &&
             sp->margin >= 0.0 && isfinite(sp->margin) && sp->obs_a_max >= 0.0 &&
             isfinite(sp->obs_a_max) && sp->lim.l_b > 0.0 && isfinite(sp->lim.l_b) &&
             sp->lim.V_max > 0.0 && isfinite(sp->lim.V_max) && sp->lim.gamma_max > 0.0 &&
             sp->lim.gamma_max < 1.5 && sp->fp.length > 0.0 && sp->fp.width > 0.0 &&
             sp->fp.rear >= 0.0 && sp->fp.rear < sp->fp.length && sp->hold >= 0.0 &&
             isfinite(sp->hold) && sp->static_margin >= 0.0 && isfinite(sp->static_margin) &&
             sp->a > 0.0 && sp->box_n >= 0 && sp->box_n <= NSB_MAX_BOX &&
             sp->follow_react >= 0.0 && isfinite(sp->follow_react) && sp->follow_b >= 0.0 &&
             isfinite(sp->follow_b) &&
             (sp->box_n < 3 || sp->box != NULL);
    for (int i = 0; i < sp->box_n && i < NSB_MAX_BOX && sp->box && ok; i++) {
        ok = isfinite(sp->box[i].x) && isfinite(sp->box[i].y);
    }
    for (int i = 0; i < 3 && ok; i++) {
        ok = sp->w_bound[i] >= 0.0 && isfinite(sp->w_bound[i]);
    }
    return ok;
}

/* The stretch of a polyline (first point, count) whose segments come within NEAR of the box
 * [x0, x1] x [y0, y1]: where the swept space can meet it, and far enough on either side for
 * its nearest segments (further away it cannot be met; an empty stretch: not near at all). */
#define NEAR 20.0 /* m */
static void near_stretch(const nsb_pt *line, int n, double x0, double x1, double y0,
                         double y1, int *first, int *count)
{
    int lo = -1, hi = -1;
    for (int i = 0; i + 1 < n; i++) {
        const nsb_pt a = line[i], b = line[i + 1];
        if (fmax(a.x, b.x) >= x0 - NEAR && fmin(a.x, b.x) <= x1 + NEAR &&
            fmax(a.y, b.y) >= y0 - NEAR && fmin(a.y, b.y) <= y1 + NEAR) {
            lo = lo < 0 ? i : lo;
            hi = i;
        }
    }
    *first = lo < 0 ? 0 : lo;
    *count = lo < 0 ? 0 : hi - lo + 2;
}

/* The check's fast way to "clear", run every sample (the full risk check, with its depths
 * and clearances to every region, costs ~20 us with two 32-point borders): no segment of a
 * border offset inward by the margin meets the swept hull and no hull vertex lies beyond it
 * (the full check's own tests: a vertex beyond, a border vertex inside, a crossing), and no
 * obstacle grown by the margin is met (a moving one block by block). 1: clear, with a lower
 * bound of the clearance to the obstacles in *clearance (1e9: none); 0: the full check
 * decides. */
static int clear_fast(const nsb_fs_spec *sp, const nsb_pt *hull, int h, double bx0, double bx1,
                      double by0, double by1, const nsb_pt *left, int nl, const nsb_pt *right,
                      int nr, const nsb_obstacle *obs, int no, const nsb_motion *mv,
                      double *clearance)
{
    const nsb_pt *lines[2] = {left, right};
    const int ns[2] = {nl, nr};
    for (int k = 0; k < 2; k++) {
        const int n = ns[k];
        if (n < 2) {
            continue;
        }
        const double sign = k == 0 ? 1.0 : -1.0; /* left: forbidden on its left */
        nsb_pt off[NSB_MAX_BND];
        geo_polyline_offset(lines[k], n, -sign * sp->margin, off);
        for (int i = 0; i + 1 < n; i++) {
            const nsb_pt seg[2] = {off[i], off[i + 1]};
            if (fmax(seg[0].x, seg[1].x) >= bx0 && fmin(seg[0].x, seg[1].x) <= bx1 &&
                fmax(seg[0].y, seg[1].y) >= by0 && fmin(seg[0].y, seg[1].y) <= by1 &&
                geo_convex_intersect(hull, h, seg, 2)) {
                return 0;
            }
        }
        for (int i = 0; i < h; i++) {
            if (sign * geo_polyline_side(off, n, hull[i]) > 0.0) {
                return 0;
            }
        }
    }
    double best = 1e9;
    for (int j = 0; j < no; j++) {
        const nsb_obstacle *o = &obs[j];
        double cl;
        if (NSB_MOVING(o)) {
            int f, l;
            nsb_pt a, b;
            if (nsb_risk_moving(mv, o, sp->margin, &f, &l, &cl, &a, &b) > 0) {
                return 0;
            }
        } else {
            nsb_pt rect[4];
            geo_rect(o->x, o->y, o->th, o->length, o->width, sp->margin, rect);
            if (geo_convex_intersect(hull, h, rect, 4)) {
                return 0;
            }
            /* a lower bound of the gap: the hull's box to the rectangle's circumcircle */
            const double dx = fmax(0.0, fmax(bx0 - o->x, o->x - bx1));
            const double dy = fmax(0.0, fmax(by0 - o->y, o->y - by1));
            cl = fmax(0.0, hypot(dx, dy) - 0.5 * hypot(o->length, o->width) - sp->margin);
        }
        best = cl < best ? cl : best;
    }
    *clearance = best;
    return 1;
}

void nsb_fs_not_verified(nsb_fs_result *res)
{
    memset(res, 0, sizeof *res);
    res->obstacle = -1;
    res->clearance = -1e9;
}

/* The box of the states at a nominal displacement D from the start (an interval: a
 * stretch of the path) and turn TH (likewise), with the disturbance's effect e (x, y,
 * heading): D rotated by the start heading's offset alpha (cos, sin of A) about the true
 * start in box x0. */
static void place(const nsb_iv x0[3], nsb_iv cA, nsb_iv sA, nsb_iv Dx, nsb_iv Dy, nsb_iv TH,
                  const double e[3], nsb_iv B[3])
{
    const nsb_iv rx = iv_sub(iv_mul(cA, Dx), iv_mul(sA, Dy));
    const nsb_iv ry = iv_add(iv_mul(sA, Dx), iv_mul(cA, Dy));
    B[0] = iv_add(iv_add(x0[0], rx), iv(-e[0], e[0]));
    B[1] = iv_add(iv_add(x0[1], ry), iv(-e[1], e[1]));
    B[2] = iv_add(iv_add(x0[2], TH), iv(-e[2], e[2]));
}

/* The obstacles as the fail-safe checks them from pose c: obs itself, or a copy in buf
 * when static_margin asks more than margin (the static ones wider and longer by twice the
 * difference: the rectangle grown by margin then holds the obstacle grown by
 * static_margin, its rounded corners included) or when follow_b leaves the followers their
 * part: then a follower is checked where it stands (s_max a hair: keeping its distance is
 * its part), or, for a manoeuvre that cuts in front of it (cut_in), as far as it goes when
 * it reacts and stops (nsb_fs_follower_reach). NULL: more than NSB_MAX_OBS, or none given
 * for no > 0. */
const nsb_obstacle *nsb_fs_widened(const nsb_fs_spec *sp, const nsb_pose *c,
                                   const nsb_obstacle *obs, int no, int cut_in,
                                   nsb_obstacle *buf)
{
    if (no < 0 || no > NSB_MAX_OBS || (no > 0 && !obs)) {
        return NULL;
    }
    const double e = sp->static_margin > sp->margin ? sp->static_margin - sp->margin : 0.0;
    const int follow = sp->follow_b > 0.0 && c != NULL;
    if (!(e > 0.0) && !follow) {
        return obs; /* nothing to copy each sample */
    }
    for (int j = 0; j < no; j++) {
        buf[j] = obs[j];
        if (!NSB_MOVING(&obs[j])) {
            buf[j].length += 2.0 * e;
            buf[j].width += 2.0 * e;
        } else if (follow && nsb_fs_follows(c, &obs[j])) {
            const double r = cut_in ? nsb_fs_follower_reach(sp, obs[j].speed) : NSB_FS_STANDS;
            buf[j].s_max = buf[j].s_max > 0.0 ? fmin(buf[j].s_max, r) : r;
        }
    }
    return buf;
}

int nsb_fs_follows(const nsb_pose *c, const nsb_obstacle *o)
{
    const double ch = cos(c->th), sh = sin(c->th);
    return o->speed > 0.0 && cos(o->th - c->th) > 0.5 &&
           (o->x - c->x) * ch + (o->y - c->y) * sh < 0.0;
}

double nsb_fs_follower_reach(const nsb_fs_spec *sp, double v)
{
    const double r = sp->follow_react, vr = v + sp->obs_a_max * r;
    /* rounded up a hair: a bound of how far it goes */
    return (v * r + 0.5 * sp->obs_a_max * r * r + vr * vr / (2.0 * sp->follow_b)) *
               (1.0 + 1e-12) + 1e-9;
}

/* The swept space of a plan, block by block: each block's footprint hull points and its
 * a priori box (for the moving obstacles' occupancies). */
typedef struct {
    double apriori[NSB_FS_BLOCKS * 6];
    nsb_pt pts[(NSB_FS_BLOCKS + 1) * 12];
    int off[NSB_FS_BLOCKS + 2]; /* block b's points: pts[off[b]] .. pts[off[b + 1] - 1] */
    int np, blocks, per; /* points, blocks, samples per block */
} fs_sweep;

/* The nominal path of samples [k0, k1) of the plan (from + k) from q, open loop: q, the
 * length s and time t advanced to the block's end, the block's displacement (Dx, Dy) and
 * turn TH from c, unwrapped; returns the largest sagitta of its arcs. */
static double advance_block(const nsb_fs_spec *sp, const nsb_fs_plan *plan, int from, int k0,
                            int k1, const nsb_pose *c, nsb_pose *q, double *s, double *t,
                            nsb_iv *Dx, nsb_iv *Dy, nsb_iv *TH)
{
    const double dt = sp->dt;
    *Dx = iv_pt(q->x), *Dy = iv_pt(q->y), *TH = iv_pt(q->th - c->th);
    double sag = 0.0;
    for (int k = k0; k < k1; k++) {
        const double V = plan->V[from + k], tg = plan->tg[from + k];
        const double L = V * dt, cv = fabs(tg) / sp->lim.l_b;
        const double sg = L * L * cv / 8.0;
        sag = sg > sag ? sg : sag;
        nsb_pose nq = *q;
        nsb_plant_step(&sp->lim, &nq, V, atan(tg), NULL, dt, NULL, NULL);
        nq.th = q->th + nsb_wrap(nq.th - q->th); /* unwrapped (the step wraps) */
        *q = nq;
        *s += L;
        *t += dt;
        *Dx = iv_hull(*Dx, iv_pt(q->x));
        *Dy = iv_hull(*Dy, iv_pt(q->y));
        *TH = iv_hull(*TH, iv_pt(q->th - c->th));
    }
    return sag;
}

/* The plan's swept space from the box x0 (nominal pose c), n samples from sample from;
 * res gets the end box, samples, stop time and distance. 0: a heading range too wide for
 * the footprint (not verified). */
static int sweep_plan(const nsb_fs_spec *sp, const nsb_iv x0[3], const nsb_pose *c,
                      const nsb_fs_plan *plan, int from, int n, fs_sweep *w,
                      nsb_fs_result *res)
{
    /* the start offsets: alpha = theta - c.th over the box */
    const nsb_iv A = iv_sub(x0[2], iv_pt(c->th));
    const nsb_iv cA = iv_cos(A), sA = iv_sin(A);
    int nb = n < NSB_FS_BLOCKS ? n : NSB_FS_BLOCKS;
    nb = nb < 1 ? 1 : nb;
    w->per = n > 0 ? (n + nb - 1) / nb : 1;
    w->np = 0;
    w->blocks = 0;
    /* displacement from c's position and the heading, unwrapped, along the nominal path */
    nsb_pose q = {0.0, 0.0, c->th};
    double s = 0.0, t = 0.0;
    const double W3 = sp->w_bound[2];
    for (int k0 = 0; k0 < n; k0 += w->per, w->blocks++) {
        const int k1 = k0 + w->per < n ? k0 + w->per : n;
        nsb_iv Dx, Dy, TH;
        const double sag = advance_block(sp, plan, from, k0, k1, c, &q, &s, &t, &Dx, &Dy, &TH);
        const double slack = FS_SLACK * (1.0 + s);
        const double e3 = iv_mul_up(W3, t) + slack;
        const double e[3] = {iv_add_up(iv_add_up(iv_mul_up(e3, s), iv_mul_up(sp->w_bound[0], t)),
                                       sag + slack),
                             iv_add_up(iv_add_up(iv_mul_up(e3, s), iv_mul_up(sp->w_bound[1], t)),
                                       sag + slack),
                             e3};
        nsb_iv B[3];
        place(x0, cA, sA, Dx, Dy, TH, e, B);
        if (k1 == n) { /* the last block ends at the stand-still: its end pose, alone */
            nsb_iv E[3];
            place(x0, cA, sA, iv_pt(q.x), iv_pt(q.y), iv_pt(q.th - c->th), e, E);
            memcpy(res->end, E, sizeof E);
        }
        const int m = geo_footprint_hull(&sp->fp, B[0], B[1], B[2], w->pts + w->np);
        if (m == 0) {
            return 0; /* a heading range too wide for the footprint: not verified */
        }
        w->off[w->blocks] = w->np;
        w->np += m;
        w->off[w->blocks + 1] = w->np;
        for (int i = 0; i < 3; i++) {
            w->apriori[6 * w->blocks + 2 * i] = B[i].lo;
            w->apriori[6 * w->blocks + 2 * i + 1] = B[i].hi;
        }
    }
    if (n == 0) { /* standing: the box itself */
        memcpy(res->end, x0, 3 * sizeof *x0);
        const int m = geo_footprint_hull(&sp->fp, x0[0], x0[1], x0[2], w->pts);
        if (m == 0) {
            return 0;
        }
        w->np = m;
        for (int i = 0; i < 3; i++) {
            w->apriori[2 * i] = x0[i].lo;
            w->apriori[2 * i + 1] = x0[i].hi;
        }
        w->blocks = 1;
        w->off[0] = 0;
        w->off[1] = m;
    }
    res->samples = n;
    res->t_stop = n * sp->dt;
    res->dist = s;
    return 1;
}

/* The swept hull (h points) against what can be near it: the borders' stretch and the
 * obstacles within NEAR of it (a moving one: within NEAR plus how far it can come until
 * the stop); the fast separation test first, the full risk check when that fails. */
static int check_swept(const nsb_fs_spec *sp, const nsb_pt *pts, int h, const nsb_motion *mv,
                       const nsb_pt *left, int nl, const nsb_pt *right, int nr,
                       const nsb_obstacle *obs, int no, nsb_fs_result *res)
{
    double bx0 = pts[0].x, bx1 = pts[0].x, by0 = pts[0].y, by1 = pts[0].y;
    for (int i = 1; i < h; i++) {
        bx0 = fmin(bx0, pts[i].x), bx1 = fmax(bx1, pts[i].x);
        by0 = fmin(by0, pts[i].y), by1 = fmax(by1, pts[i].y);
    }
    int l0, ln, r0, rn;
    near_stretch(left, nl, bx0, bx1, by0, by1, &l0, &ln);
    near_stretch(right, nr, bx0, bx1, by0, by1, &r0, &rn);
    nsb_obstacle near[NSB_MAX_OBS];
    int idx[NSB_MAX_OBS], nn = 0;
    const double T = res->t_stop;
    for (int j = 0; j < no && nn < NSB_MAX_OBS; j++) {
        const nsb_obstacle *o = &obs[j];
        const double reach = NEAR + 0.5 * hypot(o->length, o->width) + fabs(o->speed) * T +
                             0.5 * sp->obs_a_max * T * T;
        if (o->x >= bx0 - reach && o->x <= bx1 + reach && o->y >= by0 - reach &&
            o->y <= by1 + reach) {
            near[nn] = *o;
            idx[nn++] = j;
        }
    }
    if (clear_fast(sp, pts, h, bx0, bx1, by0, by1, left + l0, ln, right + r0, rn, near, nn,
                   mv, &res->clearance)) {
        res->verified = 1;
        res->kind = NSB_RISK_NONE;
        res->obstacle = -1;
        res->depth = 0.0;
        return 0;
    }
    nsb_risk rk;
    if (nsb_risk_check(pts, h, left + l0, ln, right + r0, rn, near, nn, sp->margin, mv,
                       &rk) != 0) {
        return -1;
    }
    if (rk.obstacle >= 0 && rk.obstacle < nn) {
        rk.obstacle = idx[rk.obstacle];
    }
    res->verified = !rk.risk;
    res->kind = rk.kind;
    res->obstacle = rk.risk ? rk.obstacle : -1;
    res->depth = rk.depth;
    res->clearance = 1e9;
    for (int k = 0; k < 3; k++) {
        if (!isnan(rk.clear[k]) && rk.clear[k] < res->clearance) {
            res->clearance = rk.clear[k];
        }
    }
    return 0;
}

int nsb_fs_check_plan(const nsb_fs_spec *sp, const nsb_iv x0[3], const nsb_pose *c,
                      const nsb_fs_plan *plan, int from, const nsb_pt *left, int nl,
                      const nsb_pt *right, int nr, const nsb_obstacle *obs, int no,
                      nsb_fs_result *res)
{
    if (!res) {
        return -1;
    }
    nsb_fs_not_verified(res);
    if (!sp || !x0 || !c || !plan || !nsb_fs_spec_ok(sp) || plan->n < 0 || plan->n > NSB_FS_MAX ||
        from < 0 || (no > 0 && !obs) || no < 0 || !iv_is_finite(x0[0]) ||
        !iv_is_finite(x0[1]) || !iv_is_finite(x0[2]) || !isfinite(c->x + c->y + c->th)) {
        return -1;
    }
    const int n = plan->n - from > 0 ? plan->n - from : 0;
    fs_sweep w;
    if (!sweep_plan(sp, x0, c, plan, from, n, &w, res)) {
        return 0;
    }
    nsb_pt tmp[2 * (NSB_FS_BLOCKS + 1) * 12];
    int h = geo_convex_hull(w.pts, w.np, tmp);
    if (h > 32) {
        h = geo_hull_reduce(w.pts, h, 32);
    }
    memcpy(res->hull, w.pts, (size_t)h * sizeof *w.pts);
    res->hull_n = h;
    const nsb_motion mv = {w.apriori, w.blocks, w.per * sp->dt, sp->fp, sp->obs_a_max,
                           -1.0};
    return check_swept(sp, w.pts, h, &mv, left, nl, right, nr, obs, no, res);
}

int nsb_fs_check_long(const nsb_fs_spec *sp, const nsb_iv x0[3], const nsb_pose *c,
                      const nsb_fs_plan *plan, const nsb_pt *left, int nl, const nsb_pt *right,
                      int nr, const nsb_obstacle *obs, int no, nsb_fs_result *res)
{
    if (!res) {
        return -1;
    }
    nsb_fs_not_verified(res);
    if (!sp || !x0 || !c || !plan || !nsb_fs_spec_ok(sp) || plan->n < 0 ||
        plan->n > NSB_FS_MAX || (no > 0 && !obs) || no < 0 || no > NSB_MAX_OBS ||
        !iv_is_finite(x0[0]) || !iv_is_finite(x0[1]) || !iv_is_finite(x0[2]) ||
        !isfinite(c->x + c->y + c->th)) {
        return -1;
    }
    nsb_obstacle moving[NSB_MAX_OBS], still[NSB_MAX_OBS];
    int nm = 0, ns = 0, im[NSB_MAX_OBS], is[NSB_MAX_OBS];
    for (int j = 0; j < no; j++) {
        if (NSB_MOVING(&obs[j])) {
            im[nm] = j, moving[nm++] = obs[j];
        } else {
            is[ns] = j, still[ns++] = obs[j];
        }
    }
    fs_sweep w;
    if (!sweep_plan(sp, x0, c, plan, 0, plan->n, &w, res)) {
        return 0;
    }
    nsb_pt tmp[2 * (NSB_FS_BLOCKS + 1) * 12], all[(NSB_FS_BLOCKS + 1) * 12];
    memcpy(all, w.pts, (size_t)w.np * sizeof *w.pts);
    int h = geo_convex_hull(all, w.np, tmp);
    if (h > 32) {
        h = geo_hull_reduce(all, h, 32);
    }
    memcpy(res->hull, all, (size_t)h * sizeof *all);
    res->hull_n = h;
    /* the moving ones block by block against their occupancy (the hull bounds the rest) */
    const nsb_motion mv = {w.apriori, w.blocks, w.per * sp->dt, sp->fp, sp->obs_a_max,
                           -1.0};
    if (check_swept(sp, all, h, &mv, NULL, 0, NULL, 0, moving, nm, res) != 0) {
        return -1;
    }
    if (res->obstacle >= 0) {
        res->obstacle = im[res->obstacle];
    }
    /* the borders and the static ones against each block's own hull (a bend's hull would
     * cut across its inner corner) */
    for (int b = 0; b < w.blocks && res->verified; b++) {
        nsb_pt blk[12 * 2];
        const int nb = w.off[b + 1] - w.off[b];
        memcpy(blk, w.pts + w.off[b], (size_t)nb * sizeof *blk);
        const int hb = geo_convex_hull(blk, nb, tmp);
        nsb_risk rk, rb;
        if (hb < 3 || nsb_risk_check(blk, hb, NULL, 0, NULL, 0, still, ns, sp->margin, NULL,
                                     &rk) != 0 ||
            nsb_risk_check(blk, hb, left, nl, right, nr, NULL, 0, 0.0, NULL, &rb) != 0) {
            nsb_fs_not_verified(res);
            return hb < 3 ? 0 : -1;
        }
        if (!rk.risk && rb.risk) { /* the border itself (its margin is each command's) */
            rk = rb;
        }
        if (rk.risk) {
            res->verified = 0;
            res->kind = rk.kind;
            res->obstacle = rk.kind == NSB_RISK_OBSTACLE && rk.obstacle >= 0 && rk.obstacle < ns
                                ? is[rk.obstacle] : -1;
            res->depth = rk.depth;
        }
        for (int k = 0; k < 3; k++) {
            const double cl = k < 2 ? rb.clear[k] : rk.clear[k];
            if (!isnan(cl) && cl < res->clearance) {
                res->clearance = cl;
            }
        }
    }
    return 0;
}

int nsb_fs_check(const nsb_fs_spec *sp, const nsb_iv x0[3], const nsb_pose *c,
                  const nsb_fs_plan *plan, int from, const nsb_pt *left, int nl,
                  const nsb_pt *right, int nr, const nsb_obstacle *obs, int no,
                  nsb_fs_result *res)
{
    nsb_obstacle buf[NSB_MAX_OBS];
    const nsb_obstacle *checked_obs = sp && c ? nsb_fs_widened(sp, c, obs, no, 0, buf) : NULL;
    if (!checked_obs && no != 0) {
        if (res) {
            nsb_fs_not_verified(res);
        }
        return -1;
    }
    return nsb_fs_check_plan(sp, x0, c, plan, from, left, nl, right, nr, checked_obs, no, res);
}
