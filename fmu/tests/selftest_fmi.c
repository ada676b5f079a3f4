/* FMI wrapper self-test, compiled together with one FMU's sources/all.c (so it runs the
 * exact code the FMU ships) under AddressSanitizer and UndefinedBehaviorSanitizer.
 * It drives the call sequence, the bad-input paths and the FMU-state functions. */
#include <math.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmu_model.h" /* ModelState: the layout behind the serialized bytes */
#include "vars.h"      /* the FMU's generated variable table */

#include "check.h"

static int errors_logged = 0;

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)env;
    char buf[1024];
    va_list ap;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap);
    va_end(ap);
    if (status >= fmi2Error) {
        errors_logged++;
        CHECK(strlen(buf) > 10); /* a message that says something */
    }
    (void)name;
    (void)category;
}

static int has_var(const char *name)
{
    for (int k = 0; k < NSB_NVARS; k++) {
        if (strcmp(NSB_VARS[k].name, name) == 0) {
            return 1;
        }
    }
    return 0;
}

static fmi2ValueReference vr_of(const char *name);

static void set_real(fmi2Component c, const char *name, double v)
{
    const fmi2ValueReference vr = vr_of(name);
    CHECK(fmi2SetReal(c, &vr, 1, &v) == fmi2OK);
}

static fmi2ValueReference vr_of(const char *name)
{
    for (int k = 0; k < NSB_NVARS; k++) {
        if (strcmp(NSB_VARS[k].name, name) == 0) {
            return (fmi2ValueReference)k;
        }
    }
    fprintf(stderr, "no variable %s\n", name);
    exit(2);
}

/* Instantiation refused for a wrong GUID, Model Exchange or no name; a NULL instance
 * refused by every entry point, without a crash. */
static void check_refused(const fmi2CallbackFunctions *cb)
{
    CHECK(fmi2Instantiate("x", fmi2CoSimulation, "{wrong}", "", cb, 0, 0) == NULL);
    CHECK(fmi2Instantiate("x", fmi2ModelExchange, MODEL_GUID, "", cb, 0, 0) == NULL);
    CHECK(fmi2Instantiate("", fmi2CoSimulation, MODEL_GUID, "", cb, 0, 0) == NULL);
    { /* a NULL instance is refused by every entry point, without a crash */
        fmi2FMUstate s = NULL;
        size_t n = 0;
        CHECK(fmi2SetupExperiment(NULL, 0, 0.0, 0.0, 0, 0.0) == fmi2Error);
        CHECK(fmi2ExitInitializationMode(NULL) == fmi2Error);
        CHECK(fmi2DoStep(NULL, 0.0, 0.02, fmi2True) == fmi2Error);
        CHECK(fmi2GetFMUstate(NULL, &s) == fmi2Error && fmi2SetFMUstate(NULL, s) == fmi2Error);
        CHECK(fmi2SerializedFMUstateSize(NULL, s, &n) == fmi2Error);
    }
}

/* Bad input before initialization: calls out of order, NaN, inf, out of range, unknown
 * references, NULL arrays, unknown log categories. */
static void check_bad_input(fmi2Component a)
{
    const fmi2ValueReference dt_vr = vr_of("dt");
    double dt = 0.0;
    CHECK(fmi2DoStep(a, 0.0, 0.02, fmi2True) == fmi2Error); /* before initialization */
    CHECK(fmi2GetReal(a, &dt_vr, 1, &dt) == fmi2Error);      /* not yet readable */
    const double nan_v = NAN, inf_v = INFINITY, neg = -1.0;
    CHECK(fmi2SetReal(a, &dt_vr, 1, &nan_v) == fmi2Error);
    CHECK(fmi2SetReal(a, &dt_vr, 1, &inf_v) == fmi2Error);
    CHECK(fmi2SetReal(a, &dt_vr, 1, &neg) == fmi2Error);
    fmi2ValueReference big = 100000;
    CHECK(fmi2SetReal(a, &big, 1, &neg) == fmi2Error);
    CHECK(fmi2SetReal(a, NULL, 1, &neg) == fmi2Error);
    CHECK(fmi2SetReal(a, NULL, 0, NULL) == fmi2OK);
    CHECK(fmi2SetString(a, NULL, 0, NULL) == fmi2OK);
    CHECK(fmi2SetDebugLogging(a, fmi2True, 1, (const fmi2String[]){"nope"}) == fmi2Error);
    CHECK(fmi2SetDebugLogging(a, fmi2True, 0, NULL) == fmi2OK);
}

/* Initialization, the steps (wrong points, negative, too long, not a multiple of dt) and
 * a state taken at t = 0; returns that state. */
