/* Single translation unit of NSbSWR.fmu (the <SourceFiles> entry of the FMU). */
#include "assign.c"
#include "law.c"
#include "rng.c"
#include "model.c"
#include "fmi2_wrapper.c"
