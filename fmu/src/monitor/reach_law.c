/* Instantiations of law.inc on intervals, on interval-AD numbers of order 1 and 2, and on
 * intervals with the AD's relaxations (see reach_law.h). */
#include "reach_law.h"

#include <stddef.h>

/* ---------------------------------------------------------------- intervals */
#define PI_UP 3.1415926535897936 /* > pi */

/* The avoidance law's heading error, the angle of (dot, cross) (avoid.inc): the atan of the
 * ratio while dot > 0 over the box (|e| < pi/2), else all of [-pi, pi]. */
static nsb_iv iv_heading_err(nsb_iv cross, nsb_iv dot)
{
    return dot.lo > 0.0 ? iv_atan(iv_div(cross, dot)) : iv(-PI_UP, PI_UP);
}

static nsb_ad ad_heading_err(nsb_ad cross, nsb_ad dot)
{
    if (dot.v.lo > 0.0) {
        return ad_atan(ad_div(cross, dot));
    }
    nsb_ad r = ad_var(iv(-PI_UP, PI_UP), 0); /* no bounded derivative: the caller detects */
    for (int i = 0; i < NSB_AD_N; i++) {
        r.d[i] = iv_entire();
    }
    r.n = NSB_AD_N;
    return r;
}
#define NUM nsb_iv
#define LAW(name) law_##name##_iv
#define LAW_OUT nsb_law_iv
#define ADD(a, b) iv_add((a), (b))
#define SUB(a, b) iv_sub((a), (b))
#define MUL(a, b) iv_mul((a), (b))
#define DIV(a, b) iv_div((a), (b))
#define RECIP(a) iv_pt(0.0)
#define DIVR(a, b, rb) ((void)(rb), iv_div((a), (b)))
#define NEG(a) iv_neg(a)
#define SQR(a) iv_sqr(a)
#define SQRT(a) iv_sqrt(a)
#define SIN(a) iv_sin(a)
#define COS(a) iv_cos(a)
#define TAN(a) iv_tan(a)
#define ATAN(a) iv_atan(a)
#define KON(c) iv_pt(c)
#define KSIN(c) iv_sin(iv_pt(c))
#define KCOS(c) iv_cos(iv_pt(c))
#define E_VT(thT, dy, dx, d) iv_wrap(iv_sub(iv_pt(thT), iv_atan2((dy), (dx))))
#define WRAP(a) iv_wrap(a)
#define CLIP(a, lo, hi) iv_clip((a), (lo), (hi))
#define CLIPR(a, lo, hi, k) iv_clip((a), (lo), (hi))
#define CLIP_IN(a, lo, hi) iv_clip((a), (lo), (hi))
#define SINC(a) iv_sinc(a)
#define FLOOR_COS(a) (a)
#define RECIP_SIN(s) iv_div(iv_pt(1.0), (s))
#define REG(s, e2, k) ((k) == 0 ? iv_reg_inv((s), (e2)) : iv_reg_sg((s), (e2)))
#define SIN2_VT(a, d2) iv_meet(iv_div(iv_sqr(a), (d2)), iv(0.0, 1.0))
#define HEADING_ERR(cross, dot) iv_heading_err((cross), (dot))
#include "law.inc"
#include "avoid.inc"

/* ---------------------------------------------------------------- relaxed intervals */
/* The value parts of the first-order AD instantiation on plain intervals: the relaxed
 * function at Delta = 0 (regularisation terms and straddled clips by their fitted affine
 * parts where usable, sin^2 e_VT by its pseudo-input's midpoint when that is on), the
 * arc's clips as the AD's meets. Every operation is the one the AD takes for its value, so
 * F(c) comes out bit for bit as rl_point_jac's value, without the derivative work. */
static int usable(const nsb_relax *rx, int k, nsb_iv u)
{
    return rx && rx->f[k].on && iv_subset(u, rx->f[k].dom);
}

static nsb_iv rv_affine(nsb_iv u, const nsb_relax1 *f)
{
    const nsb_iv r = iv_add(iv_pt(f->alpha), iv_mul(iv_pt(f->beta), iv_sub(u, iv_pt(f->uc))));
    return iv_meet(r, iv_hull(f->range, r));
}

