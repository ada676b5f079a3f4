"""nsbswr-cosim: NSbSWR waypoint navigation with a reachability monitor, packaged as FMI 2.0
and FMI 3.0 Co-Simulation FMUs (one C core) and co-simulated from Python with fmpy against
SUMO. docs/code-map.md maps the package's layers."""

import os as _os

# One BLAS thread unless the user says otherwise: the loop is sequential, and on a 2-core
# machine an idle OpenBLAS pool spinning after numpy's small products took a fifth of the
# CPU samples of a run (measured with perf) and made the FMU steps 2-3x slower.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    _os.environ.setdefault(_var, "1")

__version__ = "0.1.0"
