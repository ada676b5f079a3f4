/* CHECK(): count and report a failed condition without stopping the self-test. */
#ifndef NSB_CHECK_H
#define NSB_CHECK_H

#include <stdio.h>

static int failures = 0;
#define CHECK(cond)                                                                    \
    do {                                                                               \
        if (!(cond)) {                                                                 \
            fprintf(stderr, "%s:%d: CHECK failed: %s\n", __FILE__, __LINE__, #cond);  \
            failures++;                                                                \
        }                                                                              \
    } while (0)

#endif
