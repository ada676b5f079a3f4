/* Second-order interval forward AD in the 3 state directions (x, y, theta): value,
 * gradient and Hessian enclosures over a box. Used for the Lagrange remainder of the
 * enhanced reachability step, F(x) in F(c) + J(c)(x - c) + 1/2 (x - c)' H(X) (x - c).
 * A clip that straddles a limit is not twice differentiable: 'kink' marks results that
 * depend on one, and the caller then falls back to the first-order mean-value form. */
#ifndef NSB_AD2_H
#define NSB_AD2_H

#include "interval.h"

/* Hessian index of (i, j), i <= j: 00 01 02 11 12 22 */
static const int AD2_H[3][3] = {{0, 1, 2}, {1, 3, 4}, {2, 4, 5}};

typedef struct {
    nsb_iv v;
    nsb_iv d[3];
    nsb_iv h[6];
    int constant; /* all derivatives zero */
    int kink;     /* depends on a straddled clip */
} nsb_ad2;

static inline nsb_ad2 ad2_const(nsb_iv c)
{
    nsb_ad2 r;
    r.v = c;
    for (int i = 0; i < 3; i++) {
        r.d[i] = iv_pt(0.0);
    }
    for (int i = 0; i < 6; i++) {
        r.h[i] = iv_pt(0.0);
    }
    r.constant = 1;
    r.kink = 0;
    return r;
}

static inline nsb_ad2 ad2_var(nsb_iv v, int i)
{
    nsb_ad2 r = ad2_const(v);
    r.d[i] = iv_pt(1.0);
    r.constant = 0;
    return r;
}

/* r = f(a) with f' in df and f'' in ddf over a. */
static inline nsb_ad2 ad2_chain(nsb_iv v, nsb_iv df, nsb_iv ddf, const nsb_ad2 *a)
{
    if (a->constant) {
        nsb_ad2 r = ad2_const(v);
        r.kink = a->kink;
        return r;
    }
    nsb_ad2 r;
    r.v = v;
    r.constant = 0;
    r.kink = a->kink;
    for (int i = 0; i < 3; i++) {
        r.d[i] = iv_mul(df, a->d[i]);
    }
    if (ddf.lo == 0.0 && ddf.hi == 0.0) { /* linear: f'' = 0 */
        for (int k = 0; k < 6; k++) {
            r.h[k] = iv_mul(df, a->h[k]);
        }
        return r;
    }
    for (int i = 0; i < 3; i++) {
        for (int j = i; j < 3; j++) {
            const int k = AD2_H[i][j];
            r.h[k] = iv_add(iv_mul(df, a->h[k]), iv_mul(ddf, iv_mul(a->d[i], a->d[j])));
        }
    }
    return r;
}

static inline nsb_ad2 ad2_add(nsb_ad2 a, nsb_ad2 b)
{
    nsb_ad2 r;
    r.v = iv_add(a.v, b.v);
    r.kink = a.kink | b.kink;
    if (b.constant || a.constant) {
        const nsb_ad2 *s = b.constant ? &a : &b;
        for (int i = 0; i < 3; i++) {
            r.d[i] = s->d[i];
        }
        for (int i = 0; i < 6; i++) {
            r.h[i] = s->h[i];
        }
        r.constant = s->constant;
        return r;
    }
    r.constant = 0;
    for (int i = 0; i < 3; i++) {
        r.d[i] = iv_add(a.d[i], b.d[i]);
    }
    for (int i = 0; i < 6; i++) {
        r.h[i] = iv_add(a.h[i], b.h[i]);
    }
    return r;
}

static inline nsb_ad2 ad2_neg(nsb_ad2 a)
{
    a.v = iv_neg(a.v);
    for (int i = 0; i < 3; i++) {
        a.d[i] = iv_neg(a.d[i]);
    }
    for (int i = 0; i < 6; i++) {
        a.h[i] = iv_neg(a.h[i]);
    }
    return a;
}

static inline nsb_ad2 ad2_sub(nsb_ad2 a, nsb_ad2 b)
{
    nsb_ad2 r = ad2_add(a, ad2_neg(b));
    r.v = iv_sub(a.v, b.v);
    return r;
}

