/* FMI 3.0 wrapper self-test, compiled together with one FMI 3.0 FMU's sources/all.c (the
 * exact code the FMU ships) under AddressSanitizer and UndefinedBehaviorSanitizer. It drives
 * the call sequence, the array getters and setters with their bad-input paths, the event
 * mode of an importer that asks for it, the functions not provided and the FMU-state
 * functions. Every refused call must come with a message. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fmu_model.h" /* ModelState: the layout behind the serialized bytes */
#include "vars.h"      /* the FMU's generated variable tables */

#include "check.h"

static int errors_logged = 0;
static int env_seen = 0;

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message)
{
    if (status >= fmi3Error) {
        env_seen += env == (void *)&errors_logged;
        errors_logged++;
        CHECK(category && strlen(message) > 10); /* a message that says something */
    }
}

static fmi3ValueReference vr_of(const char *name)
{
    for (int k = 0; k < NSB_NVARS3; k++) {
        if (strcmp(NSB_VARS3[k].name, name) == 0) {
            return (fmi3ValueReference)k;
        }
    }
    fprintf(stderr, "no variable %s\n", name);
    exit(2);
}

static int has_var(const char *name)
{
    for (int k = 0; k < NSB_NVARS3; k++) {
        if (strcmp(NSB_VARS3[k].name, name) == 0) {
            return 1;
        }
    }
    return 0;
}

static fmi3Instance make(const char *name, int event_mode)
{
    return fmi3InstantiateCoSimulation(name, MODEL_GUID, "", fmi3False, fmi3True, event_mode,
                                       fmi3False, NULL, 0, &errors_logged, logger, NULL);
}

/* Errors logged by one call (it must fail and say why). */
#define REFUSED(call)                                                                      \
    do {                                                                                   \
        const int before_ = errors_logged;                                                 \
        CHECK((call) == fmi3Error);                                                        \
        CHECK(errors_logged > before_);                                                    \
    } while (0)

/* Instantiation refused (wrong token, no name, intermediate update, Model Exchange,
 * Scheduled Execution); an instance without a logger; a NULL instance refused by every
 * entry point, without a crash. */
static void check_refused(void)
{
    CHECK(strcmp(fmi3GetVersion(), "3.0") == 0);
    CHECK(fmi3InstantiateCoSimulation("x", "{wrong}", "", 0, 0, 0, 0, NULL, 0, NULL, logger,
                                      NULL) == NULL);
    CHECK(fmi3InstantiateCoSimulation("", MODEL_GUID, "", 0, 0, 0, 0, NULL, 0, NULL, logger,
                                      NULL) == NULL);
    const fmi3ValueReference one = 1;
    CHECK(fmi3InstantiateCoSimulation("x", MODEL_GUID, "", 0, 0, 0, 0, &one, 1, NULL, logger,
                                      NULL) == NULL); /* no intermediate update */
    CHECK(fmi3InstantiateModelExchange("x", MODEL_GUID, "", 0, 0, NULL, logger) == NULL);
    CHECK(fmi3InstantiateScheduledExecution("x", MODEL_GUID, "", 0, 0, NULL, logger, NULL, NULL,
                                            NULL) == NULL);
    CHECK(errors_logged == 5);
    { /* no logger at all: refusals are silent but still refusals */
        fmi3Instance q = fmi3InstantiateCoSimulation("q", MODEL_GUID, "", 0, 0, 0, 0, NULL, 0,
                                                     NULL, NULL, NULL);
        CHECK(q != NULL);
        const double nan_v = NAN;
        const fmi3ValueReference dtv = vr_of("dt");
        CHECK(fmi3SetFloat64(q, &dtv, 1, &nan_v, 1) == fmi3Error);
        fmi3FreeInstance(q);
    }

    { /* a NULL instance is refused by every entry point, without a crash */
        fmi3Boolean f = 0;
        double x = 0.0;
        fmi3FMUState s = NULL;
        size_t n = 0;
        CHECK(fmi3EnterInitializationMode(NULL, 0, 0.0, 0.0, 0, 0.0) == fmi3Error);
        CHECK(fmi3ExitInitializationMode(NULL) == fmi3Error);
        CHECK(fmi3DoStep(NULL, 0.0, 0.02, 1, &f, &f, &f, &x) == fmi3Error);
        CHECK(fmi3GetFMUState(NULL, &s) == fmi3Error && fmi3SetFMUState(NULL, s) == fmi3Error);
        CHECK(fmi3SerializedFMUStateSize(NULL, s, &n) == fmi3Error);
        CHECK(fmi3GetFloat64(NULL, &one, 1, &x, 1) == fmi3Error);
    }
}

