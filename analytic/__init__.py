"""The state-switching semi-analytical solver: exact modes, exact modal integration, switching."""
from .continuous import periods
from .horizontal import bearing_dashpots
from .solver import SOLVER, Options, coarsest_step, default_step, solve

__all__ = ["SOLVER", "Options", "bearing_dashpots", "coarsest_step", "default_step",
           "periods", "solve"]
