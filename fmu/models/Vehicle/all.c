/* Single translation unit of Vehicle.fmu (the <SourceFiles> entry of the FMU). */
#include "glibc_compat.h" /* first: the portable symbol versions */
#include "law.c"
#include "rng.c"
#include "model.c"
#include "fmi2_wrapper.c"
