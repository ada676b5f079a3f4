/* Single translation unit of Vehicle.fmu (the <SourceFiles> entry of the FMU). */
#include "glibc_compat.h" /* first: the portable symbol versions */
#include "law.c"
#include "rng.c"
#include "model.c"
#include "vars.h" /* NSB_FMI_VERSION: the FMU's FMI version picks its wrapper */
#if NSB_FMI_VERSION == 3
#include "fmi3_wrapper.c"
#else
#include "fmi2_wrapper.c"
#endif
