"""ctypes binding of the C core's API (``libnsbswr_core.so``): the same kernels as the FMUs.

Python never re-implements the control law, the plant or the assignment: it calls them
here. :mod:`.lib` loads the library and mirrors its structs (their sizes checked against
the C side when it loads); :mod:`.law`, :mod:`.reach`, :mod:`.geometry` and
:mod:`.failsafe` wrap what it exposes, as the C API's own files do. Users import from here.
"""

from __future__ import annotations

from .failsafe import (  # noqa: F401
    FS_MODES,
    FailSafe,
    failsafe,
    lane_change,
)
from .geometry import (  # noqa: F401
    RISK_KINDS,
    Polyline,
    convex_distance,
    convex_hull,
    convex_intersect,
    enclosing_hull,
    obstacle_row,
    occupancy,
    occupancy_pieces,
    policy_acts,
    polyline_offset,
    polyline_side,
    risk_check,
    segment_distance,
    streamed_hull,
)
from .law import (  # noqa: F401
    SimResult,
    adversarial,
    control,
    gains_struct,
    headings,
    limits_struct,
    max_waypoints,
    plant_step,
    scenario_sim,
    simulate,
    waypoint_array,
)
from .lib import (  # noqa: F401
    NSB_FS_MAX,
    NSB_MAX_HULL,
    CControlOut,
    CFootprint,
    CFsDecision,
    CFsPlan,
    CFsResult,
    CFsSpec,
    CFsState,
    CGains,
    CIv,
    CLimits,
    COrbit,
    CoreError,
    CoreMismatch,
    CPose,
    CPt,
    CReachResult,
    CReachSpec,
    CRisk,
    CSimSpec,
    CWaypoint,
    library,
)
from .reach import (  # noqa: F401
    IV_OPS,
    MODES,
    STATUS,
    ReachResult,
    avoid_control,
    gain_table,
    iv_eval,
    orbit,
    reach,
    reach_spec,
    step_ad2,
    zono_reduce,
)
