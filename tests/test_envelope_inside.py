"""`compare.envelope.inside` and the map's runners: the estimate between samples on a plane
made by hand, the spec file, a map whose estimates must hold at points drawn inside it that
it did not sample (OpenSees at each), and the same spec on a local Dask cluster. Apart from
tests/test_envelope.py so that the two files' OpenSees maps run on the two test workers."""
import json
import math

import pandas as pd
import pytest

from compare.cli import main
from compare.envelope import analysis


def _plane() -> list[dict]:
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
    samples = _plane()
    g, v = 0.13, 1.1
    lines = _bracket([0.0, 0.75, 1.5], v)
    assert [line for line, _ in lines] == [0.75, 1.5]
    value, u, checked = estimate(samples, "girder_y", g, [((line,), w) for line, w in lines])
    assert value == pytest.approx(4.0 * math.log(g) + 3.0 * v, rel=1e-12)
    corners = [4.0 * math.log(a) + 3.0 * b for a in (0.1, 0.2) for b in (0.75, 1.5)]
    assert u == pytest.approx(max(max(corners) - value, value - min(corners)), rel=1e-12)
    assert not checked                       # no midpoint sampled: a map before the check
    on = _bracket([0.0, 0.75, 1.5], 0.75)
    assert on == [(0.75, 1.0)]
    value, u, _ = estimate(samples, "girder_y", 0.2, [((0.75,), 1.0)])
    assert value == pytest.approx(4.0 * math.log(0.2) + 2.25) and u == 0.0
    assert _bracket([0.0, 0.75], 1.0) == []                    # beyond the mapped V/H


def test_a_peak_between_two_samples_that_the_check_round_found_widens_the_uncertainty():
    """1 % at 0.1 g and 2 % at 0.4 g, but 10 % at the midpoint a later round sampled:
    between the midpoint and either end the estimate interpolates through it, and its
    uncertainty is at least what interpolating across the whole interval missed the
    midpoint by (8.5 %), where the two samples either side alone would claim 4 %; a
    sample that split no interval (a second one of the first round) checks nothing."""
    from compare.envelope.inside import estimate
    rows = [{"pga_g": g, "vh": 0.5, "quantity": "girder_y", "error_pct": e, "round": r}
            for g, e, r in ((0.1, 1.0, 0), (0.2, 10.0, 1), (0.4, 2.0, 0))]
    value, u, checked = estimate(rows, "girder_y", 0.3, [((0.5,), 1.0)])
    share = math.log(0.3 / 0.2) / math.log(2.0)
    assert value == pytest.approx(10.0 - 8.0 * share, rel=1e-12)
    assert checked and u == pytest.approx(8.5, rel=1e-12)
    rows[1]["round"] = 0
    assert estimate(rows, "girder_y", 0.3, [((0.5,), 1.0)])[2] is False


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
    for shipped in ("envelope.toml", "envelope-three-span.toml", "envelope-pier-height.toml",
                    "envelope-parameters.toml"):
        spec = Spec.from_toml(root / shipped)
        assert spec.bridge is None or spec.bridge.is_file()
    assert [name for name, *_ in Spec.from_toml(root / "envelope-parameters.toml").axes()] \
        == ["pier_height", "pier_steel_ratio"]
    bad.write_text("parameters = [1.0]\n")
    with pytest.raises(ValueError, match="parameters must be a table"):
        Spec.from_toml(bad)


def test_a_maps_estimates_hold_at_points_it_did_not_sample(tmp_path, coarse_map_mesh):
    """A 3 x 3 map of the paper's bridge with every omitted physics on (0.1-0.4 g, V/H
    0.3-1.2, the first 0.3 s) and its check round, then points drawn inside it that it
    did not sample: at each, OpenSees' reduced and full-physics runs give an error within
    `inside`'s stated uncertainty of its estimate, in every quantity. The draw is seeded
    so that a failure repeats; another seed is another fair draw. Without the check round
    the fifth point (0.35 g, V/H 0.70) failed: its pier top is 14.4 % off, where the
    samples at 0.2 and 0.4 g gave 11.7 +- 1.0 % (the error peaks between them)."""
    import numpy as np
    from bridge import Bridge
    from compare.envelope import inside, page
    from compare.run.cases import run_all
    bridge, period, t_end, options = Bridge.baseline(), 0.2, 0.3, ("all together",)
    env = analysis.run(bridge, period, (0.3, 0.75, 1.2), t_end, rounds=0,
                       start=(0.1, 0.2, 0.4), cache=None, progress=False, options=options)
    page.write(env, inside.map_file(bridge, period, tmp_path).parent)
    rng = np.random.default_rng(20261224)
    points = [(float(np.exp(rng.uniform(np.log(0.1), np.log(0.4)))),
               float(rng.uniform(0.3, 1.2))) for _ in range(5)]
    runs = run_all(analysis._cases(bridge, points, period, t_end, options), cache=None,
                   progress=False)
    for i, (g, vh) in enumerate(points):
        found = inside.inside(bridge, analysis.motion(g, period, vh, t_end), tmp_path)
        assert found.mapped and found.checked, found.why
        for q, actual in analysis.errors(runs[2 * i], runs[2 * i + 1]).items():
            value, u = found.errors[q]
            assert abs(actual - value) <= u, (g, vh, q, actual, value, u)


