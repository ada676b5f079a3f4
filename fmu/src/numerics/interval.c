#include "interval.h"

#include <float.h>

#define PI_LO 3.141592653589793116  /* the double nearest pi is below pi */
#define PI_HI 3.141592653589793560  /* the next double, above pi */

static inline double ivr_dn_lib(double x)
{
    return x == INFINITY ? DBL_MAX : x - (fabs(x) * IVR_PHI_LIB + IVR_ETA);
}

static inline double ivr_up_lib(double x)
{
    return x == -INFINITY ? -DBL_MAX : x + (fabs(x) * IVR_PHI_LIB + IVR_ETA);
}





int iv_is_empty(nsb_iv a)
{
    return !(a.lo <= a.hi);
}

int iv_is_finite(nsb_iv a)
{
    return isfinite(a.lo) && isfinite(a.hi) && a.lo <= a.hi;
}

double iv_mid(nsb_iv a)
{
    if (a.lo == -INFINITY || a.hi == INFINITY) {
        return a.lo == -INFINITY ? (a.hi == INFINITY ? 0.0 : a.hi) : a.lo;
    }
    double m = 0.5 * a.lo + 0.5 * a.hi;
    return m < a.lo ? a.lo : (m > a.hi ? a.hi : m);
}

double iv_rad(nsb_iv a)
{
    const double m = iv_mid(a);
    const double r1 = ivr_up(a.hi - m), r2 = ivr_up(m - a.lo);
    return r1 > r2 ? r1 : r2;
}

double iv_width(nsb_iv a)
{
    return ivr_up(a.hi - a.lo);
}

double iv_mag(nsb_iv a)
{
    const double x = fabs(a.lo), y = fabs(a.hi);
    return x > y ? x : y;
}

int iv_contains(nsb_iv a, double x)
{
    return a.lo <= x && x <= a.hi;
}

int iv_subset(nsb_iv a, nsb_iv b)
{
    return b.lo <= a.lo && a.hi <= b.hi;
}

nsb_iv iv_hull(nsb_iv a, nsb_iv b)
{
    return iv(a.lo < b.lo ? a.lo : b.lo, a.hi > b.hi ? a.hi : b.hi);
}

nsb_iv iv_meet(nsb_iv a, nsb_iv b)
{
    return iv(a.lo > b.lo ? a.lo : b.lo, a.hi < b.hi ? a.hi : b.hi);
}









nsb_iv iv_div(nsb_iv a, nsb_iv b)
{
    if (b.lo <= 0.0 && b.hi >= 0.0) {
        return iv_entire();
    }
    /* b has one sign: x / y is monotone in x (increasing for b > 0), so the extremes take
     * a's ends, and the divisor each needs follows from that end's sign (two divisions; in
     * round-to-nearest, which is monotone, the same as the extremes of all four) */
    double lo, hi;
    if (b.lo > 0.0) {
        lo = a.lo / (a.lo >= 0.0 ? b.hi : b.lo);
        hi = a.hi / (a.hi >= 0.0 ? b.lo : b.hi);
    } else {
        lo = a.hi / (a.hi >= 0.0 ? b.hi : b.lo);
        hi = a.lo / (a.lo >= 0.0 ? b.lo : b.hi);
    }
    if (isnan(lo) || isnan(hi)) {
        return iv_entire();
    }
    return iv(lo == 0.0 && (a.lo == 0.0 || a.hi == 0.0) ? 0.0 : ivr_dn(lo),
              hi == 0.0 && (a.lo == 0.0 || a.hi == 0.0) ? 0.0 : ivr_up(hi));
}

nsb_iv iv_sqr(nsb_iv a)
{
    double lo, hi, l2, h2;
    ivr_prod(a.lo, a.lo, &lo, &hi);
    ivr_prod(a.hi, a.hi, &l2, &h2);
    if (a.lo <= 0.0 && a.hi >= 0.0) {
        return iv(0.0, hi > h2 ? hi : h2);
    }
    return a.lo > 0.0 ? iv(lo < 0.0 ? 0.0 : lo, h2) : iv(l2 < 0.0 ? 0.0 : l2, hi);
}

nsb_iv iv_sqrt(nsb_iv a)
{
    const double lo = a.lo > 0.0 ? a.lo : 0.0;
    const double hi = a.hi > 0.0 ? a.hi : 0.0;
    const double sl = sqrt(lo), sh = sqrt(hi);
    return iv(sl == 0.0 ? 0.0 : ivr_dn(sl), sh == 0.0 ? 0.0 : ivr_up(sh));
}

