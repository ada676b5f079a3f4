/* The FMI 3.0 Co-Simulation wrapper of both FMUs: the fmi3 entry points mapped onto the
 * shared wrapper core (fmu_common.inc), the same model and the same storage as the FMI 2.0
 * FMU. What differs is the interface:
 *
 * - value reference 0 is the independent variable `time`; each slot group's field of the
 *   FMI 2.0 FMU (obs[0..15].x ...) is one array variable (obs.x) of fixed size, its
 *   elements checked one by one as the FMI 2.0 setters check the scalars (an error names
 *   the element, e.g. 'obs[3].x');
 * - Float64, Int32 and Boolean variables only; the other types' getters and setters accept
 *   an empty call and refuse any value reference;
 * - no event mode is needed (hasEventMode="false"), but an importer that instantiates with
 *   eventModeUsed passes through an event mode in which nothing ever happens;
 * - memory comes from the C library (FMI 3.0 has no allocation callbacks), messages go to
 *   the importer's logMessage callback (none given: nothing is logged).
 *
 * Every function that is not provided (Model Exchange, Scheduled Execution, clocks,
 * derivatives, configuration mode) exists, logs why and returns fmi3Error. No global
 * mutable state: every instance is independent. */

#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "fmi3Functions.h"
#include "fmu_common.h"

struct Instance {
    fmi3InstanceEnvironment env;
    fmi3LogMessageCallback logger;
    int event_mode_used;
    char *name;
    ModelScratch *scratch;
    int logging_on;
    int categories; /* bit i: CATEGORIES[i] enabled */
    ModelState *states[MAX_STATES]; /* the FMU states handed out and not freed yet */
    ModelState s;
};

static void inst_emit(Instance *inst, nsb_status status, const char *category, const char *msg)
{
    if (inst->logger) {
        inst->logger(inst->env, (fmi3Status)status, category, msg);
    }
}

static void *inst_alloc(Instance *inst, size_t bytes)
{
    (void)inst;
    return calloc(1, bytes);
}

static void inst_free(Instance *inst, void *p)
{
    (void)inst;
    free(p);
}

#include "fmu_common.inc"

static const char *const TYPE_NAMES[] = {"Float64", "Int32", "Boolean"};

/* The element table entry of the first element of FMI 3.0 variable vr (> 0). */
static const nsb_var_info *elem0(fmi3ValueReference vr)
{
    return &NSB_VARS[NSB_VARS3[vr].first];
}

/* Check a getter's or setter's value references: known, of the type, writable (setters),
 * and nValues equal to their elements in total. Logs what is wrong. */
static int check_refs(Instance *inst, const char *fn, const fmi3ValueReference vr[], size_t nvr,
                      const void *values, size_t nValues, int type, int for_set)
{
    if (nvr > 0 && (!vr || !values)) {
        ERR(inst, "%s: expected non-NULL valueReferences and values arrays for "
            "nValueReferences = %zu", fn, nvr);
        return 0;
    }
    size_t total = 0;
    for (size_t k = 0; k < nvr; k++) {
        if (vr[k] >= NSB_NVARS3) {
            ERR(inst, "%s: expected a value reference < %d but was %u", fn, NSB_NVARS3, vr[k]);
            return 0;
        }
        const int vtype = vr[k] == 0 ? NSB_REAL : elem0(vr[k])->type;
        if (vtype != type) {
            ERR(inst, "%s: value reference %u ('%s') is a %s, not a %s", fn, vr[k],
                NSB_VARS3[vr[k]].name, TYPE_NAMES[vtype], TYPE_NAMES[type]);
            return 0;
        }
        if (for_set && vr[k] == 0) {
            ERR(inst, "%s: 'time' is the independent variable and cannot be set", fn);
            return 0;
        }
        if (for_set && !writable(inst, fn, elem0(vr[k]))) {
            return 0;
        }
        total += (size_t)NSB_VARS3[vr[k]].count;
    }
    if (total != nValues) {
        ERR(inst, "%s: expected nValues = %zu (the elements of the %zu value references) but "
            "was %zu", fn, total, nvr, nValues);
        return 0;
    }
    return 1;
}

/* ---------------------------------------------------------------- common functions */

FMI_EXPORT const char *fmi3GetVersion(void)
{
    return fmi3Version;
}

