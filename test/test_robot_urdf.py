"""The URDF made from a robot profile puts every link where the profile does: forward kinematics
of the URDF's joints (read back from its XML) against the profile's own head chain."""
import xml.etree.ElementTree as ET

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from semantic_map_navigation.robot_profile import load_profile
from semantic_map_navigation.robot_urdf import urdf


def joint_transform(joint, angle):
    origin = joint.find("origin")
    xyz = [float(v) for v in origin.get("xyz").split()]
    rpy = [float(v) for v in origin.get("rpy").split()]
    matrix = np.eye(4)
    matrix[:3, :3] = Rotation.from_euler("xyz", rpy).as_matrix()
    matrix[:3, 3] = xyz
    if joint.get("type") == "revolute":
        turn = np.eye(4)
        axis = np.array([float(v) for v in joint.find("axis").get("xyz").split()])
        turn[:3, :3] = Rotation.from_rotvec(axis * angle).as_matrix()
        matrix = matrix @ turn
    return matrix


@pytest.mark.parametrize("robot", ["pr2", "hrp2"])
def test_the_urdf_chain_is_the_profiles(robot):
    profile = load_profile(robot)
    root = ET.fromstring(urdf(profile))
    joints = {j.find("child").get("link"): j for j in root.findall("joint")}
    assert {link.get("name") for link in root.findall("link")} == set(profile.frames[k] for k in (
        "base", "base_link", "head_pan", "head_tilt", "camera", "optical"))
    revolute = {j.get("name"): j for j in root.findall("joint") if j.get("type") == "revolute"}
    assert set(revolute) == {profile.pan.joint, profile.tilt.joint}
    limit = revolute[profile.tilt.joint].find("limit")
    assert (float(limit.get("lower")), float(limit.get("upper"))) == pytest.approx(profile.tilt.limits)
    rng = np.random.default_rng(0)
    for _ in range(5):
        pan, tilt = rng.uniform(*profile.pan.limits), rng.uniform(*profile.tilt.limits)
        angles = {profile.pan.joint: pan, profile.tilt.joint: tilt}
        link, matrix = profile.frames["optical"], np.eye(4)
        while link in joints:
            joint = joints[link]
            matrix = joint_transform(joint, angles.get(joint.get("name"), 0.0)) @ matrix
            link = joint.find("parent").get("link")
        assert link == profile.frames["base"]
        expected = profile.optical_in_base(pan, tilt)
        np.testing.assert_allclose(matrix[:3, 3], expected.position, atol=1e-6)
        np.testing.assert_allclose(matrix[:3, :3], expected.rotation.as_matrix(), atol=1e-6)
