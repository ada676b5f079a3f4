/* Generic FMI 2.0 Co-Simulation wrapper shared by both FMUs.
 *
 * It owns everything FMI: the call-sequence state machine, argument checks against the
 * generated variable table (type, causality, range, finiteness), the internal sample
 * grid, FMU state copies, and logging through the importer's callback. The model sees
 * only ModelState and two functions (fmu_model.h). There is no global mutable state:
 * every instance is independent.
 *
 * Error policy: a rejected call (wrong state, bad argument, out-of-range value) returns
 * fmi2Error after logging what was expected and what came, and changes nothing, so the
 * importer loses nothing and may correct the call. A failure inside the model during a
 * step moves the instance to the error state, from which only getters, fmi2Reset,
 * fmi2SetFMUstate, fmi2Terminate and fmi2FreeInstance are accepted. */

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fmu_model.h"

#define FMI_EXPORT __attribute__((visibility("default")))

enum {
    ST_INSTANTIATED = 1 << 0,
    ST_INIT = 1 << 1,
    ST_STEP = 1 << 2,
    ST_TERMINATED = 1 << 3,
    ST_ERROR = 1 << 4,
};
#define ST_ANY (ST_INSTANTIATED | ST_INIT | ST_STEP | ST_TERMINATED | ST_ERROR)
#define MASK_GET (ST_INIT | ST_STEP | ST_TERMINATED | ST_ERROR)
#define MASK_SET (ST_INSTANTIATED | ST_INIT | ST_STEP)

static const char *const CATEGORIES[] = {"logStatusError", "logStatusWarning", "logEvents",
                                          "logRisk"};
#define N_CATEGORIES ((int)(sizeof CATEGORIES / sizeof CATEGORIES[0]))

#define STATE_MAGIC 0x4e53425357520003ULL /* "NSBSWR" + layout version */
#define MAX_SAMPLES_PER_STEP 100000 /* internal samples one fmi2DoStep may take */
#define MAX_STATES 64 /* FMU states alive at once per instance (freed with it) */

struct Instance {
    fmi2CallbackFunctions cb;
    char *name;
    ModelScratch *scratch;
    int logging_on;
    int categories; /* bit i: CATEGORIES[i] enabled */
    ModelState *states[MAX_STATES]; /* the FMU states handed out and not freed yet */
    ModelState s;
};

typedef struct {
    unsigned long long magic;
    unsigned long long size;
    char guid[48];
} StateHeader;

static const char *state_name(int st)
{
    switch (st) {
    case ST_INSTANTIATED: return "instantiated";
    case ST_INIT: return "initialization mode";
    case ST_STEP: return "step mode";
    case ST_TERMINATED: return "terminated";
    case ST_ERROR: return "error";
    default: return "unknown";
    }
}

ModelScratch *nsb_scratch(Instance *inst)
{
    return inst->scratch;
}

void nsb_log(Instance *inst, fmi2Status status, const char *category, const char *fmt, ...)
{
    int idx = -1;
    for (int i = 0; i < N_CATEGORIES; i++) {
        if (strcmp(category, CATEGORIES[i]) == 0) {
            idx = i;
        }
    }
    /* Errors and warnings are always reported; events only with debug logging on. */
    const int always = status >= fmi2Warning;
    if (!always && !(inst->logging_on && idx >= 0 && (inst->categories >> idx & 1))) {
        return;
    }
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    inst->cb.logger(inst->cb.componentEnvironment, inst->name, status, category, "%s", buf);
}

#define ERR(inst, ...) nsb_log((inst), fmi2Error, "logStatusError", __VA_ARGS__)

/* Common entry check: a valid instance in one of the allowed states. */
static int allowed(Instance *inst, const char *fn, int mask)
{
    if (!inst) {
        return 0;
    }
    if (!(inst->s.state & mask)) {
        ERR(inst, "%s: not allowed in state '%s'", fn, state_name(inst->s.state));
        return 0;
    }
    return 1;
}

static double sample_dt(const ModelState *s)
{
    return s->r[R_dt];
}

static double current_time(const ModelState *s)
{
    return s->t_comm;
}