/* Bad input before initialization: calls out of order, NaN, inf, out of range, time,
 * unknown references, nValues, types, log categories, modes not provided. */
static void check_bad_input(fmi3Instance a)
{
    const fmi3ValueReference one = 1;
    const fmi3ValueReference dt_vr = vr_of("dt"), t_vr = 0;
    double dt = 0.0;
    fmi3Boolean ev = 1, term = 1, early = 1;
    double last = -1.0;
    REFUSED(fmi3DoStep(a, 0.0, 0.02, fmi3True, &ev, &term, &early, &last)); /* before init */
    REFUSED(fmi3GetFloat64(a, &dt_vr, 1, &dt, 1));                          /* not readable */
    const double nan_v = NAN, inf_v = INFINITY, neg = -1.0;
    REFUSED(fmi3SetFloat64(a, &dt_vr, 1, &nan_v, 1));
    REFUSED(fmi3SetFloat64(a, &dt_vr, 1, &inf_v, 1));
    REFUSED(fmi3SetFloat64(a, &dt_vr, 1, &neg, 1));
    REFUSED(fmi3SetFloat64(a, &t_vr, 1, &neg, 1)); /* time is not settable */
    const fmi3ValueReference big = 100000;
    REFUSED(fmi3SetFloat64(a, &big, 1, &neg, 1));
    REFUSED(fmi3SetFloat64(a, NULL, 1, &neg, 1));
    REFUSED(fmi3SetFloat64(a, &dt_vr, 1, &neg, 2)); /* nValues does not match */
    const fmi3Int32 i1 = 1;
    REFUSED(fmi3SetInt32(a, &dt_vr, 1, &i1, 1)); /* dt is a Float64 */
    CHECK(fmi3SetFloat64(a, NULL, 0, NULL, 0) == fmi3OK);
    CHECK(fmi3SetString(a, NULL, 0, NULL, 0) == fmi3OK);
    REFUSED(fmi3SetString(a, &one, 1, (const fmi3String[]){"x"}, 1));
    REFUSED(fmi3SetUInt64(a, &one, 1, (const fmi3UInt64[]){1}, 1));
    REFUSED(fmi3SetBinary(a, &one, 1, (const size_t[]){1}, (const fmi3Binary[]){NULL}, 1));
    REFUSED(fmi3SetDebugLogging(a, fmi3True, 1, (const fmi3String[]){"nope"}));
    CHECK(fmi3SetDebugLogging(a, fmi3True, 0, NULL) == fmi3OK);
    REFUSED(fmi3EnterConfigurationMode(a));
    REFUSED(fmi3GetNumberOfContinuousStates(a, &(size_t){0}));
    REFUSED(fmi3EnterEventMode(a)); /* instantiated, and without eventModeUsed */
}

/* Initialization (a bad start and stop refused) and, in NSbSWR.fmu, the obstacle slots as
 * arrays: all or nothing, mixed with time. */
static void check_init(fmi3Instance a)
{
    REFUSED(fmi3EnterInitializationMode(a, fmi3False, 0.0, NAN, fmi3False, 0.0));
    REFUSED(fmi3EnterInitializationMode(a, fmi3False, 0.0, 1.0, fmi3True, 0.5));
    CHECK(fmi3EnterInitializationMode(a, fmi3False, 0.0, 0.0, fmi3False, 0.0) == fmi3OK);
    if (has_var("obs.x")) { /* NSbSWR.fmu: the obstacle slots as arrays */
        const fmi3ValueReference ox = vr_of("obs.x"), ov = vr_of("obs.valid");
        const int n = NSB_VARS3[ox].count;
        double xs[64], back[64];
        for (int k = 0; k < n; k++) {
            xs[k] = 100.0 + k;
        }
        CHECK(fmi3SetFloat64(a, &ox, 1, xs, (size_t)n) == fmi3OK);
        REFUSED(fmi3SetFloat64(a, &ox, 1, xs, (size_t)n - 1));
        CHECK(fmi3GetFloat64(a, &ox, 1, back, (size_t)n) == fmi3OK);
        CHECK(memcmp(xs, back, (size_t)n * sizeof(double)) == 0);
        /* all or nothing: a bad element leaves the whole array as it was */
        xs[3] = NAN;
        REFUSED(fmi3SetFloat64(a, &ox, 1, xs, (size_t)n));
        CHECK(fmi3GetFloat64(a, &ox, 1, back, (size_t)n) == fmi3OK && back[3] == 103.0);
        fmi3Boolean valid[64] = {0};
        CHECK(fmi3SetBoolean(a, &ov, 1, valid, (size_t)n) == fmi3OK);
        /* a mixed call: time and an array, elements in order */
        const fmi3ValueReference two[2] = {0, ox};
        double tv[65];
        CHECK(fmi3GetFloat64(a, two, 2, tv, (size_t)n + 1) == fmi3OK);
        CHECK(tv[0] == 0.0 && tv[1] == 100.0 && tv[n] == 100.0 + n - 1);
    }
}

