"""URDF of a scaled robot: the nominal template rewritten with xmltodict (paper eqs 1-10).

The template (``cpgquad/urdf/quadruped.urdf``) fixes the robot's structure: a box body and four
cylindrical legs on revolute joints (FL, FR, HL, HR). Every number that depends on the body is
recomputed here from :class:`~cpgquad.morphology.RobotSpec` and a
:class:`~cpgquad.morphology.Morphology` and written over the template's values.
"""

from __future__ import annotations

import collections
import functools
import hashlib
import math
import os
import stat
import time
from dataclasses import astuple, dataclass
from importlib import resources
from pathlib import Path

import xmltodict

from cpgquad.atomic import atomic_write
from cpgquad.errors import ConfigError
from cpgquad.morphology import LEG_NAMES, Morphology, RobotSpec

TEMPLATE_NAME = "quadruped.urdf"
CACHE_LIMIT = 512
"""Most URDFs kept in the cache; the least recently used go first (a search makes thousands)."""
STALE_TEMP_SECONDS = 3600.0
"""Age after which a temporary file in the cache is a leftover of a killed process."""


@dataclass(frozen=True)
class LinkInertial:
    """Mass (kg) and principal moments of inertia (kg m^2) of one link about its centre."""

    mass: float
    ixx: float
    iyy: float
    izz: float


@dataclass(frozen=True)
class RobotGeometry:
    """Every body-dependent number of the URDF, in SI units."""

    body_size: tuple[float, float, float]  # length (x), width (y), height (z)
    body: LinkInertial
    leg_length: dict[str, float]
    leg_radius: dict[str, float]
    leg: dict[str, LinkInertial]
    leg_origin_z: dict[str, float]  # centre of each leg below its joint (eq 9)
    joint_xyz: dict[str, tuple[float, float, float]]  # joint origins in the body frame (eq 10)


def robot_geometry(morphology: Morphology, spec: RobotSpec | None = None) -> RobotGeometry:
    """Apply eqs (1)-(10) to the nominal robot ``spec`` scaled by ``morphology``."""
    spec = spec or RobotSpec()
    length = spec.body_length * morphology.body_length  # (4)
    width = spec.body_width * morphology.body_width  # (3)
    height = spec.body_height
    body_mass = spec.body_density * height * width * length  # (2)
    body = LinkInertial(  # (1)
        mass=body_mass,
        ixx=body_mass / 12 * (height**2 + width**2),
        iyy=body_mass / 12 * (height**2 + length**2),
        izz=body_mass / 12 * (length**2 + width**2),
    )
    scale = {
        "F": (morphology.front_leg_length, morphology.front_leg_radius),
        "H": (morphology.hind_leg_length, morphology.hind_leg_radius),
    }
    leg_length, leg_radius, leg, leg_origin_z, joint_xyz = {}, {}, {}, {}, {}
    x_joint = length / 2 - spec.edge_offset
    y_joint = width / 2 - spec.edge_offset
    for name in LEG_NAMES:
        xi_length, xi_radius = scale[name[0]]
        l_leg = spec.leg_length * xi_length  # (7)
        r_leg = spec.leg_radius * xi_radius  # (8)
        m_leg = spec.leg_density * math.pi * r_leg**2 * l_leg  # (6)
        lateral = m_leg * (3 * r_leg**2 + l_leg**2) / 12  # (5)
        leg_length[name], leg_radius[name] = l_leg, r_leg
        leg[name] = LinkInertial(mass=m_leg, ixx=lateral, iyy=lateral, izz=m_leg * r_leg**2 / 2)
        leg_origin_z[name] = -l_leg / 2  # (9): the leg hangs below its joint
        joint_xyz[name] = (  # (10): front at +x, left at +y, joints on the body's underside
            x_joint if name[0] == "F" else -x_joint,
            y_joint if name[1] == "L" else -y_joint,
            -height / 2,
        )
    return RobotGeometry(
        body_size=(length, width, height),
        body=body,
        leg_length=leg_length,
        leg_radius=leg_radius,
        leg=leg,
        leg_origin_z=leg_origin_z,
        joint_xyz=joint_xyz,
    )


