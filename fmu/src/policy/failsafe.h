/* The verified fail-safe (Pek & Althoff 2020's fail-safe trajectories, the RSS safe
 * distance): a braking manoeuvre that holds the path, its swept space enclosed from a state
 * box and checked against the obstacles (static as they stand, moving ones against their
 * occupancy at the same time) and the road borders.
 *
 * The plan (nsb_fs_make): a first command (V_0, tan gamma_0), then braking at b, one sample
 * at a time as the controller commands it (nsb_speed_follow), while steering as the control
 * law would from the plan's own nominal poses (waypoint switches included): the path the
 * law drives from here, driven slower to a stand-still. Executed, it is open loop: the
 * steering tan gamma_j of sample j is replayed whatever the true pose.
 *
 * The enclosure (nsb_fs_check): with open-loop inputs the motion does not depend on the
 * position, so from a true start (p, theta) = (c_p, c_theta) + (dp, alpha) of the box
 * about the plan's start c, without disturbance, the path is the nominal one rotated by
 * alpha about its start and shifted by dp: p_j = p + R(alpha) D_j, theta_j = theta +
 * Theta_j, with D_j, Theta_j the nominal displacement and turn. A derivative disturbance
 * |w| <= w_bound adds at most w3 t to the heading and w3 t s + w_xy t to the position at
 * time t after arc length s (|int V (cos theta - cos theta_nominal)| <= int V |w3| t).
 * Between samples the path is an arc of length V_j dt: its sagitta (V_j dt)^2 |c_j| / 8
 * bounds how far it leaves the chord. Boxes over blocks of samples give the footprints,
 * whose hull is checked (risk.h) with the margin as LD; a moving obstacle is compared block
 * by block with its occupancy (its speed +- obs_a_max t^2 / 2: its own braking too). */
#ifndef NSB_FAILSAFE_H
#define NSB_FAILSAFE_H

#include "assign.h"
#include "avoid.h"
#include "geometry.h"
#include "interval.h"
#include "risk.h"
#include "types.h"

#define NSB_FS_MAX 1024  /* samples of a plan at the most (V_max / (b dt) must stay below) */
#define NSB_FS_BLOCKS 24 /* time blocks of one enclosure at the most */

typedef struct {
    int n;                 /* samples; the vehicle stands still after them */
    double V[NSB_FS_MAX];  /* speed command of sample j [m/s] */
    double tg[NSB_FS_MAX]; /* tan(gamma) of sample j */
} nsb_fs_plan;

typedef struct {
    nsb_limits lim;
    nsb_footprint fp;
    double dt;          /* the controller's sample [s] */
    double w_bound[3];  /* derivative disturbance bounds [m/s, m/s, rad/s] */
    double b;           /* braking [m/s^2], > 0 and finite */
    double margin;      /* clearance kept from the obstacles and the borders [m], >= 0 */
    double obs_a_max;   /* bound of a moving obstacle's acceleration and braking [m/s^2] */
    double hold;        /* how long the stand-still after the command's stop must stay clear of
                         * the moving obstacles that are not following the vehicle [s], >= 0 */
    double static_margin; /* clearance kept from the static obstacles (|speed| <= 0.1 m/s:
                           * parked cars, whose doors may open) [m], >= 0; below margin,
                           * margin holds (0: the same as every other obstacle) */
    double a;             /* acceleration of a plan through the junction box [m/s^2], > 0
                           * (INFINITY: the law's speed at once) */
    const nsb_pt *box;    /* the junction box ahead: a convex polygon, counter-clockwise,
                           * where the vehicle must not come to a stand-still (NULL: none) */
    int box_n;            /* its vertices (fewer than 3: none), at most NSB_MAX_BOX */
    double follow_react;  /* a follower's reaction time [s], >= 0 (see follow_b) */
    double follow_b;      /* a follower's braking [m/s^2] once it reacts (> 0: followers
                           * keep their distance). A follower, a moving obstacle behind the
                           * vehicle driving its way (within 60 degrees of its heading),
                           * answers for running into it from behind (RSS): the fail-safe's
                           * stops check it where it stands; a lane change, which cuts in
                           * front of it, as far as it goes reacting for follow_react at up
                           * to obs_a_max, then braking at follow_b to a stand-still.
                           * 0: a follower as any other obstacle (any behaviour) */
} nsb_fs_spec;

typedef struct {
    int verified;     /* 1: the swept space meets nothing within the margin */
    int kind;         /* what it meets by depth: NSB_RISK_... */
    int obstacle;     /* index into the obstacles of the check (-1: none) */
    double depth;     /* how deep [m] */
    double clearance; /* the smallest clearance to anything checked [m] (1e9: nothing) */
    double t_stop;    /* time to a stand-still [s] */
    double dist;      /* distance travelled [m] (nominal) */
    int samples;      /* samples to a stand-still */
    int hull_n;
    nsb_pt hull[32];  /* the swept space */
    nsb_iv end[3];    /* the box of the states at the stand-still */
    int held_up;      /* 1: verified up to the stand-still, which a moving obstacle may reach
                       * within sp->hold (A only) */
} nsb_fs_result;

/* The plan from pose p for navigator nav (its current target and the ones after it): the
 * first command (V0, tg0) (tg0 NaN: the law's steering at p), then braking at b with the
 * law's steering, or, while avoiding (orbit not NULL), the avoidance law's on that orbit. Returns the number of samples, or -1 when the stop takes more than
 * NSB_FS_MAX samples or an argument is bad. */
int nsb_fs_make(const nsb_nav *nav, const nsb_orbit *orbit, const nsb_pose *p, double V0,
                double tg0, double b, double dt, nsb_fs_plan *plan);

