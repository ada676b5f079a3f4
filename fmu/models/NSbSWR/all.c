/* Single translation unit of NSbSWR.fmu (the <SourceFiles> entry of the FMU). */
#include "assign.c"
#include "controller.c"
#include "plant.c"
#include "rng.c"
#include "model.c"
#include "fmi2_wrapper.c"
