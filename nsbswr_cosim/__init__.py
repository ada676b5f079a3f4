"""nsbswr-cosim: NSbSWR waypoint navigation with a reachability monitor, packaged as FMI 2.0
Co-Simulation FMUs (a C core) and co-simulated from Python with fmpy (and SUMO)."""

__version__ = "0.1.0"