/* The first real output that is not finite (its index into NSB_VARS), or -1. */
static int nonfinite_output(const ModelState *s)
{
    for (int vr = 0; vr < NSB_NVARS; vr++) {
        const nsb_var_info *v = &NSB_VARS[vr];
        if (v->type == NSB_REAL && v->causality == NSB_CAUS_OUTPUT && !isfinite(s->r[v->index])) {
            return vr;
        }
    }
    return -1;
}

/* Refuse to hand out a non-finite output: fmi2Error naming it and the extreme parameter or
 * input values that are the likely cause. */
static fmi2Status outputs_finite(Instance *inst, const char *fn)
{
    const int bad = nonfinite_output(&inst->s);
    if (bad < 0) {
        return fmi2OK;
    }
    char suspects[256] = "";
    size_t used = 0;
    for (int vr = 0; vr < NSB_NVARS && used + 48 < sizeof suspects; vr++) {
        const nsb_var_info *v = &NSB_VARS[vr];
        const double x = v->type == NSB_REAL ? inst->s.r[v->index] : 0.0;
        if (v->type == NSB_REAL && v->causality != NSB_CAUS_OUTPUT &&
            (fabs(x) >= 1e150 || (x != 0.0 && fabs(x) <= 1e-150))) {
            const int w = snprintf(suspects + used, sizeof suspects - used, "%s%s = %g",
                                   used ? ", " : "", v->name, x);
            used += w > 0 ? (size_t)w : 0;
        }
    }
    ERR(inst, "%s: the output '%s' would be %g at t = %.16g (extreme values: %s); refused", fn,
        NSB_VARS[bad].name, inst->s.r[NSB_VARS[bad].index], current_time(&inst->s),
        used ? suspects : "none: check the inputs");
    return fmi2Error;
}

static void set_defaults(ModelState *s)
{
    memset(s, 0, sizeof *s);
    for (int vr = 0; vr < NSB_NVARS; vr++) {
        const nsb_var_info *v = &NSB_VARS[vr];
        switch (v->type) {
        case NSB_REAL: s->r[v->index] = v->start; break;
        case NSB_INTEGER: s->i[v->index] = (fmi2Integer)v->start; break;
        default: s->b[v->index] = v->start != 0.0; break;
        }
    }
    s->state = ST_INSTANTIATED;
}

/* Check that vr may be set with a value of the given type now. */
static int settable(Instance *inst, const char *fn, fmi2ValueReference vr, int type)
{
    static const char *const TYPES[] = {"Real", "Integer", "Boolean"};
    if (vr >= NSB_NVARS) {
        ERR(inst, "%s: expected a value reference < %d but was %u", fn, NSB_NVARS, vr);
        return 0;
    }
    const nsb_var_info *v = &NSB_VARS[vr];
    if (v->type != type) {
        ERR(inst, "%s: value reference %u ('%s') is a %s, not a %s", fn, vr, v->name,
            TYPES[v->type], TYPES[type]);
        return 0;
    }
    if (v->causality == NSB_CAUS_OUTPUT) {
        ERR(inst, "%s: '%s' is an output and cannot be set", fn, v->name);
        return 0;
    }
    if (v->causality == NSB_CAUS_PARAMETER && !(inst->s.state & (ST_INSTANTIATED | ST_INIT))) {
        ERR(inst, "%s: '%s' is a fixed parameter; set it before fmi2ExitInitializationMode",
            fn, v->name);
        return 0;
    }
    return 1;
}

static int in_range(Instance *inst, const char *fn, const nsb_var_info *v, double x)
{
    if (!isfinite(x)) {
        ERR(inst, "%s: expected a finite value for '%s' but was %g", fn, v->name, x);
        return 0;
    }
    if (x < v->lo || x > v->hi || (v->lo_open && x <= v->lo)) {
        ERR(inst, "%s: expected '%s' in %s%.17g, %.17g] but was %.17g", fn, v->name,
            v->lo_open ? "(" : "[", v->lo, v->hi, x);
        return 0;
    }
    return 1;
}

