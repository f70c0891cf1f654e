"""URDF robot descriptions read without ROS: the links and joints, one chain of them, and its
forward kinematics (numpy).

The standard library's XML parser reads what kinematics needs: every top-level `<joint>`'s
type, parent, child, `<origin xyz rpy>`, `<axis>`, `<limit lower upper>` and `<mimic>`.
Documented limits: geometry, meshes, inertia, transmissions and Gazebo tags are not read (so
`package://` mesh paths need not resolve); xacro is refused with the command that expands it;
a DTD with entities is refused (as for RDF/XML); `floating` and `planar` joints cannot be in
a chain. An SRDF (MoveIt) gives a group's chain: its `<chain base_link tip_link>`, or the
joints it lists.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

from pmk_cli.errors import InputError, Problem

MOVING = ("revolute", "continuous", "prismatic")
KNOWN = (*MOVING, "fixed", "floating", "planar")
MAX_BYTES = 32 * 1024 * 1024


@dataclass(frozen=True)
class Joint:
    name: str
    type: str
    parent: str
    child: str
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    axis: tuple[float, float, float]
    lower: float
    upper: float
    mimic: tuple[str, float, float] | None = None  # (joint, multiplier, offset)


@dataclass
class Description:
    name: str
    file: str
    joints: dict[str, Joint] = field(default_factory=dict)
    links: set[str] = field(default_factory=set)

    def joint_to(self, link: str) -> Joint | None:
        """The joint whose child is ``link`` (None for the root)."""
        return next((j for j in self.joints.values() if j.child == link), None)

    def chain(self, base: str, tip: str) -> list[Joint]:
        """The joints from ``base`` down to ``tip``, in order; InputError when tip is not below base."""
        for link, what in ((base, "base_link"), (tip, "tip_link")):
            if link not in self.links:
                close = _close(link, sorted(self.links))
                raise InputError([Problem(self.file, "", what, f"no link '{link}' in the URDF{close}")])
        out: list[Joint] = []
        link = tip
        while link != base:
            joint = self.joint_to(link)
            if joint is None:
                raise InputError([Problem(self.file, "", "tip_link", f"'{tip}' is not below '{base}' in the URDF's tree")])
            out.append(joint)
            link = joint.parent
        out.reverse()
        for j in out:
            if j.type not in (*MOVING, "fixed"):
                raise InputError([Problem(self.file, f"joint '{j.name}'", "type", f"a {j.type} joint cannot be in an arm's chain")])
        return out

    def path_from_root(self, link: str) -> list[Joint]:
        """The joints from the tree's root down to ``link`` (where the robot's pose puts it)."""
        out: list[Joint] = []
        while (joint := self.joint_to(link)) is not None:
            out.append(joint)
            link = joint.parent
        return list(reversed(out))

    def children(self, link: str) -> list[Joint]:
        return [j for j in self.joints.values() if j.parent == link]


def _close(word: str, choices: list[str]) -> str:
    import difflib

    found = difflib.get_close_matches(word, choices, n=1, cutoff=0.6)
    return f" (did you mean '{found[0]}'?)" if found else ""


def _floats(text: str | None, n: int, default: tuple[float, ...], where: str, problems: list[Problem], file: str) -> tuple:
    if text is None:
        return default
    try:
        values = tuple(float(v) for v in text.split())
    except ValueError:
        values = ()
    if len(values) != n or not all(math.isfinite(v) for v in values):
        problems.append(Problem(file, where, "", f"'{text}' is not {n} finite numbers"))
        return default
    return values


def parse(file: str, data: bytes) -> Description:
    """The description in a URDF file's bytes; InputError naming every problem."""
    if len(data) > MAX_BYTES:
        raise InputError([Problem(file, "", "", f"larger than {MAX_BYTES} bytes: not a robot description pmk reads")])
    head = data[:65536]
    if re.search(rb"<!ENTITY", head, re.I):
        raise InputError([Problem(file, "", "", "a DTD with entities is not accepted")], hint="expand the entities, or export the URDF again")
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise InputError([Problem(file, f"line {exc.position[0]}", "", f"not valid XML ({exc})")]) from None
    # xacro: its elements (an expanded file may still declare the namespace) or its ${...} in names
    # (a file named .xacro with neither is a URDF already, and is read as one)
    if any("xacro" in el.tag for el in root.iter()) or \
            any("${" in value or "$(" in value for el in root.iter() for value in el.attrib.values()):
        raise InputError([Problem(file, "", "", "a xacro file (macros and ${...} to expand), not a URDF")],
                         hint=f"expand it first: `xacro {file} > robot.urdf` (ROS, or `pip install xacro`), then name robot.urdf")
    if root.tag != "robot":
        raise InputError([Problem(file, "", "", f"a URDF's root element is <robot>, not <{root.tag}>")])
    out = Description(root.get("name") or "robot", file)
    problems: list[Problem] = []
    out.links = {link.get("name", "") for link in root.findall("link")}
    for el in root.findall("joint"):
        name = el.get("name") or "?"
        where = f"joint '{name}'"
        kind = el.get("type", "")
        parent, child = el.find("parent"), el.find("child")
        if kind not in KNOWN:
            problems.append(Problem(file, where, "type", f"'{kind}' is not a URDF joint type ({', '.join(KNOWN)})"))
            continue
        if parent is None or child is None:
            problems.append(Problem(file, where, "", "needs <parent link=...> and <child link=...>"))
            continue
        origin = el.find("origin")
        xyz = _floats(origin.get("xyz") if origin is not None else None, 3, (0.0, 0.0, 0.0), where, problems, file)
        rpy = _floats(origin.get("rpy") if origin is not None else None, 3, (0.0, 0.0, 0.0), where, problems, file)
        axis_el = el.find("axis")
        axis = _floats(axis_el.get("xyz") if axis_el is not None else None, 3, (1.0, 0.0, 0.0), where, problems, file)
        norm = math.sqrt(sum(a * a for a in axis))
        axis = tuple(a / norm for a in axis) if norm > 1e-9 else (1.0, 0.0, 0.0)
        lower, upper = -math.pi, math.pi
        limit = el.find("limit")
        if kind in ("revolute", "prismatic"):
            if limit is None or limit.get("lower") is None or limit.get("upper") is None:
                problems.append(Problem(file, where, "limit", f"a {kind} joint needs <limit lower=... upper=...>"))
                continue
            (lower,), (upper,) = (_floats(limit.get(k), 1, (0.0,), where, problems, file) for k in ("lower", "upper"))
            if lower > upper:
                problems.append(Problem(file, where, "limit", f"lower {lower:g} is above upper {upper:g}"))
        mimic_el = el.find("mimic")
        mimic = None
        if mimic_el is not None and mimic_el.get("joint"):
            (mult,), (offset,) = (_floats(mimic_el.get(k), 1, (d,), where, problems, file) for k, d in (("multiplier", 1.0), ("offset", 0.0)))
            mimic = (str(mimic_el.get("joint")), mult, offset)
        out.joints[name] = Joint(name, kind, parent.get("link", ""), child.get("link", ""), xyz, rpy, axis, lower, upper, mimic)  # type: ignore[arg-type]
    if problems:
        raise InputError(problems, hint="fix the URDF (pmk reads joints: type, parent, child, origin, axis, limit, mimic)")
    return out