/* the speed clip with the interval limits of rx (a rate-limited command) */
static int vclip(const nsb_relax *rx, int k)
{
    return k == 2 && rx && rx->vset;
}

static nsb_iv rv_clipr(nsb_iv a, double lo, double hi, int k, const nsb_relax *rx)
{
    if (usable(rx, k, a)) {
        return rv_affine(a, &rx->f[k]);
    }
    return vclip(rx, k) ? iv_clip2(a, rx->vL, rx->vH) : iv_clip(a, lo, hi);
}

static nsb_iv rv_reg(nsb_iv s, double e2, int k, const nsb_relax *rx)
{
    if (!usable(rx, k, s)) {
        return k == 0 ? iv_reg_inv(s, e2) : iv_reg_sg(s, e2);
    }
    return rv_affine(s, &rx->f[k]);
}

static nsb_iv rv_sin2(nsb_iv a, nsb_iv d2, const nsb_relax *rx)
{
    if (rx && rx->sigma_on) {
        return iv_pt(rx->sigma_mid);
    }
    return iv_meet(iv_div(iv_sqr(a), d2), iv(0.0, 1.0));
}

/* the interval macros above, but these: */
#undef LAW
#undef CLIPR
#undef CLIP_IN
#undef REG
#undef SIN2_VT
#define LAW_DYNAMICS_ONLY
#define LAW(name) law_##name##_rv
#define CLIPR(a, lo, hi, k) rv_clipr((a), (lo), (hi), (k), (const nsb_relax *)rx)
#define CLIP_IN(a, lo, hi) iv_meet((a), iv((lo), (hi)))
#define REG(s, e2, k) rv_reg((s), (e2), (k), (const nsb_relax *)rx)
#define SIN2_VT(a, d2) rv_sin2((a), (d2), (const nsb_relax *)rx)
#include "law.inc"
#include "law_undef.inc"

/* sin^2 e_VT is in [0, 1] whatever the box: clamp the value (the derivatives stay as they
 * are: unbounded where the box covers the target, which the caller detects). */
static nsb_ad ad_unit(nsb_ad a)
{
    a.v = iv_meet(a.v, iv(0.0, 1.0));
    return a;
}

static nsb_ad2 ad2_unit(nsb_ad2 a)
{
    a.v = iv_meet(a.v, iv(0.0, 1.0));
    return a;
}

static nsb_ad ad_sin2(nsb_ad a, nsb_ad d2, const nsb_relax *rx)
{
    if (rx && rx->sigma_on) {
        const nsb_ad m = ad_const(iv_pt(rx->sigma_mid));
        return rx->sigma_rad > 0.0 ? ad_add(m, ad_var(iv(-rx->sigma_rad, rx->sigma_rad), NSB_ADD_SIGMA)) : m;
    }
    return ad_unit(ad_div(ad_sqr(a), d2));
}

static nsb_ad2 ad2_sin2(nsb_ad2 a, nsb_ad2 d2, const nsb_relax *rx)
{
    if (rx && rx->sigma_on) {
        return ad2_const(iv_pt(rx->sigma_mid));
    }
    return ad2_unit(ad2_div(ad2_sqr(a), d2));
}

/* The regularisation terms on AD numbers: exact without a relaxation, else
 * f(u) in alpha + beta (u - uc) + Delta, Delta in [-delta, delta] a pseudo-input
 * (first-order AD direction 3 + k; zero in the second-order expansion). */
/* f(u) in alpha + beta (u - uc) + Delta over the fitted domain (direction dir). */
static nsb_ad relaxed(nsb_ad u, const nsb_relax1 *f, int dir)
{
    nsb_ad r = ad_add(ad_const(iv_pt(f->alpha)),
                      ad_mul(ad_const(iv_pt(f->beta)), ad_sub(u, ad_const(iv_pt(f->uc)))));
    r.v = iv_meet(r.v, iv_hull(f->range, r.v)); /* (no-op: keeps the linear value) */
    return f->delta > 0.0 ? ad_add(r, ad_var(iv(-f->delta, f->delta), dir)) : r;
}