static int check_get(Instance *inst, const char *fn, const fmi2ValueReference vr[], size_t nvr,
                     const void *value, int type)
{
    static const char *const TYPES[] = {"Real", "Integer", "Boolean"};
    if (nvr > 0 && (!vr || !value)) {
        ERR(inst, "%s: expected non-NULL vr and value arrays for nvr = %zu", fn, nvr);
        return 0;
    }
    for (size_t k = 0; k < nvr; k++) {
        if (vr[k] >= NSB_NVARS) {
            ERR(inst, "%s: expected a value reference < %d but was %u", fn, NSB_NVARS, vr[k]);
            return 0;
        }
        if (NSB_VARS[vr[k]].type != type) {
            ERR(inst, "%s: value reference %u ('%s') is not a %s", fn, vr[k],
                NSB_VARS[vr[k]].name, TYPES[type]);
            return 0;
        }
    }
    return 1;
}

/* ---------------------------------------------------------------- common functions */

FMI_EXPORT const char *fmi2GetTypesPlatform(void)
{
    return fmi2TypesPlatform;
}

FMI_EXPORT const char *fmi2GetVersion(void)
{
    return fmi2Version;
}

FMI_EXPORT fmi2Status fmi2SetDebugLogging(fmi2Component c, fmi2Boolean loggingOn,
                                          size_t nCategories, const fmi2String categories[])
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2SetDebugLogging", ST_ANY)) {
        return fmi2Error;
    }
    if (nCategories > 0 && !categories) {
        ERR(inst, "fmi2SetDebugLogging: expected %zu category names but got NULL", nCategories);
        return fmi2Error;
    }
    int mask = 0;
    for (size_t k = 0; k < nCategories; k++) {
        int found = -1;
        for (int i = 0; i < N_CATEGORIES && categories[k]; i++) {
            if (strcmp(categories[k], CATEGORIES[i]) == 0) {
                found = i;
            }
        }
        if (found < 0) {
            ERR(inst, "fmi2SetDebugLogging: unknown log category '%s' (expected logStatusError, "
                "logStatusWarning, logEvents or logRisk)", categories[k] ? categories[k] : "(null)");
            return fmi2Error;
        }
        mask |= 1 << found;
    }
    inst->logging_on = loggingOn != fmi2False;
    inst->categories = nCategories == 0 ? (1 << N_CATEGORIES) - 1 : mask;
    return fmi2OK;
}

FMI_EXPORT fmi2Component fmi2Instantiate(fmi2String instanceName, fmi2Type fmuType,
                                         fmi2String fmuGUID, fmi2String fmuResourceLocation,
                                         const fmi2CallbackFunctions *functions,
                                         fmi2Boolean visible, fmi2Boolean loggingOn)
{
    (void)fmuResourceLocation;
    (void)visible;
    if (!functions || !functions->logger) {
        return NULL; /* nobody to tell */
    }
    const char *name = instanceName ? instanceName : "";
    if (!functions->allocateMemory || !functions->freeMemory) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: expected allocateMemory and freeMemory callbacks");
        return NULL;
    }
    if (!instanceName || !*instanceName) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: expected a non-empty instanceName");
        return NULL;
    }
    if (fmuType != fmi2CoSimulation) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: " MODEL_IDENTIFIER
                          " supports only fmi2CoSimulation (%d) but fmuType was %d",
                          (int)fmi2CoSimulation, (int)fmuType);
        return NULL;
    }
    if (!fmuGUID || strcmp(fmuGUID, MODEL_GUID) != 0) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: expected GUID %s but was %s", MODEL_GUID,
                          fmuGUID ? fmuGUID : "(null)");
        return NULL;
    }
    Instance *inst = functions->allocateMemory(1, sizeof *inst);
    if (!inst) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: allocateMemory failed for the instance (%zu bytes)",
                          sizeof *inst);
        return NULL;
    }
    memset(inst, 0, sizeof *inst);
    inst->cb = *functions;
    const size_t len = strlen(instanceName) + 1;
    inst->name = functions->allocateMemory(len, 1);
    if (!inst->name) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: allocateMemory failed for the instance name");
        functions->freeMemory(inst);
        return NULL;
    }
    memcpy(inst->name, instanceName, len);
    inst->scratch = functions->allocateMemory(1, sizeof(ModelScratch));
    if (!inst->scratch) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: allocateMemory failed for the model's scratch "
                          "memory (%zu bytes)", sizeof(ModelScratch));
        functions->freeMemory(inst->name);
        functions->freeMemory(inst);
        return NULL;
    }
    inst->logging_on = loggingOn != fmi2False;
    inst->categories = (1 << N_CATEGORIES) - 1;
    set_defaults(&inst->s);
    return inst;
}

