"""`python -m compare envelope`: the reduced model's error against OpenSees with the physics
it leaves out, over the intensity and V/H. The sampling, the boundaries and the estimate
between samples on tables made by hand, the spec file, then small maps of the paper's
bridge: one whose physics the numbers must show, one whose estimates must hold at points
it did not sample."""
import json

import pandas as pd
import pytest

from compare.cli import main
from compare.envelope import analysis


def _samples(errors: dict[float, float], vh: float = 0.65) -> pd.DataFrame:
    return pd.DataFrame([{"pga_g": g, "vh": vh, "option": "fibre pier",
                          "quantity": "pier_top_y", "reduced": 1.0, "full": 1.0,
                          "error_pct": e} for g, e in errors.items()])


def test_a_crossing_is_refined_at_the_geometric_mean_of_its_bracket_along_its_vh():
    samples = _samples({0.1: 1.0, 0.4: 3.0, 0.8: 4.0})
    assert analysis.crossings(samples) == [(0.2, 0.65)]    # 2 % crossed between 0.1 and 0.4
    assert analysis.crossings(_samples({0.1: 1.0, 0.4: 1.5})) == []
    # each V/H refined where its own error crosses, not where another's does
    two = pd.concat([_samples({0.1: 1.0, 0.4: 1.5}, 0.0), _samples({0.1: 1.0, 0.4: 3.0}, 1.5)])
    assert analysis.crossings(two) == [(0.2, 1.5)]


def test_a_boundary_is_interpolated_in_log_intensity_or_said_to_lie_outside():
    b = analysis.boundaries(_samples({0.1: -1.0, 0.4: -3.0, 0.8: -12.0}))
    at = b.set_index("level_pct")
    # |error| from 1 to 3 % over 0.1 -> 0.4 g: 2 % halfway in log, at 0.2 g
    assert at.loc[2.0, "pga_g"] == pytest.approx(0.2, rel=1e-12)
    assert at.loc[2.0, "where"] == "between" and at.loc[10.0, "where"] == "between"
    assert 0.4 < at.loc[10.0, "pga_g"] < 0.8
    beyond = analysis.boundaries(_samples({0.1: 0.5, 0.4: 1.0})).set_index("level_pct")
    assert beyond.loc[2.0, "where"] == "beyond"
    below = analysis.boundaries(_samples({0.1: 30.0, 0.4: 40.0})).set_index("level_pct")
    assert below.loc[10.0, "where"] == "below" and below.loc[10.0, "pga_g"] == 0.1


def test_a_small_map_of_the_paper_bridge_shows_its_physics(tmp_path, capsys, monkeypatch):
    """Two intensities and one round on the paper's stocky pier: P-Delta never moves the
    pier top by 2 %; the fibre pier, which cracks and yields, leaves the elastic pier's
    base moment more than 10 % too high at 0.4 g (the elastic one goes past its capacity);
    the page and its JSON carry the boundaries it found."""
    import compare.envelope.inside as inside
    monkeypatch.setattr(inside, "MAPS", tmp_path)
    out = tmp_path / "envelope_T0.2"              # where `case` looks for the baseline's map
    assert main(["envelope", "--pga", "0.1", "0.4", "--rounds", "1", "--t-end", "0.6",
                 "--no-cache", "--quiet", "--out", str(out)]) == 0
    samples = pd.read_csv(out / "envelope.csv")
    assert set(samples.option) == set(analysis.OPTIONS)
    pdelta = samples[(samples.option == "P-Delta") & (samples.quantity == "pier_top_y")]
    assert (pdelta.error_pct.abs() < 2.0).all()
    fibre = samples[(samples.option == "fibre pier") & (samples.quantity == "pier_base_moment")
                    & (samples.pga_g == 0.4)]
    assert fibre.error_pct.iloc[0] > 10.0
    found = json.loads((out / "envelope.json").read_text())
    assert len(found["boundaries"]) == len(analysis.OPTIONS) * 5 * 3
    assert found["runs"] == len(found["intensities_g"]) * (1 + len(analysis.OPTIONS))
    page = (out / "envelope.md").read_text()
    assert "## The intensity at which the error leaves each level" in page
    assert (out / "envelope.png").is_file()
    assert "pier-base moment: fibre pier" in capsys.readouterr().out
    # a case inside the map is given its estimated error; one beyond it is told so
    capsys.readouterr()
    assert main(["case", "--period", "0.2", "--amplitude", "0.2g", "--t-end", "0.6"]) == 0
    said = capsys.readouterr().out
    assert "validity: inside the map" in said and "pier-base moment +" in said
    assert main(["case", "--period", "0.2", "--amplitude", "0.6g", "--t-end", "0.6"]) == 0
    assert "validity: outside the map" in capsys.readouterr().out
    assert main(["case", "--period", "0.3"]) == 0
    assert "validity" not in capsys.readouterr().out           # no map at T = 0.3 s
    # a sweep says how many of its cases the map reaches
    grid = tmp_path / "grid.toml"
    grid.write_text('name = "grid"\n[motion]\nperiod = [0.2, 0.3]\n'
                    'amplitude = [1.96133, 5.8840]\nt_end = [0.6]\n')
    assert main(["sweep", str(grid), "--no-cache", "--quiet", "--out",
                 str(tmp_path / "grid.csv")]) == 0
    assert "validity: 1 of 4 cases inside a map of the reduced model's validity (largest " \
           "estimated error" in (said := capsys.readouterr().out)
    assert ", 1 beyond it, 2 not mapped" in said