@functools.cache
def _template_text() -> str:
    return resources.files("cpgquad").joinpath("urdf", TEMPLATE_NAME).read_text()


def default_urdf_directory() -> Path:
    """Where URDFs go when no directory is given: ``$XDG_CACHE_HOME/cpgquad/urdf`` (by default
    ``~/.cache/cpgquad/urdf``), private to the user (see :func:`private_folder`)."""
    base = os.environ.get("XDG_CACHE_HOME") or Path.home() / ".cache"
    return Path(base) / "cpgquad" / "urdf"


def private_folder(folder: Path) -> Path:
    """Create ``folder`` (mode 0700) if needed; refuse one that others could write to.

    A cache another user owns, or one group or others may write, could hold planted files, so
    :class:`ConfigError` names it and what to do.
    """
    folder.mkdir(mode=0o700, parents=True, exist_ok=True)
    info = folder.lstat()
    uid = os.getuid() if hasattr(os, "getuid") else info.st_uid
    if not stat.S_ISDIR(info.st_mode):
        raise ConfigError(f"URDF cache {str(folder)!r} is not a folder (a link?); remove it")
    if info.st_uid != uid:
        raise ConfigError(
            f"URDF cache {str(folder)!r} belongs to user id {info.st_uid}, not to you "
            f"({uid}); remove it or set XDG_CACHE_HOME to a folder of your own"
        )
    if info.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
        raise ConfigError(
            f"URDF cache {str(folder)!r} is writable by others (mode "
            f"{stat.S_IMODE(info.st_mode):o}); make it private (chmod 700) or remove it"
        )
    return folder


def _prune(folder: Path, keep: int) -> None:
    """Keep the ``keep`` most recently used URDFs of the cache; drop stale temporary files."""
    now = time.time()
    urdfs = []
    for entry in os.scandir(folder):
        try:
            if entry.name.endswith(".tmp"):
                if now - entry.stat().st_mtime > STALE_TEMP_SECONDS:
                    os.unlink(entry.path)
            elif entry.name.startswith("quadruped-") and entry.name.endswith(".urdf"):
                urdfs.append((entry.stat().st_mtime, entry.path))
        except FileNotFoundError:  # another process pruned it first
            continue
    for _, path in sorted(urdfs)[: max(len(urdfs) - keep, 0)]:
        Path(path).unlink(missing_ok=True)


def urdf_file_name(morphology: Morphology, spec: RobotSpec | None = None) -> str:
    """A file name unique to (template, spec, morphology): PyBullet caches files by path."""
    spec = spec or RobotSpec()
    key = repr((_template_text(), astuple(spec), tuple(morphology.to_array().round(12))))
    return f"quadruped-{hashlib.sha256(key.encode()).hexdigest()[:16]}.urdf"


def _fmt(value: float) -> str:
    return repr(float(value))


def _set_inertial(link: dict, inertial: LinkInertial, origin_z: float) -> None:
    block = link["inertial"]
    block["origin"]["@xyz"] = f"0 0 {_fmt(origin_z)}"
    block["mass"]["@value"] = _fmt(inertial.mass)
    for axis in ("ixx", "iyy", "izz"):
        block["inertia"][f"@{axis}"] = _fmt(getattr(inertial, axis))


def _round_foot_collision(length: float, radius: float) -> list[dict]:
    """A leg's collision shapes with a round foot: the cylinder shortened by ``radius`` and a
    sphere of ``radius`` at its end, so the foot's lowest point is where the flat end's is
    when the leg hangs straight down, and the cylinder's rim can never reach the floor first."""
    shaft = length - radius
    return [
        {
            "origin": {"@xyz": f"0 0 {_fmt(-shaft / 2)}", "@rpy": "0 0 0"},
            "geometry": {"cylinder": {"@length": _fmt(shaft), "@radius": _fmt(radius)}},
        },
        {
            "origin": {"@xyz": f"0 0 {_fmt(-shaft)}", "@rpy": "0 0 0"},
            "geometry": {"sphere": {"@radius": _fmt(radius)}},
        },
    ]


