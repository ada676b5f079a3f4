/* What the FMI 2.0 and the FMI 3.0 fuzzer share (fuzz_fmi.c, fuzz_fmi3.c): the random
 * source, the counters, the check that every error return came with a message, and the
 * values tried for a variable. Included once, by one fuzzer's translation unit. */
#ifndef NSB_FUZZ_COMMON_H
#define NSB_FUZZ_COMMON_H

#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "vars.h"

static uint64_t rng_state = 1;
static long errors_logged = 0, calls = 0, error_returns = 0, findings = 0, steps_ok = 0;

static uint64_t next(void)
{
    rng_state ^= rng_state << 13;
    rng_state ^= rng_state >> 7;
    rng_state ^= rng_state << 17;
    return rng_state;
}

static int pick(int n)
{
    return (int)(next() % (uint64_t)n);
}

static double unit(void)
{
    return (double)(next() >> 11) / 9007199254740992.0;
}

/* A logger message: an error must say something. */
static void count_message(int is_error, const char *msg)
{
    if (is_error) {
        errors_logged++;
        if (strlen(msg) < 10) {
            fprintf(stderr, "finding: an error message that says nothing: '%s'\n", msg);
            findings++;
        }
    }
}

/* A call's status: an error must have been logged during the call. */
static int seen(int st, long before, const char *what)
{
    calls++;
    if (st >= 3) { /* fmi2Error, fmi3Error */
        error_returns++;
        if (errors_logged == before) {
            fprintf(stderr, "finding: %s returned %d without a logger message\n", what, st);
            findings++;
        }
    }
    return st;
}

#define CALL(what, expr) seen((int)(expr), errors_logged, what)

static double value_for(const nsb_var_info *v)
{
    switch (pick(12)) {
    case 0: return NAN;
    case 1: return INFINITY;
    case 2: return -INFINITY;
    case 3: return 4.9e-324;
    case 4: return pick(2) ? 1e308 : -1e308;
    case 5: return 0.0;
    case 6: return v->lo - 1.0;
    case 7: return v->hi + 1.0;
    case 8: return -1.0 - 10.0 * unit();
    default: {
        const double lo = isfinite(v->lo) ? v->lo : -100.0, hi = isfinite(v->hi) ? v->hi : 100.0;
        return pick(3) ? v->start : lo + (hi - lo) * unit();
    }
    }
}

/* Flip 0-3 random bits of a serialized state. */
static void flip_bits(unsigned char *bytes, size_t size)
{
    const int flips = pick(4);
    for (int f = 0; f < flips; f++) {
        bytes[pick((int)size)] ^= (unsigned char)(1u << pick(8));
    }
}

/* Usage: NAME SEED CASES: run the cases, print the counts, exit 1 on a finding. */
static int fuzz_main(int argc, char **argv, const char *name, void (*one_case)(int))
{
    const unsigned long long seed = argc > 1 ? strtoull(argv[1], NULL, 10) : 1;
    const int cases = argc > 2 ? atoi(argv[2]) : 100;
    rng_state = seed * 2654435761ULL + 88172645463325252ULL;
    for (int k = 0; k < cases; k++) {
        one_case(k);
    }
    printf("%s(%s): %d cases, %ld FMI calls, %ld error returns, %ld steps done, %ld findings\n",
           name, MODEL_IDENTIFIER, cases, calls, error_returns, steps_ok, findings);
    return findings ? 1 : 0;
}

#endif
