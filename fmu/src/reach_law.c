/* Instantiations of law.inc on intervals and on interval-AD numbers (see reach_law.h). */
#include "reach_law.h"

#include <stddef.h>

/* ---------------------------------------------------------------- intervals */
#define NUM nsb_iv
#define LAW(name) law_##name##_iv
#define LAW_OUT nsb_law_iv
#define ADD(a, b) iv_add((a), (b))
#define SUB(a, b) iv_sub((a), (b))
#define MUL(a, b) iv_mul((a), (b))
#define DIV(a, b) iv_div((a), (b))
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
#define SINC(a) iv_sinc(a)
#define FLOOR_COS(a) (a)
#define RECIP_SIN(s) iv_div(iv_pt(1.0), (s))
#define REG(s, e2, k) ((k) == 0 ? iv_reg_inv((s), (e2)) : iv_reg_sg((s), (e2)))
#define SIN2_VT(a, d2) iv_div(iv_sqr(a), (d2))
#include "law.inc"
#undef NUM
#undef LAW
#undef LAW_OUT
#undef ADD
#undef SUB
#undef MUL
#undef DIV
#undef NEG
#undef SQR
#undef SQRT
#undef SIN
#undef COS
#undef TAN
#undef ATAN
#undef KON
#undef KSIN
#undef KCOS
#undef E_VT
#undef WRAP
#undef CLIP
#undef SINC
#undef FLOOR_COS
#undef RECIP_SIN
#undef REG
#undef SIN2_VT

/* The regularisation terms on AD numbers: exact without a relaxation, else
 * f(u) in alpha + beta (u - uc) + Delta, Delta in [-delta, delta] a pseudo-input
 * (first-order AD direction 3 + k; zero in the second-order expansion). */
static nsb_ad ad_reg(nsb_ad s, double e2, int k, const nsb_relax *rx)
{
    if (!rx) {
        return k == 0 ? ad_reg_inv(s, e2)
                      : ad_chain(iv_reg_sg(s.v, e2), iv_dreg_sg(s.v, e2), &s);
    }
    const nsb_relax1 *f = &rx->f[k];
    nsb_ad r = ad_add(ad_const(iv_pt(f->alpha)),
                      ad_mul(ad_const(iv_pt(f->beta)), ad_sub(s, ad_const(iv_pt(f->uc)))));
    return f->delta > 0.0 ? ad_add(r, ad_var(iv(-f->delta, f->delta), 3 + k)) : r;
}

static nsb_ad2 ad2_reg(nsb_ad2 s, double e2, int k, const nsb_relax *rx)
{
    if (!rx) {
        return k == 0 ? ad2_reg_inv(s, e2) : ad2_reg_sg(s, e2);
    }
    const nsb_relax1 *f = &rx->f[k];
    return ad2_add(ad2_const(iv_pt(f->alpha)), ad2_mul(ad2_const(iv_pt(f->beta)),
                                                       ad2_sub(s, ad2_const(iv_pt(f->uc)))));
}

/* ---------------------------------------------------------------- interval AD */
typedef struct {
    nsb_ad d, e_VT, e_th, e_x, e_y, xP, V_L, B, c_c, V_raw, V, gamma;
} law_out_ad;

#define NUM nsb_ad
#define LAW(name) law_##name##_ad
#define LAW_OUT law_out_ad
#define ADD(a, b) ad_add((a), (b))
#define SUB(a, b) ad_sub((a), (b))
#define MUL(a, b) ad_mul((a), (b))
#define DIV(a, b) ad_div((a), (b))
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
#define SINC(a) ad_sinc(a)
#define FLOOR_COS(a) (a)
#define RECIP_SIN(s) ad_div(ad_const(iv_pt(1.0)), (s))
#define REG(s, e2, k) ad_reg((s), (e2), (k), (const nsb_relax *)rx)
#define SIN2_VT(a, d2) ad_div(ad_sqr(a), (d2))
#include "law.inc"
#undef NUM
#undef LAW
#undef LAW_OUT
#undef ADD
#undef SUB
#undef MUL
#undef DIV
#undef NEG
#undef SQR
#undef SQRT
#undef SIN
#undef COS
#undef TAN
#undef ATAN
#undef KON
#undef KSIN
#undef KCOS
#undef E_VT
#undef WRAP
#undef CLIP
#undef SINC
#undef FLOOR_COS
#undef RECIP_SIN
#undef REG
#undef SIN2_VT

/* ---------------------------------------------------------------- second-order AD (state directions) */
typedef struct {
    nsb_ad2 d, e_VT, e_th, e_x, e_y, xP, V_L, B, c_c, V_raw, V, gamma;
} law_out_ad2;

#define NUM nsb_ad2
#define LAW(name) law_##name##_ad2
#define LAW_OUT law_out_ad2
#define ADD(a, b) ad2_add((a), (b))
#define SUB(a, b) ad2_sub((a), (b))
#define MUL(a, b) ad2_mul((a), (b))
#define DIV(a, b) ad2_div((a), (b))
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
#define SINC(a) ad2_sinc(a)
#define FLOOR_COS(a) (a)
#define RECIP_SIN(s) ad2_div(ad2_const(iv_pt(1.0)), (s))
#define REG(s, e2, k) ad2_reg((s), (e2), (k), (const nsb_relax *)rx)
#define SIN2_VT(a, d2) ad2_div(ad2_sqr(a), (d2))
#include "law.inc"
#undef NUM
#undef LAW
#undef LAW_OUT
#undef ADD
#undef SUB
#undef MUL
#undef DIV
#undef NEG
#undef SQR
#undef SQRT
#undef SIN
#undef COS
#undef TAN
#undef ATAN
#undef KON
#undef KSIN
#undef KCOS
#undef E_VT
#undef WRAP
#undef CLIP
#undef SINC
#undef FLOOR_COS
#undef RECIP_SIN
#undef REG
#undef SIN2_VT

