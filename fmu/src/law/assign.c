#include "assign.h"

#include <string.h>

#include "controller.h"
#include "nsb_math.h"

int nsb_wp_headings(nsb_waypoint *wp, int n, const int *fixed)
{
    for (int i = 0; i + 1 < n; i++) {
        const double dx = wp[i + 1].x - wp[i].x;
        const double dy = wp[i + 1].y - wp[i].y;
        if (fixed && fixed[i]) {
            continue;
        }
        if (hypot(dx, dy) <= 1e-9) {
            return -1 - i;
        }
        wp[i].th = atan2(dy, dx);
    }
    if (n >= 2 && !(fixed && fixed[n - 1])) {
        wp[n - 1].th = wp[n - 2].th;
    }
    return 0;
}

int nsb_switch_rule(const nsb_waypoint *t, const nsb_pose *p)
{
    nsb_control_out e;
    nsb_errors(t, p, &e);
    return (e.d <= t->E_d && fabs(e.e_th) <= t->E_angle) || e.xP >= 0.0;
}

int nsb_assign(const nsb_waypoint *wp, int n, int cur, const nsb_pose *p)
{
    while (cur < n && nsb_switch_rule(&wp[cur], p)) {
        cur++;
    }
    return cur;
}

int nsb_nav_sample(nsb_nav *nav, const nsb_pose *p, nsb_control_out *out)
{
    nav->cur = nsb_assign(nav->wp, nav->n, nav->cur, p);
    if (nav->cur >= nav->n) {
        memset(out, 0, sizeof *out);
        if (nav->n > 0) {
            nsb_errors(&nav->wp[nav->n - 1], p, out);
        }
        return 1;
    }
    nsb_control(&nav->gains, &nav->lim, &nav->wp[nav->cur], p, out);
    return 0;
}
