"""The one switched loop (`analytic.switched_kernel`) on a system with two unilateral
contacts at once: two masses on springs, each resting on a compression-only support
under gravity and a vertical ground motion, so that the run passes through all four
kinds of state. Uncoupled, the two-contact run must switch exactly where each contact's
own one-contact run does; coupled, its compiled and numpy paths must agree. This is the
multi-bearing bridge's loop on the smallest system that has it."""
import itertools
import math
from dataclasses import dataclass

import numpy as np
import pytest
import rounding

from analytic import kernel, switched
from analytic.driver import Description
from analytic.events import Watch
from analytic.pieces import motion_segments
from analytic.propagate import ModalSystem
from bridge import GroundMotion

G = 9.81


@dataclass(frozen=True)
class ContactEvent:
    """A switch of one support: "separation" or "recontact", at time [s], of contact
    `side`, its gap [m] and rate [m/s] there."""

    label: str
    time: float
    side: int
    residual_m: float
    rate_m_s: float


class Contacts:
    """n unit masses with stiffness K0 [N/m] between them and to the ground, mass j
    resting on a support of stiffness kc[j] [N/m] that carries compression only. A kind
    is which supports are in contact; its modes are those of K0 + diag(kc in contact);
    gap j is mass j's displacement [m] (in contact while it is <= 0)."""

    def __init__(self, K0, kc, zeta, t_out, contacts=None):
        self.K0, self.kc, self.zeta, self.t_out = np.asarray(K0), np.asarray(kc), zeta, t_out
        self.n = self.kc.size
        self.contacts = range(self.n) if contacts is None else contacts
        self.out = np.full((t_out.size, self.n), np.nan)
        self.modes = {}

    def kinds(self):
        return list(itertools.product((True, False), repeat=self.n))

    def shapes(self, kind):
        """(omega [rad/s], Phi) of kind: K = Phi diag(omega^2) Phi^T, Phi orthonormal."""
        if kind not in self.modes:
            K = self.K0 + np.diag(self.kc * np.array(kind))
            w2, phi = np.linalg.eigh(K)
            self.modes[kind] = (np.sqrt(w2), phi)
        return self.modes[kind]

    def system(self, kind):
        omega, phi = self.shapes(kind)
        ones = np.ones(self.n)
        return ModalSystem.build(omega, np.diag(2.0 * self.zeta * omega), -phi.T @ ones,
                                 -G * phi.T @ ones)

    def watches(self, kind):
        phi = self.shapes(kind)[1]
        return [Watch(phi[j], 0.0, 1.0 if kind[j] else -1.0) for j in self.contacts]

    def scan_step(self, kind):
        return min(self.t_out[1] - self.t_out[0], 0.1 * 2.0 * math.pi / self.shapes(kind)[0].max())

    def after_watch(self, kind, which):
        j = self.contacts[which]
        return tuple(not c if i == j else c for i, c in enumerate(kind))

    def event(self, kind, which, t, value, rate):
        j = self.contacts[which]
        return ContactEvent("separation" if kind[j] else "recontact", t, j, value, rate)

    def moved(self, old, new, q):
        return self.shapes(new)[1].T @ (self.shapes(old)[1] @ q)

    def on_watch(self, kind, which, t, q, qd):
        phi = self.shapes(kind)[1]
        j = self.contacts[which]
        new = self.after_watch(kind, which)
        event = self.event(kind, which, t, float(q @ phi[j]), float(qd @ phi[j]))
        return new, self.moved(kind, new, q), self.moved(kind, new, qd), event

    def record(self, kind):
        phi = self.shapes(kind)[1]

        def record(mask, q, qd):
            self.out[mask] = q @ phi.T
        return record

    def record_all(self, kinds, index, offsets, Q, QD):
        for s, kind in enumerate(kinds):
            rows = index == s
            self.out[rows] = Q[rows] @ self.shapes(kind)[1].T

    def state_of(self, kind, offsets):
        return kind

    def describe(self):
        kinds = self.kinds()
        watched = [self.watches(k) for k in kinds]
        return Description(
            kinds=kinds, systems=[self.system(k) for k in kinds],
            rotations=[self.shapes(k)[1] for k in kinds], watches=watched,
            scan_steps=[self.scan_step(k) for k in kinds],
            after_watch=[[kinds.index(self.after_watch(k, j)) for j in range(len(w))]
                         for k, w in zip(kinds, watched)],
            after_schedule=np.zeros((len(kinds), 0)), springs=np.zeros((len(kinds), 0, self.n)),
            stiffness=np.zeros(0), engaged=np.zeros((len(kinds), 0), dtype=bool),
            resets=np.zeros(0))


