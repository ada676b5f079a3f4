/* The FMI 3.0 entry points this Co-Simulation FMU has to export but does not provide:
 * getters and setters of types it has no variable of (an empty call is fine), clocks,
 * Model Exchange, derivatives, dependencies, configuration mode. Each logs why and returns
 * fmi3Error. Part of fmi3_wrapper.c's translation unit. */

/* A getter or setter of a type this FMU has no variable of: an empty call is fine. */
static fmi3Status none_of_type(fmi3Instance instance, const char *fn, size_t nvr,
                               const char *type)
{
    Instance *inst = instance;
    if (!allowed(inst, fn, ST_ANY)) {
        return fmi3Error;
    }
    if (nvr > 0) {
        ERR(inst, "%s: " MODEL_IDENTIFIER " has no %s variables (nValueReferences = %zu)", fn,
            type, nvr);
        return fmi3Error;
    }
    return fmi3OK;
}

/* Parameter names are part of the FMI prototypes; these functions use none of them but
 * the count of value references. */
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wunused-parameter"

#define NO_VARIABLES_OF(NAME, CTYPE)                                                          \
    FMI_EXPORT fmi3Status fmi3Get##NAME(fmi3Instance instance,                                \
                                        const fmi3ValueReference valueReferences[],           \
                                        size_t nValueReferences, CTYPE values[],              \
                                        size_t nValues)                                       \
    {                                                                                         \
        return none_of_type(instance, "fmi3Get" #NAME, nValueReferences, #NAME);              \
    }                                                                                         \
    FMI_EXPORT fmi3Status fmi3Set##NAME(fmi3Instance instance,                                \
                                        const fmi3ValueReference valueReferences[],           \
                                        size_t nValueReferences, const CTYPE values[],        \
                                        size_t nValues)                                       \
    {                                                                                         \
        return none_of_type(instance, "fmi3Set" #NAME, nValueReferences, #NAME);              \
    }

NO_VARIABLES_OF(Float32, fmi3Float32)
NO_VARIABLES_OF(Int8, fmi3Int8)
NO_VARIABLES_OF(UInt8, fmi3UInt8)
NO_VARIABLES_OF(Int16, fmi3Int16)
NO_VARIABLES_OF(UInt16, fmi3UInt16)
NO_VARIABLES_OF(UInt32, fmi3UInt32)
NO_VARIABLES_OF(Int64, fmi3Int64)
NO_VARIABLES_OF(UInt64, fmi3UInt64)
NO_VARIABLES_OF(String, fmi3String)

FMI_EXPORT fmi3Status fmi3GetBinary(fmi3Instance instance,
                                    const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, size_t valueSizes[],
                                    fmi3Binary values[], size_t nValues)
{
    return none_of_type(instance, "fmi3GetBinary", nValueReferences, "Binary");
}

FMI_EXPORT fmi3Status fmi3SetBinary(fmi3Instance instance,
                                    const fmi3ValueReference valueReferences[],
                                    size_t nValueReferences, const size_t valueSizes[],
                                    const fmi3Binary values[], size_t nValues)
{
    return none_of_type(instance, "fmi3SetBinary", nValueReferences, "Binary");
}

FMI_EXPORT fmi3Status fmi3GetClock(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, fmi3Clock values[])
{
    return none_of_type(instance, "fmi3GetClock", nValueReferences, "Clock");
}

FMI_EXPORT fmi3Status fmi3SetClock(fmi3Instance instance,
                                   const fmi3ValueReference valueReferences[],
                                   size_t nValueReferences, const fmi3Clock values[])
{
    return none_of_type(instance, "fmi3SetClock", nValueReferences, "Clock");
}

/* A function this FMU does not provide: logs why, fmi3Error. */
static fmi3Status refuse(fmi3Instance instance, const char *fn, const char *why)
{
    Instance *inst = instance;
    if (!allowed(inst, fn, ST_ANY)) {
        return fmi3Error;
    }
    ERR(inst, "%s: not provided (%s)", fn, why);
    return fmi3Error;
}

#define NO_DEPENDENCIES "the model structure lists no dependencies"
#define NO_DERIVATIVES "providesDirectionalDerivatives=false, providesAdjointDerivatives=false"
#define NO_CLOCKS MODEL_IDENTIFIER " has no clocks"
#define CS_ONLY MODEL_IDENTIFIER " is a Co-Simulation FMU only"

FMI_EXPORT fmi3Status fmi3GetNumberOfVariableDependencies(fmi3Instance instance,
                                                          fmi3ValueReference valueReference,
                                                          size_t *nDependencies)
{
    return refuse(instance, "fmi3GetNumberOfVariableDependencies", NO_DEPENDENCIES);
}

FMI_EXPORT fmi3Status fmi3GetVariableDependencies(fmi3Instance instance,
                                                  fmi3ValueReference dependent,
                                                  size_t elementIndicesOfDependent[],
                                                  fmi3ValueReference independents[],
                                                  size_t elementIndicesOfIndependents[],
                                                  fmi3DependencyKind dependencyKinds[],
                                                  size_t nDependencies)
{
    return refuse(instance, "fmi3GetVariableDependencies", NO_DEPENDENCIES);
}

FMI_EXPORT fmi3Status fmi3GetDirectionalDerivative(fmi3Instance instance,
                                                   const fmi3ValueReference unknowns[],
                                                   size_t nUnknowns,
                                                   const fmi3ValueReference knowns[],
                                                   size_t nKnowns, const fmi3Float64 seed[],
                                                   size_t nSeed, fmi3Float64 sensitivity[],
                                                   size_t nSensitivity)
{
    return refuse(instance, "fmi3GetDirectionalDerivative", NO_DERIVATIVES);
}

FMI_EXPORT fmi3Status fmi3GetAdjointDerivative(fmi3Instance instance,
                                               const fmi3ValueReference unknowns[],
                                               size_t nUnknowns,
                                               const fmi3ValueReference knowns[],
                                               size_t nKnowns, const fmi3Float64 seed[],
                                               size_t nSeed, fmi3Float64 sensitivity[],
                                               size_t nSensitivity)
{
    return refuse(instance, "fmi3GetAdjointDerivative", NO_DERIVATIVES);
}

FMI_EXPORT fmi3Status fmi3EnterConfigurationMode(fmi3Instance instance)
{
    return refuse(instance, "fmi3EnterConfigurationMode",
                  MODEL_IDENTIFIER " has no structural parameters");
}

FMI_EXPORT fmi3Status fmi3ExitConfigurationMode(fmi3Instance instance)
{
    return refuse(instance, "fmi3ExitConfigurationMode",
                  MODEL_IDENTIFIER " has no structural parameters");
}

FMI_EXPORT fmi3Status fmi3GetIntervalDecimal(fmi3Instance instance,
                                             const fmi3ValueReference valueReferences[],
                                             size_t nValueReferences, fmi3Float64 intervals[],
                                             fmi3IntervalQualifier qualifiers[])
{
    return refuse(instance, "fmi3GetIntervalDecimal", NO_CLOCKS);
}

FMI_EXPORT fmi3Status fmi3GetIntervalFraction(fmi3Instance instance,
                                              const fmi3ValueReference valueReferences[],
                                              size_t nValueReferences, fmi3UInt64 counters[],
                                              fmi3UInt64 resolutions[],
                                              fmi3IntervalQualifier qualifiers[])
{
    return refuse(instance, "fmi3GetIntervalFraction", NO_CLOCKS);
}

FMI_EXPORT fmi3Status fmi3GetShiftDecimal(fmi3Instance instance,
                                          const fmi3ValueReference valueReferences[],
                                          size_t nValueReferences, fmi3Float64 shifts[])
{
    return refuse(instance, "fmi3GetShiftDecimal", NO_CLOCKS);
}

FMI_EXPORT fmi3Status fmi3GetShiftFraction(fmi3Instance instance,
                                           const fmi3ValueReference valueReferences[],
                                           size_t nValueReferences, fmi3UInt64 counters[],
                                           fmi3UInt64 resolutions[])
{
    return refuse(instance, "fmi3GetShiftFraction", NO_CLOCKS);
}

FMI_EXPORT fmi3Status fmi3SetIntervalDecimal(fmi3Instance instance,
                                             const fmi3ValueReference valueReferences[],
                                             size_t nValueReferences,
                                             const fmi3Float64 intervals[])
{
    return refuse(instance, "fmi3SetIntervalDecimal", NO_CLOCKS);
}

FMI_EXPORT fmi3Status fmi3SetIntervalFraction(fmi3Instance instance,
                                              const fmi3ValueReference valueReferences[],
                                              size_t nValueReferences,
                                              const fmi3UInt64 counters[],
                                              const fmi3UInt64 resolutions[])
{
    return refuse(instance, "fmi3SetIntervalFraction", NO_CLOCKS);
}

FMI_EXPORT fmi3Status fmi3SetShiftDecimal(fmi3Instance instance,
                                          const fmi3ValueReference valueReferences[],
                                          size_t nValueReferences, const fmi3Float64 shifts[])
{
    return refuse(instance, "fmi3SetShiftDecimal", NO_CLOCKS);
}

FMI_EXPORT fmi3Status fmi3SetShiftFraction(fmi3Instance instance,
                                           const fmi3ValueReference valueReferences[],
                                           size_t nValueReferences,
                                           const fmi3UInt64 counters[],
                                           const fmi3UInt64 resolutions[])
{
    return refuse(instance, "fmi3SetShiftFraction", NO_CLOCKS);
}

FMI_EXPORT fmi3Status fmi3EvaluateDiscreteStates(fmi3Instance instance)
{
    return refuse(instance, "fmi3EvaluateDiscreteStates", "providesEvaluateDiscreteStates=false");
}

FMI_EXPORT fmi3Status fmi3EnterContinuousTimeMode(fmi3Instance instance)
{
    return refuse(instance, "fmi3EnterContinuousTimeMode", CS_ONLY);
}

FMI_EXPORT fmi3Status fmi3CompletedIntegratorStep(fmi3Instance instance,
                                                  fmi3Boolean noSetFMUStatePriorToCurrentPoint,
                                                  fmi3Boolean *enterEventMode,
                                                  fmi3Boolean *terminateSimulation)
{
    return refuse(instance, "fmi3CompletedIntegratorStep", CS_ONLY);
}

FMI_EXPORT fmi3Status fmi3SetTime(fmi3Instance instance, fmi3Float64 time)
{
    return refuse(instance, "fmi3SetTime", CS_ONLY);
}

FMI_EXPORT fmi3Status fmi3SetContinuousStates(fmi3Instance instance,
                                              const fmi3Float64 continuousStates[],
                                              size_t nContinuousStates)
{
    return refuse(instance, "fmi3SetContinuousStates", CS_ONLY);
}

FMI_EXPORT fmi3Status fmi3GetContinuousStateDerivatives(fmi3Instance instance,
                                                        fmi3Float64 derivatives[],
                                                        size_t nContinuousStates)
{
    return refuse(instance, "fmi3GetContinuousStateDerivatives", CS_ONLY);
}

FMI_EXPORT fmi3Status fmi3GetEventIndicators(fmi3Instance instance,
                                             fmi3Float64 eventIndicators[],
                                             size_t nEventIndicators)
{
    return refuse(instance, "fmi3GetEventIndicators", CS_ONLY);
}

FMI_EXPORT fmi3Status fmi3GetContinuousStates(fmi3Instance instance,
                                              fmi3Float64 continuousStates[],
                                              size_t nContinuousStates)
{
    return refuse(instance, "fmi3GetContinuousStates", CS_ONLY);
}

FMI_EXPORT fmi3Status fmi3GetNominalsOfContinuousStates(fmi3Instance instance,
                                                        fmi3Float64 nominals[],
                                                        size_t nContinuousStates)
{
    return refuse(instance, "fmi3GetNominalsOfContinuousStates", CS_ONLY);
}

FMI_EXPORT fmi3Status fmi3GetNumberOfEventIndicators(fmi3Instance instance,
                                                     size_t *nEventIndicators)
{
    return refuse(instance, "fmi3GetNumberOfEventIndicators", CS_ONLY);
}

FMI_EXPORT fmi3Status fmi3GetNumberOfContinuousStates(fmi3Instance instance,
                                                      size_t *nContinuousStates)
{
    return refuse(instance, "fmi3GetNumberOfContinuousStates", CS_ONLY);
}

FMI_EXPORT fmi3Status fmi3GetOutputDerivatives(fmi3Instance instance,
                                               const fmi3ValueReference valueReferences[],
                                               size_t nValueReferences,
                                               const fmi3Int32 orders[], fmi3Float64 values[],
                                               size_t nValues)
{
    return refuse(instance, "fmi3GetOutputDerivatives", "maxOutputDerivativeOrder=0");
}

FMI_EXPORT fmi3Status fmi3ActivateModelPartition(fmi3Instance instance,
                                                 fmi3ValueReference clockReference,
                                                 fmi3Float64 activationTime)
{
    return refuse(instance, "fmi3ActivateModelPartition", CS_ONLY);
}

#pragma GCC diagnostic pop