static nsb_ad2 relaxed2(nsb_ad2 u, const nsb_relax1 *f)
{
    return ad2_add(ad2_const(iv_pt(f->alpha)),
                   ad2_mul(ad2_const(iv_pt(f->beta)), ad2_sub(u, ad2_const(iv_pt(f->uc)))));
}

static nsb_ad ad_in(nsb_ad a, double lo, double hi)
{
    a.v = iv_meet(a.v, iv(lo, hi));
    return a;
}

static nsb_ad2 ad2_in(nsb_ad2 a, double lo, double hi)
{
    a.v = iv_meet(a.v, iv(lo, hi));
    return a;
}

/* Without a usable relaxation, the exact clip; for interval limits its value encloses every
 * limit's, and its derivative too (the mean-value form holds for each limit, whose value at
 * the centre the set-valued F(c) encloses); no second derivative where that one is not a
 * single 0 or 1 (kink). */
static nsb_ad ad_clipr(nsb_ad a, double lo, double hi, int k, const nsb_relax *rx)
{
    if (usable(rx, k, a.v)) {
        return relaxed(a, &rx->f[k], NSB_ADD_RELAX + k);
    }
    if (vclip(rx, k)) {
        return ad_chain(iv_clip2(a.v, rx->vL, rx->vH), iv_dclip2(a.v, rx->vL, rx->vH), &a);
    }
    return ad_clip(a, lo, hi);
}

static nsb_ad2 ad2_clipr(nsb_ad2 a, double lo, double hi, int k, const nsb_relax *rx)
{
    if (usable(rx, k, a.v)) {
        return relaxed2(a, &rx->f[k]);
    }
    if (vclip(rx, k)) {
        const nsb_iv dc = iv_dclip2(a.v, rx->vL, rx->vH);
        nsb_ad2 r = ad2_chain(iv_clip2(a.v, rx->vL, rx->vH), dc, iv_pt(0.0), &a);
        if (dc.lo != dc.hi || (dc.hi == 0.0 && (rx->vL.lo != rx->vL.hi ||
                                                 rx->vH.lo != rx->vH.hi))) {
            r.kink = 1;
        }
        return r;
    }
    return ad2_clip(a, lo, hi);
}

static nsb_ad ad_reg(nsb_ad s, double e2, int k, const nsb_relax *rx)
{
    if (!usable(rx, k, s.v)) {
        return k == 0 ? ad_reg_inv(s, e2)
                      : ad_chain(iv_reg_sg(s.v, e2), iv_dreg_sg(s.v, e2), &s);
    }
    return relaxed(s, &rx->f[k], NSB_ADD_RELAX + k);
}

static nsb_ad2 ad2_reg(nsb_ad2 s, double e2, int k, const nsb_relax *rx)
{
    if (!usable(rx, k, s.v)) {
        return k == 0 ? ad2_reg_inv(s, e2) : ad2_reg_sg(s, e2);
    }
    return relaxed2(s, &rx->f[k]);
}

/* ---------------------------------------------------------------- interval AD */
typedef struct {
    nsb_ad d, e_VT, e_th, e_x, e_y, xP, V_L, B, c_c, V_raw, V, tg, gamma;
} law_out_ad;

