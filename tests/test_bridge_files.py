"""Bridge files: round trips, bases and overrides, and every kind of malformed
file refused with the file, line and key named."""
import re

import pytest

from bridge import VARIANTS, Bridge, read_bridge, write_bridge
from bridge.files import BridgeFileError, key_lines, read


def _file(tmp_path, text, name="b.toml"):
    path = tmp_path / name
    path.write_text(text)
    return path


@pytest.mark.parametrize("bridge", [Bridge.baseline(), Bridge.baseline("paper-literal"),
                                    Bridge.baseline().replace(span=31.7, cap_mass=0.0,
                                                              bearing_kh=1.234567890123e9)])
def test_a_written_bridge_file_reads_back_equal(tmp_path, bridge):
    path = write_bridge(bridge, tmp_path / "b.toml")
    back = read_bridge(path)
    assert back == bridge
    assert back.to_dict() | {"variant": None} == bridge.to_dict() | {"variant": None}
    assert back.variant == bridge.variant
    # the sources travel with the values
    assert all(back.source(k) == bridge.source(k) for k in bridge.to_dict() if k != "variant")


def test_base_plus_override_equals_replace(tmp_path):
    path = _file(tmp_path, 'base = "baseline"\n[bridge.span]\nvalue = 30.0\nunit = "m"\n'
                           'source = "drawing"\n[bridge]\npier_height = 9\n'
                           'bearing_kh = { value = 1.0e9, unit = "N/m" }\n')
    bridge = read_bridge(path)
    assert bridge == Bridge.baseline().replace(span=30.0, pier_height=9.0, bearing_kh=1e9)
    assert bridge.variant == "b"                             # the file's stem by default
    assert bridge.source("span") == "drawing"
    assert bridge.source("pier_height") == "set in b.toml"
    assert bridge.source("girder_area") == Bridge.baseline().source("girder_area")


def test_a_base_may_be_a_variant_or_another_file(tmp_path):
    _file(tmp_path, 'base = "paper-literal"\nname = "first"\n[bridge]\nspan = 25.0\n', "a.toml")
    second = _file(tmp_path, 'base = "a.toml"\n[bridge]\npier_height = 7.0\n')
    bridge = read_bridge(second)
    expected = Bridge.baseline().replace(**{k: v for k, v in VARIANTS["paper-literal"].items()
                                            if k != "description"}, span=25.0, pier_height=7.0)
    assert bridge == expected


def test_the_shipped_example_is_a_different_bridge():
    bridge = read_bridge("examples/river-crossing.toml")
    assert bridge.variant == "river-crossing"
    changed = {k for k, v in bridge.to_dict().items()
               if k != "variant" and v != getattr(Bridge.baseline(), k)}
    assert {"span", "pier_height", "bearing_kh"} <= changed


MALFORMED = [
    # (file text, line, key, words of the message)
    ('base = "baseline"\n[bridge]\nspan = -1.0\n', 3, "bridge.span", "must be > 0"),
    ('base = "baseline"\n\n[bridge.span]\nunit = "m"\nvalue = 0\n', 5, "bridge.span.value",
     "must be > 0"),
    ('base = "baseline"\n[bridge]\nspam = 3.0\n', 3, "bridge.spam", "did you mean span?"),
    ('base = "baseline"\n[bridge]\nbearing_kk = 3.0\n', 3, "bridge.bearing_kk",
     "did you mean bearing_kz, bearing_kh or abutment_bearing_kz?"),
    ('base = "baseline"\n[bridge]\nxyzzy = 3.0\n', 3, "bridge.xyzzy",
     "the parameters are span, girder_density"),
    ('base = "baseline"\n[bridge]\nspan = "long"\n', 3, "bridge.span", "must be a number or a list of numbers in m"),
    ('base = "baseline"\n[bridge.span]\nvalue = 30.0\nunit = "kN"\n', 4, "bridge.span.unit",
     "unit 'kN' is a force, not a length: give it in m, mm"),
    ('base = "baseline"\n[bridge.bearing_kh]\nvalue = 3.0\nunit = "m"\n', 4,
     "bridge.bearing_kh.unit", "unit 'm' is a length, not a stiffness: give it in N/m"),
    ('base = "baseline"\n[bridge.span]\nvalue = 30.0\nunit = "furlongz"\n', 4,
     "bridge.span.unit", "unknown unit 'furlongz'"),
    ('base = "baseline"\n[bridge.span]\nvalue = 30.0\nunit = 3\n', 4, "bridge.span.unit",
     "must be a string"),
    ('base = "baseline"\n[bridge.span]\nvalue = 30.0\nsorce = "x"\n', 2, "bridge.span",
     "unknown keys ['sorce']"),
    ('base = "baseline"\n[bridge.span]\nunit = "m"\n', 2, "bridge.span", "no 'value'"),
    ('base = "baseline"\n[bridge]\npier_steel_cover = 2.0\n', 3, "bridge.pier_steel_cover",
     "pier radius"),
    ('base = "baseline"\nbearing = 3\n', 2, "bearing", "a bridge file has name, base"),
    ('base = "no-such-variant"\n', 1, "base", "known: baseline"),
    ('name = "a b"\nbase = "baseline"\n', 1, "name", "letters, digits"),
    ('base = "baseline"\n[bridge]\nbearing_damping_ratio = 1.5\n', 3,
     "bridge.bearing_damping_ratio", "bearing_damping_ratio"),
    ('base = "baseline"\n[bridge]\nspan = true\n', 3, "bridge.span", "must be a number"),
]