void rl_control_iv(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                   const nsb_iv seen[3], nsb_law_iv *o)
{
    law_control_iv(g, lim, t, seen[0], seen[1], seen[2], o, NULL);
}

#define RELAX_PIECES 16

static nsb_iv reg_f(nsb_iv u, double e2, int k)
{
    return k == 0 ? iv_reg_inv(u, e2) : iv_reg_sg(u, e2);
}

void rl_relax(const nsb_iv *u, double e2, nsb_relax *rx)
{
    for (int k = 0; k < 2; k++) {
        nsb_relax1 best = {0.0, 0.0, 0.0, INFINITY};
        const double uc = iv_mid(*u);
        const double w = u->hi - u->lo;
        const nsb_iv flo = reg_f(iv_pt(u->lo), e2, k), fhi = reg_f(iv_pt(u->hi), e2, k);
        const double dfc = iv_mid(k == 0 ? iv_dreg_inv(iv_pt(uc), e2) : iv_dreg_sg(iv_pt(uc), e2));
        const double sec = w > 0.0 ? (iv_mid(fhi) - iv_mid(flo)) / w : dfc;
        const double cand[2] = {sec, 0.5 * (sec + dfc)};
        for (int c = 0; c < 2; c++) {
            /* f(u) - beta (u - uc) over RELAX_PIECES pieces of u, each enclosed */
            nsb_iv err = iv(INFINITY, -INFINITY);
            for (int q = 0; q < RELAX_PIECES; q++) {
                const double a = q == 0 ? u->lo : u->lo + w * q / RELAX_PIECES;
                const double b = q == RELAX_PIECES - 1 ? u->hi : u->lo + w * (q + 1) / RELAX_PIECES;
                const nsb_iv piece = iv(a < b ? a : b, a < b ? b : a);
                const nsb_iv e = iv_sub(reg_f(piece, e2, k),
                                        iv_scale(iv_sub(piece, iv_pt(uc)), cand[c]));
                err = iv_hull(err, e);
            }
            const double delta = iv_rad(err);
            if (delta < best.delta) {
                best.uc = uc;
                best.beta = cand[c];
                best.alpha = iv_mid(err);
                best.delta = delta;
            }
        }
        rx->f[k] = best;
    }
}

void rl_arc_iv(const nsb_limits *lim, nsb_iv x[3], nsb_iv V, nsb_iv gamma, const nsb_iv w[3],
               double h)
{
    law_arc_iv(lim, &x[0], &x[1], &x[2], V, gamma, w[0], w[1], w[2], h);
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
        W[i] = sw ? ad_var(w[i], i) : ad_const(w[i]);
        S[i] = ad_add(X[i], sn ? ad_var(n[i], 5 + i) : ad_const(n[i])); /* the seen pose */
    }
    law_out_ad o;
    law_control_ad(g, lim, t, S[0], S[1], S[2], &o, rx);
    out->V = o.V.v;
    out->gamma = o.gamma.v;
    out->law.d = o.d.v;
    out->law.e_VT = o.e_VT.v;
    out->law.e_th = o.e_th.v;
    out->law.e_x = o.e_x.v;
    out->law.e_y = o.e_y.v;
    out->law.xP = o.xP.v;
    out->law.V_L = o.V_L.v;
    out->law.B = o.B.v;
    out->law.c_c = o.c_c.v;
    out->law.V_raw = o.V_raw.v;
    out->law.V = o.V.v;
    out->law.gamma = o.gamma.v;
    law_arc_ad(lim, &X[0], &X[1], &X[2], o.V, o.gamma, W[0], W[1], W[2], h);
    for (int i = 0; i < 3; i++) {
        out->F[i] = X[i];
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
    law_arc_ad2(lim, &X[0], &X[1], &X[2], o.V, o.gamma, zero, zero, zero, h);
    out->kink = 0;
    for (int i = 0; i < 3; i++) {
        out->F[i] = X[i];
        out->kink |= X[i].kink;
    }
}

void rl_point_jac(const nsb_gains *g, const nsb_limits *lim, const nsb_waypoint *t,
                  const double c[3], double h, const nsb_relax *rx, nsb_ad F[3])
{
    nsb_relax r0;
    const nsb_relax *use = NULL;
    if (rx) { /* the same relaxed function, at Delta = 0 */
        r0 = *rx;
        r0.f[0].delta = r0.f[1].delta = 0.0;
        use = &r0;
    }
    nsb_ad X[3];
    for (int i = 0; i < 3; i++) {
        X[i] = ad_var(iv_pt(c[i]), i);
    }
    law_out_ad o;
    law_control_ad(g, lim, t, X[0], X[1], X[2], &o, use);
    const nsb_ad zero = ad_const(iv_pt(0.0));
    law_arc_ad(lim, &X[0], &X[1], &X[2], o.V, o.gamma, zero, zero, zero, h);
    for (int i = 0; i < 3; i++) {
        F[i] = X[i];
    }
}
