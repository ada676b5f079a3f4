/* A fuzzer of one FMU's FMI 2.0 entry points, compiled together with its sources/all.c
 * under AddressSanitizer and UndefinedBehaviorSanitizer (tests/test_fuzz.py for a smoke,
 * benchmarks/fuzz.py for a long run). Usage: fuzz_fmi SEED CASES.
 *
 * Each case: an instance (its allocator failing now and then), then random calls in random
 * order: setters and getters with valid and invalid value references and values (NaN,
 * infinities, denormals, huge, out of range, in range), the mode changes, steps of random
 * length and at right and wrong communication points, reset, FMU states got, set, freed or
 * left alive, serialized and deserialized with random bytes flipped, and the instance freed.
 * The sanitizers catch memory errors and undefined behaviour; the fuzzer itself checks what
 * the standard and the product promise:
 *   - every fmi2Error (and every fmi2Instantiate that returns NULL) comes with a logger
 *     message;
 *   - after a successful step or initialization, no real output is NaN or infinite;
 *   - a deserialized state with flipped bytes is refused or is a state the FMU runs from.
 * It prints the cases, the calls and the errors seen. */
#include <math.h>
#include <stdarg.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmu_model.h"

#include "fuzz_common.h"

static int fail_alloc_per_mille = 0;

static void *alloc(size_t n, size_t size)
{
    if (pick(1000) < fail_alloc_per_mille) {
        return NULL;
    }
    return calloc(n, size);
}

static void logger(fmi2ComponentEnvironment env, fmi2String name, fmi2Status status,
                   fmi2String category, fmi2String message, ...)
{
    (void)env, (void)name, (void)category;
    char buf[1024];
    va_list ap;
    va_start(ap, message);
    vsnprintf(buf, sizeof buf, message, ap);
    va_end(ap);
    count_message(status >= fmi2Error, buf);
}

static fmi2ValueReference some_vr(void)
{
    return pick(20) ? (fmi2ValueReference)pick(NSB_NVARS)
                    : (fmi2ValueReference)(NSB_NVARS + pick(1000));
}

static void outputs_finite(fmi2Component c, const char *after)
{
    for (int vr = 0; vr < NSB_NVARS; vr++) {
        const nsb_var_info *v = &NSB_VARS[vr];
        if (v->type != NSB_REAL || v->causality != NSB_CAUS_OUTPUT) {
            continue;
        }
        const fmi2ValueReference r = (fmi2ValueReference)vr;
        double x = 0.0;
        if (fmi2GetReal(c, &r, 1, &x) == fmi2OK && !isfinite(x)) {
            fprintf(stderr, "finding: output %s = %g after a successful %s\n", v->name, x,
                    after);
            findings++;
        }
    }
}

/* A running instance for most cases (the step paths get fuzzed): NSbSWR.fmu gets three
 * waypoints ahead, so that the monitor has work. */
static void start_running(fmi2Component c)
{
#ifdef I_wp_count /* NSbSWR.fmu: three waypoints ahead, so that the monitor has work */
    for (int vr = 0; vr < NSB_NVARS; vr++) {
        const nsb_var_info *v = &NSB_VARS[vr];
        const fmi2ValueReference r = (fmi2ValueReference)vr;
        if (strcmp(v->name, "wp.count") == 0) {
            const fmi2Integer three = 3;
            fmi2SetInteger(c, &r, 1, &three);
        }
        for (int w = 1; w < 3; w++) {
            char nx[32], ny[32];
            snprintf(nx, sizeof nx, "wp[%d].x", w);
            snprintf(ny, sizeof ny, "wp[%d].y", w);
            const double x = 10.0 * w, y = pick(3) - 1.0;
            if (strcmp(v->name, nx) == 0) {
                fmi2SetReal(c, &r, 1, &x);
            } else if (strcmp(v->name, ny) == 0) {
                fmi2SetReal(c, &r, 1, &y);
            }
        }
    }
#endif
    fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0);
    fmi2EnterInitializationMode(c);
    fmi2ExitInitializationMode(c);
}

/* A set of a fuzzed value of one type (op 0-2 Real, half the parameter changes skipped so
 * that runs keep going; 3 Integer; 4 Boolean), or the three getters (5). */
static void value_call(fmi2Component c, fmi2ValueReference vr, int op)
{
    if (op <= 2) {
        const double x = vr < NSB_NVARS ? value_for(&NSB_VARS[vr]) : unit();
        if (pick(2) && vr < NSB_NVARS && NSB_VARS[vr].causality == NSB_CAUS_PARAMETER) {
            return; /* half the parameter changes are skipped: runs keep going */
        }
        CALL("fmi2SetReal", fmi2SetReal(c, &vr, 1, &x));
    } else if (op == 3) {
        const fmi2Integer x = pick(4) ? pick(70) - 3 : (fmi2Integer)next();
        CALL("fmi2SetInteger", fmi2SetInteger(c, &vr, 1, &x));
    } else if (op == 4) {
        const fmi2Boolean x = pick(4) ? pick(2) : (fmi2Boolean)pick(100);
        CALL("fmi2SetBoolean", fmi2SetBoolean(c, &vr, 1, &x));
    } else {
        double x;
        fmi2Integer i;
        fmi2Boolean b;
        CALL("fmi2GetReal", fmi2GetReal(c, &vr, 1, &x));
        CALL("fmi2GetInteger", fmi2GetInteger(c, &vr, 1, &i));
        CALL("fmi2GetBoolean", fmi2GetBoolean(c, &vr, 1, &b));
    }
}

