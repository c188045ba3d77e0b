"""Configuration object: presets, round trips, validation messages, design-value helpers."""

import dataclasses
import math

import pytest

from frbcas.config import (BearingConfig, ConfigError, FilmConfig, JeffcottRotorConfig, RingConfig,
                           Turbocharger, load_preset, preset_names)


@pytest.fixture(scope="module")
def tc():
    return load_preset("table1")


def test_presets_available():
    assert {"table1", "jeffcott"} <= set(preset_names())
    with pytest.raises(ValueError, match="table1"):
        load_preset("nonexistent")


@pytest.mark.parametrize("name", ["table1", "jeffcott"])
def test_round_trip_toml_and_dict(name, tmp_path):
    a = load_preset(name)
    path = tmp_path / f"{name}.toml"
    a.to_toml(path)
    b = Turbocharger.from_toml(path)
    assert b == a
    assert Turbocharger.from_dict(a.to_dict()) == a
    b.to_toml(tmp_path / "again.toml")
    assert (tmp_path / "again.toml").read_text() == path.read_text()


def test_table1_values(tc):
    # Table 1 of the reference paper
    b = tc.bearing("compressor")
    assert b.ring.inner_diameter_m == 0.0145 and b.ring.outer_diameter_m == 0.0221
    assert b.inner_film.clearance_m == 18.5e-6 and b.outer_film.clearance_m == 40.5e-6
    assert b.inner_film.length_m == 0.0085 and b.outer_film.length_m == 0.0102
    assert b.journal_diameter_m == pytest.approx(0.014463, rel=1e-12)
    assert tc.rotor.length_m == 0.236
    assert [d.mass_kg for d in tc.rotor.discs] == [0.158, 0.556]
    assert tc.operation.speed_rad_s == pytest.approx(110000 * math.pi / 30, rel=1e-15)
    with pytest.raises(KeyError, match="compressor"):
        tc.bearing("middle")


# (dotted path, bad value, key path that the message must start with)
INVALID = [
    ("name", "", "name"),
    ("rotor.type", "beam", "rotor.type"),
    ("rotor.length_m", -0.236, "rotor.length_m"),
    ("rotor.max_element_length_m", 0.0, "rotor.max_element_length_m"),
    ("rotor.material.density_kgm3", 0.0, "rotor.material.density_kgm3"),
    ("rotor.material.youngs_modulus_Pa", -1.0, "rotor.material.youngs_modulus_Pa"),
    ("rotor.material.poisson_ratio", 0.6, "rotor.material.poisson_ratio"),
    ("rotor.damping.type", "viscous", "rotor.damping.type"),
    ("rotor.damping.beta_s", -1e-6, "rotor.damping.beta_s"),
    ("rotor.damping.damping_ratio", 0.01, "rotor.damping.damping_ratio"),
    ("rotor.sections[0].outer_diameter_m", 0.0, "rotor.sections[0].outer_diameter_m"),
    ("rotor.sections[2].inner_diameter_m", 0.013, "rotor.sections[2].inner_diameter_m"),
    ("rotor.sections[2].end_m", 0.090, "rotor.sections[2].end_m"),
    ("rotor.sections[1].end_m", 0.095, "rotor.sections[2].start_m"),
    ("rotor.sections[4].end_m", 0.240, "rotor.sections[4].end_m"),
    ("rotor.sections[1].outer_diameter_m", 0.0145, "rotor.sections[1].outer_diameter_m"),
    ("rotor.discs[0].mass_kg", 0.0, "rotor.discs[0].mass_kg"),
    ("rotor.discs[0].transverse_inertia_kgm2", -1.0, "rotor.discs[0].transverse_inertia_kgm2"),
    ("rotor.discs[1].polar_inertia_kgm2", 400e-6, "rotor.discs[1].polar_inertia_kgm2"),
    ("rotor.discs[0].position_m", 0.3, "rotor.discs[0].position_m"),
    ("rotor.discs[1].name", "compressor", "rotor.discs[1].name"),
    ("rotor.discs[1].unbalance_gmm", -0.1, "rotor.discs[1].unbalance_gmm"),
    ("bearings[1].name", "compressor", "bearings[1].name"),
    ("bearings[0].position_m", 0.3, "bearings[0].position_m"),
    ("bearings[0].position_m", 0.12, "rotor.sections[2].outer_diameter_m"),
    ("bearings[1].outer_film.clearance_m", -40.5e-6, "bearings[1].outer_film.clearance_m"),
    ("bearings[1].outer_film.clearance_m", 0.6e-3, "bearings[1].outer_film.clearance_m"),
    ("bearings[0].inner_film.clearance_m", 0.4e-3, "bearings[0].inner_film.clearance_m"),
    ("bearings[0].inner_film.length_m", 0.0, "bearings[0].inner_film.length_m"),
    ("bearings[0].inner_film.viscosity_Pas", 0.0, "bearings[0].inner_film.viscosity_Pas"),
    ("bearings[0].outer_film.temperature_C", 400.0, "bearings[0].outer_film.temperature_C"),
    ("bearings[0].outer_film.feed", "slot", "bearings[0].outer_film.feed"),
    ("bearings[0].outer_film.feed_width_m", 0.02, "bearings[0].outer_film.feed_width_m"),
    ("bearings[0].outer_film.feed_axial_position", 1.0, "bearings[0].outer_film.feed_axial_position"),
    ("bearings[0].ring.outer_diameter_m", 0.014, "bearings[0].ring.outer_diameter_m"),
    ("bearings[0].ring.mass_kg", -0.027, "bearings[0].ring.mass_kg"),
    ("bearings[0].ring.density_kgm3", 0.0, "bearings[0].ring.density_kgm3"),
    ("bearings[0].ring.feed_holes", -1, "bearings[0].ring.feed_holes"),
    ("bearings[0].ring.feed_hole_diameter_m", 0.009, "bearings[0].ring.feed_hole_diameter_m"),
    ("bearings[0].ring.polar_inertia_kgm2", 0.0, "bearings[0].ring.polar_inertia_kgm2"),
    ("oil.nu40_mm2s", 1.0, "oil.nu40_mm2s"),
    ("oil.nu40_mm2s", 10.0, "oil.nu100_mm2s"),
    ("oil.density15_kgm3", -880.0, "oil.density15_kgm3"),
    ("oil.supply_pressure_Pa", -2e5, "oil.supply_pressure_Pa"),
    ("oil.inner_film_temperature_C", -100.0, "oil.inner_film_temperature_C"),
    ("oil.thermal_expansion_1K", -1e-4, "oil.thermal_expansion_1K"),
    ("operation.speed_rpm", -1.0, "operation.speed_rpm"),
    ("operation.gravity_mps2", -9.81, "operation.gravity_mps2"),
    ("operation.speed_rpm", "fast", "operation.speed_rpm"),
]


