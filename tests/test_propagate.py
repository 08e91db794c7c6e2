"""Exact modal integration (Eq 15-17): against a tight ODE solve, at resonance, restarts."""
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from analytic.propagate import ModalSystem, phi1, phi2
from bridge import GroundMotion


def test_phi_functions_near_zero_and_far():
    x = np.array([0.0, 1e-9, 1e-3j, -3.0 + 2.0j])
    np.testing.assert_allclose(phi1(x), np.where(x == 0, 1.0, np.expm1(x) / np.where(x == 0, 1, x)),
                               rtol=1e-14)
    exact = np.array([0.5, 0.5 + 1e-9 / 6, 0.5 + 1e-3j / 6 + (1e-3j) ** 2 / 24 + (1e-3j) ** 3 / 120,
                      (np.exp(-3 + 2j) - 1 - (-3 + 2j)) / (-3 + 2j) ** 2])
    np.testing.assert_allclose(phi2(x), exact, rtol=1e-12)


@pytest.mark.parametrize("zeta, period", [(0.02, 0.2), (0.0, 0.2), (0.0, 2 * np.pi / 10.0)])
def test_matches_reference_ode_solution(zeta, period):
    """The last case drives the first mode exactly at resonance, undamped."""
    omega = np.array([10.0, 55.0])
    C = np.diag(2 * zeta * omega)
    load, const = np.array([-1.0, -0.3]), np.array([0.5, 0.0])
    system = ModalSystem.build(omega, C, load, const)
    motion = GroundMotion.harmonic(period, amplitude=3.0, duration=1.3, t_end=2.0)
    segment = motion.segments("horizontal")[0]
    tau = np.linspace(0, 1.3, 60)
    z0 = system.to_modal(np.array([0.01, 0.0]), np.array([0.0, 0.1]))
    q, qd = system.displacement_velocity(system.propagate(z0, segment, 0.0, tau))

    def rhs(t, y):
        a = motion.acceleration("horizontal", np.array([t]))[0]
        return np.concatenate([y[2:], -omega**2 * y[:2] - C @ y[2:] + load * a + const])

    ref = solve_ivp(rhs, (0, 1.3), [0.01, 0, 0, 0.1], t_eval=tau, rtol=1e-12, atol=1e-14,
                    method="DOP853")
    # rtol: the reference integrator's own accuracy at these settings is about 1e-12
    np.testing.assert_allclose(q, ref.y[:2].T, atol=1e-10 * np.abs(q).max())
    np.testing.assert_allclose(qd, ref.y[2:].T, atol=1e-10 * np.abs(qd).max())

    # restarting mid-segment gives the same history (the state carries everything)
    z_mid = system.propagate(z0, segment, 0.0, np.array([0.4]))[0]
    q2, _ = system.displacement_velocity(system.propagate(z_mid, segment, 0.4, tau[tau >= 0.4] - 0.4))
    np.testing.assert_allclose(q2, q[tau >= 0.4], atol=1e-13 * np.abs(q).max())


def test_ramp_forcing_is_exact():
    """A linear ground acceleration (sampled motions) against its closed form."""
    omega, a1 = 7.0, 2.0
    system = ModalSystem.build(np.array([omega]), np.zeros((1, 1)), np.array([1.0]), np.zeros(1))
    motion = GroundMotion.sampled([0.0, 1.0], [0.0, a1])
    tau = np.linspace(0, 1.0, 11)
    q, _ = system.displacement_velocity(
        system.propagate(np.zeros(2, complex), motion.segments("horizontal")[0], 0.0, tau))
    exact = a1 * (tau - np.sin(omega * tau) / omega) / omega**2
    np.testing.assert_allclose(q[:, 0], exact, atol=1e-14)
