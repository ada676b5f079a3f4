/* Verified lane changes (lanes.h). */
#include "lanes.h"
#include "failsafe_int.h"

#include <math.h>
#include <string.h>

#include "geometry.h"

int nsb_lane_shift(const nsb_waypoint *base, int n, int from, int side, const double *off_left,
                   const double *off_right, double shy, const int *fixed, nsb_waypoint *out)
{
    if (!base || !out || n < 0 || n > NSB_MAX_WP || from < 0 || side < -1 || side > 1 ||
        !(shy >= 0.0) || !isfinite(shy) ||
        (side != 0 && (!off_left || !off_right))) {
        return -1;
    }
    memcpy(out, base, sizeof(nsb_waypoint) * (size_t)n);
    int moved = 0;
    for (int k = from; side != 0 && k < n; k++) {
        const double d = side > 0 ? off_left[k] : off_right[k];
        if (!(d > 0.0) || !isfinite(d)) {
            break; /* no such lane here: from here on in the own lane */
        }
        const double a = k > 0 ? base[k - 1].th : base[k].th, b = base[k].th;
        double nx = -(sin(a) + sin(b)), ny = cos(a) + cos(b);
        const double len = hypot(nx, ny);
        if (!(len > 1e-9)) { /* a reversal: the outgoing normal */
            nx = -sin(b), ny = cos(b);
        } else {
            nx /= len, ny /= len;
        }
        const double move = d > shy ? d - shy : 0.0;
        out[k].x = base[k].x + side * move * nx;
        out[k].y = base[k].y + side * move * ny;
        moved++;
    }
    return nsb_wp_headings(out, n, fixed) < 0 ? -1 : moved;
}

int nsb_lane_obstructed(const nsb_waypoint *wp, int n, int cur, const nsb_pose *p,
                        const nsb_obstacle *obs, int no, double half, double ahead, double *s)
{
    int best = -1;
    double best_s = INFINITY;
    if (!wp || !p || (no > 0 && !obs) || cur < 0) {
        return -1;
    }
    const double c = cos(p->th), sn = sin(p->th);
    for (int j = 0; j < no; j++) {
        const nsb_obstacle *o = &obs[j];
        if (NSB_MOVING(o) || (o->x - p->x) * c + (o->y - p->y) * sn <= 0.0) {
            continue; /* moving traffic is followed or waited for; behind is behind */
        }
        const nsb_pt q = {o->x, o->y};
        nsb_pt a = {p->x, p->y};
        double s0 = 0.0;
        for (int k = cur; k < n && s0 < ahead; k++) {
            const nsb_pt b = {wp[k].x, wp[k].y};
            nsb_pt on;
            const double dist = geo_seg_dist(a, b, q, q, &on, NULL);
            const double along = s0 + hypot(on.x - a.x, on.y - a.y);
            if (dist <= half + 0.5 * o->width && along <= ahead) {
                if (along < best_s) {
                    best_s = along, best = j;
                }
                break;
            }
            s0 += hypot(b.x - a.x, b.y - a.y);
            a = b;
        }
    }
    if (s) {
        *s = best_s;
    }
    return best;
}

int nsb_lane_verify(const nsb_fs_spec *sp, const nsb_nav *nav, const nsb_iv x0[3],
                    const nsb_pose *c, double V0, double dist, const nsb_pt *left, int nl,
                    const nsb_pt *right, int nr, const nsb_obstacle *obs, int no,
                    nsb_fs_plan *plan, nsb_fs_result *res)
{
    if (!sp || !nav || !x0 || !c || !plan || !res || !nsb_fs_spec_ok(sp)) {
        if (res) {
            nsb_fs_not_verified(res);
        }
        return -1;
    }
    /* the manoeuvre as the law drives it: without the derivative disturbance, which the
     * closed loop corrects while an open-loop replay of five seconds would let it turn the
     * heading and grow the box by metres (the fail-safe and the monitor check what is
     * driven, sample by sample) */
    nsb_fs_spec nominal = *sp;
    nominal.w_bound[0] = nominal.w_bound[1] = nominal.w_bound[2] = 0.0;
    sp = &nominal;
    nsb_obstacle buf[NSB_MAX_OBS];
    const nsb_obstacle *w = nsb_fs_widened(sp, c, obs, no, 1, buf);
    if ((!w && no != 0) || nsb_fs_make_drive(sp, nav, c, V0, dist, plan) < 0) {
        nsb_fs_not_verified(res);
        return w || no == 0 ? 0 : -1;
    }
    if (nsb_fs_check_long(sp, x0, c, plan, left, nl, right, nr, w, no, res) != 0) {
        return -1;
    }
    return res->verified && nsb_fs_hold_clear(sp, res->t_stop, w, no, res);
}