static inline nsb_ad2 ad2_mul(nsb_ad2 a, nsb_ad2 b)
{
    if (a.constant) {
        nsb_ad2 r = ad2_chain(iv_mul(a.v, b.v), a.v, iv_pt(0.0), &b);
        r.kink |= a.kink;
        return r;
    }
    if (b.constant) {
        nsb_ad2 r = ad2_chain(iv_mul(a.v, b.v), b.v, iv_pt(0.0), &a);
        r.kink |= b.kink;
        return r;
    }
    nsb_ad2 r;
    r.v = iv_mul(a.v, b.v);
    r.constant = 0;
    r.kink = a.kink | b.kink;
    for (int i = 0; i < 3; i++) {
        r.d[i] = iv_add(iv_mul(a.v, b.d[i]), iv_mul(b.v, a.d[i]));
    }
    for (int i = 0; i < 3; i++) {
        for (int j = i; j < 3; j++) {
            const int k = AD2_H[i][j];
            nsb_iv t = iv_add(iv_mul(a.v, b.h[k]), iv_mul(b.v, a.h[k]));
            t = iv_add(t, iv_add(iv_mul(a.d[i], b.d[j]), iv_mul(a.d[j], b.d[i])));
            r.h[k] = t;
        }
    }
    return r;
}

static inline nsb_ad2 ad2_recip(nsb_ad2 a)
{
    const nsb_iv r = iv_div(iv_pt(1.0), a.v);
    const nsb_iv r2 = iv_sqr(r);
    return ad2_chain(r, iv_neg(r2), iv_scale(iv_mul(r2, r), 2.0), &a);
}

static inline nsb_ad2 ad2_div(nsb_ad2 a, nsb_ad2 b)
{
    if (b.constant) {
        nsb_ad2 r = ad2_chain(iv_div(a.v, b.v), iv_div(iv_pt(1.0), b.v), iv_pt(0.0), &a);
        r.kink |= b.kink;
        return r;
    }
    nsb_ad2 r = ad2_mul(a, ad2_recip(b));
    r.v = iv_div(a.v, b.v); /* the direct quotient is tighter */
    return r;
}

/* a / b given rb = ad2_recip(b) (the same result as ad2_div, the reciprocal shared). */
static inline nsb_ad2 ad2_div_r(nsb_ad2 a, nsb_ad2 b, const nsb_ad2 *rb)
{
    if (b.constant) {
        return ad2_div(a, b);
    }
    nsb_ad2 r = ad2_mul(a, *rb);
    r.v = iv_div(a.v, b.v);
    return r;
}

static inline nsb_ad2 ad2_sqr(nsb_ad2 a)
{
    return ad2_chain(iv_sqr(a.v), iv_scale(a.v, 2.0), iv_pt(2.0), &a);
}

static inline nsb_ad2 ad2_sqrt(nsb_ad2 a)
{
    const nsb_iv s = iv_sqrt(a.v);
    const nsb_iv d = iv_div(iv_pt(0.5), s);
    return ad2_chain(s, d, iv_neg(iv_div(iv_sqr(d), iv_scale(s, 2.0))), &a);
}

static inline nsb_ad2 ad2_sin(nsb_ad2 a)
{
    const nsb_iv s = iv_sin(a.v);
    return ad2_chain(s, iv_cos(a.v), iv_neg(s), &a);
}

static inline nsb_ad2 ad2_cos(nsb_ad2 a)
{
    const nsb_iv c = iv_cos(a.v);
    return ad2_chain(c, iv_neg(iv_sin(a.v)), iv_neg(c), &a);
}

static inline nsb_ad2 ad2_tan(nsb_ad2 a)
{
    const nsb_iv t = iv_tan(a.v);
    const nsb_iv d = iv_add(iv_pt(1.0), iv_sqr(t));
    return ad2_chain(t, d, iv_scale(iv_mul(t, d), 2.0), &a);
}

static inline nsb_ad2 ad2_atan(nsb_ad2 a)
{
    const nsb_iv q = iv_div(iv_pt(1.0), iv_add(iv_pt(1.0), iv_sqr(a.v)));
    return ad2_chain(iv_atan(a.v), q, iv_scale(iv_mul(a.v, iv_sqr(q)), -2.0), &a);
}

