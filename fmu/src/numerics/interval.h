/* Interval arithmetic with outward rounding: the only code in the project that knows
 * about rounding. Every operation returns an interval that contains the exact result
 * for all real arguments in its input intervals.
 *
 * Rounding: results are computed in round-to-nearest and then widened by
 * x -/+ (|x| phi + eta), phi = 2^-53 (1 + 2^-52), eta = 2^-1074 (Rump, Zimmermann, Boldo,
 * Melquiond 2009): this reaches at least the neighbouring float, which bounds the exact
 * value. Exact zeros (0 * x, a + b == 0) are not widened (subnormals are slow). libm's
 * sin, cos, tan, atan, atan2 are trusted to 1 ulp and widened by 4 units of 2^-53 |x|.
 * Compiling with -DNSB_INTERVAL_NO_ROUNDING turns the widening off: the test suite builds
 * that variant to show that its inclusion tests then fail (a mutation check).
 * Never compile with -ffast-math; FMA contraction must be off (the default for -std=c11). */
#ifndef NSB_INTERVAL_H
#define NSB_INTERVAL_H

#include <math.h>

typedef struct {
    double lo, hi;
} nsb_iv;

/* ---- the rounding and the basic operations, inline (this header and interval.c are the
 * one place that knows rounding) */
#include <float.h>

#ifndef NSB_INTERVAL_NO_ROUNDING
#define IVR_PHI (0x1p-53 * (1.0 + 0x1p-52))
#define IVR_PHI_LIB (0x1p-51)
#define IVR_ETA 0x1p-1074
#else
#define IVR_PHI 0.0
#define IVR_PHI_LIB 0.0
#define IVR_ETA 0.0
#endif

/* An overflowed result (+-inf) bounds a finite value from outside: its inner bound is
 * +-DBL_MAX; the outer bound stays infinite. */
static inline double ivr_dn(double x)
{
    return x == INFINITY ? DBL_MAX : x - (fabs(x) * IVR_PHI + IVR_ETA);
}

static inline double ivr_up(double x)
{
    return x == -INFINITY ? -DBL_MAX : x + (fabs(x) * IVR_PHI + IVR_ETA);
}

/* a + b rounded outward; an exact zero stays zero (a sum that rounds to 0 is exact). */
static inline nsb_iv ivr_sum(double lo, double hi)
{
    nsb_iv r = {lo == 0.0 ? 0.0 : ivr_dn(lo), hi == 0.0 ? 0.0 : ivr_up(hi)};
    return r;
}

static inline nsb_iv iv(double lo, double hi)
{
    nsb_iv r = {lo, hi};
    return r;
}

static inline nsb_iv iv_entire(void)
{
    return iv(-INFINITY, INFINITY);
}

static inline nsb_iv iv_pt(double x)
{
    return iv(x, x);
}

static inline nsb_iv iv_add(nsb_iv a, nsb_iv b)
{
    return ivr_sum(a.lo + b.lo, a.hi + b.hi);
}

static inline nsb_iv iv_sub(nsb_iv a, nsb_iv b)
{
    return ivr_sum(a.lo - b.hi, a.hi - b.lo);
}

static inline nsb_iv iv_neg(nsb_iv a)
{
    return iv(-a.hi, -a.lo);
}

/* Products of two floats rounded down / up; exact (no widening) when a factor is zero. */
static inline double ivr_mul_dn(double a, double b)
{
    return (a == 0.0 || b == 0.0) ? 0.0 : ivr_dn(a * b);
}

static inline double ivr_mul_up(double a, double b)
{
    return (a == 0.0 || b == 0.0) ? 0.0 : ivr_up(a * b);
}

static inline void ivr_prod(double a, double b, double *lo, double *hi)
{
    *lo = ivr_mul_dn(a, b);
    *hi = ivr_mul_up(a, b);
}

static inline nsb_iv iv_mul(nsb_iv a, nsb_iv b)
{
    double lo, hi;
    /* the nine sign cases: two products except when both straddle zero */
    if (a.lo >= 0.0) {
        if (b.lo >= 0.0) {
            lo = ivr_mul_dn(a.lo, b.lo), hi = ivr_mul_up(a.hi, b.hi);
        } else if (b.hi <= 0.0) {
            lo = ivr_mul_dn(a.hi, b.lo), hi = ivr_mul_up(a.lo, b.hi);
        } else {
            lo = ivr_mul_dn(a.hi, b.lo), hi = ivr_mul_up(a.hi, b.hi);
        }
    } else if (a.hi <= 0.0) {
        if (b.lo >= 0.0) {
            lo = ivr_mul_dn(a.lo, b.hi), hi = ivr_mul_up(a.hi, b.lo);
        } else if (b.hi <= 0.0) {
            lo = ivr_mul_dn(a.hi, b.hi), hi = ivr_mul_up(a.lo, b.lo);
        } else {
            lo = ivr_mul_dn(a.lo, b.hi), hi = ivr_mul_up(a.lo, b.lo);
        }
    } else {
        if (b.lo >= 0.0) {
            lo = ivr_mul_dn(a.lo, b.hi), hi = ivr_mul_up(a.hi, b.hi);
        } else if (b.hi <= 0.0) {
            lo = ivr_mul_dn(a.hi, b.lo), hi = ivr_mul_up(a.lo, b.lo);
        } else {
            const double l1 = ivr_mul_dn(a.lo, b.hi), l2 = ivr_mul_dn(a.hi, b.lo);
            const double h1 = ivr_mul_up(a.lo, b.lo), h2 = ivr_mul_up(a.hi, b.hi);
            lo = l1 < l2 ? l1 : l2;
            hi = h1 > h2 ? h1 : h2;
        }
    }
    if (isnan(lo) || isnan(hi)) { /* 0 * inf, or a NaN operand */
        return iv_entire();
    }
    return iv(lo, hi);
}

