/* A fuzzer of one FMI 3.0 FMU's entry points, compiled together with its sources/all.c
 * under AddressSanitizer and UndefinedBehaviorSanitizer (tests/test_fuzz.py for a smoke,
 * benchmarks/fuzz.py for a long run). Usage: fuzz_fmi3 SEED CASES.
 *
 * Each case: an instance (with or without event mode, with or without a logger), then
 * random calls in random order: the array getters and setters with valid and invalid value
 * references, right and wrong nValues, and values of every kind (NaN, infinities, denormals,
 * huge, out of range, in range) per element; the other types' getters and setters; the
 * mode changes (initialization, event and step mode); steps of random length at right and
 * wrong communication points; the functions not provided; reset and terminate; FMU states
 * got, set, freed or left alive, serialized and deserialized with random bytes flipped;
 * and the instance freed. Besides what the sanitizers catch, it checks:
 *   - every fmi3Error with a logger comes with a message;
 *   - a getter writes no element past the nValues it was given;
 *   - after a successful step or initialization, no Float64 output is NaN or infinite;
 *   - a deserialized state with flipped bytes is refused or is a state the FMU runs from.
 * It prints the cases, the calls and the errors seen. */
#include <math.h>
#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fmu_model.h"

#include "fuzz_common.h"

#define MAX_VALUES 512 /* room for two of the largest arrays and a wrong count */
#define GUARD 8        /* elements past nValues that must stay untouched */
#define CANARY 12345.5

static void logger(fmi3InstanceEnvironment env, fmi3Status status, fmi3String category,
                   fmi3String message)
{
    (void)env, (void)category;
    count_message(status >= fmi3Error, message ? message : "");
}

/* A value reference: mostly one of the FMU's, sometimes past the end. */
static fmi3ValueReference some_vr(void)
{
    return pick(20) ? (fmi3ValueReference)pick(NSB_NVARS3)
                    : (fmi3ValueReference)(NSB_NVARS3 + pick(1000));
}

static int count_of(fmi3ValueReference vr)
{
    return vr < NSB_NVARS3 ? NSB_VARS3[vr].count : 1;
}

/* The element table entry of element e of vr (NULL for time or an unknown vr). */
static const nsb_var_info *elem(fmi3ValueReference vr, int e)
{
    return vr > 0 && vr < NSB_NVARS3 ? &NSB_VARS[NSB_VARS3[vr].first + e] : NULL;
}

/* 1-2 value references and the nValues to pass: their total, or now and then wrong. */
static size_t refs(fmi3ValueReference vr[2], size_t *nvr)
{
    *nvr = 1 + (size_t)pick(2);
    size_t total = 0;
    for (size_t k = 0; k < *nvr; k++) {
        vr[k] = some_vr();
        total += (size_t)count_of(vr[k]);
    }
    if (pick(6) == 0) {
        total = (size_t)pick(70);
    }
    return total < MAX_VALUES - GUARD ? total : MAX_VALUES - GUARD;
}

static void guard_intact(const double *v, size_t n, const char *what)
{
    for (size_t k = n; k < n + GUARD; k++) {
        if (v[k] != CANARY) {
            fprintf(stderr, "finding: %s wrote past nValues = %zu\n", what, n);
            findings++;
            return;
        }
    }
}

static void outputs_finite(fmi3Instance c, const char *after)
{
    static double x[MAX_VALUES];
    for (int vr = 1; vr < NSB_NVARS3; vr++) {
        const nsb_var_info *v = elem((fmi3ValueReference)vr, 0);
        if (v->type != NSB_REAL || v->causality != NSB_CAUS_OUTPUT) {
            continue;
        }
        const fmi3ValueReference r = (fmi3ValueReference)vr;
        const size_t n = (size_t)NSB_VARS3[vr].count;
        if (fmi3GetFloat64(c, &r, 1, x, n) != fmi3OK) {
            continue;
        }
        for (size_t k = 0; k < n; k++) {
            if (!isfinite(x[k])) {
                fprintf(stderr, "finding: output %s[%zu] = %g after a successful %s\n",
                        NSB_VARS3[vr].name, k, x[k], after);
                findings++;
            }
        }
    }
}