FMI_EXPORT fmi3Status fmi3SetDebugLogging(fmi3Instance instance, fmi3Boolean loggingOn,
                                          size_t nCategories, const fmi3String categories[])
{
    Instance *inst = instance;
    if (!allowed(inst, "fmi3SetDebugLogging", ST_ANY)) {
        return fmi3Error;
    }
    const int mask = category_mask(inst, "fmi3SetDebugLogging", nCategories, categories);
    if (mask < 0) {
        return fmi3Error;
    }
    inst->logging_on = loggingOn;
    inst->categories = mask;
    return fmi3OK;
}

static void tell(fmi3InstanceEnvironment env, fmi3LogMessageCallback logger, const char *msg)
{
    if (logger) {
        logger(env, fmi3Error, "logStatusError", msg);
    }
}

FMI_EXPORT fmi3Instance fmi3InstantiateCoSimulation(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3Boolean eventModeUsed,
    fmi3Boolean earlyReturnAllowed, const fmi3ValueReference requiredIntermediateVariables[],
    size_t nRequiredIntermediateVariables, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3IntermediateUpdateCallback intermediateUpdate)
{
    (void)resourcePath, (void)visible, (void)earlyReturnAllowed; /* never returns early */
    (void)requiredIntermediateVariables, (void)intermediateUpdate;
    char msg[256];
    if (!instanceName || !*instanceName) {
        tell(instanceEnvironment, logMessage,
             "fmi3InstantiateCoSimulation: expected a non-empty instanceName");
        return NULL;
    }
    if (!instantiationToken || strcmp(instantiationToken, MODEL_GUID) != 0) {
        snprintf(msg, sizeof msg, "fmi3InstantiateCoSimulation: expected the instantiation "
                 "token %s but was %s", MODEL_GUID,
                 instantiationToken ? instantiationToken : "(null)");
        tell(instanceEnvironment, logMessage, msg);
        return NULL;
    }
    if (nRequiredIntermediateVariables > 0) {
        tell(instanceEnvironment, logMessage,
             "fmi3InstantiateCoSimulation: " MODEL_IDENTIFIER " provides no intermediate "
             "update (providesIntermediateUpdate=false), so no intermediate variables");
        return NULL;
    }
    Instance *inst = calloc(1, sizeof *inst);
    if (!inst) {
        snprintf(msg, sizeof msg, "fmi3InstantiateCoSimulation: out of memory for the "
                 "instance (%zu bytes)", sizeof *inst);
        tell(instanceEnvironment, logMessage, msg);
        return NULL;
    }
    inst->env = instanceEnvironment;
    inst->logger = logMessage;
    inst->event_mode_used = eventModeUsed;
    const char *failed = init_instance(inst, instanceName, loggingOn);
    if (failed) {
        snprintf(msg, sizeof msg, "fmi3InstantiateCoSimulation: out of memory for %s", failed);
        tell(instanceEnvironment, logMessage, msg);
        free(inst);
        return NULL;
    }
    set_defaults(&inst->s);
    return inst;
}

FMI_EXPORT fmi3Instance fmi3InstantiateModelExchange(fmi3String instanceName,
                                                     fmi3String instantiationToken,
                                                     fmi3String resourcePath,
                                                     fmi3Boolean visible, fmi3Boolean loggingOn,
                                                     fmi3InstanceEnvironment instanceEnvironment,
                                                     fmi3LogMessageCallback logMessage)
{
    (void)instanceName, (void)instantiationToken, (void)resourcePath, (void)visible;
    (void)loggingOn;
    tell(instanceEnvironment, logMessage, "fmi3InstantiateModelExchange: " MODEL_IDENTIFIER
         " is a Co-Simulation FMU only; use fmi3InstantiateCoSimulation");
    return NULL;
}

FMI_EXPORT fmi3Instance fmi3InstantiateScheduledExecution(
    fmi3String instanceName, fmi3String instantiationToken, fmi3String resourcePath,
    fmi3Boolean visible, fmi3Boolean loggingOn, fmi3InstanceEnvironment instanceEnvironment,
    fmi3LogMessageCallback logMessage, fmi3ClockUpdateCallback clockUpdate,
    fmi3LockPreemptionCallback lockPreemption, fmi3UnlockPreemptionCallback unlockPreemption)
{
    (void)instanceName, (void)instantiationToken, (void)resourcePath, (void)visible;
    (void)loggingOn, (void)clockUpdate, (void)lockPreemption, (void)unlockPreemption;
    tell(instanceEnvironment, logMessage, "fmi3InstantiateScheduledExecution: "
         MODEL_IDENTIFIER " is a Co-Simulation FMU only; use fmi3InstantiateCoSimulation");
    return NULL;
}