@pytest.mark.parametrize("path, value, key", INVALID, ids=[f"{p}={v}" for p, v, _ in INVALID])
def test_invalid_value_names_key_value_and_range(tc, path, value, key):
    with pytest.raises(ConfigError) as info:
        tc.updated({path: value})
    msg = str(info.value)
    assert msg.startswith(key + ":"), msg
    assert info.value.key == key
    assert isinstance(info.value, ValueError)
    if isinstance(value, float) and key == path:
        assert repr(value) in msg, msg
    assert ("allowed" in msg) or ("choose one of" in msg) or ("unique" in msg) or ("expected" in msg), msg


UNKNOWN = ["colour", "rotor.colour", "rotor.material.colour", "rotor.damping.colour",
           "rotor.sections[0].colour", "rotor.discs[1].colour", "bearings[1].colour",
           "bearings[0].ring.colour", "bearings[0].inner_film.colour", "bearings[1].outer_film.colour",
           "oil.colour", "operation.colour"]


@pytest.mark.parametrize("path", UNKNOWN)
def test_unknown_key_rejected_with_allowed_list(tc, path):
    with pytest.raises(ConfigError) as info:
        tc.updated({path: 1.0})
    msg = str(info.value)
    assert msg.startswith(path + ":"), msg
    assert "unknown key" in msg and "allowed keys" in msg


def test_missing_and_mistyped_keys(tc):
    d = tc.to_dict()
    del d["bearings"][0]["inner_film"]["clearance_m"]
    with pytest.raises(ConfigError, match=r"^bearings\[0\]\.inner_film\.clearance_m: required"):
        Turbocharger.from_dict(d)
    d = tc.to_dict()
    d["rotor"]["sections"] = {"start_m": 0.0}
    with pytest.raises(ConfigError, match=r"^rotor\.sections: expected an array"):
        Turbocharger.from_dict(d)


def test_inner_film_feed_must_come_from_the_ring(tc):
    with pytest.raises(ConfigError, match=r"^bearings\[0\]\.inner_film\.feed: .*ring's holes"):
        tc.updated({"bearings[0].inner_film.feed": "groove", "bearings[0].inner_film.feed_width_m": 0.002})


def test_journal_diameter_tolerance(tc):
    d_j = tc.bearing("compressor").journal_diameter_m
    # within the relative tolerance 1e-6: accepted; outside: rejected with the tolerance stated
    for k in (1, 3):
        tc.updated({f"rotor.sections[{k}].outer_diameter_m": d_j * (1 + 5e-7)})
    with pytest.raises(ConfigError, match="relative tolerance 1e-06"):
        tc.updated({"rotor.sections[1].outer_diameter_m": d_j * (1 + 2e-6)})