def solve(model, motion, kick=0.0):
    """Run from the static equilibrium with every support in contact (its displacements
    scaled by 1 + `kick`, for a twin that measures the run's amplification)."""
    start = (True,) * model.n
    omega, phi = model.shapes(start)
    u0 = np.linalg.solve(model.K0 + np.diag(model.kc), -G * np.ones(model.n)) * (1.0 + kick)
    done = switched.run(model, motion_segments(motion, "vertical"), start, phi.T @ u0,
                        np.zeros(model.n), (), model.t_out)
    return done, model.out


T_OUT = np.linspace(0.0, 3.0, 3001)
#: a strong vertical shake: both masses lift off their supports, at different times
MOTION = GroundMotion.harmonic(0.35, amplitude=1.6 * G, vh=1.0, duration=3.0)
UNCOUPLED = np.diag([400.0, 900.0])
COUPLED = np.array([[400.0 + 150.0, -150.0], [-150.0, 900.0 + 150.0]])
SUPPORTS = np.array([4.0e4, 6.0e4])


@pytest.fixture(params=["compiled", "numpy"])
def backend(request, monkeypatch):
    if request.param == "compiled" and not kernel.USE_COMPILED:
        pytest.skip("numba not installed")
    if request.param == "numpy":
        monkeypatch.setattr(kernel, "USE_COMPILED", False)
    return request.param


def test_two_contacts_switch_where_each_alone_does(backend):
    """Uncoupled masses: each contact's switches in the two-contact run are its own
    one-contact run's (that run watching only its contact, the other support's state
    never changing the first mass), to 1e-10 s; the run passes through all four kinds."""
    both, u = solve(Contacts(UNCOUPLED, SUPPORTS, 0.02, T_OUT), MOTION)
    assert both.backend.split(":")[0] == backend
    assert {state for _, _, state in both.intervals} == set(itertools.product((True, False),
                                                                              repeat=2))
    for j in range(2):
        alone, u_alone = solve(Contacts(UNCOUPLED, SUPPORTS, 0.02, T_OUT, contacts=[j]), MOTION)
        mine = [e for e in both.events if e.side == j]
        assert [e.label for e in mine] == [e.label for e in alone.events] and len(mine) >= 4
        assert max(abs(a.time - b.time) for a, b in zip(mine, alone.events)) <= 1e-10
        assert np.max(np.abs(u[:, j] - u_alone[:, j])) <= 1e-9 * np.max(np.abs(u[:, j]))


def test_two_coupled_contacts_agree_compiled_and_numpy(monkeypatch):
    """Coupled masses (each kind its own mode shapes, the fields projected at every
    switch): the compiled loop and the numpy driver give the same switches, and their
    instants and histories agree within what round-off through 126 landings can give
    (tests/rounding.py: each landing's polish tolerance amplified as a perturbed twin's
    shifts; up to 5e-11 s at the last landing, 1e-16 s at the first)."""
    if not kernel.USE_COMPILED:
        pytest.skip("numba not installed")
    compiled, u = solve(Contacts(COUPLED, SUPPORTS, 0.02, T_OUT), MOTION)
    twin, u_twin = solve(Contacts(COUPLED, SUPPORTS, 0.02, T_OUT), MOTION, kick=rounding.KICK)
    monkeypatch.setattr(kernel, "USE_COMPILED", False)
    plain, u_plain = solve(Contacts(COUPLED, SUPPORTS, 0.02, T_OUT), MOTION)
    assert compiled.backend == "compiled" and plain.backend.startswith("numpy")
    switches = [(e.label, e.side) for e in compiled.events]
    assert switches == [(e.label, e.side) for e in plain.events] == \
        [(e.label, e.side) for e in twin.events]
    assert {e.side for e in compiled.events} == {0, 1}
    times = np.array([e.time for e in compiled.events])
    per_switch = rounding.injected([e.rate_m_s for e in compiled.events], np.max(np.abs(u)))
    bounds = rounding.event_bounds(times, [e.time for e in twin.events], per_switch)
    assert (np.abs(np.array([e.time for e in plain.events]) - times) <= bounds).all()
    assert bounds[0] < 1e-12 and bounds[-1] < 1e-8       # the bound itself says something
    assert np.max(np.abs(u - u_plain)) <= rounding.history_bound(u, u_twin, len(times),
                                                                 per_switch)


def test_a_contact_force_never_pulls():
    """In every kind a support in contact is compressed (gap <= 0 to round-off) and a
    lifted one is open (gap >= 0): the located switches keep each contact's law."""
    model = Contacts(COUPLED, SUPPORTS, 0.02, T_OUT)
    done, u = solve(model, MOTION)
    scale = np.max(np.abs(u))
    for t0, t1, kind in done.intervals:
        inside = (T_OUT > t0 + 1e-9) & (T_OUT < t1 - 1e-9)
        for j in range(2):
            gap = u[inside, j]
            assert (gap <= 1e-9 * scale).all() if kind[j] else (gap >= -1e-9 * scale).all()
