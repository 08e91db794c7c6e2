"""Capacities of the pier section and the shear key, and the demand-capacity ratios (paper §3.2).

The paper gives the formulas (Eq 32 for the pier, Eq 37 for the shear key) but not the
reinforcement or the strengths; those are in `baseline.toml`, marked assumed (docs/model.md §2).
Both solvers' responses take their ratios from `pier_demands`, pier by pier, so the two DCR
histories use the same capacities and differ only by the demands. A pier's capacities take a
`Pier` (`Bridge.pier(j)`); the closed forms of the paper's bridge (its static bearing force,
its pier's axial load and M_u at rest) take the `Bridge`.
"""
from __future__ import annotations

import math
from functools import lru_cache

import numpy as np


def static_bearing_force(bridge) -> float:
    """Dead load N_0 carried by the bearing of the paper's bridge at rest [N] (docs/model.md
    §4, closed form): two equal spans on one pier, pinned at the abutments.

    The girder is a 2L beam pinned at both ends with the bearing reaction at mid-length; the
    reaction follows from compatibility of the girder's mid deflection with the bearing's
    compression and the axial shortening of the pier under the reaction, the cap weight and
    its own weight. It equals the analytic vertical static solution (the same Euler-Bernoulli
    girder and axial bar; tests check both solvers against it).
    """
    if bridge.n_spans != 2 or bridge.span[0] != bridge.span[1] or bridge.abutment_bearings:
        raise ValueError("the closed-form static bearing force is two equal spans' on pinned "
                         f"abutments; this bridge has spans {list(bridge.span)} m"
                         f"{' on abutment bearings' if bridge.abutment_bearings else ''}: "
                         "each solver's statics give its bearings' forces")
    pier = bridge.pier(1)
    g = bridge.gravity
    q = bridge.girder_mass_per_length * g
    EI = bridge.girder_modulus * bridge.girder_inertia_vertical
    EA = pier.pier_modulus * pier.pier_area
    span2, H = 2.0 * bridge.span[0], pier.pier_height
    sag = 5.0 * q * span2**4 / (384.0 * EI)                         # girder mid, no reaction
    shortening = pier.cap_mass * g * H / EA + pier.pier_mass_per_length * g * H**2 / (2.0 * EA)
    flexibility = 1.0 / pier.bearing_kz + span2**3 / (48.0 * EI) + H / EA
    return (sag - shortening) / flexibility


def pier_axial_load(bridge) -> float:
    """Static axial compression at the base of the paper's pier [N]: N_0 plus the cap and
    pier weights."""
    return _axial_load(bridge.pier(1), bridge.gravity, static_bearing_force(bridge))


def _axial_load(pier, gravity: float, static_force: float) -> float:
    """The static axial compression at the base of `pier` (a `Bridge.pier(j)`) under its
    bearing's static force [N]."""
    return (static_force + pier.cap_mass * gravity
            + pier.pier_mass_per_length * pier.pier_height * gravity)


