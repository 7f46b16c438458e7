"""Each error path raises its exception, with the crate's message: a missing file is a
FileNotFoundError, a bad parameter a ValueError, the rest an armlab.Error subclass; never a
PanicException."""

from __future__ import annotations

from pathlib import Path

import pytest

import armlab
from conftest import PAPER_ARM


def test_a_missing_urdf_is_a_file_not_found_error() -> None:
    with pytest.raises(FileNotFoundError) as info:
        armlab.run(urdf="no/such/arm.urdf", duration=0.1)
    assert isinstance(info.value, armlab.Error)
    assert "no/such/arm.urdf: reading URDF failed" in str(info.value)
    with pytest.raises(FileNotFoundError):
        armlab.Arm("no/such/arm.urdf")


def test_a_missing_scenario_file_is_a_file_not_found_error(tmp_path: Path) -> None:
    with pytest.raises(FileNotFoundError, match="absent.toml"):
        armlab.run(scenario=tmp_path / "absent.toml")


@pytest.mark.parametrize(
    "options, message",
    [
        ({"duration": -1.0}, "invalid parameter `duration` = -1"),
        ({"dt": 0.0}, "invalid parameter `dt`"),
        ({"controller": "nope"}, "invalid parameter `controller` = 'nope'"),
        ({"beta": [1.0, 2.0, 3.0]}, "gains.beta"),
        ({"frobnicate": 1}, "unknown option `frobnicate`"),
        ({"seed": "one"}, "invalid parameter `seed` = 'one'"),
        ({"lock": ["joint9"]}, "is not NAME=VALUE"),
    ],
)
def test_a_bad_parameter_is_a_value_error(options: dict, message: str) -> None:
    with pytest.raises(ValueError, match=message.replace("(", r"\(")) as info:
        armlab.run(urdf=PAPER_ARM, **{"duration": 0.1, **options})
    assert isinstance(info.value, armlab.ParameterError)


def test_a_bad_scenario_dict_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="unknown field `durashun`"):
        armlab.run(scenario={"urdf": str(PAPER_ARM), "durashun": 1.0})


def test_a_bad_state_for_the_dynamics_is_a_value_error() -> None:
    arm = armlab.Arm(PAPER_ARM)
    with pytest.raises(ValueError, match="needs one per joint: 2"):
        arm.mass_matrix([0.0])
    with pytest.raises(ValueError, match="joint 'joint2'"):
        arm.gravity([0.0, float("nan")])
    with pytest.raises(TypeError):
        arm.bias("qq", [0.0, 0.0])


def test_an_invalid_urdf_is_an_armlab_urdf_error(tmp_path: Path) -> None:
    bad = tmp_path / "bad.urdf"
    bad.write_text("<robot name='x'><link name='a'/><joint name='j' type='revolute'><parent link='a'/><child link='missing'/></joint></robot>")
    with pytest.raises(armlab.UrdfError) as info:
        armlab.run(urdf=bad, duration=0.1)
    assert not isinstance(info.value, ValueError)
    assert str(bad) in str(info.value)


def test_a_file_that_is_no_log_is_an_armlab_log_error(tmp_path: Path) -> None:
    bad = tmp_path / "x.mcap"
    bad.write_bytes(b"not a log")
    with pytest.raises(armlab.LogError, match="x.mcap"):
        armlab.read_log(bad)
    with pytest.raises(FileNotFoundError):
        armlab.read_log(tmp_path / "absent.mcap")


def test_a_controller_that_is_neither_a_name_nor_callable_is_a_value_error() -> None:
    with pytest.raises(ValueError, match="controller"):
        armlab.run(urdf=PAPER_ARM, controller=42, duration=0.1)
