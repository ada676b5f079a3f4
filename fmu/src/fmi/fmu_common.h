/* What the FMI 2.0 and the FMI 3.0 wrapper share, part 1: the call-sequence states, limits
 * and the serialized-state header. Part 2 (fmu_common.inc) holds the functions; it is
 * included by each wrapper after its struct Instance, which has at least these fields:
 *
 *     char *name;                      the instance name
 *     ModelScratch *scratch;           the model's scratch memory
 *     int logging_on, categories;      debug logging and the enabled categories (bits)
 *     ModelState *states[MAX_STATES];  the FMU states handed out and not freed yet
 *     ModelState s;                    the instance's whole state
 *
 * and with three functions of the wrapper's own:
 *
 *     static void inst_emit(Instance *, nsb_status, const char *category, const char *msg);
 *     static void *inst_alloc(Instance *, size_t bytes);   zeroed memory or NULL
 *     static void inst_free(Instance *, void *p);
 *
 * So the state machine, the range checks, the sample grid, the FMU-state copies and their
 * validation exist once; each wrapper maps its FMI version's calls onto them. */
#ifndef NSB_FMU_COMMON_H
#define NSB_FMU_COMMON_H

#include "fmu_model.h"

#define FMI_EXPORT __attribute__((visibility("default")))

enum {
    ST_INSTANTIATED = 1 << 0,
    ST_INIT = 1 << 1,
    ST_STEP = 1 << 2,
    ST_TERMINATED = 1 << 3,
    ST_ERROR = 1 << 4,
    ST_EVENT = 1 << 5, /* FMI 3.0 with eventModeUsed: no events ever happen, but the
                        * importer passes through event mode */
};
#define ST_ANY (ST_INSTANTIATED | ST_INIT | ST_STEP | ST_TERMINATED | ST_ERROR | ST_EVENT)
#define MASK_GET (ST_INIT | ST_STEP | ST_TERMINATED | ST_ERROR | ST_EVENT)
#define MASK_SET (ST_INSTANTIATED | ST_INIT | ST_STEP | ST_EVENT)

#define STATE_MAGIC 0x4e53425357520003ULL /* "NSBSWR" + layout version */
#define MAX_SAMPLES_PER_STEP 100000 /* internal samples one doStep may take */
#define MAX_STATES 64 /* FMU states alive at once per instance (freed with it) */

typedef struct {
    unsigned long long magic;
    unsigned long long size;
    char guid[48];
} StateHeader;

#define NSB_STATE_BYTES (sizeof(StateHeader) + sizeof(ModelState))

#endif
