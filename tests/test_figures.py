"""The overlays draw what they say: the input motion's panel holds the motion the responses
answer, the contact-state strip one lane per response."""
import numpy as np
import pytest

import analytic
from bridge import STANDARD_GRAVITY, GroundMotion
from compare.render import plots


@pytest.fixture
def drawn(monkeypatch):
    """The figures `plots` would save, kept open instead of written."""
    figures = []
    monkeypatch.setattr(plots, "_save", lambda fig, path: figures.append(fig) or path)
    yield figures
    for fig in figures:
        plots.plt.close(fig)


def test_a_record_overlay_shows_its_ground_motion_above(baseline, drawn, tmp_path):
    rng = np.random.default_rng(3)
    t = np.arange(0.0, 1.0, 0.01)
    motion = GroundMotion.sampled(t, 2.0 * rng.standard_normal(t.size),
                                  4.0 * rng.standard_normal(t.size))
    resp = analytic.solve(baseline, motion)
    plots.overlay([resp, resp], tmp_path / "r.png", "record", labels=["a", "b"],
                  motion=motion)
    axes = drawn[0].axes
    assert len(axes) == len(plots.DISPLACEMENT_ROWS) + 2
    lines = {ln.get_label(): ln for ln in axes[0].get_lines()}
    for direction in ("horizontal", "vertical"):
        line = lines[f"{direction} ground acceleration"]
        x, y = line.get_xdata(), line.get_ydata()
        assert np.array_equal(x, resp.time)
        assert np.allclose(y * STANDARD_GRAVITY, motion.acceleration(direction, x))
    assert "ground" in axes[0].get_ylabel() and "[g]" in axes[0].get_ylabel()


def test_without_a_motion_the_overlay_has_no_motion_panel(baseline, drawn, tmp_path):
    resp = analytic.solve(baseline, GroundMotion.harmonic(0.2, t_end=0.5))
    plots.overlay([resp], tmp_path / "h.png", "harmonic")
    axes = drawn[0].axes
    assert len(axes) == len(plots.DISPLACEMENT_ROWS) + 1
    assert axes[-1].get_ylabel() == "separated" and len(axes[-1].get_yticks()) == 1