/* A state serialized, its bits flipped, deserialized: an accepted one must be a state the
 * FMU runs from. */
static void flipped_state(fmi2Component c, fmi2FMUstate states[4], double *t)
{
    fmi2FMUstate s = states[pick(4)];
    size_t size = 0;
    if (!s || fmi2SerializedFMUstateSize(c, s, &size) != fmi2OK || size == 0) {
        return;
    }
    fmi2Byte *bytes = malloc(size);
    if (CALL("fmi2SerializeFMUstate", fmi2SerializeFMUstate(c, s, bytes, size)) == fmi2OK) {
        flip_bits((unsigned char *)bytes, size);
        fmi2FMUstate d = NULL;
        if (CALL("fmi2DeSerializeFMUstate",
                 fmi2DeSerializeFMUstate(c, bytes, size, &d)) == fmi2OK) {
            /* accepted: it must be a state the FMU runs from */
            if (CALL("fmi2SetFMUstate", fmi2SetFMUstate(c, d)) == fmi2OK) {
                fmi2Real tt = 0.0;
                if (fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &tt) == fmi2OK) {
                    *t = tt;
                    if (CALL("fmi2DoStep", fmi2DoStep(c, *t, 0.02, fmi2True)) <=
                        fmi2Warning) {
                        *t += 0.02;
                    }
                }
            }
            CALL("fmi2FreeFMUstate", fmi2FreeFMUstate(c, &d));
        }
    }
    free(bytes);
}

/* One fuzzed call on c (t: the FMU's time as the fuzzer knows it). */
static void one_call(fmi2Component c, fmi2FMUstate states[4], double *t)
{
    const fmi2ValueReference vr = some_vr();
    const int op = pick(16);
    if (op <= 5) {
        value_call(c, vr, op);
    } else if (op == 6) {
        CALL("fmi2SetupExperiment", fmi2SetupExperiment(c, fmi2False, 0.0, 0.0, fmi2False, 0.0));
        CALL("fmi2EnterInitializationMode", fmi2EnterInitializationMode(c));
    } else if (op == 7) {
        if (CALL("fmi2ExitInitializationMode", fmi2ExitInitializationMode(c)) <= fmi2Warning) {
            outputs_finite(c, "fmi2ExitInitializationMode");
            *t = 0.0;
        }
    } else if (op <= 10) {
        const double h = pick(5) ? 0.005 * (1 + pick(20)) : (pick(2) ? -0.02 : 1e9);
        const double at = pick(8) ? *t : *t + 1.0;
        if (CALL("fmi2DoStep", fmi2DoStep(c, at, h, fmi2True)) <= fmi2Warning) {
            outputs_finite(c, "fmi2DoStep");
            *t = at + h;
            steps_ok++;
        }
    } else if (op == 11) {
        fmi2FMUstate *s = &states[pick(4)];
        CALL("fmi2GetFMUstate", fmi2GetFMUstate(c, s));
    } else if (op == 12) {
        fmi2FMUstate s = states[pick(4)];
        if (s && CALL("fmi2SetFMUstate", fmi2SetFMUstate(c, s)) == fmi2OK) {
            fmi2Real tt;
            *t = fmi2GetRealStatus(c, fmi2LastSuccessfulTime, &tt) == fmi2OK ? tt : *t;
        }
    } else if (op == 13) {
        fmi2FMUstate *s = &states[pick(4)];
        CALL("fmi2FreeFMUstate", fmi2FreeFMUstate(c, s));
    } else if (op == 14) {
        flipped_state(c, states, t);
    } else if (pick(3) == 0) {
        CALL("fmi2Reset", fmi2Reset(c));
        *t = 0.0;
    } else {
        CALL("fmi2Terminate", fmi2Terminate(c));
    }
}

static void one_case(int id)
{
    const fmi2CallbackFunctions cb = {logger, alloc, free, NULL, NULL};
    fail_alloc_per_mille = pick(4) == 0 ? 300 : 0;
    const long before = errors_logged;
    fmi2Component c = fmi2Instantiate("fuzz", fmi2CoSimulation, MODEL_GUID, "", &cb, 0, 1);
    calls++;
    if (!c) {
        if (errors_logged == before) {
            fprintf(stderr, "finding: case %d: fmi2Instantiate returned NULL silently\n", id);
            findings++;
        }
        return;
    }
    fmi2FMUstate states[4] = {NULL, NULL, NULL, NULL};
    double t = 0.0;
    if (pick(3)) {
        start_running(c);
    }
    const int n = 20 + pick(60);
    for (int k = 0; k < n; k++) {
        one_call(c, states, &t);
    }
    if (pick(2)) { /* or leave them to fmi2FreeInstance */
        for (int s = 0; s < 4; s++) {
            CALL("fmi2FreeFMUstate", fmi2FreeFMUstate(c, &states[s]));
        }
    }
    fmi2FreeInstance(c);
}

int main(int argc, char **argv)
{
    return fuzz_main(argc, argv, "fuzz_fmi", one_case);
}
