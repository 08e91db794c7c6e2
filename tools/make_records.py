"""Writes the small test records shipped in bridge/data/ (made here, never downloaded).

* pulse_H.AT2, pulse_V.AT2: a Mavroeidis-Papageorgiou pulse, T_p = 0.25 s, A = 0.25 m/s,
  gamma = 2, vertical 0.65 x horizontal, 1 ms steps, 3 s;
* noise_H.AT2, noise_V.AT2: band-limited (Butterworth 0.5-15 Hz) Gaussian noise, seed 2026,
  in a Saragoni-Hart-like envelope, PGA 3 m/s2 horizontal and 2 m/s2 vertical, 5 ms steps, 8 s.
* long_H.AT2, long_V.AT2: a 16 s record (10 ms steps) for the chaotic regime:
  band-limited noise (0.5-12 Hz), seed 2027, rising over 2 s, strong to 5 s, then a coda
  decaying over 3 s, PGA 3.5 m/s2 horizontal and 3 m/s2 vertical. The undamped girder
  keeps bouncing long after the strong motion: most separations come after 10 s.

Run `python tools/make_records.py` to regenerate them; tests/test_records.py checks the
shipped files equal a regeneration.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
from scipy.signal import butter, sosfiltfilt

sys.path.insert(0, str(Path(__file__).resolve().parent.parent))

from bridge.records import mavroeidis_papageorgiou, write_at2  # noqa: E402

DATA = Path(__file__).resolve().parent.parent / "bridge" / "data"


def records() -> dict[str, tuple[float, np.ndarray, str]]:
    t = 0.001 * np.arange(3001)
    pulse = mavroeidis_papageorgiou(t, 0.25, 0.25, gamma=2.0, phase=0.0, t0=0.6)
    dt = 0.005
    tn = dt * np.arange(1601)
    rng = np.random.default_rng(2026)
    sos = butter(4, [0.5, 15.0], btype="band", fs=1.0 / dt, output="sos")
    envelope = (tn / 1.5) ** 2 * np.exp(2.0 * (1.0 - tn / 1.5))
    out = {"pulse_H.AT2": (0.001, pulse, "synthetic MP pulse Tp=0.25 s A=0.25 m/s gamma=2, horizontal"),
           "pulse_V.AT2": (0.001, 0.65 * pulse, "synthetic MP pulse, vertical = 0.65 x horizontal")}
    for name, pga in (("noise_H.AT2", 3.0), ("noise_V.AT2", 2.0)):
        signal = envelope * sosfiltfilt(sos, rng.standard_normal(tn.size))
        out[name] = (dt, pga * signal / np.max(np.abs(signal)),
                     f"synthetic band-limited noise, seed 2026, PGA {pga} m/s2")
    dt = 0.01
    tl = dt * np.arange(1601)
    rng = np.random.default_rng(2027)
    sos = butter(4, [0.5, 12.0], btype="band", fs=1.0 / dt, output="sos")
    envelope = np.clip(tl / 2.0, 0.0, 1.0) * np.exp(-np.clip(tl - 5.0, 0.0, None) / 3.0)
    for name, pga in (("long_H.AT2", 3.5), ("long_V.AT2", 3.0)):
        signal = envelope * sosfiltfilt(sos, rng.standard_normal(tl.size))
        out[name] = (dt, pga * signal / np.max(np.abs(signal)),
                     f"synthetic 16 s band-limited noise with a coda, seed 2027, PGA {pga} m/s2")
    return out


def main() -> int:
    DATA.mkdir(exist_ok=True)
    for name, (dt, accel, title) in records().items():
        write_at2(DATA / name, dt, accel, title)
        print(f"wrote {DATA / name}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