/* Does [a, b] contain phase + 2 k pi for some integer k? Errs towards yes (sound). */
static int hits(double a, double b, double phase)
{
    const double two_pi = 2.0 * PI_LO;
    const double k = ceil((a - phase) / two_pi - 1e-9);
    return phase + k * two_pi <= b + 1e-9 * (1.0 + fabs(b));
}

nsb_iv iv_sin(nsb_iv a)
{
    if (!iv_is_finite(a) || a.hi - a.lo >= 2.0 * PI_LO) {
        return iv(-1.0, 1.0);
    }
    const double s1 = sin(a.lo), s2 = sin(a.hi);
    double lo = ivr_dn_lib(s1 < s2 ? s1 : s2), hi = ivr_up_lib(s1 > s2 ? s1 : s2);
    if (hits(a.lo, a.hi, 0.5 * PI_LO)) {
        hi = 1.0;
    }
    if (hits(a.lo, a.hi, -0.5 * PI_LO)) {
        lo = -1.0;
    }
    return iv(lo < -1.0 ? -1.0 : lo, hi > 1.0 ? 1.0 : hi);
}

nsb_iv iv_cos(nsb_iv a)
{
    if (!iv_is_finite(a) || a.hi - a.lo >= 2.0 * PI_LO) {
        return iv(-1.0, 1.0);
    }
    const double c1 = cos(a.lo), c2 = cos(a.hi);
    double lo = ivr_dn_lib(c1 < c2 ? c1 : c2), hi = ivr_up_lib(c1 > c2 ? c1 : c2);
    if (hits(a.lo, a.hi, 0.0)) {
        hi = 1.0;
    }
    if (hits(a.lo, a.hi, PI_LO)) {
        lo = -1.0;
    }
    return iv(lo < -1.0 ? -1.0 : lo, hi > 1.0 ? 1.0 : hi);
}

nsb_iv iv_tan(nsb_iv a)
{
    if (!iv_is_finite(a) || a.hi - a.lo >= PI_LO || hits(a.lo, a.hi, 0.5 * PI_LO) ||
        hits(a.lo, a.hi, -0.5 * PI_LO)) {
        return iv_entire();
    }
    const double t1 = tan(a.lo), t2 = tan(a.hi);
    if (!(t1 <= t2)) { /* a pole in between that the test missed */
        return iv_entire();
    }
    return iv(ivr_dn_lib(t1), ivr_up_lib(t2));
}

nsb_iv iv_atan(nsb_iv a)
{
    return iv(ivr_dn_lib(atan(a.lo)), ivr_up_lib(atan(a.hi)));
}

nsb_iv iv_atan2(nsb_iv y, nsb_iv x)
{
    if (iv_is_empty(x) || iv_is_empty(y)) {
        return iv_entire();
    }
    if (x.lo <= 0.0 && x.hi >= 0.0 && y.lo <= 0.0 && y.hi >= 0.0) {
        return iv(-PI_HI, PI_HI); /* contains the origin: every angle */
    }
    /* The box does not contain the origin, so the angle over it spans less than pi and
     * its extremes are at corners. Across the branch cut (x < 0, y straddling 0) the
     * angles are taken in (0, 2 pi). */
    y.lo += 0.0; /* -0.0 -> +0.0: atan2(-0.0, x < 0) is -pi, but the point is on the cut */
    y.hi += 0.0;
    const int cut = x.hi < 0.0 && y.lo < 0.0 && y.hi >= 0.0;
    const double cx[4] = {x.lo, x.lo, x.hi, x.hi}, cy[4] = {y.lo, y.hi, y.lo, y.hi};
    double lo = INFINITY, hi = -INFINITY;
    for (int k = 0; k < 4; k++) {
        double t = atan2(cy[k], cx[k]);
        if (cut && t < 0.0) {
            t += 2.0 * PI_LO;
            t = ivr_dn_lib(t); /* the shift itself was rounded */
            lo = t < lo ? t : lo;
            t = ivr_up_lib(atan2(cy[k], cx[k]) + 2.0 * PI_HI);
            hi = t > hi ? t : hi;
            continue;
        }
        lo = t < lo ? t : lo;
        hi = t > hi ? t : hi;
    }
    return iv(ivr_dn_lib(lo), ivr_up_lib(hi));
}

nsb_iv iv_wrap(nsb_iv a)
{
    if (!iv_is_finite(a)) {
        return a;
    }
    const double m = iv_mid(a);
    if (m > -PI_LO && m <= PI_LO) {
        return a;
    }
    const double k = floor((m + PI_LO) / (2.0 * PI_LO));
    /* subtract k * [2 pi] with [2 pi] = [2 PI_LO, 2 PI_HI] */
    return iv_sub(a, iv_scale(iv(2.0 * PI_LO, 2.0 * PI_HI), k));
}