#define LAW_DYNAMICS_ONLY
#define NUM nsb_ad
#define LAW(name) law_##name##_ad
#define LAW_OUT law_out_ad
#define ADD(a, b) ad_add((a), (b))
#define SUB(a, b) ad_sub((a), (b))
#define MUL(a, b) ad_mul((a), (b))
#define DIV(a, b) ad_div((a), (b))
#define RECIP(a) ad_const(iv_pt(0.0))
#define DIVR(a, b, rb) ((void)(rb), ad_div((a), (b)))
#define NEG(a) ad_neg(a)
#define SQR(a) ad_sqr(a)
#define SQRT(a) ad_sqrt(a)
#define SIN(a) ad_sin(a)
#define COS(a) ad_cos(a)
#define TAN(a) ad_tan(a)
#define ATAN(a) ad_atan(a)
#define KON(c) ad_const(iv_pt(c))
#define KSIN(c) ad_const(iv_sin(iv_pt(c)))
#define KCOS(c) ad_const(iv_cos(iv_pt(c)))
#define E_VT(thT, dy, dx, d) ad_wrap(ad_sub(ad_const(iv_pt(thT)), ad_atan2((dy), (dx))))
#define WRAP(a) ad_wrap(a)
#define CLIP(a, lo, hi) ad_clip((a), (lo), (hi))
#define CLIPR(a, lo, hi, k) ad_clipr((a), (lo), (hi), (k), (const nsb_relax *)rx)
#define CLIP_IN(a, lo, hi) ad_in((a), (lo), (hi))
#define SINC(a) ad_sinc(a)
#define FLOOR_COS(a) (a)
#define RECIP_SIN(s) ad_div(ad_const(iv_pt(1.0)), (s))
#define REG(s, e2, k) ad_reg((s), (e2), (k), (const nsb_relax *)rx)
#define SIN2_VT(a, d2) ad_sin2((a), (d2), (const nsb_relax *)rx)
#define HEADING_ERR(cross, dot) ad_heading_err((cross), (dot))
#include "law.inc"
#include "avoid.inc"
#include "law_undef.inc"

/* ---------------------------------------------------------------- second-order AD (state directions) */
static nsb_ad2 ad2_heading_err(nsb_ad2 cross, nsb_ad2 dot)
{
    if (dot.v.lo > 0.0) {
        return ad2_atan(ad2_div(cross, dot));
    }
    nsb_ad2 r = ad2_var(iv(-PI_UP, PI_UP), 0); /* no bounded derivatives: the caller detects */
    for (int i = 0; i < 3; i++) {
        r.d[i] = iv_entire();
    }
    for (int i = 0; i < 6; i++) {
        r.h[i] = iv_entire();
    }
    return r;
}

typedef struct {
    nsb_ad2 d, e_VT, e_th, e_x, e_y, xP, V_L, B, c_c, V_raw, V, tg, gamma;
} law_out_ad2;

#define LAW_DYNAMICS_ONLY
#define NUM nsb_ad2
#define LAW(name) law_##name##_ad2
#define LAW_OUT law_out_ad2
#define ADD(a, b) ad2_add((a), (b))
#define SUB(a, b) ad2_sub((a), (b))
#define MUL(a, b) ad2_mul((a), (b))
#define DIV(a, b) ad2_div((a), (b))
#define RECIP(a) ad2_recip(a)
#define DIVR(a, b, rb) ad2_div_r((a), (b), &(rb))
#define NEG(a) ad2_neg(a)
#define SQR(a) ad2_sqr(a)
#define SQRT(a) ad2_sqrt(a)
#define SIN(a) ad2_sin(a)
#define COS(a) ad2_cos(a)
#define TAN(a) ad2_tan(a)
#define ATAN(a) ad2_atan(a)
#define KON(c) ad2_const(iv_pt(c))
#define KSIN(c) ad2_const(iv_sin(iv_pt(c)))
#define KCOS(c) ad2_const(iv_cos(iv_pt(c)))
#define E_VT(thT, dy, dx, d) ad2_wrap(ad2_sub(ad2_const(iv_pt(thT)), ad2_atan2((dy), (dx))))
#define WRAP(a) ad2_wrap(a)
#define CLIP(a, lo, hi) ad2_clip((a), (lo), (hi))
#define CLIPR(a, lo, hi, k) ad2_clipr((a), (lo), (hi), (k), (const nsb_relax *)rx)
#define CLIP_IN(a, lo, hi) ad2_in((a), (lo), (hi))
#define SINC(a) ad2_sinc(a)
#define FLOOR_COS(a) (a)
#define RECIP_SIN(s) ad2_div(ad2_const(iv_pt(1.0)), (s))
#define REG(s, e2, k) ad2_reg((s), (e2), (k), (const nsb_relax *)rx)
#define SIN2_VT(a, d2) ad2_sin2((a), (d2), (const nsb_relax *)rx)
#define HEADING_ERR(cross, dot) ad2_heading_err((cross), (dot))
#include "law.inc"
#include "avoid.inc"
#include "law_undef.inc"