static fmi2FMUstate check_steps(fmi2Component a, const fmi2CallbackFunctions *cb)
{
    const fmi2ValueReference dt_vr = vr_of("dt");
    double dt = 0.0;
    CHECK(fmi2SetupExperiment(a, fmi2False, 0.0, 0.0, fmi2False, 0.0) == fmi2OK);
    CHECK(fmi2EnterInitializationMode(a) == fmi2OK);
    CHECK(fmi2ExitInitializationMode(a) <= fmi2Warning);
    CHECK(fmi2SetReal(a, &dt_vr, 1, &dt) == fmi2Error); /* fixed parameter after init */
    CHECK(fmi2DoStep(a, 1.0, 0.02, fmi2True) == fmi2Error); /* wrong communication point */
    CHECK(fmi2DoStep(a, 0.0, -0.02, fmi2True) == fmi2Error);
    CHECK(fmi2DoStep(a, 0.0, 1e9 * 0.02, fmi2True) == fmi2Error); /* over the per-call bound */
    fmi2FMUstate st = NULL;
    CHECK(fmi2GetFMUstate(a, &st) == fmi2OK);
    fmi2FMUstate foreign = (fmi2FMUstate)cb;
    CHECK(fmi2SetFMUstate(a, foreign) == fmi2Error); /* not a state of this instance */
    CHECK(fmi2DoStep(a, 0.0, 0.03, fmi2True) == fmi2OK);  /* not a multiple of dt: held */
    CHECK(fmi2DoStep(a, 0.03, 0.005, fmi2True) == fmi2OK); /* shorter than dt */
    CHECK(fmi2SetFMUstate(a, st) == fmi2OK);               /* back at t = 0 */
    fmi2FMUstate leak = NULL; /* left for fmi2FreeInstance to free (LeakSanitizer checks) */
    CHECK(fmi2GetFMUstate(a, &leak) == fmi2OK);
    for (int k = 0; k < 50; k++) {
        CHECK(fmi2DoStep(a, k * 0.02, 0.02, fmi2True) == fmi2OK);
    }
    CHECK(fmi2DoStep(a, 1.0, 0.1, fmi2True) == fmi2OK); /* 5 samples at once */
    return st;
}

/* Tampered bytes: each refused, field by field, as fmi2Set* would refuse the value. */
static void check_tampered(fmi2Component a, const fmi2Byte *bytes, size_t size)
{
    { /* tampered bytes: each refused, field by field, as fmi2Set* would refuse the value */
        const size_t hdr = size - sizeof(ModelState);
        fmi2Byte *bad = malloc(size);
        ModelState *ms = malloc(sizeof *ms);
#define TAMPER(stmt)                                                                       \
    do {                                                                                   \
        memcpy(ms, bytes + hdr, sizeof *ms);                                               \
        stmt;                                                                              \
        memcpy(bad, bytes, hdr);                                                           \
        memcpy(bad + hdr, ms, sizeof *ms);                                                 \
        fmi2FMUstate t = NULL;                                                             \
        CHECK(fmi2DeSerializeFMUstate(a, bad, size, &t) == fmi2Error && t == NULL);        \
    } while (0)
        TAMPER(ms->r[R_dt] = NAN);
        TAMPER(ms->r[R_dt] = -1.0);
        TAMPER(ms->state = 12345);
        TAMPER(ms->steps = -1);
        TAMPER(ms->t_comm = INFINITY);
#ifdef I_wp_count /* NSbSWR.fmu */
        TAMPER(ms->i[I_wp_count] = 100000);
        TAMPER(ms->b[B_literal_law] = 7);
        TAMPER(ms->m.n = 100000);
        TAMPER(ms->m.cur = -3);
        TAMPER(ms->m.fs.held.n = NSB_FS_MAX + 1);
        TAMPER(ms->m.avoid_slot = 99);
        TAMPER(ms->i[I_mode] = -1); /* a stored mode that indexes nothing */
        TAMPER(ms->m.fs.through = 7);
#else /* Vehicle.fmu */
        TAMPER(ms->m.V = -1.0);
        TAMPER(ms->m.pose.x = NAN);
#endif
#undef TAMPER
        memcpy(bad, bytes, size); /* and the untouched bytes still load */
        fmi2FMUstate ok = NULL;
        CHECK(fmi2DeSerializeFMUstate(a, bad, size, &ok) == fmi2OK);
        CHECK(fmi2FreeFMUstate(a, &ok) == fmi2OK);
        free(ms);
        free(bad);
    }
}

/* The state st serialized, loaded back (and a byte short refused), tampered with, set and
 * freed. */
static void check_serialized(fmi2Component a, fmi2FMUstate st)
{
    size_t size = 0;
    CHECK(fmi2SerializedFMUstateSize(a, st, &size) == fmi2OK && size > 0);
    fmi2Byte *bytes = malloc(size);
    CHECK(fmi2SerializeFMUstate(a, st, bytes, size) == fmi2OK);
    fmi2FMUstate st2 = NULL;
    CHECK(fmi2DeSerializeFMUstate(a, bytes, size, &st2) == fmi2OK);
    CHECK(fmi2DeSerializeFMUstate(a, bytes, size - 1, &st2) == fmi2Error);
    check_tampered(a, bytes, size);
    CHECK(fmi2SetFMUstate(a, st2) == fmi2OK);
    CHECK(fmi2DoStep(a, 0.0, 0.02, fmi2True) == fmi2OK); /* back at t = 0 */
    CHECK(fmi2FreeFMUstate(a, &st) == fmi2OK && st == NULL);
    CHECK(fmi2FreeFMUstate(a, &st2) == fmi2OK);
    free(bytes);
}