def srdf_chain(file: str, data: bytes, group: str | None) -> tuple[str, str]:
    """(base_link, tip_link) of an SRDF group (the one named, else the first with a chain)."""
    try:
        root = ET.fromstring(data)
    except ET.ParseError as exc:
        raise InputError([Problem(file, f"line {exc.position[0]}", "", f"not valid XML ({exc})")]) from None
    groups = root.findall("group")
    for g in groups:
        if group is not None and g.get("name") != group:
            continue
        chain = g.find("chain")
        if chain is not None and chain.get("base_link") and chain.get("tip_link"):
            return str(chain.get("base_link")), str(chain.get("tip_link"))
        if group is not None:
            raise InputError([Problem(file, f"group '{group}'", "", "has no <chain base_link tip_link>: give base_link and tip_link")])
    names = ", ".join(str(g.get("name")) for g in groups) or "none"
    raise InputError([Problem(file, "", "group", f"no group {('named ' + repr(group)) if group else 'with a <chain>'} (groups: {names})")],
                     hint="give base_link and tip_link in the lab file")


def gripper_opening(description: Description, tip: str) -> tuple[float, float] | None:
    """(smallest, largest) opening of a parallel gripper below the tip (or beside it, under the
    tip's parent link): its prismatic finger joints' travel, a mimicking finger doubling it.
    None when no prismatic joint is there."""
    for start in (tip, description.joint_to(tip).parent if description.joint_to(tip) else None):
        if start is None:
            continue
        found, todo = [], [start]
        while todo:
            link = todo.pop()
            for j in description.children(link):
                if j.type == "prismatic":
                    found.append(j)
                todo.append(j.child)
        if found:  # each finger's travel; a mimicking finger moves its driver's travel times its multiplier
            driven = {j.name: j for j in found if j.mimic is None}
            travel = sum(j.upper - j.lower for j in driven.values())
            travel += sum((driven[j.mimic[0]].upper - driven[j.mimic[0]].lower) * abs(j.mimic[1])  # type: ignore[index]
                          for j in found if j.mimic is not None and j.mimic[0] in driven)
            return 0.0, travel
    return None