/* The plan through the junction box sp->box from pose p: the first command (V0, tg0), then
 * the law's speed (within sp->a and sp->b) and steering until the nominal footprint has
 * entered the box and left it again, then braking at sp->b to a stand-still beyond it.
 * Returns the number of samples, or -1 when the footprint does not leave the box within
 * NSB_FS_MAX samples, or an argument is bad. */
int nsb_fs_make_through(const nsb_fs_spec *sp, const nsb_nav *nav, const nsb_orbit *orbit,
                        const nsb_pose *p, double V0, double tg0, nsb_fs_plan *plan);

/* The plan of a manoeuvre from pose p (a lane change, lanes.h): the first command (V0,
 * the law's steering at p), then the law's steering and speed (within sp->a and sp->b, at
 * least creeping at 1 m/s) until `dist` metres are driven, then braking at sp->b to a
 * stand-still. Returns the number of samples, or -1 when it takes more than NSB_FS_MAX
 * samples or an argument is bad. */
int nsb_fs_make_drive(const nsb_fs_spec *sp, const nsb_nav *nav, const nsb_pose *p, double V0,
                      double dist, nsb_fs_plan *plan);

/* Whether the footprints of the stand-still box r->end meet the junction box (0 without
 * one; 1 when the end's heading range is too wide for a footprint). */
int nsb_fs_ends_in_box(const nsb_fs_spec *sp, const nsb_fs_result *r);

/* Check samples from..n-1 of a plan, started at pose c (the box x0's nominal start) as if
 * sample `from` were the first. Borders as in nsb_risk_check (fewer than 2 points: not
 * given); static obstacles with the berth static_margin, the others with margin. Returns 0,
 * or -1 for bad arguments (then res says not verified). */
int nsb_fs_check(const nsb_fs_spec *sp, const nsb_iv x0[3], const nsb_pose *c,
                 const nsb_fs_plan *plan, int from, const nsb_pt *left, int nl,
                 const nsb_pt *right, int nr, const nsb_obstacle *obs, int no,
                 nsb_fs_result *res);

/* Whether moving obstacle o follows the vehicle at pose c: it drives its way (within 60
 * degrees of its heading) with its centre behind c. */
int nsb_fs_follows(const nsb_pose *c, const nsb_obstacle *o);

/* The s_max of a follower checked where it stands (keeping its distance is its part). */
#define NSB_FS_STANDS 1e-9

/* The fail-safe's memory between samples: the last verified plan (executed from `from`
 * on when it has to), the last command sent and what the fail-safe imposed then. */
typedef struct {
    nsb_fs_plan held;
    int from;
    int through;            /* 1: the held plan goes through the junction box */
    double V_prev, tg_prev; /* the last command: speed [m/s], tan(gamma) */
    int mode;               /* NSB_FS_... of the last sample */
} nsb_fs_state;

enum { NSB_FS_NOMINAL = 0, NSB_FS_BRAKE = 4, NSB_FS_EMERGENCY = 5 };

typedef struct {
    int mode;           /* NSB_FS_NOMINAL: the command goes; BRAKE: a verified stop; EMERGENCY */
    double V, tg;       /* what to send */
    nsb_fs_result first; /* the check of the command sent (A or A'), else A's */
    nsb_fs_result last;  /* the last check made (what an emergency failed on) */
} nsb_fs_decision;

/* One sample's decision for the command (V, tg) from pose c with the true state in box x0
 * (nav: the law and its targets, for the plans' steering, or the orbit while avoiding, not
 * NULL; b_emergency: INFINITY for none):
 *   A. the command, if followed by a verified path-holding stop at sp->b (held from now)
 *      that does not end in the junction box sp->box, or else by a verified plan through
 *      the box to a stop beyond it (nsb_fs_make_through: the way out clear, so the vehicle
 *      does not enter a junction it may have to stop in),
 *      or, when the vehicle stands inside the margin already, by a stop whose swept space
 *      comes no closer to anything than where it stands (and keeps 2 cm from the things
 *      themselves): it may move out of the margin instead of standing there for ever; and
 *      where that stop ends, standing for sp->hold more seconds is clear of every moving
 *      obstacle but the ones following the vehicle (their part is to keep their distance):
 *      the vehicle does not move on into a place where crossing or turning traffic may come
 *      while it stands (a stand-still inside a junction);
 *   A'. else, when the command speeds up from a moving start, the command's steering at
 *      the speed already reached, checked as in A: the speed is held where it verifies
 *      instead of sawing between accelerating (A) and braking (B) each sample;
 *   B. else braking now along the law's path, if that verifies (or comes no closer, as
 *      in A) (held from now); when that stop ends in the junction box, a verified plan
 *      through it from the speed reached comes first;
 *   C. else the held plan's next sample, if the rest of it still keeps 2 cm from the
 *      obstacles and borders themselves from here (its margin may be eaten into); a held
 *      plan through the junction box, while it still verifies against the traffic (once
 *      in, the way out);
 *   B'. else braking now, as in B, although it ends in the junction box;
 *   D. else standing still when already still, or braking at b_emergency (EMERGENCY).
 * Updates st (the held plan, the command sent). Returns the mode, or -1 for bad input
 * (then nothing is changed and d says EMERGENCY with a zero command). */
int nsb_fs_decide(const nsb_fs_spec *sp, const nsb_nav *nav, const nsb_orbit *orbit,
                  const nsb_iv x0[3],
                  const nsb_pose *c, double V, double tg, double b_emergency,
                  const nsb_pt *left, int nl, const nsb_pt *right, int nr,
                  const nsb_obstacle *obs, int no, nsb_fs_plan *scratch, nsb_fs_state *st,
                  nsb_fs_decision *d);

#endif