nsb_iv iv_sinc(nsb_iv a)
{
    if (!(iv_mag(a) <= 1.0)) {
        return iv_entire();
    }
    /* alternating series with decreasing terms on |u| <= 1:
     * 1 - u^2/6 <= sinc(u) <= 1 - u^2/6 + u^4/120 */
    const nsb_iv u2 = iv_sqr(a);
    const nsb_iv base = iv_sub(iv_pt(1.0), iv_div(u2, iv_pt(6.0)));
    const nsb_iv u4 = iv_sqr(u2);
    const nsb_iv tail = iv_div(u4, iv_pt(120.0));
    return iv(base.lo, iv_add(base, tail).hi);
}

nsb_iv iv_dsinc(nsb_iv a)
{
    if (!(iv_mag(a) <= 1.0)) {
        return iv_entire();
    }
    /* sinc'(u) = -u/3 + u^3/30 - ..., alternating: between -u/3 and -u/3 + u^3/30 (u >= 0),
     * odd in u; enclose the tail by [-|u|^3/30, |u|^3/30]. */
    const nsb_iv lin = iv_div(iv_neg(a), iv_pt(3.0));
    const double m = iv_mag(a);
    const double t = ivr_up(ivr_up(ivr_up(m * m) * m) / 30.0);
    return iv_add(lin, iv(-t, t));
}

nsb_iv iv_clip(nsb_iv a, double lo, double hi)
{
    return iv(a.lo < lo ? lo : (a.lo > hi ? hi : a.lo), a.hi > hi ? hi : (a.hi < lo ? lo : a.hi));
}

nsb_iv iv_dclip(nsb_iv a, double lo, double hi)
{
    if (a.lo >= lo && a.hi <= hi) {
        return iv_pt(1.0);
    }
    if (a.hi < lo || a.lo > hi) {
        return iv_pt(0.0);
    }
    return iv(0.0, 1.0);
}

static double clip1(double a, double lo, double hi)
{
    return a < lo ? lo : (a > hi ? hi : a);
}

nsb_iv iv_clip2(nsb_iv a, nsb_iv L, nsb_iv H)
{
    return iv(clip1(a.lo, L.lo, H.lo), clip1(a.hi, L.hi, H.hi));
}

nsb_iv iv_dclip2(nsb_iv a, nsb_iv L, nsb_iv H)
{
    if (a.lo >= L.hi && a.hi <= H.lo) {
        return iv_pt(1.0);
    }
    if (a.hi < L.lo || a.lo > H.hi) {
        return iv_pt(0.0);
    }
    return iv(0.0, 1.0);
}


static nsb_iv reg_at(nsb_iv u, double e2)
{
    return iv_div(u, iv_add(iv_sqr(u), iv_pt(e2)));
}

nsb_iv iv_reg_inv(nsb_iv a, double e2)
{
    if (!iv_is_finite(a)) {
        return iv_entire();
    }
    const nsb_iv e = iv_sqrt(iv_pt(e2));
    nsb_iv r = iv_hull(reg_at(iv_pt(a.lo), e2), reg_at(iv_pt(a.hi), e2));
    if (a.lo <= e.hi && a.hi >= e.lo) { /* the maximum 1/(2 sqrt(e2)) at u = sqrt(e2) */
        r = iv_hull(r, reg_at(e, e2));
    }
    if (a.lo <= -e.lo && a.hi >= -e.hi) {
        r = iv_hull(r, reg_at(iv_neg(e), e2));
    }
    return r;
}

nsb_iv iv_dreg_inv(nsb_iv a, double e2)
{
    const nsb_iv u2 = iv_sqr(a);
    return iv_div(iv_sub(iv_pt(e2), u2), iv_sqr(iv_add(u2, iv_pt(e2))));
}

nsb_iv iv_reg_sg(nsb_iv a, double e2)
{
    const nsb_iv r = iv_sub(iv_pt(1.0), iv_div(iv_pt(e2), iv_add(iv_sqr(a), iv_pt(e2))));
    return iv(r.lo < 0.0 ? 0.0 : r.lo, r.hi > 1.0 ? 1.0 : r.hi);
}

nsb_iv iv_dreg_sg(nsb_iv a, double e2)
{
    const nsb_iv den = iv_add(iv_sqr(a), iv_pt(e2));
    return iv_div(iv_scale(iv_mul(a, iv_pt(e2)), 2.0), iv_sqr(den));
}