void rl_control_iv(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                   const nsb_iv seen[3], nsb_law_iv *o)
{
    law_control_iv(g, lim, t, seen[0], seen[1], seen[2], o, NULL);
}

#define RELAX_PIECES 16

typedef struct {
    int k;
    double e2;
    nsb_iv L, H; /* clip limits (points but for the rate-limited speed) */
} fit_fn;

static nsb_iv fn_eval(const fit_fn *f, nsb_iv u)
{
    switch (f->k) {
    case 0: return iv_reg_inv(u, f->e2);
    case 1: return iv_reg_sg(u, f->e2);
    default: return iv_clip2(u, f->L, f->H);
    }
}

/* f(u) in alpha + beta (u - uc) + [-delta, delta] for all u in dom: slopes tried are the
 * secant and the mean of secant and centre slope; the band is enclosed piece by piece. */
static nsb_relax1 fit(const fit_fn *fn, nsb_iv dom, double slope_c)
{
    nsb_relax1 best = {1, dom, dom, 0.0, 0.0, 0.0, INFINITY};
    const double uc = iv_mid(dom), w = dom.hi - dom.lo;
    const double sec = w > 0.0 ? (iv_mid(fn_eval(fn, iv_pt(dom.hi))) -
                                  iv_mid(fn_eval(fn, iv_pt(dom.lo)))) / w
                               : slope_c;
    const double cand[2] = {sec, 0.5 * (sec + slope_c)};
    nsb_iv piece[RELAX_PIECES], fq[RELAX_PIECES]; /* f over each piece, for both slopes */
    for (int q = 0; q < RELAX_PIECES; q++) {
        const double a = q == 0 ? dom.lo : dom.lo + w * q / RELAX_PIECES;
        const double b = q == RELAX_PIECES - 1 ? dom.hi : dom.lo + w * (q + 1) / RELAX_PIECES;
        piece[q] = iv(a < b ? a : b, a < b ? b : a);
        fq[q] = fn_eval(fn, piece[q]);
    }
    for (int c = 0; c < 2; c++) {
        nsb_iv err = iv(INFINITY, -INFINITY);
        for (int q = 0; q < RELAX_PIECES; q++) {
            err = iv_hull(err, iv_sub(fq[q], iv_scale(iv_sub(piece[q], iv_pt(uc)), cand[c])));
        }
        const double delta = iv_rad(err);
        if (delta < best.delta) {
            best.uc = uc;
            best.beta = cand[c];
            best.alpha = iv_mid(err);
            best.delta = delta;
        }
    }
    best.range = iv_add(iv_pt(best.alpha), iv(-best.delta, best.delta));
    return best;
}

void rl_relax(const nsb_iv *u, double e2, nsb_relax *rx)
{
    for (int k = 0; k < 2; k++) {
        const fit_fn fn = {k, e2, iv_pt(0.0), iv_pt(0.0)};
        const double uc = iv_mid(*u);
        const double dfc = iv_mid(k == 0 ? iv_dreg_inv(iv_pt(uc), e2) : iv_dreg_sg(iv_pt(uc), e2));
        rx->f[k] = fit(&fn, *u, dfc);
    }
}

/* Fit clip relaxation k over u between the limits lo and hi, on a slightly wider domain
 * so the AD's own evaluation of u stays inside. */
static void fit_clip(nsb_relax *rx, int k, nsb_iv u, nsb_iv lo, nsb_iv hi)
{
    const double pad = 0.25 * (u.hi - u.lo) + 1e-9;
    const fit_fn fn = {2, 0.0, lo, hi};
    rx->f[k] = fit(&fn, iv(u.lo - pad, u.hi + pad), 0.5);
}

void rl_relax_clip(nsb_relax *rx, int k, nsb_iv u, double lo, double hi)
{
    rx->f[k].on = 0;
    if (!iv_is_finite(u) || (u.lo >= lo && u.hi <= hi) || u.hi < lo || u.lo > hi) {
        return; /* no straddle: the exact clip is smooth over u */
    }
    fit_clip(rx, k, u, iv_pt(lo), iv_pt(hi));
}