/* The steps after initialization (wrong points, negative, too long, not a multiple of dt)
 * and a state taken at t = 0; returns that state. */
static fmi3FMUState check_steps(fmi3Instance a)
{
    const fmi3ValueReference dt_vr = vr_of("dt"), t_vr = 0;
    double dt = 0.0;
    fmi3Boolean ev = 1, term = 1, early = 1;
    double last = -1.0;
    CHECK(fmi3ExitInitializationMode(a) <= fmi3Warning);
    REFUSED(fmi3SetFloat64(a, &dt_vr, 1, &dt, 1)); /* fixed parameter after init */
    REFUSED(fmi3DoStep(a, 1.0, 0.02, fmi3True, &ev, &term, &early, &last));
    REFUSED(fmi3DoStep(a, 0.0, -0.02, fmi3True, &ev, &term, &early, &last));
    REFUSED(fmi3DoStep(a, 0.0, 1e9 * 0.02, fmi3True, &ev, &term, &early, &last));
    REFUSED(fmi3EnterStepMode(a)); /* step mode already, no event mode */
    fmi3FMUState st = NULL;
    CHECK(fmi3GetFMUState(a, &st) == fmi3OK);
    REFUSED(fmi3SetFMUState(a, (fmi3FMUState)&errors_logged)); /* not one of its states */
    CHECK(fmi3DoStep(a, 0.0, 0.03, fmi3True, &ev, &term, &early, &last) == fmi3OK);
    CHECK(!ev && !term && !early && fabs(last - 0.03) < 1e-15);
    CHECK(fmi3DoStep(a, 0.03, 0.005, fmi3True, &ev, &term, &early, &last) == fmi3OK);
    CHECK(fmi3SetFMUState(a, st) == fmi3OK); /* back at t = 0 */
    fmi3FMUState leak = NULL; /* left for fmi3FreeInstance to free (LeakSanitizer checks) */
    CHECK(fmi3GetFMUState(a, &leak) == fmi3OK);
    for (int k = 0; k < 50; k++) {
        CHECK(fmi3DoStep(a, k * 0.02, 0.02, fmi3True, &ev, &term, &early, &last) == fmi3OK);
    }
    double now = -1.0;
    CHECK(fmi3GetFloat64(a, &t_vr, 1, &now, 1) == fmi3OK && fabs(now - 1.0) < 1e-12);
    return st;
}

/* Tampered bytes are refused field by field. */
static void check_tampered(fmi3Instance a, const fmi3Byte *bytes, size_t size)
{
    { /* tampered bytes are refused field by field */
        const size_t hdr = size - sizeof(ModelState);
        fmi3Byte *bad = malloc(size);
        ModelState *ms = malloc(sizeof *ms);
        memcpy(bad, bytes, size);
        memcpy(ms, bytes + hdr, sizeof *ms);
        ms->r[R_dt] = NAN;
        memcpy(bad + hdr, ms, sizeof *ms);
        fmi3FMUState t = NULL;
        REFUSED(fmi3DeserializeFMUState(a, bad, size, &t));
        CHECK(t == NULL);
        memcpy(ms, bytes + hdr, sizeof *ms);
        ms->state = 12345;
        memcpy(bad + hdr, ms, sizeof *ms);
        REFUSED(fmi3DeserializeFMUState(a, bad, size, &t));
        bad[0] ^= 0xff; /* not a state of this FMU at all */
        REFUSED(fmi3DeserializeFMUState(a, bad, size, &t));
        free(ms);
        free(bad);
    }
}

/* The state st serialized (a byte short refused), loaded back, tampered with, set and
 * freed. */
