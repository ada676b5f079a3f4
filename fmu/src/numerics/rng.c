#include "rng.h"

#include <math.h>

static uint64_t splitmix64(uint64_t *x)
{
    uint64_t z = (*x += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}

static uint64_t rotl(uint64_t x, int k)
{
    return (x << k) | (x >> (64 - k));
}

static uint64_t next(nsb_rng *r)
{
    uint64_t *s = r->s;
    const uint64_t result = rotl(s[1] * 5, 7) * 9;
    const uint64_t t = s[1] << 17;
    s[2] ^= s[0];
    s[3] ^= s[1];
    s[1] ^= s[2];
    s[0] ^= s[3];
    s[2] ^= t;
    s[3] = rotl(s[3], 45);
    return result;
}

void nsb_rng_seed(nsb_rng *r, uint64_t seed)
{
    uint64_t x = seed;
    for (int i = 0; i < 4; i++) {
        r->s[i] = splitmix64(&x);
    }
}

double nsb_rng_uniform(nsb_rng *r)
{
    return (double)(next(r) >> 11) * 0x1.0p-53;
}

double nsb_rng_truncnorm(nsb_rng *r, double bound)
{
    if (!(bound > 0.0)) {
        return 0.0;
    }
    const double sigma = 0.5 * bound;
    for (;;) {
        /* Marsaglia polar method; one of the pair is used, then truncation by rejection. */
        double u, v, q;
        do {
            u = 2.0 * nsb_rng_uniform(r) - 1.0;
            v = 2.0 * nsb_rng_uniform(r) - 1.0;
            q = u * u + v * v;
        } while (q >= 1.0 || q == 0.0);
        const double z = u * sqrt(-2.0 * log(q) / q) * sigma;
        if (fabs(z) <= bound) {
            return z;
        }
    }
}
