"""The problem definition shared by both solvers: bridge parameters, ground motion, the
solver contract (options, events, response assembly) and the response container."""
from .files import read_bridge, write_bridge
from .contract import DAMPING, SWITCHING, ResolutionError, Solver, SolverOptions
from .events import EVENT_KINDS, Event
from .motion import GroundMotion, HarmonicMotion, SampledMotion, Segment, dynamic_vh
from .parameters import ANALYSIS, EXCITATION, VARIANTS, Bridge, assumed, sources, units
from .records import STANDARD_GRAVITY
from .response import COLUMNS, Response

__all__ = ["ANALYSIS", "COLUMNS", "DAMPING", "EVENT_KINDS", "EXCITATION", "STANDARD_GRAVITY",
           "SWITCHING", "VARIANTS", "Bridge", "Event", "GroundMotion", "HarmonicMotion",
           "ResolutionError", "Response", "SampledMotion", "Segment", "Solver", "SolverOptions",
           "assumed", "dynamic_vh", "read_bridge", "sources", "units", "write_bridge"]