FMI_EXPORT void fmi3FreeInstance(fmi3Instance instance)
{
    Instance *inst = instance;
    if (!inst) {
        return;
    }
    free_instance_parts(inst);
    free(inst);
}

FMI_EXPORT fmi3Status fmi3EnterInitializationMode(fmi3Instance instance,
                                                  fmi3Boolean toleranceDefined,
                                                  fmi3Float64 tolerance, fmi3Float64 startTime,
                                                  fmi3Boolean stopTimeDefined,
                                                  fmi3Float64 stopTime)
{
    Instance *inst = instance;
    (void)toleranceDefined, (void)tolerance;
    if (setup_times(inst, "fmi3EnterInitializationMode", startTime, stopTimeDefined,
                    stopTime) != NSB_OK) {
        return fmi3Error;
    }
    inst->s.state = ST_INIT;
    return fmi3OK;
}

FMI_EXPORT fmi3Status fmi3ExitInitializationMode(fmi3Instance instance)
{
    const Instance *inst = instance; /* NULL: exit_initialization refuses it */
    return (fmi3Status)exit_initialization(instance, "fmi3ExitInitializationMode",
                                           inst && inst->event_mode_used ? ST_EVENT : ST_STEP);
}

FMI_EXPORT fmi3Status fmi3EnterEventMode(fmi3Instance instance)
{
    Instance *inst = instance;
    if (!allowed(inst, "fmi3EnterEventMode", ST_STEP)) {
        return fmi3Error;
    }
    if (!inst->event_mode_used) {
        ERR(inst, "fmi3EnterEventMode: the instance was created with eventModeUsed = false");
        return fmi3Error;
    }
    inst->s.state = ST_EVENT;
    return fmi3OK;
}

FMI_EXPORT fmi3Status fmi3EnterStepMode(fmi3Instance instance)
{
    Instance *inst = instance;
    if (!allowed(inst, "fmi3EnterStepMode", ST_EVENT)) {
        return fmi3Error;
    }
    inst->s.state = ST_STEP;
    return fmi3OK;
}

FMI_EXPORT fmi3Status fmi3UpdateDiscreteStates(fmi3Instance instance,
                                               fmi3Boolean *discreteStatesNeedUpdate,
                                               fmi3Boolean *terminateSimulation,
                                               fmi3Boolean *nominalsOfContinuousStatesChanged,
                                               fmi3Boolean *valuesOfContinuousStatesChanged,
                                               fmi3Boolean *nextEventTimeDefined,
                                               fmi3Float64 *nextEventTime)
{
    Instance *inst = instance;
    if (!allowed(inst, "fmi3UpdateDiscreteStates", ST_EVENT)) {
        return fmi3Error;
    }
    fmi3Boolean *flags[] = {discreteStatesNeedUpdate, terminateSimulation,
                            nominalsOfContinuousStatesChanged, valuesOfContinuousStatesChanged,
                            nextEventTimeDefined};
    for (size_t k = 0; k < sizeof flags / sizeof flags[0]; k++) {
        if (flags[k]) {
            *flags[k] = fmi3False; /* no events: nothing to update, no next event */
        }
    }
    if (nextEventTime) {
        *nextEventTime = 0.0;
    }
    return fmi3OK;
}

FMI_EXPORT fmi3Status fmi3Terminate(fmi3Instance instance)
{
    Instance *inst = instance;
    if (!allowed(inst, "fmi3Terminate", ST_STEP | ST_EVENT | ST_ERROR)) {
        return fmi3Error;
    }
    inst->s.state = ST_TERMINATED;
    return fmi3OK;
}

FMI_EXPORT fmi3Status fmi3Reset(fmi3Instance instance)
{
    Instance *inst = instance;
    if (!allowed(inst, "fmi3Reset", ST_ANY)) {
        return fmi3Error;
    }
    set_defaults(&inst->s);
    return fmi3OK;
}

/* ---------------------------------------------------------------- getters and setters */

/* The elements of a getter's or setter's value references in order, one at a time:
 * NSB_VARS indices, TIME_ELEM for the independent variable. */
