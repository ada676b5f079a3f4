/* What the FMI 2.0 and the FMI 3.0 wrapper share, part 2: the functions (see fmu_common.h
 * for what the including wrapper provides). Every function takes the name of the FMI
 * function it serves, so that each message names the call the importer made.
 *
 * Error policy: a rejected call (wrong state, bad argument, out-of-range value) returns
 * NSB_ERROR after logging what was expected and what came, and changes nothing, so the
 * importer loses nothing and may correct the call. A failure inside the model during a step
 * moves the instance to the error state, from which only getters, reset, setting an FMU
 * state, terminate and freeing the instance are accepted. */

#include <math.h>
#include <stdio.h>
#include <string.h>

/* The call-sequence states the including wrapper's FMI version has (a stored state in
 * another is refused). */
#ifndef NSB_STATES_USED
#define NSB_STATES_USED ST_ANY
#endif

static const char *const CATEGORIES[] = {"logStatusError", "logStatusWarning", "logEvents",
                                          "logRisk"};
#define N_CATEGORIES ((int)(sizeof CATEGORIES / sizeof CATEGORIES[0]))

static const char *state_name(int st)
{
    switch (st) {
    case ST_INSTANTIATED: return "instantiated";
    case ST_INIT: return "initialization mode";
    case ST_STEP: return "step mode";
    case ST_EVENT: return "event mode";
    case ST_TERMINATED: return "terminated";
    case ST_ERROR: return "error";
    default: return "unknown";
    }
}

ModelScratch *nsb_scratch(Instance *inst)
{
    return inst->scratch;
}

void nsb_log(Instance *inst, nsb_status status, const char *category, const char *fmt, ...)
{
    int idx = -1;
    for (int i = 0; i < N_CATEGORIES; i++) {
        if (strcmp(category, CATEGORIES[i]) == 0) {
            idx = i;
        }
    }
    /* Errors and warnings are always reported; events only with debug logging on. */
    const int always = status >= NSB_WARNING;
    if (!always && !(inst->logging_on && idx >= 0 && (inst->categories >> idx & 1))) {
        return;
    }
    char buf[512];
    va_list ap;
    va_start(ap, fmt);
    vsnprintf(buf, sizeof buf, fmt, ap);
    va_end(ap);
    inst_emit(inst, status, category, buf);
}

#define ERR(inst, ...) nsb_log((inst), NSB_ERROR, "logStatusError", __VA_ARGS__)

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

static double current_time(const ModelState *s)
{
    return s->t_comm;
}

/* The categories named (none: all) as a bit mask, or -1 after logging an unknown name. */
static int category_mask(Instance *inst, const char *fn, size_t n, const char *const names[])
{
    if (n > 0 && !names) {
        ERR(inst, "%s: expected %zu category names but got NULL", fn, n);
        return -1;
    }
    int mask = n == 0 ? (1 << N_CATEGORIES) - 1 : 0;
    for (size_t k = 0; k < n; k++) {
        int found = -1;
        for (int i = 0; i < N_CATEGORIES && names[k]; i++) {
            if (strcmp(names[k], CATEGORIES[i]) == 0) {
                found = i;
            }
        }
        if (found < 0) {
            ERR(inst, "%s: unknown log category '%s' (expected logStatusError, "
                "logStatusWarning, logEvents or logRisk)", fn, names[k] ? names[k] : "(null)");
            return -1;
        }
        mask |= 1 << found;
    }
    return mask;
}

/* The instance's name and scratch memory (the instance itself is zeroed and allocated by
 * the wrapper): NULL when done, else what could not be allocated. */
static const char *init_instance(Instance *inst, const char *instanceName, int loggingOn)
{
    const size_t len = strlen(instanceName) + 1;
    inst->name = inst_alloc(inst, len);
    if (!inst->name) {
        return "the instance name";
    }
    memcpy(inst->name, instanceName, len);
    inst->scratch = inst_alloc(inst, sizeof(ModelScratch));
    if (!inst->scratch) {
        inst_free(inst, inst->name);
        inst->name = NULL;
        return "the model's scratch memory";
    }
    inst->logging_on = loggingOn != 0;
    inst->categories = (1 << N_CATEGORIES) - 1;
    return NULL;
}