void rl_relax_vclip(nsb_relax *rx, nsb_iv u)
{
    rx->f[2].on = 0;
    const nsb_iv dc = iv_dclip2(u, rx->vL, rx->vH);
    if (!iv_is_finite(u) || dc.lo == dc.hi) {
        return; /* the identity for every limit, or beyond them all: the exact clip */
    }
    fit_clip(rx, 2, u, rx->vL, rx->vH);
}

void rl_arc_iv(const nsb_limits *lim, nsb_iv x[3], nsb_iv V, nsb_iv tg, const nsb_iv w[3],
               double h)
{
    law_arc_iv(lim, &x[0], &x[1], &x[2], V, tg, w[0], w[1], w[2], h);
}

void rl_step_ad(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                const nsb_iv x[3], const nsb_iv w[3], const nsb_iv n[3], double h,
                const nsb_relax *rx, int seed_all, nsb_step_ad *out)
{
    nsb_ad X[3], W[3], S[3];
    for (int i = 0; i < 3; i++) {
        X[i] = ad_const(x[i]);
        const int sw = seed_all || w[i].lo != 0.0 || w[i].hi != 0.0;
        const int sn = seed_all || n[i].lo != 0.0 || n[i].hi != 0.0;
        W[i] = sw ? ad_var(w[i], NSB_ADD_W + i) : ad_const(w[i]);
        S[i] = ad_add(X[i], sn ? ad_var(n[i], NSB_ADD_N + i) : ad_const(n[i])); /* the seen pose */
    }
    law_out_ad o;
    law_control_ad(g, lim, t, S[0], S[1], S[2], &o, rx);
    out->V = o.V.v;
    out->tg = o.tg.v;
    law_arc_ad(lim, &X[0], &X[1], &X[2], o.V, o.tg, W[0], W[1], W[2], h);
    for (int i = 0; i < 3; i++) {
        out->F[i] = X[i];
        ad_tail(&out->F[i]);
    }
}

void rl_step_ad2(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                 const nsb_iv x[3], double h, const nsb_relax *rx, nsb_step_ad2 *out)
{
    nsb_ad2 X[3];
    for (int i = 0; i < 3; i++) {
        X[i] = ad2_var(x[i], i);
    }
    law_out_ad2 o;
    law_control_ad2(g, lim, t, X[0], X[1], X[2], &o, rx);
    const nsb_ad2 zero = ad2_const(iv_pt(0.0));
    law_arc_ad2(lim, &X[0], &X[1], &X[2], o.V, o.tg, zero, zero, zero, h);
    out->kink = 0;
    for (int i = 0; i < 3; i++) {
        out->F[i] = X[i];
        out->kink |= X[i].kink;
    }
}

void rl_state_ad(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                 const nsb_iv x[3], double h, const nsb_relax *rx, int jac, nsb_ad F[3])
{
    nsb_relax r0;
    const nsb_relax *use = NULL;
    if (rx) { /* the same relaxed function, at Delta = 0 */
        r0 = *rx;
        for (int k = 0; k < NSB_NRELAX; k++) {
            r0.f[k].delta = 0.0;
        }
        r0.sigma_rad = 0.0;
        use = &r0;
    }
    if (!jac) {
        nsb_iv X[3] = {x[0], x[1], x[2]};
        nsb_law_iv o;
        law_control_rv(g, lim, t, X[0], X[1], X[2], &o, use);
        const nsb_iv zero = iv_pt(0.0);
        law_arc_rv(lim, &X[0], &X[1], &X[2], o.V, o.tg, zero, zero, zero, h);
        for (int i = 0; i < 3; i++) {
            F[i] = ad_const(X[i]);
            ad_tail(&F[i]);
        }
        return;
    }
    nsb_ad X[3];
    for (int i = 0; i < 3; i++) {
        X[i] = ad_var(x[i], i);
    }
    law_out_ad o;
    law_control_ad(g, lim, t, X[0], X[1], X[2], &o, use);
    const nsb_ad zero = ad_const(iv_pt(0.0));
    law_arc_ad(lim, &X[0], &X[1], &X[2], o.V, o.tg, zero, zero, zero, h);
    for (int i = 0; i < 3; i++) {
        F[i] = X[i];
        ad_tail(&F[i]);
    }
}