def test_a_spec_runs_on_a_local_dask_cluster_as_on_the_process_pool(tmp_path, coarse_map_mesh):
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


def test_a_map_over_a_bridge_parameter_reaches_the_bridges_between_its_values(tmp_path,
                                                                             coarse_map_mesh):
    """A map of the paper's bridge over its pier height (6 and 10 m, V/H 0.3 and 1.2, two
    intensities, every physics on): filed under the base bridge, it reaches a bridge whose
    pier is 8 m tall, interpolated between the two heights, and not a 12 m one or one that
    differs in another parameter; its page has a row of panels per height."""
    import math
    from bridge import Bridge
    from compare.envelope import inside, page
    bridge = Bridge.baseline()
    env = analysis.run(bridge, 0.2, (0.3, 1.2), 0.2, rounds=0, start=(0.05, 0.2), cache=None,
                       progress=False, options=("all together",), parameter="pier_height",
                       values=(6.0, 10.0))
    assert env.lines == [(0.3, 6.0), (1.2, 6.0), (0.3, 10.0), (1.2, 10.0)]
    assert set(env.boundaries.value) == {6.0, 10.0}
    # where `envelope` writes a map over a parameter: beside the bridge's own map
    paths = page.write(env, inside.map_file(bridge, 0.2, tmp_path).parent.with_name(
        "envelope_T0.2_pier_height"))
    assert paths["map"].is_file() and "| quantity | V/H | pier_height |" in (
        paths["md"].read_text())
    motion = analysis.motion(0.07, 0.2, 0.75, 0.2)
    found = inside.inside(bridge.replace(pier_height=8.0), motion, tmp_path)
    assert found.mapped and "pier_height 6-10" in found.why, found.why
    assert inside.inside(bridge, motion, tmp_path).mapped     # its own 6 m line
    rows = env.samples[env.samples.quantity == "girder_y"]
    # between 0.05 g and the check round's 0.1 g, the geometric mean of 0.05 and 0.2 g
    assert set(rows[rows.check].pga_g) == {0.1}
    share = math.log(0.07 / 0.05) / math.log(0.1 / 0.05)

    def along(vh, h):
        line = rows[(rows.vh == vh) & (rows.value == h)].set_index("pga_g").error_pct
        return line[0.05] + share * (line[0.1] - line[0.05])
    expected = 0.25 * sum(along(vh, h) for vh in (0.3, 1.2) for h in (6.0, 10.0))
    assert found.errors["girder_y"][0] == pytest.approx(expected, rel=1e-12)
    assert "pier_height = 12 beyond" in inside.inside(
        bridge.replace(pier_height=12.0), motion, tmp_path).why
    assert not inside.inside(bridge.replace(pier_height=8.0, cap_mass=3.0e5), motion,
                             tmp_path).mapped


def test_a_parameter_needs_its_values():
    from compare.envelope.spec import Spec
    with pytest.raises(ValueError, match="Spec.parameter and Spec.values go together"):
        Spec(parameter="pier_height")
    from bridge import Bridge
    with pytest.raises(ValueError, match="unknown Bridge parameters"):
        analysis.run(Bridge.baseline(), parameter="pier_heights", values=(6.0,),
                     progress=False)