typedef struct {
    const fmi3ValueReference *vr;
    size_t nvr, k;
    int e;
} elem_iter;

#define TIME_ELEM (-1)
#define NO_ELEM (-2)

static int next_elem(elem_iter *it)
{
    while (it->k < it->nvr) {
        const fmi3ValueReference vr = it->vr[it->k];
        if (it->e < NSB_VARS3[vr].count) {
            const int e = it->e++;
            return vr == 0 ? TIME_ELEM : NSB_VARS3[vr].first + e;
        }
        it->k++;
        it->e = 0;
    }
    return NO_ELEM;
}

/* The common entry of the array getters and setters: state, references, nValues. */
static int access_ok(Instance *inst, const char *fn, const fmi3ValueReference vr[], size_t nvr,
                     const void *values, size_t nValues, int type, int for_set)
{
    return allowed(inst, fn, for_set ? MASK_SET : MASK_GET) &&
           check_refs(inst, fn, vr, nvr, values, nValues, type, for_set);
}

FMI_EXPORT fmi3Status fmi3GetFloat64(fmi3Instance instance,
                                     const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, fmi3Float64 values[],
                                     size_t nValues)
{
    Instance *inst = instance;
    if (!access_ok(inst, "fmi3GetFloat64", valueReferences, nValueReferences, values, nValues,
                   NSB_REAL, 0)) {
        return fmi3Error;
    }
    elem_iter it = {valueReferences, nValueReferences, 0, 0};
    for (int ix, j = 0; (ix = next_elem(&it)) != NO_ELEM; j++) {
        values[j] = ix == TIME_ELEM ? current_time(&inst->s) : inst->s.r[NSB_VARS[ix].index];
    }
    return fmi3OK;
}

FMI_EXPORT fmi3Status fmi3GetInt32(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3Int32 values[], size_t nValues)
{
    Instance *inst = instance;
    if (!access_ok(inst, "fmi3GetInt32", valueReferences, nValueReferences, values, nValues,
                   NSB_INTEGER, 0)) {
        return fmi3Error;
    }
    elem_iter it = {valueReferences, nValueReferences, 0, 0};
    for (int ix, j = 0; (ix = next_elem(&it)) != NO_ELEM; j++) {
        values[j] = inst->s.i[NSB_VARS[ix].index];
    }
    return fmi3OK;
}

FMI_EXPORT fmi3Status fmi3GetBoolean(fmi3Instance instance,
                                     const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, fmi3Boolean values[],
                                     size_t nValues)
{
    Instance *inst = instance;
    if (!access_ok(inst, "fmi3GetBoolean", valueReferences, nValueReferences, values, nValues,
                   NSB_BOOLEAN, 0)) {
        return fmi3Error;
    }
    elem_iter it = {valueReferences, nValueReferences, 0, 0};
    for (int ix, j = 0; (ix = next_elem(&it)) != NO_ELEM; j++) {
        values[j] = inst->s.b[NSB_VARS[ix].index] != 0;
    }
    return fmi3OK;
}

/* Setters validate every element (as the FMI 2.0 setters check each scalar), then commit:
 * all or nothing. */
FMI_EXPORT fmi3Status fmi3SetFloat64(fmi3Instance instance,
                                     const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, const fmi3Float64 values[],
                                     size_t nValues)
{
    Instance *inst = instance;
    static const char FN[] = "fmi3SetFloat64";
    if (!access_ok(inst, FN, valueReferences, nValueReferences, values, nValues, NSB_REAL, 1)) {
        return fmi3Error;
    }
    elem_iter it = {valueReferences, nValueReferences, 0, 0};
    for (int ix, j = 0; (ix = next_elem(&it)) != NO_ELEM; j++) {
        if (!in_range(inst, FN, &NSB_VARS[ix], values[j])) {
            return fmi3Error;
        }
    }
    it = (elem_iter){valueReferences, nValueReferences, 0, 0};
    for (int ix, j = 0; (ix = next_elem(&it)) != NO_ELEM; j++) {
        inst->s.r[NSB_VARS[ix].index] = values[j];
    }
    return fmi3OK;
}

