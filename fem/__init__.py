"""The OpenSeesPy finite-element model generated from the same `bridge.Bridge`."""
from .eigen import periods
from .model import Mesh, build, static_reactions
from .export import export_script
from .solver import SOLVER, Options, bearing_dashpots, coarsest_step, default_step, solve
from .stepping import ConvergenceError

__all__ = ["SOLVER", "ConvergenceError", "Mesh", "Options", "bearing_dashpots", "build",
           "coarsest_step", "default_step", "export_script", "periods", "solve",
           "static_reactions"]
