/* The C API's basics: its version and sizes, error texts, one sample of the control law,
 * one step of the plant, the waypoints' Eq. 9 headings. */
#include "capi_int.h"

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
        {"nsb_reach_spec", (int)sizeof(nsb_reach_spec)},
        {"nsb_orbit", (int)sizeof(nsb_orbit)},
        {"nsb_reach_result", (int)sizeof(nsb_reach_result)},
        {"nsb_risk", (int)sizeof(nsb_risk)},
        {"nsb_fs_spec", (int)sizeof(nsb_fs_spec)},
        {"nsb_fs_result", (int)sizeof(nsb_fs_result)},
        {"nsb_fs_state", (int)sizeof(nsb_fs_state)},
        {"nsb_fs_decision", (int)sizeof(nsb_fs_decision)},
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