FMI_EXPORT void fmi2FreeInstance(fmi2Component c)
{
    Instance *inst = c;
    if (!inst) {
        return;
    }
    fmi2CallbackFreeMemory free_fn = inst->cb.freeMemory;
    for (int k = 0; k < MAX_STATES; k++) { /* states the importer did not free */
        if (inst->states[k]) {
            free_fn(inst->states[k]);
        }
    }
    free_fn(inst->scratch);
    free_fn(inst->name);
    free_fn(inst);
}

FMI_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                          fmi2Real tolerance, fmi2Real startTime,
                                          fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    Instance *inst = c;
    (void)toleranceDefined;
    (void)tolerance;
    if (!allowed(inst, "fmi2SetupExperiment", ST_INSTANTIATED)) {
        return fmi2Error;
    }
    if (!isfinite(startTime)) {
        ERR(inst, "fmi2SetupExperiment: expected a finite startTime but was %g", startTime);
        return fmi2Error;
    }
    if (stopTimeDefined && !(stopTime >= startTime)) {
        ERR(inst, "fmi2SetupExperiment: expected stopTime >= startTime = %.16g but was %.16g",
            startTime, stopTime);
        return fmi2Error;
    }
    inst->s.t_start = startTime;
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2EnterInitializationMode(fmi2Component c)
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2EnterInitializationMode", ST_INSTANTIATED)) {
        return fmi2Error;
    }
    inst->s.state = ST_INIT;
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2ExitInitializationMode(fmi2Component c)
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2ExitInitializationMode", ST_INIT)) {
        return fmi2Error;
    }
    inst->s.steps = 0;
    inst->s.t_comm = inst->s.t_start;
    fmi2Status st = model_start(inst, &inst->s);
    if (st < fmi2Error) {
        const fmi2Status fin = outputs_finite(inst, "fmi2ExitInitializationMode");
        st = fin > st ? fin : st;
    }
    if (st >= fmi2Error) {
        return st; /* stays in initialization mode: parameters can be corrected */
    }
    inst->s.state = ST_STEP;
    return st;
}

FMI_EXPORT fmi2Status fmi2Terminate(fmi2Component c)
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2Terminate", ST_STEP | ST_ERROR)) {
        return fmi2Error;
    }
    inst->s.state = ST_TERMINATED;
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2Reset(fmi2Component c)
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2Reset", ST_ANY)) {
        return fmi2Error;
    }
    set_defaults(&inst->s);
    return fmi2OK;
}

/* ---------------------------------------------------------------- getters and setters */