/* NSbSWR.fmu: three waypoints ahead, so that the monitor has work. */
static void some_waypoints(fmi3Instance c)
{
    for (int vr = 1; vr < NSB_NVARS3; vr++) {
        const fmi3ValueReference r = (fmi3ValueReference)vr;
        if (strcmp(NSB_VARS3[vr].name, "wp.count") == 0) {
            const fmi3Int32 three = 3;
            fmi3SetInt32(c, &r, 1, &three, 1);
        } else if (strcmp(NSB_VARS3[vr].name, "wp.y") == 0) {
            static double y[MAX_VALUES];
            for (int k = 0; k < NSB_VARS3[vr].count; k++) {
                y[k] = k < 3 ? pick(3) - 1.0 : 0.0;
            }
            fmi3SetFloat64(c, &r, 1, y, (size_t)NSB_VARS3[vr].count);
        }
    }
}

/* Random values for the elements of vr[0..nvr) (n in total), element by element. */
static void fill_values(const fmi3ValueReference vr[], size_t nvr, double *v, size_t n)
{
    size_t j = 0;
    for (size_t k = 0; k < nvr && j < n; k++) {
        for (int e = 0; e < count_of(vr[k]) && j < n; e++) {
            const nsb_var_info *info = elem(vr[k], e);
            v[j++] = info ? value_for(info) : unit();
        }
    }
    while (j < n) {
        v[j++] = unit();
    }
}

/* One case's instance as the fuzzer knows it: quiet without a logger (no message can
 * come), its stored states and its time. */
typedef struct {
    fmi3Instance c;
    long quiet;
    fmi3FMUState states[4];
    double t;
} fz_case;

#define CHECKED(what, expr) (f->quiet ? (calls++, (int)(expr)) : CALL(what, expr))

/* A set of fuzzed values of one type (op 0-2 Float64, half the parameter changes skipped
 * so that runs keep going; 3 Int32; 4 Boolean), or the three getters with a canary past
 * nValues (5). */
static void value_call(fz_case *f, int op)
{
    static double v[MAX_VALUES];
    static fmi3Int32 iv[MAX_VALUES];
    static fmi3Boolean bv[MAX_VALUES];
    fmi3Instance c = f->c;
    fmi3ValueReference vr[2];
    size_t nvr = 0;
    if (op <= 2) {
        const size_t nv = refs(vr, &nvr);
        const nsb_var_info *e0 = elem(vr[0], 0);
        if (pick(2) && e0 && e0->causality == NSB_CAUS_PARAMETER) {
            return; /* half the parameter changes are skipped: runs keep going */
        }
        fill_values(vr, nvr, v, nv);
        CHECKED("fmi3SetFloat64", fmi3SetFloat64(c, vr, nvr, v, nv));
    } else if (op == 3) {
        const size_t nv = refs(vr, &nvr);
        for (size_t j = 0; j < nv; j++) {
            iv[j] = pick(4) ? pick(70) - 3 : (fmi3Int32)next();
        }
        CHECKED("fmi3SetInt32", fmi3SetInt32(c, vr, nvr, iv, nv));
    } else if (op == 4) {
        const size_t nv = refs(vr, &nvr);
        for (size_t j = 0; j < nv; j++) {
            bv[j] = pick(2);
        }
        CHECKED("fmi3SetBoolean", fmi3SetBoolean(c, vr, nvr, bv, nv));
    } else {
        const size_t nv = refs(vr, &nvr);
        for (size_t j = 0; j < nv + GUARD; j++) {
            v[j] = CANARY;
        }
        CHECKED("fmi3GetFloat64", fmi3GetFloat64(c, vr, nvr, v, nv));
        guard_intact(v, nv, "fmi3GetFloat64");
        CHECKED("fmi3GetInt32", fmi3GetInt32(c, vr, nvr, iv, nv));
        CHECKED("fmi3GetBoolean", fmi3GetBoolean(c, vr, nvr, bv, nv));
    }
}