def render_urdf(morphology: Morphology, spec: RobotSpec | None = None) -> str:
    """The URDF text of ``morphology`` (the template with every scaled value rewritten)."""
    spec = spec or RobotSpec()
    geometry = robot_geometry(morphology, spec)
    document = xmltodict.parse(_template_text())
    robot = document["robot"]
    links = {link["@name"]: link for link in robot["link"]}
    joints = {joint["@name"]: joint for joint in robot["joint"]}

    body = links["body"]
    _set_inertial(body, geometry.body, 0.0)
    for part in ("visual", "collision"):
        body[part]["geometry"]["box"]["@size"] = " ".join(_fmt(v) for v in geometry.body_size)

    for name in LEG_NAMES:
        leg = links[f"{name}_leg"]
        length, radius = geometry.leg_length[name], geometry.leg_radius[name]
        _set_inertial(leg, geometry.leg[name], geometry.leg_origin_z[name])
        if spec.foot == "round":
            leg["collision"] = _round_foot_collision(length, radius)
        for part in ("visual", "collision") if spec.foot == "flat" else ("visual",):
            leg[part]["origin"]["@xyz"] = f"0 0 {_fmt(geometry.leg_origin_z[name])}"
            cylinder = leg[part]["geometry"]["cylinder"]
            cylinder["@length"] = _fmt(length)
            cylinder["@radius"] = _fmt(radius)
        joint = joints[f"{name}_joint"]
        joint["origin"]["@xyz"] = " ".join(_fmt(v) for v in geometry.joint_xyz[name])
        limit = joint["limit"]
        limit["@lower"] = _fmt(spec.joint_lower)
        limit["@upper"] = _fmt(spec.joint_upper)
        limit["@effort"] = _fmt(spec.servo_max_torque)
        limit["@velocity"] = _fmt(spec.servo_max_velocity)
    return xmltodict.unparse(document, pretty=True)


_RENDERED: collections.OrderedDict[str, bytes] = collections.OrderedDict()


def _rendered(name: str, morphology: Morphology, spec: RobotSpec) -> bytes:
    """The URDF bytes behind file name ``name``; the last 64 are kept (a search revisits)."""
    if name in _RENDERED:
        _RENDERED.move_to_end(name)
    else:
        _RENDERED[name] = render_urdf(morphology, spec).encode()
        if len(_RENDERED) > 64:
            _RENDERED.popitem(last=False)
    return _RENDERED[name]


def write_urdf(
    morphology: Morphology | None = None,
    spec: RobotSpec | None = None,
    directory: str | os.PathLike | None = None,
) -> Path:
    """Write the URDF of ``morphology`` and return its path.

    The file name depends on the template, ``spec`` and ``morphology`` (see
    :func:`urdf_file_name`). An existing file of that name is reused only if its content hash
    equals that of the URDF it should hold (anything else is rewritten). Writing goes through
    a temporary file and a rename, so parallel workers never read a half-written file.
    Without ``directory`` the file goes to the user's private cache
    (:func:`default_urdf_directory`), which keeps the :data:`CACHE_LIMIT` most recently used.
    """
    if morphology is not None and not isinstance(morphology, Morphology):
        raise ConfigError(
            f"write_urdf: morphology must be a Morphology (e.g. Morphology.from_array(...)), "
            f"not {type(morphology).__name__}"
        )
    morphology = morphology or Morphology.nominal()
    spec = spec or RobotSpec()
    if directory is None:
        folder = private_folder(default_urdf_directory())
    else:
        folder = Path(directory)
        if folder.exists() and not folder.is_dir():
            raise ConfigError(f"URDF folder {str(folder)!r} is a file; give a folder")
        folder.mkdir(parents=True, exist_ok=True)
    name = urdf_file_name(morphology, spec)
    path = folder / name
    text = _rendered(name, morphology, spec)
    try:
        reusable = hashlib.sha256(path.read_bytes()).digest() == hashlib.sha256(text).digest()
    except FileNotFoundError:
        reusable = False
    if reusable:
        os.utime(path)  # most recently used
        return path
    atomic_write(path, text)
    if directory is None:
        _prune(folder, CACHE_LIMIT)
    return path