def circular_section_capacity(axial_force: float, concrete_strength: float, area: float,
                              steel_yield: float, steel_area: float, steel_radius: float
                              ) -> tuple[float, float]:
    """Nominal flexural capacity M_u [N m] of a circular RC section under axial compression.

    The paper's Eq 32, which is GB 50010-2010 Eq 6.2.7 (alpha_1 = 1 for concrete up to C50):

        N   = alpha f_c A (1 - sin(2 pi alpha) / (2 pi alpha)) + (alpha - alpha_t) f_y A_s
        M_u = 2/3 f_c A r sin^3(pi alpha) / pi + f_y A_s r_s (sin pi alpha + sin pi alpha_t) / pi

    with alpha the compression-zone angle over 2 pi and alpha_t = 1.25 - 2 alpha (0 once
    alpha > 0.625) the share of the bars in tension. alpha is solved from the first line
    (the axial equilibrium) by Brent's method; the right-hand side rises monotonically from
    -1.25 f_y A_s at alpha = 0 to f_c A + f_y A_s at alpha = 1.

    Parameters
    ----------
    axial_force : compression N >= 0 [N]
    concrete_strength : f_c [Pa]; area : A [m2] (radius r = sqrt(A / pi))
    steel_yield : f_y [Pa]; steel_area : total longitudinal A_s [m2]
    steel_radius : radius r_s of the bars' centroid circle [m]

    Returns
    -------
    (M_u [N m], alpha [-])
    """
    r = math.sqrt(area / math.pi)
    fcA, fyAs = concrete_strength * area, steel_yield * steel_area
    if not 0.0 <= axial_force < fcA + fyAs:
        raise ValueError(f"axial_force must be in [0, {fcA + fyAs:.4g}) N (the squash load), "
                         f"got {axial_force!r}")

    def tension_share(alpha):
        return max(1.25 - 2.0 * alpha, 0.0)

    def axial(alpha):
        concrete = fcA * (alpha - math.sin(2.0 * math.pi * alpha) / (2.0 * math.pi))
        return concrete + (alpha - tension_share(alpha)) * fyAs - axial_force

    if fyAs == 0.0 and axial_force == 0.0:
        alpha = 0.0
    else:
        # imported here: scipy.optimize is half a second of the start-up of every command
        # that imports `bridge`, most of which never compute a capacity
        from scipy.optimize import brentq
        alpha = brentq(axial, 0.0, 1.0, xtol=1e-15, rtol=1e-14, maxiter=200)
    at = tension_share(alpha)
    concrete = 2.0 / 3.0 * fcA * r * math.sin(math.pi * alpha) ** 3 / math.pi
    steel = fyAs * steel_radius * (math.sin(math.pi * alpha) + math.sin(math.pi * at)) / math.pi
    return concrete + steel, alpha


def _pier_section(pier) -> dict[str, float]:
    """The section of `pier` (a `Bridge.pier(j)`) as `circular_section_capacity` takes it
    (SI)."""
    r = math.sqrt(pier.pier_area / math.pi)
    return dict(concrete_strength=pier.pier_concrete_strength, area=pier.pier_area,
                steel_yield=pier.pier_steel_yield,
                steel_area=pier.pier_steel_ratio * pier.pier_area,
                steel_radius=r - pier.pier_steel_cover)


def moment_capacity(bridge, axial_force: float | None = None) -> float:
    """M_u of the paper's pier base [N m] (Eq 32) at `axial_force` [N], by default its
    static axial load (`pier_axial_load`)."""
    N = pier_axial_load(bridge) if axial_force is None else axial_force
    M_u, _ = circular_section_capacity(N, **_pier_section(bridge.pier(1)))
    return M_u


def shear_key_capacity(pier) -> float:
    """Nominal shear-friction capacity V_N [N] of the shear key at `pier` (a
    `Bridge.pier(j)`), Eq 37: mu (A_vf f_vf + A_vs f_vs)."""
    return pier.shear_key_friction * (pier.shear_key_area_vf * pier.shear_key_strength_vf
                                      + pier.shear_key_area_vs * pier.shear_key_strength_vs)


def squash_load(pier) -> float:
    """Axial capacity of the section of `pier` (a `Bridge.pier(j)`) without bending,
    f_c A + f_y A_s [N]."""
    return _squash(_pier_section(pier))


def _squash(section: dict) -> float:
    return section["concrete_strength"] * section["area"] \
        + section["steel_yield"] * section["steel_area"]


def _capacity_table(pier) -> tuple[np.ndarray, np.ndarray]:
    """M_u (Eq 32) at 257 axial loads from 0 to just below the squash load, per pier
    section (a sweep over spans or bearings reuses one table)."""
    return _section_table(tuple(_pier_section(pier).items()))