FMI_EXPORT fmi2Status fmi2GetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                  fmi2Real value[])
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2GetReal", MASK_GET) ||
        !check_get(inst, "fmi2GetReal", vr, nvr, value, NSB_REAL)) {
        return fmi2Error;
    }
    for (size_t k = 0; k < nvr; k++) {
        value[k] = inst->s.r[NSB_VARS[vr[k]].index];
    }
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2GetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     fmi2Integer value[])
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2GetInteger", MASK_GET) ||
        !check_get(inst, "fmi2GetInteger", vr, nvr, value, NSB_INTEGER)) {
        return fmi2Error;
    }
    for (size_t k = 0; k < nvr; k++) {
        value[k] = inst->s.i[NSB_VARS[vr[k]].index];
    }
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2GetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     fmi2Boolean value[])
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2GetBoolean", MASK_GET) ||
        !check_get(inst, "fmi2GetBoolean", vr, nvr, value, NSB_BOOLEAN)) {
        return fmi2Error;
    }
    for (size_t k = 0; k < nvr; k++) {
        value[k] = inst->s.b[NSB_VARS[vr[k]].index];
    }
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2GetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                    fmi2String value[])
{
    Instance *inst = c;
    (void)vr;
    (void)value;
    if (!allowed(inst, "fmi2GetString", MASK_GET)) {
        return fmi2Error;
    }
    if (nvr > 0) {
        ERR(inst, "fmi2GetString: " MODEL_IDENTIFIER " has no String variables (nvr = %zu)", nvr);
        return fmi2Error;
    }
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2SetReal(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                  const fmi2Real value[])
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2SetReal", MASK_SET)) {
        return fmi2Error;
    }
    if (nvr > 0 && (!vr || !value)) {
        ERR(inst, "fmi2SetReal: expected non-NULL vr and value arrays for nvr = %zu", nvr);
        return fmi2Error;
    }
    for (size_t k = 0; k < nvr; k++) { /* validate all, then commit: all or nothing */
        if (!settable(inst, "fmi2SetReal", vr[k], NSB_REAL) ||
            !in_range(inst, "fmi2SetReal", &NSB_VARS[vr[k]], value[k])) {
            return fmi2Error;
        }
    }
    for (size_t k = 0; k < nvr; k++) {
        inst->s.r[NSB_VARS[vr[k]].index] = value[k];
    }
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2SetInteger(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     const fmi2Integer value[])
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2SetInteger", MASK_SET)) {
        return fmi2Error;
    }
    if (nvr > 0 && (!vr || !value)) {
        ERR(inst, "fmi2SetInteger: expected non-NULL vr and value arrays for nvr = %zu", nvr);
        return fmi2Error;
    }
    for (size_t k = 0; k < nvr; k++) {
        if (!settable(inst, "fmi2SetInteger", vr[k], NSB_INTEGER) ||
            !in_range(inst, "fmi2SetInteger", &NSB_VARS[vr[k]], (double)value[k])) {
            return fmi2Error;
        }
    }
    for (size_t k = 0; k < nvr; k++) {
        inst->s.i[NSB_VARS[vr[k]].index] = value[k];
    }
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2SetBoolean(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                     const fmi2Boolean value[])
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2SetBoolean", MASK_SET)) {
        return fmi2Error;
    }
    if (nvr > 0 && (!vr || !value)) {
        ERR(inst, "fmi2SetBoolean: expected non-NULL vr and value arrays for nvr = %zu", nvr);
        return fmi2Error;
    }
    for (size_t k = 0; k < nvr; k++) {
        if (!settable(inst, "fmi2SetBoolean", vr[k], NSB_BOOLEAN)) {
            return fmi2Error;
        }
    }
    for (size_t k = 0; k < nvr; k++) {
        inst->s.b[NSB_VARS[vr[k]].index] = value[k] != fmi2False;
    }
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2SetString(fmi2Component c, const fmi2ValueReference vr[], size_t nvr,
                                    const fmi2String value[])
{
    Instance *inst = c;
    (void)vr;
    (void)value;
    if (!allowed(inst, "fmi2SetString", MASK_SET)) {
        return fmi2Error;
    }
    if (nvr > 0) {
        ERR(inst, "fmi2SetString: " MODEL_IDENTIFIER " has no String variables (nvr = %zu)", nvr);
        return fmi2Error;
    }
    return fmi2OK;
}

/* ---------------------------------------------------------------- FMU state */

/* The slot of a state this instance handed out (-1: not one of its states). */
static int state_slot(const Instance *inst, const void *st)
{
    for (int k = 0; k < MAX_STATES; k++) {
        if (st && inst->states[k] == st) {
            return k;
        }
    }
    return -1;
}

/* A new FMU state, registered so that fmi2FreeInstance frees what the importer does not. */
static ModelState *new_state(Instance *inst, const char *fn)
{
    for (int j = 0; j < MAX_STATES; j++) {
        if (!inst->states[j]) {
            ModelState *st = inst->cb.allocateMemory(1, sizeof(ModelState));
            if (!st) {
                ERR(inst, "%s: out of memory (allocateMemory failed for %zu bytes)", fn,
                    sizeof(ModelState));
                return NULL;
            }
            inst->states[j] = st;
            return st;
        }
    }
    ERR(inst, "%s: %d FMU states are alive already; free some with fmi2FreeFMUstate", fn,
        MAX_STATES);
    return NULL;
}

/* Whether a state's bytes are a state this model can run from: every parameter and input
 * as fmi2Set* would accept it, Booleans 0 or 1, a call-sequence state, finite times, and
 * the model's own data consistent (model_state_check). Logs why not. */