static inline nsb_ad2 ad2_atan2(nsb_ad2 y, nsb_ad2 x)
{
    nsb_ad2 r;
    r.v = iv_atan2(y.v, x.v);
    r.constant = x.constant && y.constant;
    r.kink = x.kink | y.kink;
    const nsb_iv r2 = iv_add(iv_sqr(x.v), iv_sqr(y.v));
    const nsb_iv fy = iv_div(x.v, r2), fx = iv_neg(iv_div(y.v, r2));
    const nsb_iv r4 = iv_sqr(r2), xy = iv_mul(x.v, y.v);
    const nsb_iv fyy = iv_scale(iv_div(xy, r4), -2.0), fxx = iv_scale(iv_div(xy, r4), 2.0);
    const nsb_iv fxy = iv_div(iv_sub(iv_sqr(y.v), iv_sqr(x.v)), r4);
    for (int i = 0; i < 3; i++) {
        r.d[i] = iv_add(iv_mul(fy, y.d[i]), iv_mul(fx, x.d[i]));
    }
    for (int i = 0; i < 3; i++) {
        for (int j = i; j < 3; j++) {
            const int k = AD2_H[i][j];
            nsb_iv t = iv_add(iv_mul(fy, y.h[k]), iv_mul(fx, x.h[k]));
            t = iv_add(t, iv_mul(fyy, iv_mul(y.d[i], y.d[j])));
            t = iv_add(t, iv_mul(fxx, iv_mul(x.d[i], x.d[j])));
            t = iv_add(t, iv_mul(fxy, iv_add(iv_mul(x.d[i], y.d[j]), iv_mul(y.d[i], x.d[j]))));
            r.h[k] = t;
        }
    }
    return r;
}

static inline nsb_ad2 ad2_wrap(nsb_ad2 a)
{
    a.v = iv_wrap(a.v);
    return a;
}

static inline nsb_ad2 ad2_clip(nsb_ad2 a, double lo, double hi)
{
    const nsb_iv dc = iv_dclip(a.v, lo, hi);
    nsb_ad2 r = ad2_chain(iv_clip(a.v, lo, hi), dc, iv_pt(0.0), &a);
    if (dc.lo != dc.hi) {
        r.kink = 1;
    }
    return r;
}

static inline nsb_ad2 ad2_sinc(nsb_ad2 a)
{
    /* sinc''(u) = -1/3 + u^2/10 - ... in [-1/3, -1/3 + u^2/10] for |u| <= 1 */
    nsb_iv dd = iv_entire();
    if (iv_mag(a.v) <= 1.0) {
        const nsb_iv t = iv_div(iv_sqr(a.v), iv_pt(10.0));
        dd = iv_add(iv_div(iv_pt(-1.0), iv_pt(3.0)), iv(0.0, t.hi));
    }
    return ad2_chain(iv_sinc(a.v), iv_dsinc(a.v), dd, &a);
}

static inline nsb_ad2 ad2_reg_inv(nsb_ad2 a, double e2)
{
    /* f = u / (u^2 + e2), f'' = 2 u (u^2 - 3 e2) / (u^2 + e2)^3 */
    const nsb_iv u2 = iv_sqr(a.v);
    const nsb_iv den = iv_add(u2, iv_pt(e2));
    const nsb_iv dd = iv_div(iv_scale(iv_mul(a.v, iv_sub(u2, iv_scale(iv_pt(e2), 3.0))), 2.0),
                             iv_mul(iv_sqr(den), den));
    return ad2_chain(iv_reg_inv(a.v, e2), iv_dreg_inv(a.v, e2), dd, &a);
}

static inline nsb_ad2 ad2_reg_sg(nsb_ad2 a, double e2)
{
    /* f = u^2 / (u^2 + e2), f' = 2 u e2 / (u^2 + e2)^2, f'' = 2 e2 (e2 - 3 u^2) / (u^2 + e2)^3 */
    const nsb_iv u2 = iv_sqr(a.v);
    const nsb_iv den = iv_add(u2, iv_pt(e2));
    const nsb_iv dd = iv_div(iv_scale(iv_mul(iv_pt(e2), iv_sub(iv_pt(e2), iv_scale(u2, 3.0))), 2.0),
                             iv_mul(iv_sqr(den), den));
    return ad2_chain(iv_reg_sg(a.v, e2), iv_dreg_sg(a.v, e2), dd, &a);
}

#endif
