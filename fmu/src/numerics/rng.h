/* Seeded random numbers for reproducible disturbances (SPEC section 5):
 * xoshiro256** seeded through splitmix64, truncated Gaussian sigma = bound/2 on +-bound. */
#ifndef NSB_RNG_H
#define NSB_RNG_H

#include <stdint.h>

typedef struct {
    uint64_t s[4];
} nsb_rng;

void nsb_rng_seed(nsb_rng *r, uint64_t seed);
/* Uniform in [0, 1). */
double nsb_rng_uniform(nsb_rng *r);
/* Gaussian with sigma = bound/2 truncated to [-bound, bound]; 0 when bound <= 0. */
double nsb_rng_truncnorm(nsb_rng *r, double bound);

#endif
