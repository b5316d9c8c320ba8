"""The robot model as data: masses, Table II corrections, limits (paper Tables II-IV)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from numpy.testing import assert_allclose

from pipeline.errors import ConfigError
from pipeline.joints import NAO_V5_LIMITS
from pipeline.robot.model import PAPER_TABLE_II, ankle_roll_limits, robot_model


def test_v5_link_masses_sum_to_the_paper_total() -> None:
    model = robot_model("V5")
    assert len(model.links) == 25
    assert abs(model.total_mass - 5.30535) < 1e-4  # 0.1 g
    assert abs(math.fsum(link.mass_kg for link in model.links) - 5.305350006) < 1e-4


def test_v4_link_masses_sum() -> None:
    model = robot_model("V4")
    assert abs(model.total_mass - 5.19535) < 1e-4
    v5 = robot_model("V5")
    changed = {
        a.label for a, b in zip(model.links, v5.links, strict=True) if a.mass_kg != b.mass_kg
    }
    assert changed == {
        "Neck", "Right Shoulder", "Left Shoulder", "Right Hip", "Left Hip",
        "Right Tibia", "Left Tibia", "Right Foot", "Left Foot",
    }  # fmt: skip
    assert all(a.com_m == b.com_m for a, b in zip(model.links, v5.links, strict=True))


def test_table_ii_as_printed_is_wrong_and_the_corrections_fix_it() -> None:
    assert abs(math.fsum(r[1] for r in PAPER_TABLE_II) - 6.00388) < 1e-9
    model = robot_model()
    assert model.link("r_wrist").com_m[0] == 0.03434
    assert model.link("LForeArm").mass_kg == 0.07761
    assert model.link("torso").mass_kg == 1.04956
    # everything else is verbatim, and left/right are mirror images
    for (label, mass, x, y, z), link in zip(PAPER_TABLE_II, model.links, strict=True):
        if label not in ("Right Hand", "Left ForeArm", "Torso"):
            assert (link.mass_kg, link.com_m) == (mass, (x, y, z))
    for link in model.links:
        if link.label.startswith("Left"):
            twin = next(t for t in model.links if t.label == "Right" + link.label[4:])
            assert twin.mass_kg == link.mass_kg
            assert_allclose(twin.com_m, np.multiply(link.com_m, [1, -1, 1]))


def test_limits_match_the_paper_tables_in_degrees() -> None:
    lim = robot_model().limits
    assert dict(lim) == NAO_V5_LIMITS
    deg = {k: tuple(np.degrees(v)) for k, v in lim.items()}
    # Table III (pitch control) and Table IV (roll control), 0.05° rounding of the paper
    expected = {
        "RHipPitch": (-88.0, 27.73), "LHipPitch": (-88.0, 27.73),
        "RKneePitch": (-5.9, 121.47), "LKneePitch": (-5.29, 121.04),
        "RAnklePitch": (-67.97, 53.4), "LAnklePitch": (-68.15, 52.86),
        "RAnkleRoll": (-44.06, 22.80), "LAnkleRoll": (-22.79, 44.06),
        "RHipRoll": (-45.29, 21.74), "LHipRoll": (-21.74, 45.29),
    }  # fmt: skip
    for name, (lo, hi) in expected.items():
        assert_allclose(deg[name], (lo, hi), atol=0.05, err_msg=name)


def test_ankle_roll_limit_table_interpolates_and_mirrors() -> None:
    model = robot_model()
    pitch = np.radians([-68.15, -44.12, 0.0, 52.87, 70.0])
    lo, hi = ankle_roll_limits(pitch, "L", model)
    # -44.12° is halfway between -48.13° and -40.11°
    assert_allclose(np.degrees(lo), [-2.86, (-10.31 - 22.80) / 2, -22.79, 0.0, 0.0], atol=0.02)
    assert_allclose(np.degrees(hi), [4.30, (9.74 + 12.61) / 2, 44.06, 2.86, 2.86], atol=0.02)
    rlo, rhi = ankle_roll_limits(pitch, "R", model)
    assert_allclose(rlo, -hi, atol=1e-4)
    assert_allclose(rhi, -lo, atol=1e-4)


def test_unknown_version_is_a_config_error() -> None:
    with pytest.raises(ConfigError):
        robot_model("V6")


def test_foot_height_is_data() -> None:
    model = robot_model().with_dims(foot_height=0.04511)
    assert model.dims.foot_height == 0.04511
    assert robot_model().dims.foot_height == 0.04519