def test_updated_by_name_and_index_and_helpers(tc):
    a = tc.updated({"bearings.turbine.outer_film.clearance_m": 45e-6})
    b = tc.updated({"bearings[1].outer_film.clearance_m": 45e-6})
    c = tc.with_film("turbine", "outer", clearance_m=45e-6)
    assert a == b == c
    assert a.bearing("turbine").outer_film.clearance_m == 45e-6
    assert a.bearing("compressor") == tc.bearing("compressor")
    assert tc.bearing("turbine").outer_film.clearance_m == 40.5e-6  # original unchanged
    e = tc.with_bearing("compressor", position_m=0.08)
    assert e.bearing("compressor").position_m == 0.08
    # None removes a key (back to the default)
    f = tc.updated({"bearings.turbine.outer_film.viscosity_Pas": 0.01})
    assert f.updated({"bearings.turbine.outer_film.viscosity_Pas": None}) == tc
    for bad in ("bearings.middle.outer_film.clearance_m", "bearings[5].position_m", "nothing.x"):
        with pytest.raises(ConfigError, match="bearings|nothing"):
            tc.updated({bad: 1.0})
    with pytest.raises(ValueError, match="which"):
        tc.with_film("turbine", "middle", clearance_m=1e-5)


def test_frozen(tc):
    with pytest.raises(dataclasses.FrozenInstanceError):
        tc.name = "x"


def test_ring_mass_and_inertia_from_geometry(tc):
    b = tc.bearing("compressor")
    ro, ri = 0.0221 / 2, 0.0145 / 2
    assert b.ring_mass_kg == 0.027  # given (Table 1)
    assert b.ring_polar_inertia_kgm2 == pytest.approx(0.027 * (ro**2 + ri**2) / 2, rel=1e-14)
    g = tc.updated({"bearings.compressor.ring.mass_kg": None}).bearing("compressor")
    m = 8800.0 * math.pi * (ro**2 - ri**2) * 0.0102  # axial length = outer film length
    assert g.ring_mass_kg == pytest.approx(m, rel=1e-14)
    assert g.ring_polar_inertia_kgm2 == pytest.approx(m * (ro**2 + ri**2) / 2, rel=1e-14)


def test_inner_film_feed_from_ring_holes(tc):
    f = tc.film("compressor", "inner")
    assert f.feed == "holes" and f.feed_angles_deg == (0.0, 90.0, 180.0, 270.0)
    assert f.feed_hole_diameter_m == 0.0015
    assert tc.bearing("compressor").inner_film.feed == "none"
    assert tc.film("compressor", "outer").feed == "groove"


def test_film_viscosity_precedence(tc):
    oil = tc.oil
    assert tc.film_viscosity_Pas("turbine", "inner") == oil.viscosity_Pas(120.0)
    assert tc.film_viscosity_Pas("turbine", "outer") == oil.viscosity_Pas(100.0)
    t = tc.with_film("turbine", "inner", temperature_C=140.0)
    assert t.film_viscosity_Pas("turbine", "inner") == oil.viscosity_Pas(140.0)
    assert t.film_temperature_C("turbine", "inner") == 140.0
    v = t.with_film("turbine", "inner", viscosity_Pas=0.005)  # fixed viscosity wins
    assert v.film_viscosity_Pas("turbine", "inner") == 0.005
    assert oil.inner_viscosity() == oil.viscosity_Pas(120.0)
    assert oil.outer_viscosity(FilmConfig(0.01, 4e-5, viscosity_Pas=0.02)) == 0.02


def test_direct_construction_validates():
    with pytest.raises(ConfigError, match=r"^clearance_m: value -1"):
        FilmConfig(length_m=0.01, clearance_m=-1e-5)
    with pytest.raises(ConfigError, match=r"^outer_diameter_m"):
        RingConfig(inner_diameter_m=0.02, outer_diameter_m=0.01)
    ring = RingConfig(0.0145, 0.0221)
    with pytest.raises(ConfigError, match=r"^inner_film.clearance_m.*c/R < 0.05"):
        BearingConfig("b", 0.05, ring, FilmConfig(0.0085, 5e-4), FilmConfig(0.01, 4e-5))


def test_jeffcott_config():
    j = load_preset("jeffcott")
    assert isinstance(j.rotor, JeffcottRotorConfig)
    assert j.bearings == load_preset("table1").bearings and j.oil == load_preset("table1").oil
    # a single number applies to both sides
    s = j.updated({"rotor.shaft_stiffness_Npm": 1e6})
    assert s.rotor.shaft_stiffness_Npm == (1e6, 1e6)
    with pytest.raises(ConfigError, match=r"^rotor.journal_mass_kg\[1\]"):
        j.updated({"rotor.journal_mass_kg": [0.01, -0.01]})
    with pytest.raises(ConfigError, match=r"^rotor.shaft_stiffness_Npm: .*one number or two"):
        j.updated({"rotor.shaft_stiffness_Npm": [1.0, 2.0, 3.0]})
    d = j.to_dict()
    d["bearings"].append(dict(d["bearings"][0], name="third"))
    with pytest.raises(ConfigError, match=r"^bearings: the Jeffcott rotor needs exactly 2"):
        Turbocharger.from_dict(d)