FMI_EXPORT fmi3Status fmi3SetInt32(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3Int32 values[],
                                   size_t nValues)
{
    Instance *inst = instance;
    static const char FN[] = "fmi3SetInt32";
    if (!access_ok(inst, FN, valueReferences, nValueReferences, values, nValues, NSB_INTEGER,
                   1)) {
        return fmi3Error;
    }
    elem_iter it = {valueReferences, nValueReferences, 0, 0};
    for (int ix, j = 0; (ix = next_elem(&it)) != NO_ELEM; j++) {
        if (!in_range(inst, FN, &NSB_VARS[ix], (double)values[j])) {
            return fmi3Error;
        }
    }
    it = (elem_iter){valueReferences, nValueReferences, 0, 0};
    for (int ix, j = 0; (ix = next_elem(&it)) != NO_ELEM; j++) {
        inst->s.i[NSB_VARS[ix].index] = values[j];
    }
    return fmi3OK;
}

FMI_EXPORT fmi3Status fmi3SetBoolean(fmi3Instance instance,
                                     const fmi3ValueReference valueReferences[],
                                     size_t nValueReferences, const fmi3Boolean values[],
                                     size_t nValues)
{
    Instance *inst = instance;
    if (!access_ok(inst, "fmi3SetBoolean", valueReferences, nValueReferences, values, nValues,
                   NSB_BOOLEAN, 1)) {
        return fmi3Error;
    }
    elem_iter it = {valueReferences, nValueReferences, 0, 0};
    for (int ix, j = 0; (ix = next_elem(&it)) != NO_ELEM; j++) {
        inst->s.b[NSB_VARS[ix].index] = values[j] ? 1 : 0;
    }
    return fmi3OK;
}

#include "fmi3_refused.inc" /* the entry points not provided */

/* ---------------------------------------------------------------- FMU state */

FMI_EXPORT fmi3Status fmi3GetFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    return (fmi3Status)get_state(instance, "fmi3GetFMUState", "fmi3FreeFMUState", FMUState);
}

FMI_EXPORT fmi3Status fmi3SetFMUState(fmi3Instance instance, fmi3FMUState FMUState)
{
    return (fmi3Status)set_state(instance, "fmi3SetFMUState", FMUState);
}

FMI_EXPORT fmi3Status fmi3FreeFMUState(fmi3Instance instance, fmi3FMUState *FMUState)
{
    return (fmi3Status)free_state(instance, "fmi3FreeFMUState", FMUState);
}

FMI_EXPORT fmi3Status fmi3SerializedFMUStateSize(fmi3Instance instance, fmi3FMUState FMUState,
                                                 size_t *size)
{
    (void)FMUState;
    return (fmi3Status)serialized_size(instance, "fmi3SerializedFMUStateSize", size);
}

FMI_EXPORT fmi3Status fmi3SerializeFMUState(fmi3Instance instance, fmi3FMUState FMUState,
                                            fmi3Byte serializedState[], size_t size)
{
    return (fmi3Status)serialize_state(instance, "fmi3SerializeFMUState", FMUState,
                                       serializedState, size);
}

FMI_EXPORT fmi3Status fmi3DeserializeFMUState(fmi3Instance instance,
                                              const fmi3Byte serializedState[], size_t size,
                                              fmi3FMUState *FMUState)
{
    return (fmi3Status)deserialize_state(instance, "fmi3DeserializeFMUState", "fmi3FreeFMUState",
                                         serializedState, size, FMUState);
}

/* ---------------------------------------------------------------- co-simulation */

FMI_EXPORT fmi3Status fmi3DoStep(fmi3Instance instance, fmi3Float64 currentCommunicationPoint,
                                 fmi3Float64 communicationStepSize,
                                 fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                 fmi3Boolean *eventHandlingNeeded,
                                 fmi3Boolean *terminateSimulation, fmi3Boolean *earlyReturn,
                                 fmi3Float64 *lastSuccessfulTime)
{
    Instance *inst = instance;
    (void)noSetFMUStatePriorToCurrentPoint;
    if (!allowed(inst, "fmi3DoStep", ST_STEP)) {
        return fmi3Error;
    }
    const nsb_status st =
        do_step(inst, "fmi3DoStep", currentCommunicationPoint, communicationStepSize);
    if (eventHandlingNeeded) {
        *eventHandlingNeeded = fmi3False;
    }
    if (terminateSimulation) {
        *terminateSimulation = fmi3False; /* the FMU never asks to terminate */
    }
    if (earlyReturn) {
        *earlyReturn = fmi3False;
    }
    if (lastSuccessfulTime) {
        *lastSuccessfulTime = current_time(&inst->s);
    }
    return (fmi3Status)st;
}
