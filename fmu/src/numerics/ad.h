/* Interval forward-mode automatic differentiation: a value interval and the interval
 * partial derivatives with respect to NSB_AD_N inputs. Evaluating a function on ad
 * numbers seeded over a box gives an enclosure of its value and of its Jacobian over the
 * box (the mean-value form needs the latter). All arithmetic goes through interval.h. */
#ifndef NSB_AD_H
#define NSB_AD_H

#include "interval.h"

/* Inputs of the reachability step: disturbance w1..w3 (0-2), the errors of the four linear
 * relaxations of reach_law.h (3-6), the perception error n1..n3 (7-9) and the sin^2 e_VT
 * pseudo-input (10); or, for a
 * Jacobian at a point, the state x, y, theta (0-2). Only the first n directions of a
 * number are used (those beyond are zero), so unused trailing inputs cost nothing. */
#define NSB_AD_N 11
#define NSB_ADD_W 0
#define NSB_ADD_RELAX 3
#define NSB_ADD_N 7
#define NSB_ADD_SIGMA 10

typedef struct {
    nsb_iv v;
    nsb_iv d[NSB_AD_N];
    int constant; /* all derivatives are zero (lets operations skip them) */
    int n;        /* directions in use: d[i] = 0 for i >= n */
} nsb_ad;

static inline int ad_nmax(const nsb_ad *a, const nsb_ad *b)
{
    return a->n > b->n ? a->n : b->n;
}

/* d[i] for i >= n of a result are zero: write them. */
static inline void ad_tail(nsb_ad *r)
{
    for (int i = r->n; i < NSB_AD_N; i++) {
        r->d[i] = iv_pt(0.0);
    }
}

static inline nsb_iv ad_d(const nsb_ad *a, int i)
{
    return i < a->n ? a->d[i] : iv_pt(0.0);
}

static inline nsb_ad ad_const(nsb_iv c)
{
    nsb_ad r;
    r.v = c;
    r.constant = 1;
    r.n = 0;
    return r;
}

static inline nsb_ad ad_var(nsb_iv v, int i)
{
    nsb_ad r = ad_const(v);
    for (int j = 0; j < i; j++) {
        r.d[j] = iv_pt(0.0);
    }
    r.d[i] = iv_pt(1.0);
    r.constant = 0;
    r.n = i + 1;
    return r;
}

static inline nsb_ad ad_add(nsb_ad a, nsb_ad b)
{
    if (b.constant) {
        a.v = iv_add(a.v, b.v);
        return a;
    }
    if (a.constant) {
        b.v = iv_add(a.v, b.v);
        return b;
    }
    nsb_ad r;
    r.constant = 0;
    r.n = ad_nmax(&a, &b);
    r.v = iv_add(a.v, b.v);
    for (int i = 0; i < r.n; i++) {
        r.d[i] = iv_add(ad_d(&a, i), ad_d(&b, i));
    }
    return r;
}

static inline nsb_ad ad_neg(nsb_ad a);

static inline nsb_ad ad_sub(nsb_ad a, nsb_ad b)
{
    if (b.constant) {
        a.v = iv_sub(a.v, b.v);
        return a;
    }
    if (a.constant) {
        nsb_ad r = ad_neg(b);
        r.v = iv_sub(a.v, b.v);
        return r;
    }
    nsb_ad r;
    r.constant = 0;
    r.n = ad_nmax(&a, &b);
    r.v = iv_sub(a.v, b.v);
    for (int i = 0; i < r.n; i++) {
        r.d[i] = iv_sub(ad_d(&a, i), ad_d(&b, i));
    }
    return r;
}

static inline nsb_ad ad_neg(nsb_ad a)
{
    nsb_ad r;
    r.constant = a.constant;
    r.n = a.n;
    r.v = iv_neg(a.v);
    for (int i = 0; i < r.n; i++) {
        r.d[i] = iv_neg(a.d[i]);
    }
    return r;
}

