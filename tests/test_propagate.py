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


def test_record_run_equals_piece_by_piece_propagation():
    """A record's samples marched at once (LinearRun, the Nigam-Jennings recursion) give the
    state that propagating piece by piece gives, from a start inside a piece, with a
    constant load, at times inside pieces and at samples."""
    from analytic.propagate import LinearRun
    from analytic.pieces import merge_runs

    rng = np.random.default_rng(3)
    omega = np.array([9.0, 40.0, 300.0])
    system = ModalSystem.build(omega, np.diag(2 * 0.02 * omega), np.array([-1.0, 0.4, -0.2]),
                               np.array([0.3, 0.0, -0.1]))
    t = np.linspace(0.0, 0.5, 101)
    motion = GroundMotion.sampled(t, rng.normal(size=t.size))
    segments = motion.segments("horizontal")
    (run,) = merge_runs(segments)
    assert isinstance(run, LinearRun) and run.const.size == 100
    z0 = system.to_modal(np.array([0.01, -0.02, 0.001]), np.array([0.1, 0.0, -0.3]))
    t0 = 0.0123                                          # inside the third piece
    tau = np.array([0.0, 0.0027, 0.1377, 0.25, 0.5 - t0])
    fast = system.propagate(z0, run, t0, tau)
    slow = []
    for target in t0 + tau:
        z, t_now = z0, t0
        for seg in segments:
            if seg.t1 <= t_now:
                continue
            stop = min(seg.t1, target)
            z = system.propagate(z, seg, t_now, np.array([stop - t_now]))[0]
            t_now = stop
            if t_now >= target:
                break
        slow.append(z)
    np.testing.assert_allclose(fast, np.array(slow), atol=1e-12 * np.abs(slow).max())


@pytest.mark.parametrize("detuning", [2e-4, 1e-3, 1.5e-4])
def test_near_resonance_split_agrees_with_the_convolution(monkeypatch, detuning):
    """A forcing just outside `analytic.propagate.RESONANCE` of a mode (relative detuning
    above 1e-4) is split into free vibration and particular solution; beside a mode 130
    times stiffer it agrees with the convolution form to 1e-9 over 3 s."""
    import analytic.propagate as propagate
    omega = np.array([27.314, 3700.0])
    system = ModalSystem.build(omega, np.zeros((2, 2)), np.array([-1.0, -0.2]), np.zeros(2))
    period = 2 * np.pi / (omega[0] * (1 + detuning))
    segment = GroundMotion.harmonic(period, amplitude=3.0, duration=3.0, t_end=3.0
                                    ).segments("horizontal")[0]
    tau = np.linspace(0.0, 3.0, 301)
    z0 = system.to_modal(np.array([0.01, 0.0]), np.zeros(2))
    assert system._coefficients(segment) is not None
    split = system.displacement_velocity(system.propagate(z0, segment, 0.0, tau))[0]
    monkeypatch.setattr(propagate, "RESONANCE", 1e-2)
    convolved_system = system.fresh()
    assert convolved_system._coefficients(segment) is None
    convolved = convolved_system.displacement_velocity(
        convolved_system.propagate(z0, segment, 0.0, tau))[0]
    np.testing.assert_allclose(split, convolved, rtol=0, atol=1e-9 * np.abs(convolved).max())


def test_secular_term_is_the_convolution_on_both_sides_of_its_switch_over():
    """`analytic.kernel.secular` (the compiled loop's resonant term, a series of phi1 where
    |(mu - lam) u| < 1) against `exp_convolution` and against quadrature, at resonance and
    detuned across the switch-over; and G' = lam G + e^(mu u), the rate the scan uses."""
    from scipy.integrate import quad
    from analytic import kernel
    from analytic.expsum import ExpSum
    from analytic.propagate import exp_convolution
    lam = -0.3 + 27.0j
    u = np.array([0.0, 0.01, 0.5, 2.0, 3.7])
    for delta in (0.0, 1e-9, 0.25j, 0.27j, 0.5 - 0.4j, 3.0j):
        mu = lam + delta
        want = exp_convolution(np.array([lam]), mu, u)[:, 0]
        got = np.array([kernel.secular(lam, mu, x, np.exp(lam * x), np.exp(mu * x)) for x in u])
        np.testing.assert_allclose(got, want, rtol=1e-13, atol=1e-15)
        # the numpy ExpSum's secular basis (the reference of the compiled scan)
        form = ExpSum(np.array([lam]), np.array([0.0, np.inf]), np.ones((1, 1, 1)),
                      np.zeros((1, 1)), np.zeros((1, 1)), np.array([mu]), np.array([True]))
        np.testing.assert_allclose(form.bases(u)[:, 0], want, rtol=1e-13, atol=1e-15)
        x = 2.0
        parts = [quad(lambda s, f=f: f(np.exp(lam * (x - s)) * np.exp(mu * s)), 0.0, x,
                      limit=200, epsabs=1e-13, epsrel=1e-13)[0] for f in (np.real, np.imag)]
        assert abs(kernel.secular(lam, mu, x, np.exp(lam * x), np.exp(mu * x))
                   - complex(*parts)) <= 1e-11
        h = 1e-6
        rate = (kernel.secular(lam, mu, x + h, np.exp(lam * (x + h)), np.exp(mu * (x + h)))
                - kernel.secular(lam, mu, x - h, np.exp(lam * (x - h)), np.exp(mu * (x - h))))
        assert abs(rate / (2 * h) - (lam * want[3] + np.exp(mu * x))) <= 1e-6