static void check_serialized(fmi3Instance a, fmi3FMUState st)
{
    fmi3Boolean ev = 1, term = 1, early = 1;
    double last = -1.0;
    size_t size = 0;
    CHECK(fmi3SerializedFMUStateSize(a, st, &size) == fmi3OK && size > sizeof(ModelState));
    fmi3Byte *bytes = malloc(size);
    CHECK(fmi3SerializeFMUState(a, st, bytes, size) == fmi3OK);
    REFUSED(fmi3SerializeFMUState(a, st, bytes, size - 1));
    fmi3FMUState st2 = NULL;
    CHECK(fmi3DeserializeFMUState(a, bytes, size, &st2) == fmi3OK);
    REFUSED(fmi3DeserializeFMUState(a, bytes, size - 1, &st2));
    check_tampered(a, bytes, size);
    CHECK(fmi3SetFMUState(a, st2) == fmi3OK);
    CHECK(fmi3DoStep(a, 0.0, 0.02, fmi3True, &ev, &term, &early, &last) == fmi3OK);
    CHECK(fmi3FreeFMUState(a, &st) == fmi3OK && st == NULL);
    CHECK(fmi3FreeFMUState(a, &st2) == fmi3OK);
    free(bytes);
}

/* The end of a's run (terminate, reset); b untouched by it. */
static void check_end(fmi3Instance a, fmi3Instance b)
{
    fmi3Boolean ev = 1, term = 1, early = 1;
    double last = -1.0;
    CHECK(fmi3Terminate(a) == fmi3OK);
    REFUSED(fmi3DoStep(a, 0.02, 0.02, fmi3True, &ev, &term, &early, &last));
    CHECK(fmi3Reset(a) == fmi3OK);
    CHECK(fmi3EnterInitializationMode(a, fmi3False, 0.0, 0.0, fmi3False, 0.0) == fmi3OK);

    /* b is untouched by everything done to a */
    CHECK(fmi3EnterInitializationMode(b, fmi3False, 0.0, 0.0, fmi3False, 0.0) == fmi3OK);
    CHECK(fmi3ExitInitializationMode(b) <= fmi3Warning);
    CHECK(fmi3DoStep(b, 0.0, 0.02, fmi3True, &ev, &term, &early, &last) == fmi3OK);
}

/* An importer that uses event mode: it passes through, nothing ever happens. */
static void check_event_mode(void)
{
    fmi3Boolean ev = 1, term = 1, early = 1;
    double last = -1.0;
    { /* an importer that uses event mode: it passes through, nothing ever happens */
        fmi3Instance e = make("e", 1);
        CHECK(fmi3EnterInitializationMode(e, fmi3False, 0.0, 0.0, fmi3False, 0.0) == fmi3OK);
        CHECK(fmi3ExitInitializationMode(e) <= fmi3Warning);
        REFUSED(fmi3DoStep(e, 0.0, 0.02, fmi3True, &ev, &term, &early, &last));
        fmi3Boolean f[5] = {1, 1, 1, 1, 1};
        double next = -1.0;
        CHECK(fmi3UpdateDiscreteStates(e, &f[0], &f[1], &f[2], &f[3], &f[4], &next) == fmi3OK);
        CHECK(!f[0] && !f[1] && !f[2] && !f[3] && !f[4]);
        CHECK(fmi3EnterStepMode(e) == fmi3OK);
        CHECK(fmi3DoStep(e, 0.0, 0.02, fmi3True, &ev, &term, &early, &last) == fmi3OK);
        CHECK(fmi3EnterEventMode(e) == fmi3OK);
        CHECK(fmi3EnterStepMode(e) == fmi3OK);
        CHECK(fmi3Terminate(e) == fmi3OK);
        fmi3FreeInstance(e);
    }
}

int main(void)
{
    check_refused();
    fmi3Instance a = make("a", 0), b = make("b", 0);
    CHECK(a && b && a != b);
    check_bad_input(a);
    check_init(a);
    fmi3FMUState st = check_steps(a);
    check_serialized(a, st);
    check_end(a, b);
    check_event_mode();
    fmi3FreeInstance(a);
    fmi3FreeInstance(b);
    fmi3FreeInstance(NULL);
    CHECK(env_seen == errors_logged - 5); /* each message reached its instance environment */
    if (failures) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("selftest_fmi3(%s): all checks passed, %d errors logged as expected\n",
           MODEL_IDENTIFIER, errors_logged);
    return 0;
}