static int state_valid(Instance *inst, const ModelState *st)
{
    static const char FN[] = "fmi2DeSerializeFMUstate";
    for (int vr = 0; vr < NSB_NVARS; vr++) {
        const nsb_var_info *v = &NSB_VARS[vr];
        if (v->type == NSB_BOOLEAN) {
            if (st->b[v->index] != fmi2True && st->b[v->index] != fmi2False) {
                ERR(inst, "%s: the stored '%s' is %d, not a Boolean", FN, v->name,
                    (int)st->b[v->index]);
                return 0;
            }
        } else if (v->causality != NSB_CAUS_OUTPUT &&
                   !in_range(inst, FN, v, v->type == NSB_REAL ? st->r[v->index]
                                                                : (double)st->i[v->index])) {
            return 0;
        }
    }
    const int known = ST_INSTANTIATED | ST_INIT | ST_STEP | ST_TERMINATED | ST_ERROR;
    if (!(st->state & known) || (st->state & (st->state - 1)) != 0) {
        ERR(inst, "%s: the stored call-sequence state %d is not one of the model's", FN,
            st->state);
        return 0;
    }
    if (!isfinite(st->t_start) || !isfinite(st->t_comm) || st->steps < 0 ||
        st->t_comm < st->t_start) {
        ERR(inst, "%s: the stored times are not consistent (start %g, now %g, %lld samples)",
            FN, st->t_start, st->t_comm, st->steps);
        return 0;
    }
    const char *why = model_state_check(st);
    if (why) {
        ERR(inst, "%s: the stored model data are not consistent: %s", FN, why);
        return 0;
    }
    return 1;
}

FMI_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2GetFMUstate", ST_ANY)) {
        return fmi2Error;
    }
    if (!FMUstate) {
        ERR(inst, "fmi2GetFMUstate: expected a non-NULL FMUstate pointer");
        return fmi2Error;
    }
    if (*FMUstate && state_slot(inst, *FMUstate) < 0) {
        ERR(inst, "fmi2GetFMUstate: *FMUstate is not NULL and not a state of this instance");
        return fmi2Error;
    }
    if (!*FMUstate) {
        *FMUstate = new_state(inst, "fmi2GetFMUstate");
        if (!*FMUstate) {
            return fmi2Error;
        }
    }
    memcpy(*FMUstate, &inst->s, sizeof(ModelState));
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2SetFMUstate", ST_ANY)) {
        return fmi2Error;
    }
    if (!FMUstate || state_slot(inst, FMUstate) < 0) {
        ERR(inst, "fmi2SetFMUstate: expected a state of this instance (from fmi2GetFMUstate or "
            "fmi2DeSerializeFMUstate) but got %p", FMUstate);
        return fmi2Error;
    }
    memcpy(&inst->s, FMUstate, sizeof(ModelState));
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2FreeFMUstate", ST_ANY)) {
        return fmi2Error;
    }
    if (FMUstate && *FMUstate) {
        const int k = state_slot(inst, *FMUstate);
        if (k < 0) {
            ERR(inst, "fmi2FreeFMUstate: %p is not a state of this instance", *FMUstate);
            return fmi2Error;
        }
        inst->cb.freeMemory(*FMUstate);
        inst->states[k] = NULL;
        *FMUstate = NULL;
    }
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate,
                                                 size_t *size)
{
    Instance *inst = c;
    (void)FMUstate;
    if (!allowed(inst, "fmi2SerializedFMUstateSize", ST_ANY)) {
        return fmi2Error;
    }
    if (!size) {
        ERR(inst, "fmi2SerializedFMUstateSize: expected a non-NULL size pointer");
        return fmi2Error;
    }
    *size = sizeof(StateHeader) + sizeof(ModelState);
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                            fmi2Byte serializedState[], size_t size)
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2SerializeFMUstate", ST_ANY)) {
        return fmi2Error;
    }
    const size_t need = sizeof(StateHeader) + sizeof(ModelState);
    if (!FMUstate || !serializedState || size < need || state_slot(inst, FMUstate) < 0) {
        ERR(inst, "fmi2SerializeFMUstate: expected a state of this instance and a buffer of %zu "
            "bytes (got %zu)",
            need, size);
        return fmi2Error;
    }
    StateHeader h;
    memset(&h, 0, sizeof h);
    h.magic = STATE_MAGIC;
    h.size = need;
    strncpy(h.guid, MODEL_GUID, sizeof h.guid - 1);
    memcpy(serializedState, &h, sizeof h);
    memcpy(serializedState + sizeof h, FMUstate, sizeof(ModelState));
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                              size_t size, fmi2FMUstate *FMUstate)
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2DeSerializeFMUstate", ST_ANY)) {
        return fmi2Error;
    }
    const size_t need = sizeof(StateHeader) + sizeof(ModelState);
    StateHeader h;
    if (!serializedState || !FMUstate || size != need) {
        ERR(inst, "fmi2DeSerializeFMUstate: expected %zu bytes but got %zu", need, size);
        return fmi2Error;
    }
    memcpy(&h, serializedState, sizeof h);
    if (h.magic != STATE_MAGIC || strncmp(h.guid, MODEL_GUID, sizeof h.guid - 1) != 0) {
        ERR(inst, "fmi2DeSerializeFMUstate: the bytes are not a state of this " MODEL_IDENTIFIER
            " version");
        return fmi2Error;
    }
    if (*FMUstate && state_slot(inst, *FMUstate) < 0) {
        ERR(inst, "fmi2DeSerializeFMUstate: *FMUstate is not NULL and not a state of this "
            "instance");
        return fmi2Error;
    }
    ModelState *tmp = inst->cb.allocateMemory(1, sizeof(ModelState));
    if (!tmp) {
        ERR(inst, "fmi2DeSerializeFMUstate: out of memory");
        return fmi2Error;
    }
    memcpy(tmp, serializedState + sizeof h, sizeof(ModelState));
    if (!state_valid(inst, tmp)) { /* field by field, as fmi2Set* would check them */
        inst->cb.freeMemory(tmp);
        return fmi2Error;
    }
    if (!*FMUstate) {
        *FMUstate = new_state(inst, "fmi2DeSerializeFMUstate");
        if (!*FMUstate) {
            inst->cb.freeMemory(tmp);
            return fmi2Error;
        }
    }
    memcpy(*FMUstate, tmp, sizeof(ModelState));
    inst->cb.freeMemory(tmp);
    return fmi2OK;
}

