/* Small inline helpers shared by the kernels (plain floating point, no rounding control). */
#ifndef NSB_MATH_H
#define NSB_MATH_H

#include <math.h>

#define NSB_PI 3.14159265358979323846

/* Wrap an angle to (-pi, pi]. */
static inline double nsb_wrap(double a)
{
    if (a > -NSB_PI && a <= NSB_PI) {
        return a;
    }
    a = fmod(a + NSB_PI, 2.0 * NSB_PI);
    if (a <= 0.0) {
        a += 2.0 * NSB_PI;
    }
    return a - NSB_PI;
}

static inline double nsb_clip(double v, double lo, double hi)
{
    return v < lo ? lo : (v > hi ? hi : v);
}

/* sin(u)/u, accurate near 0. */
static inline double nsb_sinc(double u)
{
    if (fabs(u) < 1e-4) {
        double u2 = u * u;
        return 1.0 - u2 / 6.0 + u2 * u2 / 120.0;
    }
    return sin(u) / u;
}

#endif
