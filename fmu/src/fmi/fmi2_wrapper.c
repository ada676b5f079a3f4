/* The FMI 2.0 Co-Simulation wrapper of both FMUs: the fmi2 entry points mapped onto the
 * shared wrapper core (fmu_common.inc: call sequence, range checks, sample grid, FMU state
 * copies) and the importer's callbacks. Every variable is a scalar; value references are
 * the indices into the generated NSB_VARS table. There is no global mutable state: every
 * instance is independent. */

#include <math.h>
#include <stdio.h>
#include <string.h>

#include "fmi2Functions.h"
#include "fmu_common.h"

struct Instance {
    fmi2CallbackFunctions cb;
    char *name;
    ModelScratch *scratch;
    int logging_on;
    int categories; /* bit i: CATEGORIES[i] enabled */
    ModelState *states[MAX_STATES]; /* the FMU states handed out and not freed yet */
    ModelState s;
};

static void inst_emit(Instance *inst, nsb_status status, const char *category, const char *msg)
{
    inst->cb.logger(inst->cb.componentEnvironment, inst->name, (fmi2Status)status, category,
                    "%s", msg);
}

static void *inst_alloc(Instance *inst, size_t bytes)
{
    return inst->cb.allocateMemory(1, bytes); /* calloc semantics: zeroed */
}

static void inst_free(Instance *inst, void *p)
{
    inst->cb.freeMemory(p);
}

#define NSB_STATES_USED (ST_ANY & ~ST_EVENT) /* FMI 2.0 has no event mode in co-simulation */
#include "fmu_common.inc"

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
    return writable(inst, fn, v);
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
    const int mask = category_mask(inst, "fmi2SetDebugLogging", nCategories, categories);
    if (mask < 0) {
        return fmi2Error;
    }
    inst->logging_on = loggingOn != fmi2False;
    inst->categories = mask;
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
    const char *failed = init_instance(inst, instanceName, loggingOn != fmi2False);
    if (failed) {
        functions->logger(functions->componentEnvironment, name, fmi2Error, "logStatusError",
                          "fmi2Instantiate: allocateMemory failed for %s", failed);
        functions->freeMemory(inst);
        return NULL;
    }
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
    free_instance_parts(inst);
    free_fn(inst);
}

FMI_EXPORT fmi2Status fmi2SetupExperiment(fmi2Component c, fmi2Boolean toleranceDefined,
                                          fmi2Real tolerance, fmi2Real startTime,
                                          fmi2Boolean stopTimeDefined, fmi2Real stopTime)
{
    Instance *inst = c;
    (void)toleranceDefined;
    (void)tolerance;
    return (fmi2Status)setup_times(inst, "fmi2SetupExperiment", startTime,
                                   stopTimeDefined != fmi2False, stopTime);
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
    return (fmi2Status)exit_initialization(c, "fmi2ExitInitializationMode", ST_STEP);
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

FMI_EXPORT fmi2Status fmi2GetFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    return (fmi2Status)get_state(c, "fmi2GetFMUstate", "fmi2FreeFMUstate", FMUstate);
}

FMI_EXPORT fmi2Status fmi2SetFMUstate(fmi2Component c, fmi2FMUstate FMUstate)
{
    return (fmi2Status)set_state(c, "fmi2SetFMUstate", FMUstate);
}

FMI_EXPORT fmi2Status fmi2FreeFMUstate(fmi2Component c, fmi2FMUstate *FMUstate)
{
    return (fmi2Status)free_state(c, "fmi2FreeFMUstate", FMUstate);
}

FMI_EXPORT fmi2Status fmi2SerializedFMUstateSize(fmi2Component c, fmi2FMUstate FMUstate,
                                                 size_t *size)
{
    (void)FMUstate;
    return (fmi2Status)serialized_size(c, "fmi2SerializedFMUstateSize", size);
}

FMI_EXPORT fmi2Status fmi2SerializeFMUstate(fmi2Component c, fmi2FMUstate FMUstate,
                                            fmi2Byte serializedState[], size_t size)
{
    return (fmi2Status)serialize_state(c, "fmi2SerializeFMUstate", FMUstate,
                                       (unsigned char *)serializedState, size);
}

FMI_EXPORT fmi2Status fmi2DeSerializeFMUstate(fmi2Component c, const fmi2Byte serializedState[],
                                              size_t size, fmi2FMUstate *FMUstate)
{
    return (fmi2Status)deserialize_state(c, "fmi2DeSerializeFMUstate", "fmi2FreeFMUstate",
                                         (const unsigned char *)serializedState, size,
                                         FMUstate);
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
    return (fmi2Status)do_step(inst, "fmi2DoStep", currentCommunicationPoint,
                               communicationStepSize);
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
