"""PackIceShip's physics: a 3-D discrete-element model of drifting ice floes and a ship hull.

Ji, Li, Li & Zhang (2013), *Discrete element analysis of sea ice - ship structure
interaction in broken ice zone*. numpy + numba only (no gymnasium here).

Frame: world x, y horizontal (periodic domain), z up, calm water surface z = 0; SI units.
"""

from .kernel_cache import announce_compile, keyed_cache_dir

# every module with cached kernels is imported here, under the source-keyed cache directory
with keyed_cache_dir() as _cache:
    announce_compile(_cache)
    from .contact import geometry
    from .errors import SimulationError
    from .params import (
        ContactParams,
        DomainParams,
        FloeDistribution,
        HydroParams,
        IceParams,
        Scenario,
        SolverParams,
        TileParams,
        WaterParams,
        ice_time_step_limit,
        time_step_limit,
    )
    from .ship import hull, manoeuvre
    from .step.driver import LoadHistory, Simulation
    from .study import loads

__all__ = [
    "ContactParams",
    "DomainParams",
    "FloeDistribution",
    "HydroParams",
    "IceParams",
    "LoadHistory",
    "Scenario",
    "Simulation",
    "SimulationError",
    "SolverParams",
    "TileParams",
    "WaterParams",
    "geometry",
    "hull",
    "ice_time_step_limit",
    "loads",
    "manoeuvre",
    "time_step_limit",
]