FMI_EXPORT fmi2Status fmi2GetDirectionalDerivative(fmi2Component c,
                                                   const fmi2ValueReference vUnknown_ref[],
                                                   size_t nUnknown,
                                                   const fmi2ValueReference vKnown_ref[],
                                                   size_t nKnown, const fmi2Real dvKnown[],
                                                   fmi2Real dvUnknown[])
{
    Instance *inst = c;
    (void)vUnknown_ref, (void)nUnknown, (void)vKnown_ref, (void)nKnown, (void)dvKnown;
    (void)dvUnknown;
    if (!allowed(inst, "fmi2GetDirectionalDerivative", ST_ANY)) {
        return fmi2Error;
    }
    ERR(inst, "fmi2GetDirectionalDerivative: not provided (providesDirectionalDerivative=false)");
    return fmi2Error;
}

/* ---------------------------------------------------------------- co-simulation */

FMI_EXPORT fmi2Status fmi2SetRealInputDerivatives(fmi2Component c, const fmi2ValueReference vr[],
                                                  size_t nvr, const fmi2Integer order[],
                                                  const fmi2Real value[])
{
    Instance *inst = c;
    (void)vr, (void)order, (void)value;
    if (!allowed(inst, "fmi2SetRealInputDerivatives", ST_ANY)) {
        return fmi2Error;
    }
    if (nvr == 0) {
        return fmi2OK;
    }
    ERR(inst, "fmi2SetRealInputDerivatives: not supported (canInterpolateInputs=false)");
    return fmi2Error;
}

FMI_EXPORT fmi2Status fmi2GetRealOutputDerivatives(fmi2Component c,
                                                   const fmi2ValueReference vr[], size_t nvr,
                                                   const fmi2Integer order[], fmi2Real value[])
{
    Instance *inst = c;
    (void)vr, (void)order, (void)value;
    if (!allowed(inst, "fmi2GetRealOutputDerivatives", ST_ANY)) {
        return fmi2Error;
    }
    if (nvr == 0) {
        return fmi2OK;
    }
    ERR(inst, "fmi2GetRealOutputDerivatives: not supported (maxOutputDerivativeOrder=0)");
    return fmi2Error;
}

