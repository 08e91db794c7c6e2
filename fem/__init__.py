"""The OpenSeesPy finite-element model generated from the same `bridge.Bridge`."""
from .eigen import periods
from .model import Mesh, build
from .export import export_script
from .solver import Options, solve
from .stepping import ConvergenceError

__all__ = ["ConvergenceError", "Mesh", "Options", "build", "export_script", "periods", "solve"]