def test_a_spec_maps_each_of_several_parameters_alone(tmp_path, coarse_map_mesh):
    """A `[parameters]` table maps each parameter over its values with the others at the
    bridge's own, each map filed as a map over that parameter: a bridge between two pier
    heights is reached by the first, one between two cap masses by the second, and one that
    differs in both by neither."""
    from bridge import Bridge
    from compare.envelope import inside
    from compare.envelope.spec import Spec
    spec = tmp_path / "two.toml"
    spec.write_text("vh = [0.5]\npga = [0.1, 0.2]\nt_end = 0.2\nrounds = 0\n"
                    "[parameters]\npier_height = [6.0, 10.0]\ncap_mass = [2.0e5, 4.0e5]\n")
    assert Spec.from_toml(spec).axes() == [("pier_height", (6.0, 10.0), ()),
                                          ("cap_mass", (2.0e5, 4.0e5), ())]
    assert main(["envelope", str(spec), "--no-cache", "--quiet", "-o",
                 str(tmp_path / "maps")]) == 0
    for name in ("pier_height", "cap_mass"):
        assert (tmp_path / "maps" / f"envelope_T0.2_{name}" / "envelope.md").is_file()
    base, motion = Bridge.baseline(), analysis.motion(0.15, 0.2, 0.5, 0.2)
    taller = inside.inside(base.replace(pier_height=8.0), motion, tmp_path)
    heavier = inside.inside(base.replace(cap_mass=3.0e5), motion, tmp_path)
    assert taller.mapped and "pier_height 6-10" in taller.why, taller.why
    assert heavier.mapped and "cap_mass" in heavier.why, heavier.why
    assert not inside.inside(base.replace(pier_height=8.0, cap_mass=3.0e5), motion,
                             tmp_path).mapped
    with pytest.raises(ValueError, match="Spec.parameter and Spec.parameters"):
        Spec(parameter="pier_height", values=(6.0,), parameters=(("cap_mass", (2e5,)),))
    with pytest.raises(ValueError, match="Spec.parameters must name each"):
        Spec(parameters=(("cap_mass", ()),))


def test_a_grid_over_two_parameters_reaches_the_bridges_between_both(tmp_path, coarse_map_mesh):
    """A `[grid]` of pier height (6, 10 m) by cap mass (2e5, 4e5 kg): a map over the pier
    height at each cap mass, filed with the cap mass it holds. A bridge between both
    values is estimated in the two maps and weighted between them: at a sampled intensity
    the mean of the four corners' errors, its uncertainty the farthest bound the two maps
    give; one on a map's cap mass is that map's alone; one beyond the grid is not
    mapped."""
    from bridge import Bridge
    from compare.envelope import inside
    from compare.envelope.spec import Spec
    spec = tmp_path / "grid.toml"
    spec.write_text("vh = [0.5]\npga = [0.2]\nt_end = 0.2\nrounds = 0\n"
                    "[grid]\npier_height = [6.0, 10.0]\ncap_mass = [2.0e5, 4.0e5]\n")
    assert Spec.from_toml(spec).axes() == [
        ("pier_height", (6.0, 10.0), (("cap_mass", 2.0e5),)),
        ("pier_height", (6.0, 10.0), (("cap_mass", 4.0e5),))]
    assert main(["envelope", str(spec), "--no-cache", "--quiet", "-o",
                 str(tmp_path / "maps")]) == 0
    corners = {}
    for mass in (2.0e5, 4.0e5):
        found = json.loads((tmp_path / "maps" / f"envelope_T0.2_pier_height_at_cap_mass_{mass:g}"
                            / "envelope.json").read_text())
        assert found["across"] == [["cap_mass", mass]]
        for s in found["samples"]:
            if s["option"] == "all together":
                corners[(s["value"], mass, s["quantity"])] = s["error_pct"]
    base, motion = Bridge.baseline(), analysis.motion(0.2, 0.2, 0.5, 0.2)
    between = inside.inside(base.replace(pier_height=8.0, cap_mass=3.0e5), motion, tmp_path)
    assert between.mapped and "between the maps of a grid at cap_mass" in between.why, \
        between.why
    for q, (error, u) in between.errors.items():
        per_map = [0.5 * (corners[(6.0, m, q)] + corners[(10.0, m, q)]) for m in (2e5, 4e5)]
        own = [0.5 * abs(corners[(6.0, m, q)] - corners[(10.0, m, q)]) for m in (2e5, 4e5)]
        assert error == pytest.approx(0.5 * sum(per_map), rel=1e-12, abs=1e-12), q
        assert u == pytest.approx(max(o + abs(e - error) for o, e in zip(own, per_map)),
                                  rel=1e-12, abs=1e-12), q
    on_one = inside.inside(base.replace(pier_height=8.0, cap_mass=4.0e5), motion, tmp_path)
    assert on_one.mapped and "cap_mass_400000" in on_one.why, on_one.why
    assert not inside.inside(base.replace(pier_height=8.0, cap_mass=5.0e5), motion,
                             tmp_path).mapped
    with pytest.raises(ValueError, match="Spec.grid must name two or more bridge parameters"):
        Spec(grid=(("cap_mass", (2e5,)),))