/* r = f(a) with f' enclosed by df over a: the chain rule. */
static inline nsb_ad ad_chain(nsb_iv v, nsb_iv df, const nsb_ad *a)
{
    if (a->constant) {
        return ad_const(v);
    }
    nsb_ad r;
    r.constant = 0;
    r.n = a->n;
    r.v = v;
    for (int i = 0; i < r.n; i++) {
        r.d[i] = iv_mul(df, ad_d(a, i));
    }
    return r;
}

static inline nsb_ad ad_mul(nsb_ad a, nsb_ad b)
{
    if (a.constant) {
        return ad_chain(iv_mul(a.v, b.v), a.v, &b);
    }
    if (b.constant) {
        return ad_chain(iv_mul(a.v, b.v), b.v, &a);
    }
    nsb_ad r;
    r.constant = 0;
    r.n = ad_nmax(&a, &b);
    r.v = iv_mul(a.v, b.v);
    for (int i = 0; i < r.n; i++) {
        r.d[i] = iv_add(iv_mul(a.v, ad_d(&b, i)), iv_mul(b.v, ad_d(&a, i)));
    }
    return r;
}

static inline nsb_ad ad_div(nsb_ad a, nsb_ad b)
{
    if (b.constant) {
        return ad_chain(iv_div(a.v, b.v), iv_div(iv_pt(1.0), b.v), &a);
    }
    nsb_ad r;
    r.constant = 0;
    r.n = ad_nmax(&a, &b);
    r.v = iv_div(a.v, b.v);
    for (int i = 0; i < r.n; i++) {
        /* (a' b - a b') / b^2, evaluated as (a' - r b') / b */
        r.d[i] = iv_div(iv_sub(ad_d(&a, i), iv_mul(r.v, ad_d(&b, i))), b.v);
    }
    return r;
}

static inline nsb_ad ad_sqr(nsb_ad a)
{
    return ad_chain(iv_sqr(a.v), iv_scale(a.v, 2.0), &a);
}

static inline nsb_ad ad_sqrt(nsb_ad a)
{
    const nsb_iv s = iv_sqrt(a.v);
    return ad_chain(s, iv_div(iv_pt(0.5), s), &a);
}

static inline nsb_ad ad_sin(nsb_ad a)
{
    return ad_chain(iv_sin(a.v), iv_cos(a.v), &a);
}

static inline nsb_ad ad_cos(nsb_ad a)
{
    return ad_chain(iv_cos(a.v), iv_neg(iv_sin(a.v)), &a);
}

static inline nsb_ad ad_tan(nsb_ad a)
{
    const nsb_iv t = iv_tan(a.v);
    return ad_chain(t, iv_add(iv_pt(1.0), iv_sqr(t)), &a);
}

static inline nsb_ad ad_atan(nsb_ad a)
{
    return ad_chain(iv_atan(a.v), iv_div(iv_pt(1.0), iv_add(iv_pt(1.0), iv_sqr(a.v))), &a);
}

static inline nsb_ad ad_atan2(nsb_ad y, nsb_ad x)
{
    nsb_ad r;
    r.constant = x.constant && y.constant;
    r.n = ad_nmax(&x, &y);
    r.v = iv_atan2(y.v, x.v);
    const nsb_iv den = iv_add(iv_sqr(x.v), iv_sqr(y.v));
    for (int i = 0; i < r.n; i++) {
        r.d[i] = iv_div(iv_sub(iv_mul(x.v, ad_d(&y, i)), iv_mul(y.v, ad_d(&x, i))), den);
    }
    return r;
}

static inline nsb_ad ad_wrap(nsb_ad a)
{
    a.v = iv_wrap(a.v); /* a shift by a multiple of 2 pi: derivative 1 */
    return a;
}

static inline nsb_ad ad_clip(nsb_ad a, double lo, double hi)
{
    return ad_chain(iv_clip(a.v, lo, hi), iv_dclip(a.v, lo, hi), &a);
}

static inline nsb_ad ad_sinc(nsb_ad a)
{
    return ad_chain(iv_sinc(a.v), iv_dsinc(a.v), &a);
}

static inline nsb_ad ad_reg_inv(nsb_ad a, double e2)
{
    return ad_chain(iv_reg_inv(a.v, e2), iv_dreg_inv(a.v, e2), &a);
}

#endif