void rl_point_jac(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                  const double c[3], double h, const nsb_relax *rx, nsb_ad F[3])
{
    const nsb_iv x[3] = {iv_pt(c[0]), iv_pt(c[1]), iv_pt(c[2])};
    rl_state_ad(g, lim, t, x, h, rx, 1, F);
}

nsb_iv rl_sin2_vt(const nsb_waypoint *t, const nsb_iv seen[3])
{
    const nsb_iv dx = iv_sub(iv_pt(t->x), seen[0]), dy = iv_sub(iv_pt(t->y), seen[1]);
    const nsb_iv a = iv_sub(iv_mul(iv_sin(iv_pt(t->th)), dx), iv_mul(iv_cos(iv_pt(t->th)), dy));
    return iv_meet(iv_div(iv_sqr(a), iv_add(iv_sqr(dx), iv_sqr(dy))), iv(0.0, 1.0));
}

/* ---------------------------------------------------------------- the avoidance map */

void rl_avoid_iv(const nsb_orbit *o, const nsb_limits *lim, const nsb_iv x[3],
                 const nsb_iv w[3], const nsb_iv n[3], double h, nsb_iv F[3], nsb_iv *tg)
{
    const nsb_iv s0 = iv_add(x[0], n[0]), s1 = iv_add(x[1], n[1]), s2 = iv_add(x[2], n[2]);
    *tg = law_avoid_tg_iv(o, lim, s0, s1, s2);
    F[0] = x[0], F[1] = x[1], F[2] = x[2];
    law_arc_iv(lim, &F[0], &F[1], &F[2], iv_pt(o->V), *tg, w[0], w[1], w[2], h);
}

void rl_avoid_ad(const nsb_orbit *o, const nsb_limits *lim, const nsb_iv x[3],
                 const nsb_iv w[3], const nsb_iv n[3], double h, nsb_ad F[3], nsb_iv *tg)
{
    nsb_ad X[3], Wd[3], S[3];
    for (int i = 0; i < 3; i++) {
        X[i] = ad_var(x[i], NSB_AVD_X + i);
        Wd[i] = w[i].lo == 0.0 && w[i].hi == 0.0 ? ad_const(w[i]) : ad_var(w[i], NSB_AVD_W + i);
        S[i] = n[i].lo == 0.0 && n[i].hi == 0.0
                   ? X[i]
                   : ad_add(X[i], ad_var(n[i], NSB_AVD_N + i));
    }
    const nsb_ad t = law_avoid_tg_ad(o, lim, S[0], S[1], S[2]);
    *tg = t.v;
    F[0] = X[0], F[1] = X[1], F[2] = X[2];
    law_arc_ad(lim, &F[0], &F[1], &F[2], ad_const(iv_pt(o->V)), t, Wd[0], Wd[1], Wd[2], h);
    for (int i = 0; i < 3; i++) {
        ad_tail(&F[i]);
    }
}

void rl_avoid_ad2(const nsb_orbit *o, const nsb_limits *lim, const nsb_iv x[3], double h,
                  nsb_step_ad2 *out)
{
    nsb_ad2 X[3];
    for (int i = 0; i < 3; i++) {
        X[i] = ad2_var(x[i], i);
    }
    const nsb_ad2 t = law_avoid_tg_ad2(o, lim, X[0], X[1], X[2]);
    const nsb_ad2 zero = ad2_const(iv_pt(0.0));
    law_arc_ad2(lim, &X[0], &X[1], &X[2], ad2_const(iv_pt(o->V)), t, zero, zero, zero, h);
    out->kink = 0;
    for (int i = 0; i < 3; i++) {
        out->F[i] = X[i];
        out->kink |= X[i].kink;
    }
}
