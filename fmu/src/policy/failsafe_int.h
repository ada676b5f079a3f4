/* The fail-safe's inner parts shared by its files: the enclosure and its checks
 * (failsafe.c), used by the decision (decide.c). Not part of the kernel's interface. */
#ifndef NSB_FAILSAFE_INT_H
#define NSB_FAILSAFE_INT_H

#include "failsafe.h"

/* The spec's values are in range. */
int nsb_fs_spec_ok(const nsb_fs_spec *sp);

/* A result that says: not verified, nothing known. */
void nsb_fs_not_verified(nsb_fs_result *res);

/* The obstacles as the fail-safe checks them from pose c (the static ones with their
 * wider berth; with follow_b, a follower where it stands, or, for a manoeuvre that cuts in
 * front of it, as far as it goes reacting and stopping; in buf when asked; NULL: more than
 * NSB_MAX_OBS, or none given for no > 0). */
const nsb_obstacle *nsb_fs_widened(const nsb_fs_spec *sp, const nsb_pose *c,
                                   const nsb_obstacle *obs, int no, int cut_in,
                                   nsb_obstacle *buf);

/* How far [m] a follower at speed v goes at the most: reacting for follow_react at up to
 * obs_a_max, then braking at follow_b to a stand-still (the RSS rear distance). */
double nsb_fs_follower_reach(const nsb_fs_spec *sp, double v);

/* nsb_fs_check on obstacles as given (already widened). */
int nsb_fs_check_plan(const nsb_fs_spec *sp, const nsb_iv x0[3], const nsb_pose *c,
                      const nsb_fs_plan *plan, int from, const nsb_pt *left, int nl,
                      const nsb_pt *right, int nr, const nsb_obstacle *obs, int no,
                      nsb_fs_result *res);

/* A long plan (a lane change) from sample 0 against the borders themselves (fewer than 2
 * points: not given; their margin is each command's own check) and the obstacles as given
 * (already widened): the moving ones by their occupancy block by block, the borders and
 * the static ones against each block's own footprint hull (the hull of a whole S-bend
 * would cut across its inner corner). Returns 0, or -1 for bad
 * arguments (then res says not verified). */
int nsb_fs_check_long(const nsb_fs_spec *sp, const nsb_iv x0[3], const nsb_pose *c,
                      const nsb_fs_plan *plan, const nsb_pt *left, int nl, const nsb_pt *right,
                      int nr, const nsb_obstacle *obs, int no, nsb_fs_result *res);

/* Whether standing in r->end from t0 [s] on for sp->hold seconds is clear of every moving
 * obstacle that does not follow the vehicle (else r says not verified, held_up, and the
 * obstacle met). */
int nsb_fs_hold_clear(const nsb_fs_spec *sp, double t0, const nsb_obstacle *obs, int no,
                      nsb_fs_result *r);

#endif