static inline nsb_iv iv_scale(nsb_iv a, double c)
{
    return iv_mul(a, iv_pt(c));
}

static inline double iv_add_up(double a, double b)
{
    const double s = a + b;
    return s == 0.0 ? 0.0 : ivr_up(s);
}

static inline double iv_mul_up(double a, double b)
{
    double lo, hi;
    ivr_prod(a, b, &lo, &hi);
    return hi;
}

/* An upper bound of the exact sum of at most 100 non-negative doubles from s, their sum
 * computed in round-to-nearest in any order: at most 99 roundings lie on any path of the
 * sum, so the exact value is at most s / (1 - u)^99 <= s (1 + 1.01 * 99 u) < s (1 + 2^-46)
 * (u = 2^-53); plus 2^-1060 for underflow. One bound per sum instead of an outward
 * rounding per addition. */
static inline double iv_sum_up(double s)
{
    return iv_add_up(iv_mul_up(s, 1.0 + 0x1p-46), 0x1p-1060);
}

/* ---- the rest, in interval.c */

int iv_is_empty(nsb_iv a);   /* NaN bound or lo > hi */
int iv_is_finite(nsb_iv a);
double iv_mid(nsb_iv a);     /* a float inside a (not necessarily the exact midpoint) */
double iv_rad(nsb_iv a);     /* an upper bound of max(hi - mid, mid - lo) */
double iv_width(nsb_iv a);   /* an upper bound of hi - lo */
double iv_mag(nsb_iv a);     /* max |x| over a */
int iv_contains(nsb_iv a, double x);
int iv_subset(nsb_iv a, nsb_iv b); /* a inside b */
nsb_iv iv_hull(nsb_iv a, nsb_iv b);
nsb_iv iv_meet(nsb_iv a, nsb_iv b); /* intersection (may be empty) */

nsb_iv iv_div(nsb_iv a, nsb_iv b); /* entire when b contains 0 */
nsb_iv iv_sqr(nsb_iv a);
nsb_iv iv_sqrt(nsb_iv a);          /* of a clipped to [0, inf) */
nsb_iv iv_sin(nsb_iv a);
nsb_iv iv_cos(nsb_iv a);
nsb_iv iv_tan(nsb_iv a);           /* entire when a reaches a pole */
nsb_iv iv_atan(nsb_iv a);
/* Angle of the box x * y seen from the origin, as an interval that may extend beyond
 * (-pi, pi] (it is continuous over the box); [-pi, pi]-wide entire circle when the box
 * contains the origin. */
nsb_iv iv_atan2(nsb_iv y, nsb_iv x);
/* Shift an angle interval by a multiple of 2 pi so that its midpoint is in (-pi, pi]. */
nsb_iv iv_wrap(nsb_iv a);
/* sin(u)/u and its derivative, for |u| <= 1 (entire beyond). */
nsb_iv iv_sinc(nsb_iv a);
nsb_iv iv_dsinc(nsb_iv a);
/* u / (u^2 + e2), e2 > 0, tight (increasing on |u| <= sqrt(e2), decreasing beyond), and
 * its derivative (e2 - u^2) / (u^2 + e2)^2. */
nsb_iv iv_reg_inv(nsb_iv a, double e2);
nsb_iv iv_dreg_inv(nsb_iv a, double e2);
/* u^2 / (u^2 + e2) = 1 - e2 / (u^2 + e2) (tight: one occurrence of u^2) and its derivative
 * 2 u e2 / (u^2 + e2)^2. */
nsb_iv iv_reg_sg(nsb_iv a, double e2);
nsb_iv iv_dreg_sg(nsb_iv a, double e2);
/* Clip to [lo, hi], and the derivative of the clip ([0, 1] while a straddles a limit). */
nsb_iv iv_clip(nsb_iv a, double lo, double hi);
nsb_iv iv_dclip(nsb_iv a, double lo, double hi);
/* clip(a, l, h) for every l in L, h in H (L.hi <= H.lo): a rate-limited speed, whose limits
 * come from an uncertain previous speed. Clips are monotone in a, l and h, so the range is
 * [clip(a.lo, L.lo, H.lo), clip(a.hi, L.hi, H.hi)]; the derivative in a is 1 where a lies in
 * [L.hi, H.lo] (the identity for every limit), 0 where a is beyond the limits' ranges, else
 * [0, 1]. With point limits these are iv_clip and iv_dclip. */
nsb_iv iv_clip2(nsb_iv a, nsb_iv L, nsb_iv H);
nsb_iv iv_dclip2(nsb_iv a, nsb_iv L, nsb_iv H);

#endif
