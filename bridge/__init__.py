"""The problem definition shared by both solvers: bridge parameters, ground motion, the
solver contract (options, events, response assembly) and the response container."""
from .contract import DAMPING, EVENT_KINDS, SWITCHING, Event, Solver, SolverOptions
from .motion import GroundMotion, Segment, dynamic_vh
from .parameters import ANALYSIS, EXCITATION, VARIANTS, Bridge, assumed, sources, units
from .response import COLUMNS, Response

__all__ = ["ANALYSIS", "COLUMNS", "DAMPING", "EVENT_KINDS", "EXCITATION", "SWITCHING",
           "VARIANTS", "Bridge", "Event", "GroundMotion", "Response", "Segment", "Solver",
           "SolverOptions", "assumed", "dynamic_vh", "sources", "units"]
