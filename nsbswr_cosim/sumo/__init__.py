"""SUMO coupling: ``session`` (the only module importing libsumo), ``network`` (road geometry
from the net file) and ``netbuild`` (netconvert on a scenario's plain sources)."""