/* The end of a's run (last successful time, terminate, reset); b untouched by it. */
static void check_end(fmi2Component a, fmi2Component b)
{
    fmi2Real tl = -1.0;
    CHECK(fmi2GetRealStatus(a, fmi2LastSuccessfulTime, &tl) == fmi2OK && fabs(tl - 0.02) < 1e-12);
    CHECK(fmi2Terminate(a) == fmi2OK);
    CHECK(fmi2DoStep(a, 0.02, 0.02, fmi2True) == fmi2Error);
    CHECK(fmi2Reset(a) == fmi2OK);
    CHECK(fmi2EnterInitializationMode(a) == fmi2OK);

    /* b is untouched by everything done to a. */
    CHECK(fmi2EnterInitializationMode(b) == fmi2OK);
    CHECK(fmi2ExitInitializationMode(b) <= fmi2Warning);
    CHECK(fmi2DoStep(b, 0.0, 0.02, fmi2True) == fmi2OK);
}

static void check_avoidance_run(const fmi2CallbackFunctions *cb)
{
    if (has_var("avoid.mode")) {
        /* NSbSWR.fmu: a car on the line to the waypoint with avoidance and the monitor on,
         * the pose moved along the commanded speed and steering (a crude plant): the
         * avoidance analysis and its per-step obstacle check run under the sanitizers */
        fmi2Component c = fmi2Instantiate("c", fmi2CoSimulation, MODEL_GUID, "", cb, 0, 1);
        CHECK(c != NULL);
        CHECK(fmi2EnterInitializationMode(c) == fmi2OK);
        const fmi2ValueReference av = vr_of("avoid.mode"), ov = vr_of("obs[0].valid");
        const fmi2Boolean on = fmi2True;
        const fmi2ValueReference cnt[2] = {vr_of("wp.count"), vr_of("obs.count")};
        const fmi2Integer ones[2] = {1, 1};
        CHECK(fmi2SetBoolean(c, &av, 1, &on) == fmi2OK && fmi2SetBoolean(c, &ov, 1, &on) == fmi2OK);
        CHECK(fmi2SetInteger(c, cnt, 2, ones) == fmi2OK);
        set_real(c, "wp[0].x", 45.0);
        set_real(c, "wp[0].V_T", 4.0);
        set_real(c, "LD", 1.0);
        const char *on_names[5] = {"obs[0].x", "obs[0].y", "obs[0].length", "obs[0].width",
                                   "obs[0].theta"};
        const double on_vals[5] = {30.0, 0.4, 4.5, 1.8, 0.0};
        for (int k = 0; k < 5; k++) {
            set_real(c, on_names[k], on_vals[k]);
        }
        CHECK(fmi2ExitInitializationMode(c) <= fmi2Warning);
        const fmi2ValueReference pose[3] = {vr_of("pose.x"), vr_of("pose.y"), vr_of("pose.theta")};
        const fmi2ValueReference cmd[2] = {vr_of("V"), vr_of("gamma")}, mode_vr = vr_of("mode");
        double p[3] = {0.0, 0.0, 0.0}, u[2];
        int avoided = 0;
        for (int k = 0; k < 400; k++) {
            CHECK(fmi2SetReal(c, pose, 3, p) == fmi2OK);
            CHECK(fmi2DoStep(c, k * 0.02, 0.02, fmi2True) == fmi2OK);
            CHECK(fmi2GetReal(c, cmd, 2, u) == fmi2OK);
            fmi2Integer mode = 0;
            CHECK(fmi2GetInteger(c, &mode_vr, 1, &mode) == fmi2OK);
            avoided |= mode == 1;
            p[2] += 0.02 * u[0] * tan(u[1]) / 2.5;
            p[0] += 0.02 * u[0] * cos(p[2]);
            p[1] += 0.02 * u[0] * sin(p[2]);
        }
        CHECK(avoided);
        fmi2FreeInstance(c);
    }
}

int main(void)
{
    const fmi2CallbackFunctions cb = {logger, calloc, free, NULL, NULL};
    check_refused(&cb);
    fmi2Component a = fmi2Instantiate("a", fmi2CoSimulation, MODEL_GUID, "", &cb, 0, 1);
    fmi2Component b = fmi2Instantiate("b", fmi2CoSimulation, MODEL_GUID, "", &cb, 0, 1);
    CHECK(a && b && a != b);
    check_bad_input(a);
    fmi2FMUstate st = check_steps(a, &cb);
    check_serialized(a, st);
    check_end(a, b);
    check_avoidance_run(&cb);
    fmi2FreeInstance(a);
    fmi2FreeInstance(b);
    fmi2FreeInstance(NULL);
    CHECK(errors_logged >= 12);
    if (failures) {
        fprintf(stderr, "%d check(s) failed\n", failures);
        return 1;
    }
    printf("selftest_fmi(%s): all checks passed, %d errors logged as expected\n",
           MODEL_IDENTIFIER, errors_logged);
    return 0;
}
