"""URDF values against eqs (1)-(10) computed here by hand, and against what PyBullet loads."""

import math
import xml.etree.ElementTree as ET

import numpy as np
import pybullet as pb
import pytest

from cpgquad import Morphology, RobotSpec
from cpgquad.errors import ConfigError
from cpgquad.urdf import urdf_file_name, write_urdf

MORPHOLOGIES = [
    Morphology.nominal(),
    Morphology(0.8, 1.2, 0.9, 1.1, 1.2, 0.8),
    Morphology(1.2, 0.8, 1.2, 0.8, 0.85, 1.15),
]
LEGS = ["FL", "FR", "HL", "HR"]


def expected(m: Morphology, s: RobotSpec) -> dict:
    """Eqs (1)-(10) written out independently of cpgquad.urdf."""
    w, ln, h = s.body_width * m.body_width, s.body_length * m.body_length, s.body_height
    mb = s.body_density * h * w * ln
    out = {
        "body": (
            mb,
            mb / 12 * (h * h + w * w),
            mb / 12 * (h * h + ln * ln),
            mb / 12 * (ln * ln + w * w),
        )
    }
    for j, leg in enumerate(LEGS, start=1):
        front = leg[0] == "F"
        ll = s.leg_length * (m.front_leg_length if front else m.hind_leg_length)
        rl = s.leg_radius * (m.front_leg_radius if front else m.hind_leg_radius)
        ml = s.leg_density * math.pi * rl**2 * ll
        side = ml * (3 * rl**2 + ll**2) / 12
        half_x = ln / 2 - s.edge_offset
        sign_x = (-1) ** (j + 1) if j in (1, 4) else (-1) ** j
        y = (-1) ** (j + 1) * (w / 2 - s.edge_offset)
        out[leg] = {
            "inertial": (ml, side, side, ml * rl**2 / 2),
            "origin_z": -ll / 2,
            "length": ll,
            "radius": rl,
            "joint": (sign_x * half_x, y, -h / 2),
        }
    return out


def floats(text: str) -> list[float]:
    return [float(v) for v in text.split()]


@pytest.mark.parametrize("morphology", MORPHOLOGIES)
def test_urdf_file_matches_equations(tmp_path, morphology):
    spec = RobotSpec()
    want = expected(morphology, spec)
    root = ET.parse(write_urdf(morphology, spec, tmp_path)).getroot()
    links = {link.get("name"): link for link in root.iter("link")}
    joints = {joint.get("name"): joint for joint in root.iter("joint")}

    body = links["body"]
    inertia = body.find("inertial/inertia")
    got = (
        float(body.find("inertial/mass").get("value")),
        *(float(inertia.get(k)) for k in ("ixx", "iyy", "izz")),
    )
    np.testing.assert_allclose(got, want["body"], rtol=1e-12)
    np.testing.assert_allclose(
        floats(body.find("collision/geometry/box").get("size")),
        [
            spec.body_length * morphology.body_length,
            spec.body_width * morphology.body_width,
            spec.body_height,
        ],
    )
    for leg in LEGS:
        link = links[f"{leg}_leg"]
        inertia = link.find("inertial/inertia")
        got = (
            float(link.find("inertial/mass").get("value")),
            *(float(inertia.get(k)) for k in ("ixx", "iyy", "izz")),
        )
        np.testing.assert_allclose(got, want[leg]["inertial"], rtol=1e-12)
        for tag in ("inertial", "visual", "collision"):
            assert floats(link.find(f"{tag}/origin").get("xyz"))[2] == pytest.approx(
                want[leg]["origin_z"]
            )
        cylinder = link.find("collision/geometry/cylinder")
        assert float(cylinder.get("length")) == pytest.approx(want[leg]["length"])
        assert float(cylinder.get("radius")) == pytest.approx(want[leg]["radius"])
        np.testing.assert_allclose(
            floats(joints[f"{leg}_joint"].find("origin").get("xyz")), want[leg]["joint"], atol=1e-15
        )


def test_joint_signs_follow_front_plus_x_left_plus_y(tmp_path):
    root = ET.parse(write_urdf(Morphology.nominal(), None, tmp_path)).getroot()
    xyz = {j.get("name")[:2]: floats(j.find("origin").get("xyz")) for j in root.iter("joint")}
    assert xyz["FL"][0] > 0 and xyz["FR"][0] > 0 and xyz["HL"][0] < 0 and xyz["HR"][0] < 0
    assert xyz["FL"][1] > 0 and xyz["HL"][1] > 0 and xyz["FR"][1] < 0 and xyz["HR"][1] < 0