@lru_cache(maxsize=64)
def _section_table(section: tuple) -> tuple[np.ndarray, np.ndarray]:
    """`_capacity_table` of the section (`_pier_section`'s items): 257 root-solves."""
    section = dict(section)
    loads = np.linspace(0.0, _squash(section) * (1.0 - 1e-9), 257)
    return loads, np.array([circular_section_capacity(float(N), **section)[0] for N in loads])


def moment_capacity_history(pier, gravity: float, contact_force: np.ndarray) -> np.ndarray:
    """M_u(t) [N m] (Eq 32) of `pier` (a `Bridge.pier(j)`) at its base's axial load N(t) +
    (M_a + rho_c A_c H) g, `contact_force` N(t) [N] its bearing's, `gravity` [m/s2].

    The axial load follows the bearing's contact force quasi-statically: the vertical
    inertia of the pier and cap is left out (it is small next to N(t): the axial pier is
    stiff). Tension (only the bilateral switching="none" model pulls on the bearing) is
    taken as no axial load, Eq 32 being a compression formula; beyond the squash load the
    section has no flexural capacity left, M_u = 0. Interpolated in a table of M_u against
    the axial load, since alpha needs a root-solve per load.
    """
    weights = (pier.cap_mass + pier.pier_mass_per_length * pier.pier_height) * gravity
    axial = np.maximum(np.asarray(contact_force, dtype=float) + weights, 0.0)
    loads, values = _capacity_table(pier)
    return np.where(axial < squash_load(pier), np.interp(axial, loads, values), 0.0)


def pier_demands(pier, gravity: float, static_force: float, pier_base_moment: np.ndarray,
                 shear_key_force: np.ndarray, contact_force: np.ndarray
                 ) -> tuple[dict[str, np.ndarray], dict[str, float]]:
    """DCR_M(t) = |M(0, t)| / M_u (Eq 30) and DCR_V(t) = |F_col(t)| / V_N (Eq 33) of one
    pier: `pier` a `Bridge.pier(j)` (its section, cap, key), `static_force` its bearing's
    static force [N], `gravity` [m/s2].

    Returns the columns {"dcr_moment", "dcr_moment_axial", "dcr_shear_key"} and the metadata
    {"moment_capacity_N_m", "shear_key_capacity_N", "pier_axial_load_N"}. "dcr_moment" takes
    M_u at the static axial load, as the paper's §3.2.1 does (it neglects the effect of N(t)
    on the capacity); "dcr_moment_axial" takes it at the axial load of the moment, N(t)
    plus the pier and cap weights (`moment_capacity_history`): lower while the girder lifts,
    and infinite while a landing's axial load exceeds the squash load.
    """
    axial = _axial_load(pier, gravity, static_force)
    squash = squash_load(pier)
    if axial >= squash:
        # a unit slip (a density in t/m3, an area in cm2) more often than a design: say
        # what makes up the load rather than refuse an `axial_force` the user never gave
        raise ValueError(
            f"the pier's dead load, {axial / 1e6:.4g} MN (its bearing's {static_force / 1e6:.4g}"
            f" MN, the cap's and its own weight), is beyond its squash load f_c A + f_y A_s ="
            f" {squash / 1e6:.4g} MN: no bending capacity is left; check the girder's "
            f"girder_density [kg/m3] and girder_area [m2], cap_mass [kg] and the pier section")
    M_u, _ = circular_section_capacity(axial, **_pier_section(pier))
    V_N = shear_key_capacity(pier)
    moment = np.abs(pier_base_moment)
    varying = moment_capacity_history(pier, gravity, contact_force)
    with np.errstate(divide="ignore", invalid="ignore"):
        # infinite where a landing's axial load exceeds the squash load (no M_u left)
        axial_dcr = np.where(varying > 0.0, moment / varying, np.inf)
    columns = {"dcr_moment": moment / M_u, "dcr_moment_axial": axial_dcr,
               "dcr_shear_key": np.abs(shear_key_force) / V_N}
    meta = {"moment_capacity_N_m": M_u, "shear_key_capacity_N": V_N,
            "pier_axial_load_N": axial}
    return columns, meta
