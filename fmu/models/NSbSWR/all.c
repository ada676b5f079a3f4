/* Single translation unit of NSbSWR.fmu (the <SourceFiles> entry of the FMU). */
#include "glibc_compat.h" /* first: the portable symbol versions */
#ifndef _POSIX_C_SOURCE
#define _POSIX_C_SOURCE 199309L /* before any system header: reach.c's thread CPU clock */
#endif
/* the kernels, layer by layer (numerics, law, monitor, policy) */
#include "interval.c"
#include "zonotope.c"
#include "geometry.c"
#include "polyline.c"
#include "rng.c"
#include "assign.c"
#include "law.c"
#include "avoid.c"
#include "reach_law.c"
#include "reach_step.c"
#include "reach_enhanced.c"
#include "reach_paper.c"
#include "reach_guard.c"
#include "reach_pieces.c"
#include "reach.c"
#include "reach_avoid.c"
#include "occupancy.c"
#include "risk.c"
#include "adapt.c"
#include "plans.c"
#include "failsafe.c"
#include "decide.c"
#include "lanes.c"
#include "policy.c"
#include "monitor.c" /* the model: its monitor and driving glue, then the FMU model */
#include "drive.c"
#include "lane_change.c"
#include "model.c"
#include "vars.h" /* NSB_FMI_VERSION: the FMU's FMI version picks its wrapper */
#if NSB_FMI_VERSION == 3
#include "fmi3_wrapper.c"
#else
#include "fmi2_wrapper.c"
#endif
