"""The subcommands of ``nsbswr-cosim``, each command's options beside its handler. PARSERS
lists each command's ``add_*`` in the order ``--help`` shows them."""

from __future__ import annotations

from . import batches, build, monitor, replay, run

PARSERS = (
    run.add_run,
    replay.add_replay,
    batches.add_new,
    batches.add_stress,
    batches.add_batch,
    monitor.add_reach,
    monitor.add_validate,
    monitor.add_sweep,
    build.add_build_net,
    monitor.add_gain_table,
    build.add_build_fmu,
    build.add_info,
)
