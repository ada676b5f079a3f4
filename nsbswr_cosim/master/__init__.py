"""The co-simulation master's parts, each one concept: the FMUs' start values (params), the
controller's obstacle and boundary inputs (inputs), the stages of one sample (stages), the
judge of each sample (judge), the post-run clearances (clearances) and the closing files
(summary). :mod:`nsbswr_cosim.cosim` runs them in order; nothing here imports it."""