@pytest.mark.parametrize("text, line, key, words", MALFORMED)
def test_malformed_files_are_refused_with_file_line_and_key(tmp_path, text, line, key, words):
    path = _file(tmp_path, text)
    with pytest.raises(BridgeFileError) as err:
        read_bridge(path)
    message = str(err.value)
    assert message.startswith(f"{path}: line {line}: {key}"), message
    assert words in message


def test_a_file_without_base_must_give_every_value(tmp_path):
    with pytest.raises(BridgeFileError, match=r"no value for girder_density, .*base"):
        read_bridge(_file(tmp_path, "[bridge]\nspan = 30.0\n"))


def test_bad_toml_and_a_loop_of_bases_are_refused(tmp_path):
    with pytest.raises(BridgeFileError, match=r"b\.toml: not a valid TOML file .*line 1"):
        read_bridge(_file(tmp_path, "span = = 3\n"))
    loop = _file(tmp_path, 'base = "b.toml"\n')
    with pytest.raises(BridgeFileError, match="the bases form a loop"):
        read_bridge(loop)
    with pytest.raises(BridgeFileError, match="no such bridge file"):
        read_bridge(tmp_path / "missing.toml")


def test_key_lines_finds_headers_keys_and_inline_tables():
    lines = key_lines('a = 1\n[bridge]\nspan = {value = 3, unit = "m"}\n# x\n[bridge.cap_mass]\n'
                      'value = 2\n[[target]]\nname = "t"\n')
    assert lines[("a",)] == 1
    assert lines[("bridge", "span")] == 3 and lines[("bridge", "span", "unit")] == 3
    assert lines[("bridge", "cap_mass")] == 5 and lines[("bridge", "cap_mass", "value")] == 6
    assert lines[("target", "name")] == 8


def test_read_keeps_the_verify_table(tmp_path):
    found = read(_file(tmp_path, 'base = "baseline"\n[verify]\nperiods = [0.2]\n'))
    assert found.verify == {"periods": [0.2]}
    assert re.fullmatch(r"\d+", str(found.line_of("verify", "periods")))


def test_units_as_a_drawing_gives_them_are_converted_and_kept_as_the_source(tmp_path):
    """mm, kN/m, GPa, t, ft, mm4 and percent read into SI; the unit written stays in the
    parameter's source; SI units and bare numbers read as before."""
    text = ('base = "baseline"\n'
            '[bridge.pier_height]\nvalue = 9000.0\nunit = "mm"\nsource = "drawing S-101"\n'
            '[bridge.bearing_kh]\nvalue = 37500.0\nunit = "kN/m"\n'
            '[bridge.pier_modulus]\nvalue = 32.5\nunit = "GPa"\n'
            '[bridge.cap_mass]\nvalue = 120.0\nunit = "t"\n'
            '[bridge.span]\nvalue = 100.0\nunit = "ft"\n'
            '[bridge.girder_inertia_vertical]\nvalue = 4.2e12\nunit = "mm4"\n'
            '[bridge.bearing_damping_ratio]\nvalue = 3.0\nunit = "%"\n'
            '[bridge]\ngirder_density = 2500.0\n')
    b = read_bridge(_file(tmp_path, text))
    pier = b.pier(1)
    assert pier.pier_height == pytest.approx(9.0, rel=1e-15)
    assert pier.bearing_kh == pytest.approx(3.75e7, rel=1e-15)
    assert pier.pier_modulus == pytest.approx(3.25e10, rel=1e-15)
    assert pier.cap_mass == pytest.approx(1.2e5, rel=1e-15)
    assert b.span == pytest.approx((30.48, 30.48), rel=1e-15)
    assert b.girder_inertia_vertical == pytest.approx(4.2, rel=1e-14)
    assert b.bearing_damping_ratio == pytest.approx(0.03, rel=1e-15)
    assert b.source("pier_height") == "drawing S-101; given as 9000 mm"
    assert b.source("bearing_kh") == "set in b.toml; given as 37500 kN/m"
    assert b.source("girder_density") == "set in b.toml"
    # written back in SI and read again: the same bridge
    again = read_bridge(write_bridge(b, tmp_path / "again.toml"))
    assert again == b


@pytest.mark.parametrize("unit", ["degree", "rad", "dozen"])
def test_a_ratio_takes_a_number_or_percent_only(tmp_path, unit):
    """A damping ratio of 5 "degree" is no ratio, though pint counts an angle as
    dimensionless (it read as 0.0873): refused naming the key and what a ratio takes."""
    text = f'[bridge.bearing_damping_ratio]\nvalue = 5.0\nunit = "{unit}"\n'
    with pytest.raises(ValueError, match=r"bearing_damping_ratio.*not a unit of a ratio.*%"):
        read_bridge(_file(tmp_path, text))