/* The types this FMU has no variable of, and what it does not provide. */
static void refused_call(fz_case *f)
{
    static double v[MAX_VALUES];
    fmi3Instance c = f->c;
    fmi3ValueReference vr[2];
    vr[0] = some_vr();
    const size_t none = (size_t)pick(2);
    fmi3UInt64 u = 0;
    fmi3Clock clk = fmi3False;
    CHECKED("fmi3GetUInt64", fmi3GetUInt64(c, vr, none, &u, none));
    CHECKED("fmi3GetClock", fmi3GetClock(c, vr, none, &clk));
    CHECKED("fmi3SetFloat32", fmi3SetFloat32(c, vr, none, (const fmi3Float32[]){1}, none));
    CHECKED("fmi3EnterConfigurationMode", fmi3EnterConfigurationMode(c));
    CHECKED("fmi3GetOutputDerivatives",
            fmi3GetOutputDerivatives(c, vr, 1, (const fmi3Int32[]){1}, v, 1));
}

/* Initialization (7, 8), event mode and back (9). */
static void mode_call(fz_case *f, int op)
{
    fmi3Instance c = f->c;
    if (op == 7) {
        CHECKED("fmi3EnterInitializationMode",
                fmi3EnterInitializationMode(c, fmi3False, 0.0, pick(8) ? 0.0 : NAN,
                                            fmi3False, 0.0));
    } else if (op == 8) {
        if (CHECKED("fmi3ExitInitializationMode", fmi3ExitInitializationMode(c)) <=
            fmi3Warning) {
            outputs_finite(c, "fmi3ExitInitializationMode");
            f->t = 0.0;
        }
    } else {
        fmi3Boolean fl[5];
        double next_t;
        switch (pick(3)) {
        case 0: CHECKED("fmi3EnterEventMode", fmi3EnterEventMode(c)); break;
        case 1:
            CHECKED("fmi3UpdateDiscreteStates",
                    fmi3UpdateDiscreteStates(c, &fl[0], &fl[1], &fl[2], &fl[3], &fl[4], &next_t));
            break;
        default: CHECKED("fmi3EnterStepMode", fmi3EnterStepMode(c)); break;
        }
    }
}

/* A step of a fuzzed size from the fuzzer's time (or a wrong one); its flags checked. */
static void step_call(fz_case *f)
{
    fmi3Instance c = f->c;
    const double h = pick(5) ? 0.005 * (1 + pick(20)) : (pick(2) ? -0.02 : 1e9);
    const double at = pick(8) ? f->t : f->t + 1.0;
    fmi3Boolean ev = fmi3True, term = fmi3True, early = fmi3True;
    double last = -1.0;
    if (CHECKED("fmi3DoStep", fmi3DoStep(c, at, h, fmi3True, &ev, &term, &early,
                                          &last)) <= fmi3Warning) {
        outputs_finite(c, "fmi3DoStep");
        f->t = at + h;
        steps_ok++;
        if (ev || term || early || fabs(last - f->t) > 1e-9 * (1.0 + fabs(f->t))) {
            fprintf(stderr, "finding: fmi3DoStep's flags or lastSuccessfulTime\n");
            findings++;
        }
    }
}

