"""The state-switching semi-analytical solver: exact modes, exact modal integration, switching."""
from .basis import state_modes, trial_space
from .modes import exact_modes, periods
from .solver import DAMPING, SWITCHING, Options, bearing_dashpot, solve
from .timegrid import output_times

__all__ = ["DAMPING", "SWITCHING", "Options", "bearing_dashpot", "exact_modes", "output_times",
           "periods", "solve", "state_modes", "trial_space"]