/* Free what the instance owns, the FMU states the importer did not free included. */
static void free_instance_parts(Instance *inst)
{
    for (int k = 0; k < MAX_STATES; k++) {
        if (inst->states[k]) {
            inst_free(inst, inst->states[k]);
        }
    }
    inst_free(inst, inst->scratch);
    inst_free(inst, inst->name);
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

/* Refuse to hand out a non-finite output: NSB_ERROR naming it and the extreme parameter or
 * input values that are the likely cause. */
static nsb_status outputs_finite(Instance *inst, const char *fn)
{
    const int bad = nonfinite_output(&inst->s);
    if (bad < 0) {
        return NSB_OK;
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
    return NSB_ERROR;
}

static void set_defaults(ModelState *s)
{
    memset(s, 0, sizeof *s);
    for (int vr = 0; vr < NSB_NVARS; vr++) {
        const nsb_var_info *v = &NSB_VARS[vr];
        switch (v->type) {
        case NSB_REAL: s->r[v->index] = v->start; break;
        case NSB_INTEGER: s->i[v->index] = (int)v->start; break;
        default: s->b[v->index] = v->start != 0.0; break;
        }
    }
    s->state = ST_INSTANTIATED;
}

/* Whether the variable may be set now (not an output; a parameter only before the end of
 * initialization). */
static int writable(Instance *inst, const char *fn, const nsb_var_info *v)
{
    if (v->causality == NSB_CAUS_OUTPUT) {
        ERR(inst, "%s: '%s' is an output and cannot be set", fn, v->name);
        return 0;
    }
    if (v->causality == NSB_CAUS_PARAMETER && !(inst->s.state & (ST_INSTANTIATED | ST_INIT))) {
        ERR(inst, "%s: '%s' is a fixed parameter; set it before %s", fn, v->name,
            NSB_FN_EXIT_INIT);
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

/* ---------------------------------------------------------------- life cycle
 * These functions and the FMU-state ones below check the call state first (the wrappers'
 * entry points are then one call each). */

static nsb_status setup_times(Instance *inst, const char *fn, double startTime,
                              int stopTimeDefined, double stopTime)
{
    if (!allowed(inst, fn, ST_INSTANTIATED)) {
        return NSB_ERROR;
    }
    if (!isfinite(startTime)) {
        ERR(inst, "%s: expected a finite startTime but was %g", fn, startTime);
        return NSB_ERROR;
    }
    if (stopTimeDefined && !(stopTime >= startTime)) {
        ERR(inst, "%s: expected stopTime >= startTime = %.16g but was %.16g", fn, startTime,
            stopTime);
        return NSB_ERROR;
    }
    inst->s.t_start = startTime;
    return NSB_OK;
}

/* Leave initialization mode into `next` (step or event mode): the model starts and the
 * outputs at the start time are computed. A refusal keeps initialization mode, so the
 * parameters can be corrected. */
static nsb_status exit_initialization(Instance *inst, const char *fn, int next)
{
    if (!allowed(inst, fn, ST_INIT)) {
        return NSB_ERROR;
    }
    inst->s.steps = 0;
    inst->s.t_comm = inst->s.t_start;
    nsb_status st = model_start(inst, &inst->s);
    if (st < NSB_ERROR) {
        const nsb_status fin = outputs_finite(inst, fn);
        st = fin > st ? fin : st;
    }
    if (st >= NSB_ERROR) {
        return st;
    }
    inst->s.state = next;
    return st;
}

/* One communication step [t, t + H): the samples whose instants t_start + k dt fall in it
 * (a step that is not a multiple of dt, or is shorter: the last sample's outputs are held
 * until the next instant). A model failure moves the instance to the error state. */
static nsb_status do_step(Instance *inst, const char *fn, double t, double H)
{
    if (!allowed(inst, fn, ST_STEP)) {
        return NSB_ERROR;
    }
    const double dt = inst->s.r[R_dt];
    const double now = current_time(&inst->s);
    if (!isfinite(t) || fabs(t - now) > 1e-9 * (1.0 + fabs(now))) {
        ERR(inst, "%s: expected currentCommunicationPoint = %.16g but was %.16g", fn, now, t);
        return NSB_ERROR;
    }
    if (!isfinite(H) || !(H > 0.0)) {
        ERR(inst, "%s: expected communicationStepSize > 0 but was %.16g", fn, H);
        return NSB_ERROR;
    }
    const double t_end = t + H; /* the importer's own point, not one of the sample grid */
    const double due = ceil((t_end - inst->s.t_start) / dt - 1e-6);
    const double n = due - (double)inst->s.steps;
    if (n > MAX_SAMPLES_PER_STEP) {
        ERR(inst, "%s: a communication step of %.16g s is %.6g samples of dt = %.16g s; at "
            "most %d per call", fn, H, n, dt, MAX_SAMPLES_PER_STEP);
        return NSB_ERROR;
    }
    nsb_status st = NSB_OK;
    if (n >= 1.0) {
        st = model_step(inst, &inst->s, (int)n);
        if (st < NSB_ERROR) {
            const nsb_status fin = outputs_finite(inst, fn);
            st = fin > st ? fin : st;
        }
        if (st >= NSB_ERROR) {
            inst->s.state = ST_ERROR;
            return st;
        }
        inst->s.steps += (long long)n;
    }
    inst->s.t_comm = t_end;
    return st;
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

/* A new FMU state, registered so that freeing the instance frees what the importer does
 * not. */
static ModelState *new_state(Instance *inst, const char *fn, const char *free_fn)
{
    for (int j = 0; j < MAX_STATES; j++) {
        if (!inst->states[j]) {
            ModelState *st = inst_alloc(inst, sizeof(ModelState));
            if (!st) {
                ERR(inst, "%s: out of memory (allocation failed for %zu bytes)", fn,
                    sizeof(ModelState));
                return NULL;
            }
            inst->states[j] = st;
            return st;
        }
    }
    ERR(inst, "%s: %d FMU states are alive already; free some with %s", fn, MAX_STATES,
        free_fn);
    return NULL;
}

/* Whether a state's bytes are a state this model can run from: every parameter and input
 * as the setters would accept it, Booleans 0 or 1, a call-sequence state, finite times, and
 * the model's own data consistent (model_state_check). Logs why not. */
static int state_valid(Instance *inst, const char *fn, const ModelState *st)
{
    for (int vr = 0; vr < NSB_NVARS; vr++) {
        const nsb_var_info *v = &NSB_VARS[vr];
        if (v->type == NSB_BOOLEAN) {
            if (st->b[v->index] != 1 && st->b[v->index] != 0) {
                ERR(inst, "%s: the stored '%s' is %d, not a Boolean", fn, v->name,
                    st->b[v->index]);
                return 0;
            }
        } else if (v->causality != NSB_CAUS_OUTPUT &&
                   !in_range(inst, fn, v, v->type == NSB_REAL ? st->r[v->index]
                                                                : (double)st->i[v->index])) {
            return 0;
        }
    }
    if (!(st->state & NSB_STATES_USED) || (st->state & (st->state - 1)) != 0) {
        ERR(inst, "%s: the stored call-sequence state %d is not one of the model's", fn,
            st->state);
        return 0;
    }
    if (!isfinite(st->t_start) || !isfinite(st->t_comm) || st->steps < 0 ||
        st->t_comm < st->t_start) {
        ERR(inst, "%s: the stored times are not consistent (start %g, now %g, %lld samples)",
            fn, st->t_start, st->t_comm, st->steps);
        return 0;
    }
    const char *why = model_state_check(st);
    if (why) {
        ERR(inst, "%s: the stored model data are not consistent: %s", fn, why);
        return 0;
    }
    return 1;
}

/* Copy the instance's state into *state (a new one when *state is NULL). */
static nsb_status get_state(Instance *inst, const char *fn, const char *free_fn, void **state)
{
    if (!allowed(inst, fn, ST_ANY)) {
        return NSB_ERROR;
    }
    if (!state) {
        ERR(inst, "%s: expected a non-NULL FMU state pointer", fn);
        return NSB_ERROR;
    }
    if (*state && state_slot(inst, *state) < 0) {
        ERR(inst, "%s: the FMU state given is not NULL and not a state of this instance", fn);
        return NSB_ERROR;
    }
    if (!*state) {
        *state = new_state(inst, fn, free_fn);
        if (!*state) {
            return NSB_ERROR;
        }
    }
    memcpy(*state, &inst->s, sizeof(ModelState));
    return NSB_OK;
}

static nsb_status set_state(Instance *inst, const char *fn, const void *state)
{
    if (!allowed(inst, fn, ST_ANY)) {
        return NSB_ERROR;
    }
    if (!state || state_slot(inst, state) < 0) {
        ERR(inst, "%s: expected a state of this instance (got or deserialized by it) but got "
            "%p", fn, state);
        return NSB_ERROR;
    }
    memcpy(&inst->s, state, sizeof(ModelState));
    return NSB_OK;
}

static nsb_status free_state(Instance *inst, const char *fn, void **state)
{
    if (!allowed(inst, fn, ST_ANY)) {
        return NSB_ERROR;
    }
    if (state && *state) {
        const int k = state_slot(inst, *state);
        if (k < 0) {
            ERR(inst, "%s: %p is not a state of this instance", fn, *state);
            return NSB_ERROR;
        }
        inst_free(inst, *state);
        inst->states[k] = NULL;
        *state = NULL;
    }
    return NSB_OK;
}

static nsb_status serialized_size(Instance *inst, const char *fn, size_t *size)
{
    if (!allowed(inst, fn, ST_ANY)) {
        return NSB_ERROR;
    }
    if (!size) {
        ERR(inst, "%s: expected a non-NULL size pointer", fn);
        return NSB_ERROR;
    }
    *size = NSB_STATE_BYTES;
    return NSB_OK;
}

static nsb_status serialize_state(Instance *inst, const char *fn, const void *state,
                                  unsigned char *bytes, size_t size)
{
    if (!allowed(inst, fn, ST_ANY)) {
        return NSB_ERROR;
    }
    if (!state || !bytes || size < NSB_STATE_BYTES || state_slot(inst, state) < 0) {
        ERR(inst, "%s: expected a state of this instance and a buffer of %zu bytes (got %zu)",
            fn, NSB_STATE_BYTES, size);
        return NSB_ERROR;
    }
    StateHeader h;
    memset(&h, 0, sizeof h);
    h.magic = STATE_MAGIC;
    h.size = NSB_STATE_BYTES;
    strncpy(h.guid, MODEL_GUID, sizeof h.guid - 1);
    memcpy(bytes, &h, sizeof h);
    memcpy(bytes + sizeof h, state, sizeof(ModelState));
    return NSB_OK;
}

static nsb_status deserialize_state(Instance *inst, const char *fn, const char *free_fn,
                                    const unsigned char *bytes, size_t size, void **state)
{
    if (!allowed(inst, fn, ST_ANY)) {
        return NSB_ERROR;
    }
    StateHeader h;
    if (!bytes || !state || size != NSB_STATE_BYTES) {
        ERR(inst, "%s: expected %zu bytes but got %zu", fn, NSB_STATE_BYTES, size);
        return NSB_ERROR;
    }
    memcpy(&h, bytes, sizeof h);
    if (h.magic != STATE_MAGIC || strncmp(h.guid, MODEL_GUID, sizeof h.guid - 1) != 0) {
        ERR(inst, "%s: the bytes are not a state of this " MODEL_IDENTIFIER " version", fn);
        return NSB_ERROR;
    }
    if (*state && state_slot(inst, *state) < 0) {
        ERR(inst, "%s: the FMU state given is not NULL and not a state of this instance", fn);
        return NSB_ERROR;
    }
    ModelState *tmp = inst_alloc(inst, sizeof(ModelState));
    if (!tmp) {
        ERR(inst, "%s: out of memory", fn);
        return NSB_ERROR;
    }
    memcpy(tmp, bytes + sizeof h, sizeof(ModelState));
    if (!state_valid(inst, fn, tmp)) { /* field by field, as the setters would check them */
        inst_free(inst, tmp);
        return NSB_ERROR;
    }
    if (!*state) {
        *state = new_state(inst, fn, free_fn);
        if (!*state) {
            inst_free(inst, tmp);
            return NSB_ERROR;
        }
    }
    memcpy(*state, tmp, sizeof(ModelState));
    inst_free(inst, tmp);
    return NSB_OK;
}
