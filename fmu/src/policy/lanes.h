/* Verified lane changes (docs/method.md, "Lane changes"): the waypoints ahead moved to an
 * adjacent lane of their direction, whether a static obstacle obstructs the lane ahead, and
 * the manoeuvre's check: the law driven into the new lane, then a stop, enclosed as the
 * fail-safe's plans are and checked against the traffic's occupancy at the same time
 * (gap acceptance), the stand-still at its end clear for the fail-safe's hold. */
#ifndef NSB_LANES_H
#define NSB_LANES_H

#include "assign.h"
#include "failsafe.h"
#include "types.h"

/* Waypoints from..n-1 of base moved to the lane on side (+1 left, -1 right, 0 none): each
 * by its offset (off_left[k] or off_right[k], metres to that lane's centre) less `shy`
 * (the law's overshoot as it turns into the lane, >= 0) along the normal of its path (the
 * mean direction of the base segments into and out of it), up to the first one without
 * that lane (offset 0), from which on all stay where they are (the
 * lane ends, or a junction comes: back in the own lane); the others copied. Headings by
 * Eq. 9 again (fixed: as nsb_wp_headings). Returns the number moved, or -1 when a move
 * makes two waypoints coincide (out then undefined). */
int nsb_lane_shift(const nsb_waypoint *base, int n, int from, int side, const double *off_left,
                   const double *off_right, double shy, const int *fixed, nsb_waypoint *out);

/* The nearest static obstacle (|speed| <= 0.1 m/s) whose centre lies within `half` plus
 * half its width of the path from pose p through wp[cur], wp[cur + 1], ... and ahead of p,
 * at most `ahead` metres along that path: its index (-1: none) and its distance along the
 * path in *s. */
int nsb_lane_obstructed(const nsb_waypoint *wp, int n, int cur, const nsb_pose *p,
                        const nsb_obstacle *obs, int no, double half, double ahead, double *s);

/* Whether a lane change may start (its gap acceptance): the manoeuvre from pose c (the
 * state in box x0 about it), the first command V0 with the law's steering to nav's targets,
 * the law for `dist` metres (nsb_fs_make_drive), then a stop at sp->b, as the law drives
 * it (no derivative disturbance: the closed loop corrects it, while an open-loop replay of
 * five seconds would turn the heading and grow the box by metres). Its swept space must
 * keep clear of the obstacles (static ones with their berth, each block's footprints
 * against them; moving ones by their occupancy at the same time, sp->margin; a follower as
 * far as it goes reacting and stopping, the cut-in's RSS rule) and of the road borders
 * themselves (fewer than 2 points: not given; each block against them), and the stand-still after
 * it of the moving ones but the followers for sp->hold (nsb_fs_hold_clear). The gate is
 * not the safety proof: each command driven is still checked
 * by the fail-safe, and the new segment by the monitor. Returns 1 clear, 0 not, -1 bad
 * input; res gets the check. */
int nsb_lane_verify(const nsb_fs_spec *sp, const nsb_nav *nav, const nsb_iv x0[3],
                    const nsb_pose *c, double V0, double dist, const nsb_pt *left, int nl,
                    const nsb_pt *right, int nr, const nsb_obstacle *obs, int no,
                    nsb_fs_plan *plan, nsb_fs_result *res);

#endif
