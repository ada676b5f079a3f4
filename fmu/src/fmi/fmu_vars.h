/* The run-time description of one FMI variable, as generated into vars.h. */
#ifndef NSB_FMU_VARS_H
#define NSB_FMU_VARS_H

#include <math.h>

enum { NSB_REAL, NSB_INTEGER, NSB_BOOLEAN };
enum { NSB_CAUS_PARAMETER, NSB_CAUS_INPUT, NSB_CAUS_OUTPUT };

typedef struct {
    const char *name;
    int type;      /* NSB_REAL ... */
    int causality; /* NSB_CAUS_... */
    int index;     /* index into the typed storage array */
    double lo, hi; /* allowed range (inclusive unless lo_open) */
    int lo_open;   /* value must be strictly above lo */
    double start;
} nsb_var_info;

#endif
