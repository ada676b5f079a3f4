/* The verified fail-safe braking manoeuvre (failsafe.h). */
#include "failsafe.h"

#include <math.h>
#include <string.h>

#include "plant.h"

#define MAX_SAMPLES 100000 /* a stop longer than this many samples is refused */
#define TURN_PER_BLOCK 0.03 /* rad of the path's own turn per block, at the most (tightness) */

static int spec_ok(const nsb_fs_spec *sp)
{
    int ok = sp->dt > 0.0 && isfinite(sp->dt) && sp->b > 0.0 && isfinite(sp->b) &&
             sp->margin >= 0.0 && isfinite(sp->margin) && sp->obs_a_max >= 0.0 &&
             isfinite(sp->obs_a_max) && sp->lim.l_b > 0.0 && isfinite(sp->lim.l_b) &&
             sp->lim.V_max > 0.0 && isfinite(sp->lim.V_max) && sp->fp.length > 0.0 &&
             sp->fp.width > 0.0 && sp->fp.rear >= 0.0 && sp->fp.rear < sp->fp.length;
    for (int i = 0; i < 3 && ok; i++) {
        ok = sp->w_bound[i] >= 0.0 && isfinite(sp->w_bound[i]);
    }
    return ok;
}

/* The box of every state of the manoeuvre over the arc lengths S and times T (both within
 * the manoeuvre): the closed form of failsafe.h. */
static void block_box(const nsb_fs_spec *sp, const nsb_iv x0[3], double c, nsb_iv S, nsb_iv T,
                      nsb_iv B[3])
{
    const nsb_iv C = iv_pt(c);
    const nsb_iv half = iv_mul(iv_mul(C, S), iv_pt(0.5));
    const nsb_iv thm = iv_add(x0[2], half);
    const nsb_iv chord = iv_mul(S, iv_sinc(half));
    const double t = T.hi;
    const nsb_iv e3 = iv_mul(iv_pt(sp->w_bound[2]), iv_pt(t));          /* heading drift */
    const nsb_iv lat = iv_mul(e3, iv_pt(S.hi));                           /* its position effect */
    const nsb_iv ex = iv_add(lat, iv_mul(iv_pt(sp->w_bound[0]), iv_pt(t)));
    const nsb_iv ey = iv_add(lat, iv_mul(iv_pt(sp->w_bound[1]), iv_pt(t)));
    B[0] = iv_add(iv_add(x0[0], iv_mul(chord, iv_cos(thm))), iv(-ex.hi, ex.hi));
    B[1] = iv_add(iv_add(x0[1], iv_mul(chord, iv_sin(thm))), iv(-ey.hi, ey.hi));
    B[2] = iv_add(iv_add(x0[2], iv_mul(C, S)), iv(-e3.hi, e3.hi));
}

static void not_verified(nsb_fs_result *res)
{
    memset(res, 0, sizeof *res);
    res->kind = NSB_RISK_NONE;
    res->obstacle = -1;
    res->clearance = -1e9;
}

int nsb_failsafe(const nsb_fs_spec *sp, const nsb_iv x0[3], double V_cmd, double tg,
                 const nsb_pt *left, int nl, const nsb_pt *right, int nr,
                 const nsb_obstacle *obs, int no, nsb_fs_result *res)
{
    if (!res) {
        return -1;
    }
    not_verified(res);
    if (!sp || !x0 || !spec_ok(sp) || !(V_cmd >= 0.0 && V_cmd <= sp->lim.V_max) ||
        !isfinite(tg) || (no > 0 && !obs) || no < 0 || !iv_is_finite(x0[0]) ||
        !iv_is_finite(x0[1]) || !iv_is_finite(x0[2])) {
        return -1;
    }
    const double dt = sp->dt, c = tg / sp->lim.l_b;
    /* the speed profile as the controller commands it: V_cmd, then braking to 0 */
    int n = 1;
    for (double V = V_cmd; V > 0.0 && n < MAX_SAMPLES; n++) {
        V = nsb_speed_follow(V, 0.0, INFINITY, sp->b, sp->lim.V_max, dt);
    }
    if (n >= MAX_SAMPLES) {
        return -1;
    }
    /* arc lengths at the sample times (outward rounded) */
    double V = V_cmd;
    nsb_iv s = iv_pt(0.0);
    const double s_total_est = V_cmd * V_cmd / (2.0 * sp->b) + V_cmd * dt;
    int nb = (int)ceil(fabs(c) * s_total_est / TURN_PER_BLOCK);
    nb = nb < 8 ? 8 : (nb > NSB_FS_BLOCKS ? NSB_FS_BLOCKS : nb);
    nb = nb > n ? n : nb;
    const int per = (n + nb - 1) / nb;
    double apriori[NSB_FS_BLOCKS * 6];
    nsb_pt pts[NSB_FS_BLOCKS * 12 + 12], tmp[2 * (NSB_FS_BLOCKS * 12 + 12)];
    int np = 0, blocks = 0;
    for (int k0 = 0; k0 < n; k0 += per, blocks++) {
        const int k1 = k0 + per < n ? k0 + per : n;
        const nsb_iv s0 = s;
        for (int k = k0; k < k1; k++) {
            s = iv_add(s, iv_mul(iv_pt(V), iv_pt(dt)));
            V = nsb_speed_follow(V, 0.0, INFINITY, sp->b, sp->lim.V_max, dt);
        }
        nsb_iv B[3];
        /* the last block: the stand-still at its end too */
        block_box(sp, x0, c, iv(s0.lo, s.hi), iv(k0 * dt, k1 * dt), B);
        const int m = geo_footprint_hull(&sp->fp, B[0], B[1], B[2], pts + np);
        if (m == 0) {
            return 0; /* a heading range too wide for the footprint: not verified */
        }
        np += m;
        for (int i = 0; i < 3; i++) {
            apriori[6 * blocks + 2 * i] = B[i].lo;
            apriori[6 * blocks + 2 * i + 1] = B[i].hi;
        }
    }
    res->samples = n;
    res->t_stop = n * dt;
    res->dist = s.hi;
    int h = geo_convex_hull(pts, np, tmp);
    if (h > 32) {
        h = geo_hull_reduce(pts, h, 32);
    }
    memcpy(res->hull, pts, (size_t)h * sizeof *pts);
    res->hull_n = h;
    const nsb_motion mv = {apriori, blocks, per * dt, sp->fp, sp->obs_a_max};
    nsb_risk rk;
    if (nsb_risk_check(pts, h, left, nl, right, nr, obs, no, sp->margin, &mv, &rk) != 0) {
        return -1;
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