FMI_EXPORT fmi2Status fmi2DoStep(fmi2Component c, fmi2Real currentCommunicationPoint,
                                 fmi2Real communicationStepSize,
                                 fmi2Boolean noSetFMUStatePriorToCurrentPoint)
{
    Instance *inst = c;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!allowed(inst, "fmi2DoStep", ST_STEP)) {
        return fmi2Error;
    }
    const double dt = sample_dt(&inst->s);
    const double now = current_time(&inst->s);
    if (!isfinite(currentCommunicationPoint) ||
        fabs(currentCommunicationPoint - now) > 1e-9 * (1.0 + fabs(now))) {
        ERR(inst, "fmi2DoStep: expected currentCommunicationPoint = %.16g but was %.16g", now,
            currentCommunicationPoint);
        return fmi2Error;
    }
    if (!isfinite(communicationStepSize) || !(communicationStepSize > 0.0)) {
        ERR(inst, "fmi2DoStep: expected communicationStepSize > 0 but was %.16g",
            communicationStepSize);
        return fmi2Error;
    }
    /* the samples whose instants t_start + k dt fall in [now, now + H) (a step that is not
     * a multiple of dt, or is shorter: the last sample's outputs are held until the next
     * instant) */
    const double t_end = currentCommunicationPoint + communicationStepSize; /* the importer's */
    const double due = ceil((t_end - inst->s.t_start) / dt - 1e-6);
    const double n = due - (double)inst->s.steps;
    if (n > MAX_SAMPLES_PER_STEP) {
        ERR(inst, "fmi2DoStep: a communication step of %.16g s is %.6g samples of dt = %.16g s; "
            "at most %d per call", communicationStepSize, n, dt, MAX_SAMPLES_PER_STEP);
        return fmi2Error;
    }
    fmi2Status st = fmi2OK;
    if (n >= 1.0) {
        st = model_step(inst, &inst->s, (int)n);
        if (st < fmi2Error) {
            const fmi2Status fin = outputs_finite(inst, "fmi2DoStep");
            st = fin > st ? fin : st;
        }
        if (st >= fmi2Error) {
            inst->s.state = ST_ERROR;
            return st;
        }
        inst->s.steps += (long long)n;
    }
    inst->s.t_comm = t_end;
    return st;
}

FMI_EXPORT fmi2Status fmi2CancelStep(fmi2Component c)
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2CancelStep", ST_ANY)) {
        return fmi2Error;
    }
    ERR(inst, "fmi2CancelStep: not supported (canRunAsynchronuously=false)");
    return fmi2Error;
}

FMI_EXPORT fmi2Status fmi2GetStatus(fmi2Component c, const fmi2StatusKind s, fmi2Status *value)
{
    Instance *inst = c;
    (void)s;
    if (!allowed(inst, "fmi2GetStatus", ST_ANY)) {
        return fmi2Error;
    }
    if (value) {
        *value = fmi2OK;
    }
    return fmi2Discard; /* nothing asynchronous to report */
}

FMI_EXPORT fmi2Status fmi2GetRealStatus(fmi2Component c, const fmi2StatusKind s, fmi2Real *value)
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2GetRealStatus", ST_ANY)) {
        return fmi2Error;
    }
    if (s == fmi2LastSuccessfulTime && value) {
        *value = current_time(&inst->s);
        return fmi2OK;
    }
    return fmi2Discard;
}

FMI_EXPORT fmi2Status fmi2GetIntegerStatus(fmi2Component c, const fmi2StatusKind s,
                                           fmi2Integer *value)
{
    Instance *inst = c;
    (void)s, (void)value;
    if (!allowed(inst, "fmi2GetIntegerStatus", ST_ANY)) {
        return fmi2Error;
    }
    return fmi2Discard;
}

FMI_EXPORT fmi2Status fmi2GetBooleanStatus(fmi2Component c, const fmi2StatusKind s,
                                           fmi2Boolean *value)
{
    Instance *inst = c;
    if (!allowed(inst, "fmi2GetBooleanStatus", ST_ANY)) {
        return fmi2Error;
    }
    if (s == fmi2Terminated && value) {
        *value = fmi2False; /* the FMU never asks to terminate */
        return fmi2OK;
    }
    return fmi2Discard;
}

FMI_EXPORT fmi2Status fmi2GetStringStatus(fmi2Component c, const fmi2StatusKind s,
                                          fmi2String *value)
{
    Instance *inst = c;
    (void)s, (void)value;
    if (!allowed(inst, "fmi2GetStringStatus", ST_ANY)) {
        return fmi2Error;
    }
    return fmi2Discard;
}