/* A state serialized, its bits flipped, deserialized, run from if accepted. */
static void flipped_state(fz_case *f)
{
    fmi3Instance c = f->c;
    fmi3FMUState s = f->states[pick(4)];
    size_t size = 0;
    if (!s || fmi3SerializedFMUStateSize(c, s, &size) != fmi3OK || size == 0) {
        return;
    }
    fmi3Byte *bytes = malloc(size);
    if (CHECKED("fmi3SerializeFMUState", fmi3SerializeFMUState(c, s, bytes, size)) ==
        fmi3OK) {
        flip_bits((unsigned char *)bytes, size);
        fmi3FMUState d = NULL;
        if (CHECKED("fmi3DeserializeFMUState",
                    fmi3DeserializeFMUState(c, bytes, size, &d)) == fmi3OK) {
            const fmi3ValueReference tv = 0;
            double tt = 0.0;
            if (CHECKED("fmi3SetFMUState", fmi3SetFMUState(c, d)) == fmi3OK &&
                fmi3GetFloat64(c, &tv, 1, &tt, 1) == fmi3OK) {
                fmi3Boolean ev, term, early;
                double last;
                f->t = tt;
                if (CHECKED("fmi3DoStep", fmi3DoStep(c, f->t, 0.02, fmi3True, &ev, &term,
                                                      &early, &last)) <= fmi3Warning) {
                    f->t += 0.02;
                }
            }
            CHECKED("fmi3FreeFMUState", fmi3FreeFMUState(c, &d));
        }
    }
    free(bytes);
}

/* Take (13), set (14), free (15) or flip (16) a stored state. */
static void state_call(fz_case *f, int op)
{
    fmi3Instance c = f->c;
    if (op == 13) {
        CHECKED("fmi3GetFMUState", fmi3GetFMUState(c, &f->states[pick(4)]));
    } else if (op == 14) {
        fmi3FMUState s = f->states[pick(4)];
        const fmi3ValueReference tv = 0;
        if (s && CHECKED("fmi3SetFMUState", fmi3SetFMUState(c, s)) == fmi3OK) {
            double tt;
            f->t = fmi3GetFloat64(c, &tv, 1, &tt, 1) == fmi3OK ? tt : f->t;
        }
    } else if (op == 15) {
        CHECKED("fmi3FreeFMUState", fmi3FreeFMUState(c, &f->states[pick(4)]));
    } else {
        flipped_state(f);
    }
}

/* One fuzzed call. */
static void one_call(fz_case *f)
{
    fmi3Instance c = f->c;
    const int op = pick(18);
    if (op <= 5) {
        value_call(f, op);
    } else if (op == 6) {
        refused_call(f);
    } else if (op <= 9) {
        mode_call(f, op);
    } else if (op <= 12) {
        step_call(f);
    } else if (op <= 16) {
        state_call(f, op);
    } else {
        if (pick(3) == 0) {
            CHECKED("fmi3Reset", fmi3Reset(c));
            f->t = 0.0;
        } else {
            CHECKED("fmi3Terminate", fmi3Terminate(c));
        }
    }
}

static void one_case(int id)
{
    const int with_logger = pick(8) != 0, event_mode = pick(3) == 0;
    const long before = errors_logged;
    fmi3Instance c = fmi3InstantiateCoSimulation("fuzz", MODEL_GUID, "", fmi3False, fmi3True,
                                                 event_mode, fmi3False, NULL, 0, NULL,
                                                 with_logger ? logger : NULL, NULL);
    calls++;
    if (!c) {
        if (with_logger && errors_logged == before) {
            fprintf(stderr, "finding: case %d: fmi3InstantiateCoSimulation returned NULL "
                    "silently\n", id);
            findings++;
        }
        return;
    }
    fz_case fc = {c, with_logger ? 0 : 1, {NULL, NULL, NULL, NULL}, 0.0};
    if (pick(3)) { /* most cases start from a running instance: the step paths get fuzzed */
        fmi3EnterInitializationMode(c, fmi3False, 0.0, 0.0, fmi3False, 0.0);
        some_waypoints(c);
        fmi3ExitInitializationMode(c);
        if (event_mode) {
            fmi3EnterStepMode(c);
        }
    }
    const int n = 20 + pick(60);
    for (int k = 0; k < n; k++) {
        one_call(&fc);
    }
    if (pick(2)) { /* or leave them to fmi3FreeInstance */
        for (int s = 0; s < 4; s++) {
            fmi3FreeFMUState(c, &fc.states[s]);
        }
    }
    fmi3FreeInstance(c);
}

#undef CHECKED

int main(int argc, char **argv)
{
    return fuzz_main(argc, argv, "fuzz_fmi3", one_case);
}
