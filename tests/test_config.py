"""Typed configuration: defaults, YAML overrides and the errors that name the offender."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import pytest
import yaml

from soccer_marl import config
from soccer_marl.config import CONFIG_DIR, ConfigError, find_config, load, read_yaml, to_dict
from soccer_marl.physics_config import PhysicsConfig

REPO = Path(__file__).resolve().parent.parent
PHYSICS_YAML = REPO / "configs" / "physics.yaml"


def test_defaults_load():
    assert load(PhysicsConfig) == PhysicsConfig()


def test_physics_yaml_equals_defaults():
    loaded = load(PhysicsConfig, PHYSICS_YAML)
    assert loaded == PhysicsConfig()
    # and it lists every key, so it documents all of them
    assert set(read_yaml(PHYSICS_YAML)) == {f.name for f in dataclasses.fields(PhysicsConfig)}


def test_physics_yaml_found_relative_to_config_dir():
    assert load(PhysicsConfig, "physics.yaml") == PhysicsConfig()


def test_unknown_key_is_named():
    with pytest.raises(ConfigError, match="unknown_key"):
        load(PhysicsConfig, unknown_key=1)


def test_unknown_key_in_yaml_is_named(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("timestep: 0.005\ntimestpe: 0.01\n")
    with pytest.raises(ConfigError, match="timestpe"):
        load(PhysicsConfig, path)


@pytest.mark.parametrize(("key", "value"), [
    ("timestep", "fast"), ("iterations", 2.5), ("iterations", True), ("cone", "round"),
    ("contact_solref", 0.02), ("contact_solref", [0.02]), ("contact_solref", ["a", 1.0]),
])
def test_wrong_type_raises_naming_key(key, value):
    with pytest.raises(ConfigError, match=key):
        load(PhysicsConfig, **{key: value})


def test_ints_accepted_for_floats_and_tuples_coerced():
    c = load(PhysicsConfig, motor_gain=30, contact_solref=[0.04, 1])
    assert c.motor_gain == 30.0 and isinstance(c.motor_gain, float)
    assert c.contact_solref == (0.04, 1.0)
    assert all(isinstance(v, float) for v in c.contact_solref)


def test_invalid_value_raises():
    with pytest.raises(ConfigError, match="divide"):
        load(PhysicsConfig, timestep=0.003)
    with pytest.raises(ConfigError, match="solref"):
        load(PhysicsConfig, timestep=0.01, contact_solref=[0.015, 1.0])


@pytest.mark.parametrize("text", ["- 1\n- 2\n", "just a string\n", "42\n"])
def test_non_mapping_yaml_raises(tmp_path, text):
    path = tmp_path / "bad.yaml"
    path.write_text(text)
    with pytest.raises(ConfigError, match="mapping"):
        load(PhysicsConfig, path)


def test_invalid_yaml_raises(tmp_path):
    path = tmp_path / "broken.yaml"
    path.write_text("timestep: [0.005\n")
    with pytest.raises(ConfigError, match="YAML"):
        load(PhysicsConfig, path)


def test_missing_file_raises(tmp_path):
    with pytest.raises(ConfigError, match="cannot read"):
        load(PhysicsConfig, tmp_path / "nope.yaml")


def test_empty_yaml_is_defaults(tmp_path):
    path = tmp_path / "empty.yaml"
    path.write_text("# nothing\n")
    assert load(PhysicsConfig, path) == PhysicsConfig()


def test_yaml_then_keyword_overrides(tmp_path):
    path = tmp_path / "p.yaml"
    path.write_text("timestep: 0.01\nmotor_gain: 10\n")
    c = load(PhysicsConfig, path, motor_gain=12.5)
    assert (c.timestep, c.motor_gain, c.substeps) == (0.01, 12.5, 2)


def test_to_dict_round_trip():
    c = load(PhysicsConfig, timestep=0.0025)
    assert load(PhysicsConfig, **to_dict(c)) == c


# -- where the shipped configs are found -------------------------------------------------------
def test_relative_names_prefer_the_working_directory(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert find_config("env/racing.yaml") == CONFIG_DIR / "env" / "racing.yaml"
    assert read_yaml("env/racing.yaml") == yaml.safe_load(
        (REPO / "configs" / "env" / "racing.yaml").read_text())
    (tmp_path / "physics.yaml").write_text("timestep: 0.0025\n")
    assert find_config("physics.yaml") == Path("physics.yaml")
    assert load(PhysicsConfig, "physics.yaml").timestep == 0.0025
    with pytest.raises(ConfigError, match=r"cannot read config env/nosuch\.yaml"):
        read_yaml("env/nosuch.yaml")


def test_shipped_configs_come_from_the_installed_package(tmp_path, monkeypatch):
    """An installed ``soccer_marl.configs`` (here a stand-in package) is read through
    importlib.resources; where none is importable, the checkout's ``configs/`` serves."""
    package = tmp_path / "site" / "standin_configs"
    (package / "env").mkdir(parents=True)
    (package / "physics.yaml").write_text("timestep: 0.01\n")
    (package / "env" / "racing.yaml").write_text("max_steps: 7\n")
    monkeypatch.syspath_prepend(str(tmp_path / "site"))
    monkeypatch.setattr(config, "CONFIG_PACKAGE", "standin_configs")
    root = config.shipped_config_dir()
    assert Path(str(root.joinpath("physics.yaml"))) == package / "physics.yaml"
    monkeypatch.setattr(config, "CONFIG_DIR", root)
    monkeypatch.chdir(tmp_path)
    assert read_yaml("env/racing.yaml") == {"max_steps": 7}
    assert load(PhysicsConfig, "physics.yaml").timestep == 0.01
    monkeypatch.setattr(config, "CONFIG_PACKAGE", "standin_configs_nosuch")
    assert config.shipped_config_dir() == config.CHECKOUT_CONFIG_DIR == REPO / "configs"
    (package / "physics.yaml").unlink()  # a package without the configs does not count
    monkeypatch.setattr(config, "CONFIG_PACKAGE", "standin_configs")
    assert config.shipped_config_dir() == config.CHECKOUT_CONFIG_DIR