def test_a_grid_over_three_parameters_is_read_multilinearly_between_its_corners(tmp_path):
    """Maps made by hand of a grid over pier height (6, 10 m) at each cap mass (2e5, 4e5
    kg) and span (30, 50 m), the all-physics error a plane in pier height, cap mass and
    span, 1 % uncertain at each map: a bridge inside the grid is the plane's value, its
    uncertainty the farthest bound the four corners give; a bridge on a corner's cap
    mass and span is that map's alone; one whose span no map reaches is not mapped, and
    neither is one where a corner's map is missing. A map of a two-parameter grid written
    before grids held several parameters (across one [name, value] pair) still reads."""
    import itertools

    from bridge import Bridge
    from compare.envelope import inside
    from compare.envelope.spec import Spec
    base = Bridge.baseline()

    def plane(h, m, L):
        return 0.5 * h + 1e-5 * m + 0.1 * L

    def write(mass, span, across=None):
        folder = tmp_path / f"envelope_T0.2_pier_height_at_cap_mass_{mass:g}_span_{span:g}"
        folder.mkdir()
        samples = [{"option": "all together", "pga_g": g, "vh": 0.5, "value": h,
                    "quantity": q,
                    "error_pct": plane(h, mass, span) + math.log(g / 0.2) / math.log(2.0)}
                   for g in (0.1, 0.4) for h in (6.0, 10.0) for q in analysis.QUANTITIES]
        (folder / "envelope.json").write_text(json.dumps({
            "bridge": base.replace(cap_mass=mass, span=span).to_dict(), "vh": [0.5],
            "parameter": "pier_height", "values": [6.0, 10.0], "t_end_s": 0.5,
            "across": across or [["cap_mass", mass], ["span", span]], "samples": samples}))
        return folder

    assert Spec(grid=(("pier_height", (6.0, 10.0)), ("cap_mass", (2e5, 4e5)),
                      ("span", (30.0, 50.0)))).axes()[1] == (
        "pier_height", (6.0, 10.0), (("cap_mass", 2e5), ("span", 50.0)))
    with pytest.raises(ValueError, match="each once"):
        Spec(grid=(("pier_height", (6.0,)), ("span", (30.0,)), ("span", (50.0,))))
    for mass, span in itertools.product((2e5, 4e5), (30.0, 50.0)):
        write(mass, span)
    motion = analysis.motion(0.2, 0.2, 0.5, 0.5)
    h, m, L = 7.0, 2.5e5, 45.0
    found = inside.inside(base.replace(pier_height=h, cap_mass=m, span=L), motion, tmp_path)
    assert found.mapped and "between the maps of a grid at cap_mass 200000 and 400000, " \
        "span 30 and 50" in found.why, found.why
    # each corner's map alone: at 0.2 g midway (in log intensity) between its 0.1 and
    # 0.4 g samples, 1 % from either, and at 7 m a quarter of the way from 6 to 10 m,
    # 1.5 % from the 10 m line: its farthest sample 2.5 % away
    corners = [inside.inside(base.replace(pier_height=h, cap_mass=mm, span=LL), motion,
                             tmp_path) for mm in (2e5, 4e5) for LL in (30.0, 50.0)]
    for q, (error, u) in found.errors.items():
        assert error == pytest.approx(plane(h, m, L), rel=1e-9), q
        assert all(c.errors[q][1] == pytest.approx(2.5, rel=1e-9) for c in corners), q
        assert u == pytest.approx(max(c.errors[q][1] + abs(c.errors[q][0] - error)
                                      for c in corners), rel=1e-9), q
        assert u == pytest.approx(4.5, rel=1e-9), q
    on = inside.inside(base.replace(pier_height=h, cap_mass=4e5, span=30.0), motion, tmp_path)
    assert on.mapped and "cap_mass_400000_span_30" in on.why, on.why
    assert on.errors["girder_y"][0] == pytest.approx(plane(h, 4e5, 30.0), rel=1e-9)
    assert not inside.inside(base.replace(pier_height=h, cap_mass=m, span=55.0), motion,
                             tmp_path).mapped
    import shutil
    shutil.rmtree(tmp_path / "envelope_T0.2_pier_height_at_cap_mass_400000_span_50")
    assert not inside.inside(base.replace(pier_height=h, cap_mass=m, span=L), motion,
                             tmp_path).mapped
    # a two-parameter grid's map as written before: across one pair
    for folder in tmp_path.iterdir():
        shutil.rmtree(folder)
    for mass in (2e5, 4e5):
        write(mass, 40.0, across=["cap_mass", mass])
    old = inside.inside(base.replace(pier_height=h, cap_mass=m, span=40.0), motion, tmp_path)
    assert old.mapped and "between the maps of a grid at cap_mass" in old.why, old.why
    assert old.errors["girder_y"][0] == pytest.approx(plane(h, m, 40.0), rel=1e-9)
