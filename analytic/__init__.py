"""The state-switching semi-analytical solver: exact modes, exact modal integration, switching."""
from .modes import exact_modes, periods
from .solver import SOLVER, Options, bearing_dashpot, coarsest_step, default_step, solve

__all__ = ["SOLVER", "Options", "bearing_dashpot", "coarsest_step", "default_step",
           "exact_modes", "periods", "solve"]
