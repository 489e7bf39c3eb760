"""Scenes: presets, TOML in and out, the CLI's `--set` semantics, sun placement, errors."""

import copy
import json
import pickle

import pytest

import skyscatter
from skyscatter import Scene


def test_presets_are_the_commands():
    names = skyscatter.presets()
    assert names[:2] == ["earth", "earth-reference"]
    assert {"mars", "seed", "earth-orbit", "lunar-eclipse", "full-moon", "aircraft"} <= set(names)
    for name in names:
        scene = Scene.preset(name)
        assert scene.name == name
        scene.validate()


def test_unknown_preset_names_the_valid_ones():
    with pytest.raises(ValueError, match=r"^invalid preset = nowhere: expected one of earth, earth-reference"):
        Scene.preset("nowhere")


def test_set_follows_the_cli_paths_and_types():
    scene = Scene.preset("earth")
    scene.set("bodies[0].albedo", [0.1, 0.2, 0.3])
    scene.set("camera.width", 640)
    scene.set("render.multiple_scattering", "none")
    scene.set("camera.fov_deg=90")  # the --set form: one TOML assignment
    text = scene.to_toml()
    again = Scene.from_toml(text)
    assert again.to_toml() == text
    assert "albedo = [0.1, 0.2, 0.3]" in text
    assert "width = 640" in text
    assert 'multiple_scattering = "none"' in text
    assert "fov_deg = 90" in text


def test_numpy_values_are_toml_values():
    np = pytest.importorskip("numpy")
    scene = Scene.preset("earth")
    scene.set("bodies[0].albedo", np.array([0.25, 0.25, 0.25]))
    scene.set("camera.width", np.int64(32))
    assert "albedo = [0.25, 0.25, 0.25]" in scene.to_toml()
    assert "width = 32" in scene.to_toml()


def test_a_set_that_does_not_parse_names_the_field_and_changes_nothing():
    scene = Scene.preset("earth")
    before = scene.to_toml()
    with pytest.raises(ValueError, match=r"^invalid camera\.width = -3: expected a value the scene schema accepts"):
        scene.set("camera.width", -3)
    with pytest.raises(ValueError, match=r"invalid set bodies\.4 = 4: expected an index below 1"):
        scene.set("bodies[4].albedo", 1.0)
    with pytest.raises(ValueError, match=r"^invalid camera\.width = <object"):
        scene.set("camera.width", object())
    assert scene.to_toml() == before


def test_bad_values_are_reported_by_validate_with_field_value_and_range():
    scene = Scene.preset("earth")
    scene.set("render.view_steps", 2)
    with pytest.raises(ValueError) as e:
        scene.validate()
    assert str(e.value) == "invalid render.view_steps = 2: expected 4 to 4096"
    with pytest.raises(ValueError, match="render.view_steps"):
        skyscatter.render(scene, width=4, height=2)


def test_toml_errors_carry_line_and_column(tmp_path):
    with pytest.raises(ValueError, match=r"^<string>:2:9: "):
        Scene.from_toml('name = "x"\nwidth = = 3\n')
    path = tmp_path / "bad.toml"
    path.write_text('name = "x"\nwidth = = 3\n')
    with pytest.raises(ValueError, match=r"bad\.toml:2:9: "):
        Scene.load(path)
    with pytest.raises(OSError, match="missing.toml"):
        Scene.load(tmp_path / "missing.toml")


def test_load_reads_what_to_toml_wrote(tmp_path):
    scene = Scene.preset("mars")
    scene.set_sun(elevation_deg=20.0, azimuth_deg=90.0)
    path = tmp_path / "mars.toml"
    path.write_text(scene.to_toml())
    assert Scene.load(path).to_toml() == scene.to_toml()


def test_sun_by_angles_replaces_a_direction():
    scene = Scene.preset("earth")
    scene.set("suns[0].direction", [1.0, 0.0, 0.0])
    assert scene.sun_elevation_azimuth_deg == pytest.approx((0.0, 90.0), abs=1e-12)
    scene.set_sun(elevation_deg=30.0)
    elevation, azimuth = scene.sun_elevation_azimuth_deg
    assert elevation == pytest.approx(30.0, abs=1e-12)
    assert azimuth == pytest.approx(180.0, abs=1e-12)  # the preset's azimuth is kept
    assert "direction" not in scene.to_toml()


def test_sun_by_date_and_place():
    scene = Scene.preset("earth")
    # Greenwich, local noon at the June solstice: the sun due south, 90 − 51.48 + 23.44 ≈ 62° up.
    scene.set_sun(time="2024-06-20T12:02:00Z", latitude=51.48, longitude=0.0)
    elevation, azimuth = scene.sun_elevation_azimuth_deg
    assert elevation == pytest.approx(61.96, abs=0.1)
    assert azimuth == pytest.approx(180.0, abs=1.0)
    # The date and the place bring that Moon in, as --time does; a later date moves it.
    assert scene.to_toml().count('name = "moon"') == 1
    first = scene.to_toml()
    scene.set_sun(time="2024-06-20T22:00:00Z", latitude=51.48, longitude=0.0)
    assert scene.to_toml().count('name = "moon"') == 1 and scene.to_toml() != first
    scene.set("observer.moon", False)
    scene.set_sun(time="2024-06-21T22:00:00Z", latitude=51.48, longitude=0.0)
    assert 'name = "moon"' not in scene.to_toml()
    with pytest.raises(ValueError, match="time/latitude/longitude"):
        scene.set_sun(time="2024-06-20T12:00:00Z", latitude=51.48)
    with pytest.raises(ValueError, match="latitude"):
        scene.set_sun(time="2024-06-20T12:00:00Z", latitude=95.0, longitude=0.0)
    with pytest.raises(ValueError, match="time"):
        scene.set_sun(time="noon", latitude=0.0, longitude=0.0)


def test_ephemeris_is_the_command(cli):
    args = ("2024-04-08T18:17:18Z", 25.29, -104.14, 1200.0)
    ours = skyscatter.ephemeris(*args)
    theirs = json.loads(
        cli("ephemeris", "--time", args[0], "--latitude", args[1], "--longitude", args[2], "--altitude", args[3], "--json")
    )
    assert ours == theirs
    # Greatest eclipse (NASA): the Moon's centre on the Sun's.
    assert ours["moon"]["elevation_deg"] == pytest.approx(ours["sun"]["elevation_deg"], abs=0.02)
    with pytest.raises(ValueError, match="latitude"):
        skyscatter.ephemeris("2024-04-08T18:17:18Z", 91.0, 0.0)
    with pytest.raises(ValueError, match="time"):
        skyscatter.ephemeris("2024-04-08", 0.0, 0.0)


def test_aerosol_optical_depth_as_the_flag():
    scene = Scene.preset("earth")
    scene.set_aerosol_optical_depth(0.3)
    assert "optical_depth_550nm = 0.3" in scene.to_toml()
    with pytest.raises(ValueError, match=r"^invalid aerosol_optical_depth = 101: expected an optical depth in \[0, 100\]"):
        scene.set_aerosol_optical_depth(101.0)


def test_scenes_copy_and_pickle_as_their_document():
    scene = Scene.preset("earth")
    scene.set("camera.width", 100)
    for other in (scene.copy(), copy.copy(scene), copy.deepcopy(scene), pickle.loads(pickle.dumps(scene))):
        assert other.to_toml() == scene.to_toml()
    twin = scene.copy()
    twin.set("camera.width", 200)
    assert "width = 100" in scene.to_toml()