def test_pybullet_loads_the_equations(tmp_path):
    """Load two bodies in one client; PyBullet reports the hand-computed values for each."""
    spec = RobotSpec()
    client = pb.connect(pb.DIRECT)
    try:
        loaded = []
        for morphology in MORPHOLOGIES[1:]:
            body = pb.loadURDF(
                str(write_urdf(morphology, spec, tmp_path)),
                flags=pb.URDF_USE_INERTIA_FROM_FILE,
                physicsClientId=client,
            )
            want = expected(morphology, spec)
            mass, _, inertia, *_ = pb.getDynamicsInfo(body, -1, physicsClientId=client)
            np.testing.assert_allclose((mass, *inertia), want["body"], rtol=1e-9)
            for index, leg in enumerate(LEGS):
                info = pb.getDynamicsInfo(body, index, physicsClientId=client)
                np.testing.assert_allclose((info[0], *info[2]), want[leg]["inertial"], rtol=1e-9)
                np.testing.assert_allclose(info[3], (0, 0, want[leg]["origin_z"]), atol=1e-12)
                joint = pb.getJointInfo(body, index, physicsClientId=client)
                assert joint[1].decode() == f"{leg}_joint"
                # the joint frame is given relative to the parent's centre of mass (the body's)
                np.testing.assert_allclose(joint[14], want[leg]["joint"], atol=1e-12)
            loaded.append(body)
        inertias = [pb.getDynamicsInfo(b, -1, physicsClientId=client)[2] for b in loaded]
        front_legs = [pb.getDynamicsInfo(b, 0, physicsClientId=client)[0] for b in loaded]
        assert inertias[0][0] != pytest.approx(inertias[1][0])
        assert front_legs[0] != pytest.approx(front_legs[1])
    finally:
        pb.disconnect(client)


def test_a_round_foot_is_a_sphere_ending_where_the_flat_end_does(tmp_path):
    morphology = MORPHOLOGIES[1]
    client = pb.connect(pb.DIRECT)
    try:
        flat, round_ = (
            pb.loadURDF(
                str(write_urdf(morphology, RobotSpec(foot=foot), tmp_path)),
                flags=pb.URDF_USE_INERTIA_FROM_FILE,
                physicsClientId=client,
            )
            for foot in ("flat", "round")
        )
        want = expected(morphology, RobotSpec())
        for index, leg in enumerate(LEGS):
            info = pb.getDynamicsInfo(round_, index, physicsClientId=client)
            np.testing.assert_allclose((info[0], *info[2]), want[leg]["inertial"], rtol=1e-9)
            assert len(pb.getCollisionShapeData(flat, index, physicsClientId=client)) == 1
            shaft, foot = pb.getCollisionShapeData(round_, index, physicsClientId=client)
            length, radius = want[leg]["length"], want[leg]["radius"]
            # PyBullet loads a URDF cylinder as a convex mesh of its polygon; a sphere stays one
            assert (shaft[2], foot[2]) == (pb.GEOM_MESH, pb.GEOM_SPHERE)
            assert foot[3][0] == pytest.approx(radius, rel=1e-9)
            # PyBullet gives the shape's place relative to the leg's centre of mass, which
            # is origin_z below the joint; the sphere's lowest point is the flat end's
            assert foot[5][2] + want[leg]["origin_z"] - radius == pytest.approx(-length, abs=1e-12)
    finally:
        pb.disconnect(client)
    with pytest.raises(ConfigError, match="foot = 'pointy'; allowed: flat, round"):
        RobotSpec(foot="pointy")


def test_file_name_depends_on_morphology_and_spec(tmp_path):
    a, b = MORPHOLOGIES[1], MORPHOLOGIES[2]
    assert urdf_file_name(a) != urdf_file_name(b)
    assert urdf_file_name(a) != urdf_file_name(a, RobotSpec(leg_length=0.06))
    assert urdf_file_name(a) == urdf_file_name(Morphology.from_array(a.to_array()))
    assert write_urdf(a, None, tmp_path) == write_urdf(a, None, tmp_path)