def test_a_map_of_another_bridge_or_motion_says_so(tmp_path):
    from bridge import Bridge, GroundMotion
    from compare.envelope import inside
    path = inside.map_file(Bridge.baseline(), 0.2, tmp_path)
    path.parent.mkdir(parents=True)
    path.write_text(json.dumps({"bridge": Bridge.baseline().replace(span=30.0).to_dict(),
                                "vh": 0.65, "samples": []}))
    motion = GroundMotion.harmonic(0.2, vh=0.65)
    assert "another bridge" in inside.inside(Bridge.baseline(), motion, tmp_path).why
    import numpy as np
    t = np.linspace(0.0, 1.0, 101)
    record = GroundMotion.sampled(t, np.sin(2 * np.pi * t / 0.2))
    assert "harmonic motions" in inside.inside(Bridge.baseline(), record, tmp_path).why
    other_vh = GroundMotion.harmonic(0.2, vh=1.0)
    path.write_text(json.dumps({"bridge": Bridge.baseline().to_dict(), "vh": 0.65,
                                "samples": []}))
    assert "V/H = 0.65" in inside.inside(Bridge.baseline(), other_vh, tmp_path).why


def _plane(pga_vh) -> list[dict]:
    """Samples of an error linear in log intensity and in V/H, on a 3 x 3 grid."""
    import math
    return [{"pga_g": g, "vh": v, "quantity": q, "error_pct": 4.0 * math.log(g) + 3.0 * v}
            for g in (0.1, 0.2, 0.4) for v in (0.0, 0.75, 1.5) for q in analysis.QUANTITIES]


def test_the_estimate_between_samples_is_bilinear_and_bounded_by_them():
    """Exact where the error is linear in log intensity and V/H; its uncertainty the
    distance to the farthest of the four samples around it, and on a mapped V/H of the
    two beside it."""
    import math
    from compare.envelope.inside import _bracket, estimate
    samples = _plane(None)
    g, v = 0.13, 1.1
    lines = _bracket([0.0, 0.75, 1.5], v)
    assert lines == [0.75, 1.5]
    value, u = estimate(samples, "girder_y", g, v, lines)
    assert value == pytest.approx(4.0 * math.log(g) + 3.0 * v, rel=1e-12)
    corners = [4.0 * math.log(a) + 3.0 * b for a in (0.1, 0.2) for b in (0.75, 1.5)]
    assert u == pytest.approx(max(max(corners) - value, value - min(corners)), rel=1e-12)
    on = _bracket([0.0, 0.75, 1.5], 0.75)
    assert on == [0.75]
    value, u = estimate(samples, "girder_y", 0.2, 0.75, on)
    assert value == pytest.approx(4.0 * math.log(0.2) + 2.25) and u == 0.0
    assert _bracket([0.0, 0.75], 1.0) == []                    # beyond the mapped V/H