# ---- forward kinematics -----------------------------------------------------------------
def _origin(j: Joint):
    import numpy as np

    r, p, y = j.rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    m = np.eye(4)
    m[:3, :3] = [[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                 [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                 [-sp, cp * sr, cp * cr]]
    m[:3, 3] = j.xyz
    return m


def fixed_transform(joints: list[Joint]):
    """The product of the joints' origins at zero (the root -> base link path)."""
    import numpy as np

    m = np.eye(4)
    for j in joints:
        m = m @ _origin(j)
    return m


def moving(chain: list[Joint]) -> list[Joint]:
    """The chain's joints that a configuration sets (mimic joints follow theirs)."""
    return [j for j in chain if j.type in MOVING and j.mimic is None]


def limits(chain: list[Joint]):
    import numpy as np

    joints = moving(chain)
    return np.array([j.lower for j in joints]), np.array([j.upper for j in joints])


def forward(chain: list[Joint], q, start=None, frames: bool = False):
    """Tip positions (N, 3) for configurations q (N, dof), from ``start`` (a 4x4: where the
    base link is; identity by default). With ``frames``, also each moving joint's axis and
    origin in that frame (N, dof, 3) twice, for Jacobians."""
    import numpy as np

    n = q.shape[0]
    t = np.broadcast_to(np.eye(4) if start is None else start, (n, 4, 4)).copy()
    index = {j.name: k for k, j in enumerate(moving(chain))}
    axes, origins = [], []
    for j in chain:
        t = t @ _origin(j)
        if j.type == "fixed":
            continue
        k = index.get(j.mimic[0] if j.mimic else j.name)
        if k is None:  # mimics a joint outside the chain: held at zero
            continue
        value = q[:, k] * (j.mimic[1] if j.mimic else 1.0) + (j.mimic[2] if j.mimic else 0.0)
        a = np.asarray(j.axis)
        if frames and j.mimic is None:
            axes.append(t[:, :3, :3] @ a)
            origins.append(t[:, :3, 3].copy())
        if j.type == "prismatic":
            step = np.zeros((n, 4, 4))
            step[:, [0, 1, 2, 3], [0, 1, 2, 3]] = 1.0
            step[:, :3, 3] = value[:, None] * a
        else:  # Rodrigues: rotation by value about the unit axis a
            c, s = np.cos(value), np.sin(value)
            x, y, z = a
            step = np.zeros((n, 4, 4))
            step[:, 0, 0], step[:, 0, 1], step[:, 0, 2] = c + x * x * (1 - c), x * y * (1 - c) - z * s, x * z * (1 - c) + y * s
            step[:, 1, 0], step[:, 1, 1], step[:, 1, 2] = y * x * (1 - c) + z * s, c + y * y * (1 - c), y * z * (1 - c) - x * s
            step[:, 2, 0], step[:, 2, 1], step[:, 2, 2] = z * x * (1 - c) - y * s, z * y * (1 - c) + x * s, c + z * z * (1 - c)
            step[:, 3, 3] = 1.0
        t = t @ step
    if frames:
        return t[:, :3, 3], np.stack(axes, 1), np.stack(origins, 1)
    return t[:, :3, 3]
