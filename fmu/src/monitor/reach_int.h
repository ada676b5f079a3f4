/* The reachability monitor's inner parts (reach.h), shared by its files, in the one
 * direction they call one another: the step kit (reach_step.c) <- the enhanced and paper
 * steps <- the guard step and the split set <- the driver (reach.c) <- the avoidance
 * mode's driver (reach_avoid.c). Each section below is called only by the files of the
 * sections after it. Not part of the kernel's interface. */
#ifndef NSB_REACH_INT_H
#define NSB_REACH_INT_H

#include "reach.h"
#include "reach_law.h"
#include "zonotope.h"

#define HALF_PI 1.5707963267948966

/* one step's image: the kept generators, a fresh one per AD column and 3 box ones */
_Static_assert(NSB_ZONO_CAP >= NSB_MAX_GEN + NSB_AD_N + 3, "zonotope room for one step");
#define SLACK 1e-12 /* per step, covers the double controller's own rounding (~1e-15) */


typedef struct {
    const nsb_reach_spec *sp;
    const nsb_waypoint *t;
    nsb_iv W[3], N[3];
    /* a rate-limited speed command (reach.h): this step's limits [vL], [vH] from the
     * previous command's interval, and where each evaluation of the law over a box of this
     * step hulls its command (the next step's previous command) */
    int vset;
    nsb_iv vL, vH;
    nsb_iv *vnext;
} ctx_t;

/* ---------------------------------------------------------------- pieces */

/* The enhanced mode's set as the union of up to sp->pieces zonotopes, each with its box.
 * Near the target the law's regularised 1/sin e_theta, s / (s^2 + eps^2), is steep where
 * |e_theta| < eps (slope up to 1/eps^2): where a set's heading range is wider than eps and
 * meets that band, the affine relaxation of the term errs by a good part of its range
 * (two_bends, segment 5: heading 0.07 -> 0.6 rad over 25 steps against a true 0.06 ->
 * 0.035, UNVERIFIED at step 79). Bisecting such a set along its generator with the largest
 * heading part narrows each half's heading range and so its relaxation's error; a piece
 * that stops meeting the band is left alone (the same segment: VERIFIED at step 78 with up
 * to 8 pieces, from 7 on, before the guard step sliced headings; since then it verifies in
 * one piece too, and 8 pieces narrow its heading at step 50 from 0.37 to 0.25 rad). The
 * pieces are stepped one by one; the step box is the hull of theirs, and a guard step
 * (some state may switch) boxes them into one again. */
typedef struct {
    int n;
    nsb_zono z[NSB_MAX_PIECES];
    nsb_iv B[NSB_MAX_PIECES][3];
    double grow[NSB_MAX_PIECES]; /* the relaxations' heading error of the last step over the
                                    piece's heading width */
} pieces_t;

/* reach_step.c: the step kit (calls no other part) */
void rch_law_iv(const ctx_t *c, const nsb_iv seen[3], nsb_law_iv *e);
void rch_apriori_box(const ctx_t *c, const nsb_iv X[3], nsb_iv V, nsb_iv tg, nsb_iv A[3]);
void rch_rule(const ctx_t *c, const nsb_iv B[3], int *all, int *any, nsb_law_iv *e);
int rch_law_defined(const ctx_t *c, const nsb_law_iv *e);
void rch_add_exit(nsb_reach_result *res, int *have, const nsb_iv B[3]);
int rch_add_footprint(const nsb_reach_spec *sp, const nsb_iv A[3], nsb_hull_acc *acc);

/* reach_enhanced.c: one sample of the enhanced mode */
int rch_ad_finite(const nsb_ad F[3], int cols);
nsb_iv rch_lagrange(const nsb_ad2 *F, const double rz[3]);
void rch_zono_image(nsb_zono *z, const nsb_iv base[3], const nsb_iv *const lin[3],
                       const nsb_ad F[3], const double bnd[NSB_AD_N], int max_gen);
nsb_iv rch_widen_slack(nsb_iv v);
nsb_iv rch_meet_natural(nsb_iv img, nsb_iv nat);
void rch_step_box(nsb_zono *z, const nsb_iv B[3], nsb_iv X[3]);
void rch_heading_relax(const ctx_t *c, const nsb_iv X[3], nsb_relax *relax);
void rch_relax_clips(const ctx_t *c, const nsb_iv X[3], nsb_relax *relax, nsb_iv seen[3],
                        const nsb_law_iv *known);
void rch_sigma_input(const ctx_t *c, const nsb_iv seen[3], nsb_relax *relax);
void rch_input_bounds(const ctx_t *c, const nsb_relax *rx, double bnd[NSB_AD_N]);
void rch_step_enhanced(const ctx_t *c, nsb_zono *z, nsb_iv B[3], nsb_iv A[3],
                          const nsb_relax *cell_heading, const nsb_law_iv *rule_law,
                          double *reg_err);

/* reach_paper.c: one sample of the paper mode */
int rch_step_paper(const ctx_t *c, nsb_iv B[3], nsb_iv A[3]);

/* reach_guard.c: the guard step */
int rch_guard_step(const ctx_t *c, nsb_iv B[3], nsb_hull_acc *acc, nsb_iv Aout[3]);

/* reach_pieces.c: the split set */
void rch_pieces_one(pieces_t *P, const nsb_iv B[3]);
void rch_pieces_step(const ctx_t *c, pieces_t *P, nsb_iv B[3], nsb_iv A[3],
                        const nsb_law_iv *rule_law);

/* reach.c: the driver; reach_avoid.c, the avoidance mode's driver, runs its steps through
 * these (the steps above never call them) */
int rch_fail(nsb_reach_result *res, int status, int reason, int step, const char *what);
void rch_begin(const nsb_reach_spec *sp, const nsb_waypoint *t, const nsb_iv x0[3],
                  nsb_hull_acc *acc, ctx_t *c, nsb_iv B[3], nsb_zono *z);
int rch_open_step(nsb_reach_result *res, double *boxes, int k, const nsb_iv B[3],
                     const char *phase);
int rch_close_step(const nsb_reach_spec *sp, nsb_reach_result *res, double *apriori, int k,
                      const nsb_iv A[3], nsb_hull_acc *acc, const char *phase);
int rch_analyse(const nsb_reach_spec *sp, const nsb_waypoint *t, const nsb_iv x0[3],
                   nsb_hull_acc *acc, nsb_reach_result *res, double *boxes, double *apriori,
                   const nsb_reach_stop *stop);
int rch_start(const nsb_reach_spec *sp, const nsb_waypoint *t, const nsb_iv x0[3],
                 const nsb_hull_acc *acc, nsb_reach_result *res);
double rch_cpu_now(void);
int rch_finish(int st, nsb_hull_acc *acc, nsb_reach_result *res, double c0);

#endif