def test_a_spec_file_is_read_and_checked(tmp_path, capsys):
    from compare.envelope.spec import Spec
    good = tmp_path / "map.toml"
    good.write_text('bridge = "b.toml"\nvh = [0.0, 1.5]\npga = [0.1, 0.5]\nrounds = 0\n')
    spec = Spec.from_toml(good)
    assert spec.bridge == tmp_path / "b.toml" and spec.vh == (0.0, 1.5)
    assert spec.period == 0.2 and spec.rounds == 0
    bad = tmp_path / "bad.toml"
    bad.write_text("vh = [0.5]\npgas = [0.1]\n")
    with pytest.raises(ValueError, match="bad.toml: unknown keys \\['pgas'\\]"):
        Spec.from_toml(bad)
    bad.write_text("pga = [0.0, 0.2]\n")
    with pytest.raises(ValueError, match="bad.toml: Spec.pga must list numbers > 0"):
        Spec.from_toml(bad)
    assert main(["envelope", str(good), "--vh", "-1", "--quiet"]) != 0
    assert "envelope --vh: Spec.vh must list numbers >= 0" in capsys.readouterr().err
    from pathlib import Path
    root = Path(__file__).resolve().parents[1] / "examples"
    for shipped in ("envelope.toml", "envelope-three-span.toml"):
        spec = Spec.from_toml(root / shipped)
        assert spec.bridge is None or spec.bridge.is_file()


def test_a_maps_estimates_hold_at_points_it_did_not_sample(tmp_path):
    """A 3 x 3 map of the paper's bridge with every omitted physics on (0.1-0.4 g, V/H
    0.3-1.2, the first 0.4 s), then points drawn inside it that it did not sample: at
    each, OpenSees' reduced and full-physics runs give an error within `inside`'s stated
    uncertainty of its estimate, in every quantity. The draw is seeded so that a failure
    repeats; another seed is another fair draw."""
    import numpy as np
    from bridge import Bridge
    from compare.envelope import inside, page
    from compare.run.cases import run_all
    bridge, period, t_end, options = Bridge.baseline(), 0.2, 0.4, ("all together",)
    env = analysis.run(bridge, period, (0.3, 0.75, 1.2), t_end, rounds=0,
                       start=(0.1, 0.2, 0.4), cache=None, progress=False, options=options)
    page.write(env, inside.map_file(bridge, period, tmp_path).parent)
    rng = np.random.default_rng(20261224)
    points = [(float(np.exp(rng.uniform(np.log(0.1), np.log(0.4)))),
               float(rng.uniform(0.3, 1.2))) for _ in range(3)]
    runs = run_all(analysis._cases(bridge, points, period, t_end, options), cache=None,
                   progress=False)
    for i, (g, vh) in enumerate(points):
        found = inside.inside(bridge, analysis.motion(g, period, vh, t_end), tmp_path)
        assert found.mapped, found.why
        for q, actual in analysis.errors(runs[2 * i], runs[2 * i + 1]).items():
            value, u = found.errors[q]
            assert abs(actual - value) <= u, (g, vh, q, actual, value, u)


def test_a_spec_runs_on_a_local_dask_cluster_as_on_the_process_pool(tmp_path):
    """The same spec, with `--scheduler ADDRESS` on loopback and without: the same
    samples."""
    distributed = pytest.importorskip("distributed")
    spec = tmp_path / "tiny.toml"
    spec.write_text("vh = [0.5]\npga = [0.2]\nt_end = 0.2\nrounds = 0\n")
    assert main(["envelope", str(spec), "--no-cache", "--quiet", "-o",
                 str(tmp_path / "pool")]) == 0
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, host="127.0.0.1",
                                  dashboard_address=None, processes=True) as cluster:
        try:
            assert main(["envelope", str(spec), "--no-cache", "--quiet", "--scheduler",
                         cluster.scheduler_address, "-o", str(tmp_path / "dask")]) == 0
        finally:
            distributed.default_client().close()
    pd.testing.assert_frame_equal(pd.read_csv(tmp_path / "pool" / "envelope.csv"),
                                  pd.read_csv(tmp_path / "dask" / "envelope.csv"))
