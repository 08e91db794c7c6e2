"""The problem definition shared by both solvers: bridge parameters, ground motion, response."""
from .motion import GroundMotion, Segment, dynamic_vh
from .parameters import ANALYSIS, EXCITATION, VARIANTS, Bridge, assumed, sources, units
from .response import COLUMNS, Response

__all__ = ["ANALYSIS", "COLUMNS", "EXCITATION", "VARIANTS", "Bridge", "GroundMotion", "Response",
           "Segment", "assumed", "dynamic_vh", "sources", "units"]
