"""An independent checker of `pmk plan --goal TARGET --json` plans (numpy + pyyaml only): a
helper of tests/test_rearrange.py, written apart from pmk's planner and sharing none of its code.

It reads a lab file, a pair's initial.yaml and target.yaml (tests/data/tidy-pairs) and a plan
JSON, replays the plan on oriented boxes, reports every step that a parallel-gripper arm could
not do, and scores the final boxes against the target boxes with 3-D IoU, as
table-organisation benchmarks do (an object succeeds when IoU > 0.2).

    python tests/tidy_check.py PAIR_DIR PLAN.json [--json] [--match class|identity]
    python tests/tidy_check.py --all PAIRS_DIR PLANS_DIR      # PLANS_DIR/<pair>.json for each pair

The rules (each constant below is one):
- pick / pick-off: the arm holds nothing; the object is movable, in reach, within the payload,
  and clear (no box's bottom on its top over a shared footprint, nothing inside it); the
  grasp's part is the class's, no wider than the aperture, closing along an axis it can (a
  part as wide as one of the box's sides, within 2 mm, spans it there; a narrower one closes
  along the object's x or y);
- turning: the closing axis's |vertical component| at the place is the pick's, within 0.05;
- place / place-on / put-in: the box is supported (its lowest point within 0.01 m of a top with
  shared footprint and its centre over the contacts, or inside a container) and interpenetrates
  no other box by more than 0.01 m but its supports;
- push: the object only slides (friction x mass x g within the push force), its path sampled
  every 1 cm overlaps only its supports;
- the end: no arm holds anything; each target object's IoU with its target box, copies of one
  model matched for the most successes.
"""
from __future__ import annotations

import argparse
import itertools
import json
import math
import os
import re
import sys
from dataclasses import dataclass, field

import numpy as np
import yaml

# ---------------------------------------------------------------------------------------------
# Tolerances (metres, radians). They are the relations' eps (docs/relations.md) unless noted.
SUPPORT_TOL = 0.01       # a bottom within this of a top rests on it
PENETRATION_TOL = 0.01   # interpenetration up to this is perception noise, not a collision
FOOTPRINT_EPS = 0.01     # "footprint within a container's" allows this much overhang
FLOOR = 0.01             # a container's floor is this far above its box's bottom (docs/goals.md)
TURN_TOL = 0.05          # the closing axis's |vertical component| may change by this much
STABLE_MARGIN = 0.002    # the centre may lie this far outside the support polygon
MIN_CONTACT_AREA = 1e-6  # m^2: a contact smaller than 1 mm^2 is a touch, not a support
SIZE_MATCH = 0.005       # objects whose sizes match within this per side are copies (goals.md)
PART_MATCH = 0.002       # a grasp part this close to a box extent spans the whole object there
PUSH_STEP = 0.01         # a push is sampled every centimetre
IOU_SUCCESS = 0.2        # the benchmark's threshold
MC_POINTS = 200_000      # Monte Carlo IoU for boxes tilted other than by 90-degree turns
MC_SEED = 20261218
VERTICAL = 1.0 - 1e-6    # |R[2,k]| above this: the box's axis k is vertical
GRAVITY = 9.81

ACTIONS_PICK = {"pick", "pick-off"}
ACTIONS_PLACE = {"place", "place-on", "put-in"}
AXES = {"x": 0, "y": 1, "z": 2}


# ---------------------------------------------------------------------------------------------
# Rotations

def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]], float)


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s], [0, 1, 0], [-s, 0, c]], float)


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]], float)


def rpy_to_matrix(rpy):
    """ROS convention: R = Rz(yaw) Ry(pitch) Rx(roll)."""
    r, p, y = rpy
    return rot_z(y) @ rot_y(p) @ rot_x(r)


def quat_to_matrix(q):
    """[x, y, z, w] (ROS order) to a rotation matrix; q must be (close to) unit."""
    x, y, z, w = (float(v) for v in q)
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def matrix_to_quat(R):
    """Rotation matrix to [x, y, z, w] (used by tests and by make_pairs.py)."""
    t = np.trace(R)
    if t > 0:
        s = math.sqrt(t + 1.0) * 2
        w, x = 0.25 * s, (R[2, 1] - R[1, 2]) / s
        y, z = (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s
    elif R[0, 0] > R[1, 1] and R[0, 0] > R[2, 2]:
        s = math.sqrt(1.0 + R[0, 0] - R[1, 1] - R[2, 2]) * 2
        w, x = (R[2, 1] - R[1, 2]) / s, 0.25 * s
        y, z = (R[0, 1] + R[1, 0]) / s, (R[0, 2] + R[2, 0]) / s
    elif R[1, 1] > R[2, 2]:
        s = math.sqrt(1.0 + R[1, 1] - R[0, 0] - R[2, 2]) * 2
        w, x = (R[0, 2] - R[2, 0]) / s, (R[0, 1] + R[1, 0]) / s
        y, z = 0.25 * s, (R[1, 2] + R[2, 1]) / s
    else:
        s = math.sqrt(1.0 + R[2, 2] - R[0, 0] - R[1, 1]) * 2
        w, x = (R[1, 0] - R[0, 1]) / s, (R[0, 2] + R[2, 0]) / s
        y, z = (R[1, 2] + R[2, 1]) / s, 0.25 * s
    return [x, y, z, w]


def best_yaw(A):
    """The angle t maximising trace(A @ Rz(t)): the rotation about z that best aligns two frames."""
    return math.atan2(A[0, 1] - A[1, 0], A[0, 0] + A[1, 1])


# ---------------------------------------------------------------------------------------------
# Polygons (convex, counter-clockwise), for footprints

def convex_hull(pts):
    pts = sorted(set((round(float(p[0]), 12), round(float(p[1]), 12)) for p in pts))
    if len(pts) <= 2:
        return [np.array(p) for p in pts]

    def cross(o, a, b):
        return (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])

    lower, upper = [], []
    for p in pts:
        while len(lower) >= 2 and cross(lower[-2], lower[-1], p) <= 1e-15:
            lower.pop()
        lower.append(p)
    for p in reversed(pts):
        while len(upper) >= 2 and cross(upper[-2], upper[-1], p) <= 1e-15:
            upper.pop()
        upper.append(p)
    return [np.array(p) for p in lower[:-1] + upper[:-1]]


def poly_area(P):
    if len(P) < 3:
        return 0.0
    a = 0.0
    for i in range(len(P)):
        x1, y1 = P[i]
        x2, y2 = P[(i + 1) % len(P)]
        a += x1 * y2 - x2 * y1
    return abs(a) / 2.0


def clip_convex(subject, clipper):
    """Sutherland-Hodgman: the intersection of two convex CCW polygons."""
    out = list(subject)
    n = len(clipper)
    for i in range(n):
        a, b = clipper[i], clipper[(i + 1) % n]
        edge = b - a
        inp, out = out, []
        if not inp:
            break

        def side(p):
            return edge[0] * (p[1] - a[1]) - edge[1] * (p[0] - a[0])

        for j in range(len(inp)):
            p, q = inp[j], inp[(j + 1) % len(inp)]
            sp, sq = side(p), side(q)
            if sp >= 0:
                out.append(p)
            if (sp >= 0) != (sq >= 0):
                t = sp / (sp - sq)
                out.append(p + t * (q - p))
    return out


def inside_convex(p, P, margin=0.0):
    """p lies in convex CCW polygon P, or at most `margin` outside it."""
    if len(P) < 3:
        return False
    for i in range(len(P)):
        a, b = P[i], P[(i + 1) % len(P)]
        e = b - a
        L = math.hypot(e[0], e[1])
        if L < 1e-12:
            continue
        if (e[0] * (p[1] - a[1]) - e[1] * (p[0] - a[0])) / L < -margin:
            return False
    return True


# ---------------------------------------------------------------------------------------------
# Oriented boxes

@dataclass
class Box:
    center: np.ndarray
    R: np.ndarray
    size: np.ndarray

    @property
    def half(self):
        return self.size / 2.0

    def corners(self):
        signs = np.array(list(itertools.product((-1, 1), repeat=3)), float)
        return self.center + (signs * self.half) @ self.R.T

    def zmin(self):
        return float(self.center[2] - np.abs(self.R[2]) @ self.half)

    def zmax(self):
        return float(self.center[2] + np.abs(self.R[2]) @ self.half)

    def footprint(self):
        return convex_hull(self.corners()[:, :2])

    def vertical_axis(self):
        """The own axis that is vertical, or None when the box is tilted."""
        k = int(np.argmax(np.abs(self.R[2])))
        return k if abs(self.R[2, k]) >= VERTICAL else None

    def volume(self):
        return float(np.prod(self.size))

    def contains_points(self, pts):
        local = (pts - self.center) @ self.R
        return np.all(np.abs(local) <= self.half + 1e-12, axis=1)

    def moved(self, center, R):
        return Box(np.asarray(center, float), np.asarray(R, float), self.size)


def penetration(a: Box, b: Box) -> float:
    """Interpenetration depth of two oriented boxes (the separating-axis theorem over the 15
    candidate axes): the smallest overlap along any axis, 0 when they are apart. It is the
    distance one box must move to clear the other."""
    d = b.center - a.center
    axes = [a.R[:, i] for i in range(3)] + [b.R[:, j] for j in range(3)]
    axes += [np.cross(a.R[:, i], b.R[:, j]) for i in range(3) for j in range(3)]
    best = math.inf
    for u in axes:
        n = np.linalg.norm(u)
        if n < 1e-9:
            continue
        u = u / n
        ra = np.abs(u @ a.R) @ a.half
        rb = np.abs(u @ b.R) @ b.half
        overlap = ra + rb - abs(d @ u)
        if overlap <= 0:
            return 0.0
        best = min(best, overlap)
    return float(best)


def iou(a: Box, b: Box) -> float:
    """3-D IoU of two oriented boxes as point sets (so a box's own half-turn symmetries need no
    handling). Exact when both have a vertical axis (they differ by rotations about z and by
    90-degree turns: footprints are convex polygons, heights are intervals); deterministic Monte
    Carlo otherwise."""
    if a.vertical_axis() is not None and b.vertical_axis() is not None:
        dz = min(a.zmax(), b.zmax()) - max(a.zmin(), b.zmin())
        if dz <= 0:
            return 0.0
        inter = poly_area(clip_convex(a.footprint(), b.footprint())) * dz
    else:
        if penetration(a, b) <= 0:
            return 0.0
        rng = np.random.default_rng(MC_SEED)
        local = rng.uniform(-1.0, 1.0, size=(MC_POINTS, 3)) * a.half
        pts = a.center + local @ a.R.T
        inter = a.volume() * float(np.mean(b.contains_points(pts)))
    union = a.volume() + b.volume() - inter
    return float(inter / union) if union > 0 else 0.0


# ---------------------------------------------------------------------------------------------
# Reading YAML as YAML 1.2 reads numbers (PyYAML alone takes 1e-3 for a string)

class _Loader(yaml.SafeLoader):
    pass


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"""^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?(?:[eE][-+]?[0-9]+)?$
                  |^[-+]?\.[0-9_]+(?:[eE][-+]?[0-9]+)?$""", re.X),
    list("-+0123456789."))
# YAML 1.2: on/off/yes/no are words (a region's `on:` key must stay the string "on").
for _ch in "oOyYnN":
    _Loader.yaml_implicit_resolvers[_ch] = [
        (tag, rx) for tag, rx in _Loader.yaml_implicit_resolvers.get(_ch, [])
        if tag != "tag:yaml.org,2002:bool"]
_Loader.add_implicit_resolver("tag:yaml.org,2002:bool", re.compile(r"^(?:true|false)$"), list("tf"))


def load_yaml(path):
    with open(path) as f:
        return yaml.load(f, Loader=_Loader)


def pose_of(pose):
    """(centre, R) from a lab or scene pose: position plus orientation [x,y,z,w] or rpy."""
    c = np.array(pose["position"], float)
    if "orientation" in pose and pose["orientation"] is not None:
        R = quat_to_matrix(pose["orientation"])
    elif "rpy" in pose and pose["rpy"] is not None:
        R = rpy_to_matrix(pose["rpy"])
    else:
        R = np.eye(3)
    return c, R


# ---------------------------------------------------------------------------------------------
# The lab

@dataclass
class ObjClass:
    name: str
    parents: list
    size: list | None = None
    mass: float | None = None
    friction: float | None = None
    grasp: list = field(default_factory=list)      # [{part, width, approach}]
    push: list = field(default_factory=list)
    symmetry: str = "box"
    container: bool = False
    movable: bool = False


@dataclass
class Arm:
    name: str
    payload: float
    reach: list            # [(min, max)]
    max_aperture: float
    min_aperture: float
    max_push_force: float


@dataclass
class Lab:
    path: str
    classes: dict
    furniture: dict        # name -> (Box, class name)
    arms: dict
    objects: dict          # lab-known objects with a pose: id -> scene-like dict

    def is_a(self, cls, base):
        seen, todo = set(), [cls]
        while todo:
            c = todo.pop()
            if c == base:
                return True
            if c in seen or c not in self.classes:
                continue
            seen.add(c)
            todo.extend(self.classes[c].parents)
        return False

    def inherited(self, cls, attr, default=None):
        """A class's own value, else its nearest lab ancestor's (breadth first)."""
        todo, seen = [cls], set()
        while todo:
            c = todo.pop(0)
            if c in seen or c not in self.classes:
                continue
            seen.add(c)
            v = getattr(self.classes[c], attr)
            if (v != "box") if attr == "symmetry" else (v not in (None, [])):
                return v
            todo.extend(self.classes[c].parents)
        return default


def load_lab(path) -> Lab:
    d = load_yaml(path)
    classes = {}
    for name, c in (d.get("classes") or {}).items():
        c = c or {}
        parents = c.get("parent", [])
        parents = [parents] if isinstance(parents, str) else list(parents)
        classes[name] = ObjClass(
            name=name, parents=parents, size=c.get("size"), mass=c.get("mass"),
            friction=c.get("friction"), grasp=list(c.get("grasp") or []),
            push=list(c.get("push") or []), symmetry=c.get("symmetry", "box"))
    lab = Lab(path=os.path.abspath(path), classes=classes, furniture={}, arms={}, objects={})
    for c in classes.values():
        c.container = lab.is_a(c.name, "Container")
        c.movable = lab.is_a(c.name, "MovableObject")
    for name, f in (d.get("furniture") or {}).items():
        cls = f.get("class", "Furniture")
        size = f.get("size") or lab.inherited(cls, "size")
        center, R = pose_of(f.get("pose") or {"position": [0, 0, 0]})
        lab.furniture[name] = (Box(center, R, np.array(size, float)), cls)
    for rname, r in (d.get("robots") or {}).items():
        for aname, a in ((r or {}).get("arms") or {}).items():
            g = dict(a.get("gripper") or {})
            if "class" in g:                      # a gripper class gives its figures
                gc = (d.get("classes") or {}).get(g["class"], {})
                g = {**gc, **g}
            payload = a.get("payload")
            if payload is None and a.get("class"):
                payload = (d.get("classes") or {}).get(a["class"], {}).get("payload")
            reach = [(np.array(b["min"], float), np.array(b["max"], float))
                     for b in (a.get("reach") or [])]
            lab.arms[aname] = Arm(aname, float(payload if payload is not None else math.inf),
                                  reach, float(g.get("max_aperture", math.inf)),
                                  float(g.get("min_aperture", 0.0)),
                                  float(g.get("max_push_force", math.inf)))
    for oid, o in (d.get("objects") or {}).items():
        if o.get("pose"):
            lab.objects[oid] = {"id": oid, **o}
    return lab


def closing_axes(width, size):
    """The object's own axes that a grasp part of this width closes along.

    The lab gives a part's width, not its axis, so the checker reads one from the box: a part
    as wide as one of the box's extents (within PART_MATCH) spans the whole object there (a
    book's cover: its thickness) and closes across that extent only; a part narrower than the
    box everywhere it does not match (a handle, a neck, a rim, a wall) closes along the object's
    own x or y, its horizontal axes as it usually stands. Without this link any flip could be
    claimed by naming a narrow part with a convenient axis."""
    match = [k for k in range(3) if abs(size[k] - width) <= PART_MATCH]
    if match:
        return match
    return [k for k in (0, 1) if size[k] > width]


# ---------------------------------------------------------------------------------------------
# Scenes

@dataclass
class SceneObject:
    id: str
    cls: str
    box: Box
    mass: float | None = None     # the scene's override (its whole mass), else the class's


def load_scene(path, lab: Lab | None = None, known: dict | None = None):
    """(lab, {id: SceneObject}) for a scene file. `known` gives the classes and sizes of ids a
    target scene lists without them (the initial scene's)."""
    d = load_yaml(path)
    if lab is None:
        lp = d.get("lab")
        if not lp:
            raise ValueError(f"{path}: no `lab:` to read the classes from")
        lab = load_lab(os.path.join(os.path.dirname(os.path.abspath(path)), lp))
    objs = {}
    for o in d.get("objects") or []:
        oid = o["id"]
        cls = o.get("class") or (known[oid].cls if known and oid in known else None)
        if cls is None:
            raise ValueError(f"{path}: object {oid} has no class")
        size = o.get("size")
        if size is None and known and oid in known and known[oid].cls == cls:
            size = known[oid].box.size
        if size is None:
            size = lab.inherited(cls, "size")
        if size is None:
            raise ValueError(f"{path}: object {oid} has no size (its class {cls} has none)")
        center, R = pose_of(o["pose"])
        objs[oid] = SceneObject(oid, cls, Box(center, R, np.array(size, float)), o.get("mass"))
    return lab, objs


def initial_world(lab, initial):
    """The lab's posed objects, then the initial scene's (which wins)."""
    world = {}
    for oid, o in lab.objects.items():
        size = o.get("size") or lab.inherited(o["class"], "size")
        c, R = pose_of(o["pose"])
        world[oid] = SceneObject(oid, o["class"], Box(c, R, np.array(size, float)))
    world.update(initial)
    return world


# ---------------------------------------------------------------------------------------------
# Support, rest and collision tests on a world of boxes

@dataclass
class Solid:
    """A box in the world: an object (movable or fixed) or a piece of furniture."""
    name: str
    cls: str
    box: Box
    furniture: bool = False
    mass: float | None = None


def supports(lab, box, others, self_name=None):
    """What holds `box` up: (surfaces, containers, contact polygons of the surfaces).

    A surface supports it when the box's lowest point is within SUPPORT_TOL of the surface's
    top and their footprints share some area; a container holds it when the box's footprint is
    within the container's (FOOTPRINT_EPS) and its bottom is within the container's box and not
    below its floor (FLOOR, less SUPPORT_TOL)."""
    zmin = box.zmin()
    fp = box.footprint()
    surfaces, containers, contacts = [], [], []
    for s in others:
        if s.name == self_name:
            continue
        sfp = s.box.footprint()
        if abs(zmin - s.box.zmax()) <= SUPPORT_TOL:
            inter = clip_convex(fp, sfp)
            if poly_area(inter) > MIN_CONTACT_AREA:
                surfaces.append(s.name)
                contacts.append(inter)
        cls = lab.classes.get(s.cls)
        if cls is not None and cls.container:
            floor = s.box.zmin() + FLOOR
            if (floor - SUPPORT_TOL <= zmin < s.box.zmax()
                    and all(inside_convex(p, sfp, FOOTPRINT_EPS) for p in fp)):
                containers.append(s.name)
    return surfaces, containers, contacts


def stable(box, contacts):
    """The box's centre lies over the convex hull of its contacts with its supports."""
    pts = [p for poly in contacts for p in poly]
    if len(pts) < 3:
        return False
    hull = convex_hull(pts)
    return inside_convex(box.center[:2], hull, STABLE_MARGIN)


def resting_on(lab, solid, others):
    """The names of the boxes that rest on `solid` or stand inside it (they block a pick)."""
    out = []
    for o in others:
        if o.name == solid.name:
            continue
        surf, cont, _ = supports(lab, o.box, [solid])
        # "rests on": its bottom meets the top over a shared area; "inside": a container's content
        if surf or cont:
            out.append(o.name)
    return out


def support_failure(lab, box, others, name):
    """None, or why `box` is not held up by anything among `others`."""
    surf, cont, contacts = supports(lab, box, others, name)
    if cont:
        return None, surf + cont
    if not surf:
        fp = box.footprint()
        under = [s for s in others if s.name != name and s.box.zmax() <= box.zmin() + SUPPORT_TOL
                 and poly_area(clip_convex(fp, s.box.footprint())) > MIN_CONTACT_AREA]
        near = max(under, key=lambda s: s.box.zmax(), default=None)
        below = f"the top under it is {near.name}'s at z = {near.box.zmax():.3f}" if near else "nothing is under it"
        return (f"is not supported: its bottom at z = {box.zmin():.3f} rests on no top and is in no "
                f"container ({below})"), []
    if not stable(box, contacts):
        return (f"is not stable: its centre ({box.center[0]:.3f}, {box.center[1]:.3f}) is not over "
                f"its support on {', '.join(surf)}"), surf
    return None, surf


# ---------------------------------------------------------------------------------------------
# The report

@dataclass
class Report:
    pair: str
    ok: bool
    failures: list
    warnings: list
    iou: dict               # target id -> IoU of the object that took that target
    matched: dict           # target id -> the plan's object that took it (when not itself)
    score: float            # mean over target objects of IoU > 0.2 (the benchmark's score)
    mean_iou: float
    steps: int
    no_plan: bool = False   # the plan file says there is no plan (pmk's exit 1: reasons)
    reasons: list = field(default_factory=list)

    @property
    def valid_score(self):
        """The score when the plan is possible, else 0: what a robot would get."""
        return self.score if self.ok else 0.0

    def as_dict(self):
        return {"pair": self.pair, "ok": self.ok, "no_plan": self.no_plan,
                "score": self.score, "valid_score": self.valid_score,
                "mean_iou": self.mean_iou, "steps": self.steps, "iou": self.iou,
                "matched": self.matched, "failures": self.failures,
                "warnings": self.warnings, "reasons": self.reasons}


# ---------------------------------------------------------------------------------------------
# Replaying a plan

class _Sim:
    def __init__(self, lab, world, lenient):
        self.lab = lab
        self.lenient = lenient
        self.objects = {oid: Solid(oid, o.cls, o.box, mass=o.mass) for oid, o in world.items()}
        self.furniture = {n: Solid(n, c, b, True) for n, (b, c) in lab.furniture.items()}
        self.held = {}          # arm -> (object id, closing axis or None, its |vertical| at the pick, Solid)
        self.failures = []      # (step index, text)
        self.warnings = []
        # (step index, text, moved id, its box, other id, its box): judged once matching is known
        self.collisions = []

    def solids(self, exclude=()):
        return [s for s in list(self.objects.values()) + list(self.furniture.values())
                if s.name not in exclude]

    def fail(self, i, step, text):
        self.failures.append((i, f"step {i + 1} ({step.get('action')} {step.get('object')}): {text}"))

    def in_reach(self, arm, p):
        return any(np.all(p >= lo - 1e-9) and np.all(p <= hi + 1e-9) for lo, hi in arm.reach)

    def mass(self, oid):
        o = self.objects[oid]
        if o.mass is not None:
            return float(o.mass)
        return float(self.lab.inherited(o.cls, "mass", 0.0) or 0.0)

    # -- the steps ------------------------------------------------------------------------------
    def step(self, i, st):
        action = st.get("action")
        arm = self.lab.arms.get(st.get("arm"))
        oid = st.get("object")
        if arm is None:
            return self.fail(i, st, f"arm {st.get('arm')!r} is not an arm of the lab "
                                    f"({', '.join(self.lab.arms)})")
        if action in ACTIONS_PICK:
            return self.pick(i, st, arm, oid)
        if action in ACTIONS_PLACE:
            return self.place(i, st, arm, oid)
        if action == "push":
            return self.push(i, st, arm, oid)
        self.fail(i, st, f"unknown action {action!r} (pick, pick-off, place, place-on, put-in, push)")

    def pick(self, i, st, arm, oid):
        held_obj = self.held.get(arm.name)
        if held_obj is not None:
            self.fail(i, st, f"arm {arm.name} already holds {held_obj[0]}")
            return
        if oid not in self.objects:
            where = [a for a, h in self.held.items() if h[0] == oid]
            self.fail(i, st, f"{oid} is held by {where[0]}" if where else f"{oid} is not in the scene")
            return
        solid = self.objects[oid]
        cls = self.lab.classes.get(solid.cls)
        if cls is None or not cls.movable:
            self.fail(i, st, f"{oid} ({solid.cls}) is not a MovableObject: it cannot be picked")
        on_it = resting_on(self.lab, solid, self.solids(exclude={oid}))
        if on_it:
            self.fail(i, st, f"{', '.join(on_it)} rest{'s' if len(on_it) == 1 else ''} on or in {oid}: "
                             f"it is not clear")
        if not self.in_reach(arm, solid.box.center):
            self.fail(i, st, f"{oid} at {_fmt(solid.box.center)} is outside {arm.name}'s reach")
        mass = self.mass(oid)
        if mass > arm.payload:
            self.fail(i, st, f"{oid} ({mass:.2f} kg) is over {arm.name}'s payload ({arm.payload} kg)")
        parts = {g["part"]: g for g in (self.lab.inherited(solid.cls, "grasp", []) or [])}
        grasp = st.get("grasp")
        axis = None
        if not parts:
            self.fail(i, st, f"{oid} ({solid.cls}) has no grasp part: it cannot be picked")
        elif grasp is None:
            if not self.lenient:
                self.fail(i, st, "the step has no \"grasp\" {part, axis}")
            narrow = min(parts.values(), key=lambda g: g["width"])
            if narrow["width"] > arm.max_aperture:
                self.fail(i, st, f"{oid} ({narrow['width']:.3f} m at its narrowest part "
                                 f"{narrow['part']}) does not fit {arm.name}'s gripper "
                                 f"(max {arm.max_aperture} m)")
        else:
            part = parts.get(grasp.get("part"))
            axis = AXES.get(grasp.get("axis"))
            if part is None:
                self.fail(i, st, f"{oid} has no grasp part {grasp.get('part')!r} "
                                 f"({', '.join(parts)})")
            else:
                if part["width"] > arm.max_aperture:
                    self.fail(i, st, f"{oid}'s part {part['part']} ({part['width']:.3f} m) is too "
                                     f"wide for {arm.name}'s gripper (max {arm.max_aperture} m)")
                if part["width"] < arm.min_aperture:
                    self.fail(i, st, f"{oid}'s part {part['part']} ({part['width']:.3f} m) is "
                                     f"narrower than the gripper closes ({arm.min_aperture} m)")
            if axis is None:
                self.fail(i, st, f"grasp axis {grasp.get('axis')!r} is not x, y or z")
            elif part is not None:
                ok_axes = closing_axes(part["width"], solid.box.size)
                if axis not in ok_axes:
                    self.fail(i, st, f"part {part['part']} ({part['width']:.3f} m) closes along "
                                     f"{oid}'s {'/'.join('xyz'[k] for k in ok_axes) or 'no'} axis, "
                                     f"not {grasp.get('axis')} (its box is "
                                     f"{' x '.join(f'{v:.3f}' for v in solid.box.size)} m)")
                    axis = None
        vert = abs(float(solid.box.R[2, axis])) if axis is not None else None
        self.held[arm.name] = (oid, axis, vert, solid)
        del self.objects[oid]

    def _pose(self, i, st, old_R):
        pos = st.get("position")
        if pos is None or len(pos) != 3:
            self.fail(i, st, "the step has no \"position\" [x, y, z]")
            return None, None
        q = st.get("orientation")
        if q is None:
            if not self.lenient:
                self.fail(i, st, "the step has no \"orientation\" [x, y, z, w]")
            return np.array(pos, float), old_R
        n = math.sqrt(sum(float(v) ** 2 for v in q))
        if len(q) != 4 or abs(n - 1) > 1e-3:
            self.fail(i, st, f"orientation {q} is not a unit quaternion [x, y, z, w]")
            return np.array(pos, float), old_R
        return np.array(pos, float), quat_to_matrix(q)

    def place(self, i, st, arm, oid):
        h = self.held.get(arm.name)
        if h is None or h[0] != oid:
            self.fail(i, st, f"arm {arm.name} does not hold {oid}"
                             + (f" (it holds {h[0]})" if h else ""))
            return
        _, axis, vert, solid = h
        center, R = self._pose(i, st, solid.box.R)
        if center is None:
            return
        box = solid.box.moved(center, R)
        if axis is not None:
            now = abs(float(R[2, axis]))
            if abs(now - vert) > TURN_TOL:
                self.fail(i, st, f"a parallel gripper closing along {oid}'s {'xyz'[axis]} axis "
                                 f"cannot turn it so: that axis's vertical component goes from "
                                 f"{vert:.2f} at the pick to {now:.2f} (it may turn only about "
                                 f"the closing axis and the vertical)")
        if not self.in_reach(arm, center):
            self.fail(i, st, f"{_fmt(center)} is outside {arm.name}'s reach")
        others = self.solids()
        why, sup = support_failure(self.lab, box, others, oid)
        if why:
            self.fail(i, st, f"{oid} at {_fmt(center)} {why}")
        self._warn_to(i, st, sup)
        self._collide(i, st, oid, box, others, set(sup))
        self.objects[oid] = Solid(oid, solid.cls, box, mass=solid.mass)
        del self.held[arm.name]

    def _warn_to(self, i, st, sup):
        to = st.get("to")
        if st.get("action") in ("place-on", "put-in") and to and to not in sup:
            self.warnings.append(f"step {i + 1} ({st['action']} {st.get('object')}): \"to\" is "
                                 f"{to} but the box rests on/in {', '.join(sup) or 'nothing'}")

    def _collide(self, i, st, oid, box, others, exempt, prefix=""):
        for s in others:
            if s.name == oid or s.name in exempt:
                continue
            d = penetration(box, s.box)
            if d > PENETRATION_TOL:
                self.collisions.append((i, f"step {i + 1} ({st.get('action')} {st.get('object')}): "
                                           f"{prefix}{oid} interpenetrates {s.name} by {d:.3f} m",
                                        oid, box, s.name, s.box))

    def riders(self, oid):
        """What rests on or stands in `oid`, and on those, recursively (they move with a push)."""
        out, todo = [], [oid]
        while todo:
            base = self.objects[todo.pop()]
            for r in resting_on(self.lab, base, [o for n, o in self.objects.items()
                                                 if n != base.name and n not in out and n != oid]):
                out.append(r)
                todo.append(r)
        return out

    def push(self, i, st, arm, oid):
        if oid not in self.objects:
            self.fail(i, st, f"{oid} is not on the table to push (held or unknown)")
            return
        if self.held.get(arm.name) is not None:
            self.fail(i, st, f"arm {arm.name} holds {self.held[arm.name][0]}: it cannot push")
        solid = self.objects[oid]
        if not (self.lab.inherited(solid.cls, "push", []) or []):
            self.fail(i, st, f"{oid} ({solid.cls}) has no push region: it cannot be pushed")
        center, R = self._pose(i, st, solid.box.R)
        if center is None:
            return
        b0 = solid.box
        # A push slides the box on its support: it may turn about the vertical, nothing else,
        # and stays at its height. Compared per own axis, up to sign (the box's half-turns).
        if np.any(np.abs(np.abs(R[2]) - np.abs(b0.R[2])) > TURN_TOL) or abs(center[2] - b0.center[2]) > SUPPORT_TOL:
            self.fail(i, st, f"a push only slides {oid} on its support (turning it about the "
                             f"vertical): it cannot lift or tilt it")
        riders = self.riders(oid)
        mass = self.mass(oid) + sum(self.mass(r) for r in riders)
        mu = float(self.lab.inherited(solid.cls, "friction", 0.5) or 0.5)
        if mu * mass * GRAVITY > arm.max_push_force:
            self.fail(i, st, f"pushing {oid}{' with ' + ', '.join(riders) if riders else ''} needs "
                             f"{mu * mass * GRAVITY:.1f} N, over {arm.name}'s {arm.max_push_force} N")
        for p in (b0.center, center):
            if not self.in_reach(arm, p):
                self.fail(i, st, f"{_fmt(p)} is outside {arm.name}'s reach")
        yaw = best_yaw((R @ b0.R.T).T)
        moving = {oid, *riders}
        still = [s for s in self.solids() if s.name not in moving]
        s0, c0, _ = supports(self.lab, b0, still, oid)
        sup0 = set(s0) | set(c0)
        end = b0.moved(center, rot_z(yaw) @ b0.R)
        why, sup1 = support_failure(self.lab, end, still, oid)
        if why:
            self.fail(i, st, f"{oid} at {_fmt(center)} {why}")
        radius = float(np.linalg.norm(b0.half[:2])) + 0.1 * len(riders)
        n = max(1, math.ceil(max(np.linalg.norm(center - b0.center), abs(yaw) * radius) / PUSH_STEP))
        seen = set()
        for k in range(1, n + 1):
            t = k / n
            Rt = rot_z(t * yaw)
            c_t = b0.center + t * (center - b0.center)
            for m in [oid] + riders:
                mb = self.objects[m].box
                bt = mb.moved(c_t + Rt @ (mb.center - b0.center), Rt @ mb.R)
                exempt = (sup0 | set(sup1)) if m == oid else set()
                for s in still:
                    if s.name in exempt or (m, s.name) in seen:
                        continue
                    d = penetration(bt, s.box)
                    if d > PENETRATION_TOL:
                        seen.add((m, s.name))
                        self.collisions.append(
                            (i, f"step {i + 1} (push {oid}): {m} sweeps through {s.name} "
                                f"({d:.3f} m deep at {t:.0%} of the push)", m, bt, s.name, s.box))
        Rn = rot_z(yaw)
        for m in [oid] + riders:
            o = self.objects[m]
            box = o.box.moved(center + Rn @ (o.box.center - b0.center), Rn @ o.box.R)
            self.objects[m] = Solid(m, o.cls, box, mass=o.mass)


def _fmt(p):
    return "(" + ", ".join(f"{float(v):.3f}" for v in p) + ")"


# ---------------------------------------------------------------------------------------------
# Matching target objects to the plan's objects, and the score

def _sym_aligned(lab, cls, final: Box, target: Box) -> Box:
    """A `symmetry: cylinder` object is the same under any turn about its own z axis: turn the
    final box about it to the target's best before comparing."""
    if lab.inherited(cls, "symmetry", "box") != "cylinder":
        return final
    t = best_yaw(target.R.T @ final.R)
    return final.moved(final.center, final.R @ rot_z(t))


def _assign(matrix, threshold=IOU_SUCCESS):
    """Rows (targets) to distinct columns (candidates) maximising (successes, total IoU): every
    assignment when both sides have up to 8, greedily (best pair first) beyond. {row: col}."""
    nr, nc = matrix.shape
    if nr == 0 or nc == 0:
        return {}
    if max(nr, nc) <= 8:
        if nr <= nc:       # each row gets a column
            options = ([(r, c) for r, c in enumerate(cols)]
                       for cols in itertools.permutations(range(nc), nr))
        else:              # more targets than copies: each column gets a row
            options = ([(r, c) for c, r in enumerate(rows)]
                       for rows in itertools.permutations(range(nr), nc))
        best, best_key = None, None
        for pairs in options:
            vals = [matrix[r, c] for r, c in pairs]
            key = (sum(v > threshold for v in vals), sum(vals))
            if best_key is None or key > best_key:
                best, best_key = pairs, key
        return dict(best)
    out, used = {}, set()
    for r, c in sorted(((r, c) for r in range(nr) for c in range(nc)), key=lambda rc: -matrix[rc]):
        if r not in out and c not in used:
            out[r] = c
            used.add(c)
    return out


def score_final(lab, world_initial, final_boxes, target, match="class", threshold=IOU_SUCCESS):
    """({target id: IoU}, {target id: plan object}) for final boxes against the target scene.

    A target scene matches by class by default (docs/goals.md): objects of one class whose
    sizes agree within SIZE_MATCH are copies of one model, and each target box goes to one of
    them, the assignment with the most successes (then the most IoU)."""
    ious, who = {}, {}
    groups = {}
    for tid, t in target.items():
        groups.setdefault((t.cls, tuple(np.round(t.box.size / SIZE_MATCH))), []).append(tid)
    for (cls, _), tids in groups.items():
        if match == "identity":
            cands = [tid for tid in tids if tid in final_boxes]
        else:
            size = target[tids[0]].box.size
            cands = sorted(oid for oid, o in world_initial.items()
                           if o.cls == cls and np.all(np.abs(o.box.size - size) <= SIZE_MATCH)
                           and oid in final_boxes)
            # an id the target names that the initial scene has is a candidate of its own class
            cands += [tid for tid in tids if tid in final_boxes and tid not in cands]
        M = np.zeros((len(tids), len(cands)))
        for r, tid in enumerate(tids):
            for c, oid in enumerate(cands):
                if match == "identity" and oid != tid:
                    continue
                fb = _sym_aligned(lab, cls, final_boxes[oid], target[tid].box)
                M[r, c] = iou(fb, target[tid].box)
        if match == "identity":
            assign = {r: cands.index(tid) for r, tid in enumerate(tids) if tid in cands}
        else:
            assign = _assign(M, threshold)
        for r, tid in enumerate(tids):
            if r in assign:
                ious[tid] = float(M[r, assign[r]])
                who[tid] = cands[assign[r]]
            else:
                ious[tid] = 0.0
                who[tid] = None
    return ious, who


def target_interpenetrations(lab, target):
    """The pairs (by target id, or furniture name) that interpenetrate in the target scene
    itself: a plan may make them too (a target's own overlap is what the benchmark asks)."""
    pairs = set()
    items = [(tid, t.box) for tid, t in target.items()] + \
            [(n, b) for n, (b, _) in lab.furniture.items()]
    for (a, ba), (b, bb) in itertools.combinations(items, 2):
        if penetration(ba, bb) > PENETRATION_TOL:
            pairs.add(frozenset((a, b)))
    return pairs


# ---------------------------------------------------------------------------------------------
# The entry points

def load_pair(pair_dir):
    ip = os.path.join(pair_dir, "initial.yaml")
    lab, initial = load_scene(ip)
    world = initial_world(lab, initial)
    _, target = load_scene(os.path.join(pair_dir, "target.yaml"), lab, known=world)
    return lab, world, target


def check(pair_dir, plan_json, lenient=False, match="class", threshold=IOU_SUCCESS) -> Report:
    """Replay `plan_json` (a dict, a JSON string or a path) on the pair and score it. An object
    succeeds when its IoU > threshold (the benchmark's 0.2; a stricter one shows turns of
    near-cubic objects, which keep IoU > 0.2 even lying on their side)."""
    lab, world, target = load_pair(pair_dir)
    if isinstance(plan_json, (str, os.PathLike)):
        if os.path.exists(plan_json):
            with open(plan_json) as f:
                plan_json = json.load(f)
        else:
            plan_json = json.loads(plan_json)
    steps = plan_json.get("plan") or []
    reasons = list(plan_json.get("reasons") or [])
    no_plan = not steps and bool(reasons)

    sim = _Sim(lab, world, lenient)
    for i, st in enumerate(steps):
        sim.step(i, st)
    for arm, h in sim.held.items():
        sim.failures.append((len(steps), f"end: arm {arm} still holds {h[0]}"))

    final = {oid: s.box for oid, s in sim.objects.items()}
    for h in sim.held.values():                # a held object is nowhere on the table
        final.pop(h[0], None)
    ious, who = score_final(lab, world, final, target, match, threshold)

    # An interpenetration that the target scene itself has is its own: excused when the pair
    # interpenetrates in the target and both boxes stand at their targets (IoU > 0.2) then.
    plan_to_target = {oid: tid for tid, oid in who.items() if oid is not None}
    own = target_interpenetrations(lab, target)

    def at_target(name, box):
        if name in lab.furniture:
            return name
        tid = plan_to_target.get(name)
        if tid is None:
            return None
        aligned = _sym_aligned(lab, target[tid].cls, box, target[tid].box)
        return tid if iou(aligned, target[tid].box) > IOU_SUCCESS else None

    for i, text, a, box_a, b, box_b in sim.collisions:
        ta, tb = at_target(a, box_a), at_target(b, box_b)
        if ta and tb and frozenset((ta, tb)) in own:
            sim.warnings.append(text + " (as in the target scene)")
            continue
        sim.failures.append((i, text))
    failures = [t for _, t in sorted(sim.failures, key=lambda x: x[0])]
    if no_plan:
        failures.insert(0, "no plan: " + "; ".join(reasons))

    n = len(ious)
    succ = sum(v > threshold for v in ious.values())
    return Report(
        pair=os.path.basename(os.path.normpath(pair_dir)), ok=not failures, failures=failures,
        warnings=sim.warnings, iou={k: round(v, 4) for k, v in ious.items()},
        matched={t: o for t, o in who.items() if o != t},
        score=succ / n if n else 1.0, mean_iou=sum(ious.values()) / n if n else 1.0,
        steps=len(steps), no_plan=no_plan, reasons=reasons)


def check_scene(lab, objects):
    """Problems of a scene itself (used to validate the pairs): every box held up and stable,
    no two boxes interpenetrating beyond the tolerance except a container and its content."""
    problems = []
    solids = [Solid(o.id, o.cls, o.box) for o in objects.values()] + \
             [Solid(n, c, b, True) for n, (b, c) in lab.furniture.items()]
    for s in solids:
        if s.furniture:
            continue
        why, sup = support_failure(lab, s.box, solids, s.name)
        if why:
            problems.append(f"{s.name} {why}")
        for o in solids:
            if o.name == s.name or o.name in sup:
                continue
            if not o.furniture and s.name in supports(lab, o.box, [s])[1]:
                continue                      # o stands in s
            if o.furniture or o.name > s.name:
                d = penetration(s.box, o.box)
                if d > PENETRATION_TOL:
                    problems.append(f"{s.name} interpenetrates {o.name} by {d:.3f} m")
    return problems


def _print_report(r: Report, threshold=IOU_SUCCESS):
    print(f"pair {r.pair}: {r.steps} steps, {'ok' if r.ok else 'NOT ok'}, score {r.score:.3f} "
          f"(mean IoU {r.mean_iou:.3f})")
    for f in r.failures:
        print(f"  FAIL {f}")
    for w in r.warnings:
        print(f"  warn {w}")
    for tid, v in r.iou.items():
        m = f" (taken by {r.matched[tid]})" if tid in r.matched else ""
        print(f"  {tid:<14} IoU {v:.3f} {'ok' if v > threshold else 'MISSED'}{m}")


def run_all(pairs_dir, plans_dir, lenient=False, match="class", threshold=IOU_SUCCESS):
    index_path = os.path.join(pairs_dir, "index.json")
    if os.path.exists(index_path):
        with open(index_path) as f:
            index = json.load(f)
    else:
        index = [{"name": n} for n in sorted(os.listdir(pairs_dir))
                 if os.path.isdir(os.path.join(pairs_dir, n))]
    rows, missing = [], []
    print(f"{'pair':<28} {'expect':<7} {'steps':>5} {'ok':<4} {'score':>6} {'valid':>6} {'IoU':>6}  first failure")
    for e in index:
        name = e["name"]
        pp = os.path.join(plans_dir, name + ".json")
        if not os.path.exists(pp):
            missing.append(name)
            continue
        try:
            r = check(os.path.join(pairs_dir, name), pp, lenient, match, threshold)
        except (ValueError, KeyError, TypeError, AttributeError) as exc:   # json errors are ValueErrors
            # an empty or broken plan file (a planner that crashed): no plan, and a failure
            r = Report(pair=name, ok=False, failures=[f"unreadable plan file {pp}: {exc}"],
                       warnings=[], iou={}, matched={}, score=0.0, mean_iou=0.0, steps=0)
        expect = e.get("expect", "plan")
        right = (expect == "no-plan") == r.no_plan
        rows.append((r, expect, right))
        first = (r.failures[0] if r.failures else "")[:70]
        ok = "no" if r.no_plan else ("yes" if r.ok else "NO")
        print(f"{name:<28} {expect:<7} {r.steps:>5} {ok:<4} {r.score:>6.3f} {r.valid_score:>6.3f} "
              f"{r.mean_iou:>6.3f}  {first}")
    if rows:
        n = len(rows)
        print(f"\n{n} pairs scored, {len(missing)} without a plan file")
        print(f"mean score {sum(r.score for r, _, _ in rows) / n:.3f}; mean valid score "
              f"(0 for a plan with a failure) {sum(r.valid_score for r, _, _ in rows) / n:.3f}; "
              f"{sum(r.ok for r, _, _ in rows)} plans ok; "
              f"{sum(right for _, _, right in rows)} as expected (a plan, or no plan)")
    else:
        print(f"no plan files in {plans_dir}")
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--all", action="store_true", help="score every pair of PAIRS_DIR that has PLANS_DIR/<pair>.json")
    ap.add_argument("--json", action="store_true", help="print the report as JSON")
    ap.add_argument("--lenient", action="store_true",
                    help="a place without orientation keeps the object's; a pick without grasp skips the turning check")
    ap.add_argument("--match", choices=["class", "identity"], default="class")
    ap.add_argument("--threshold", type=float, default=IOU_SUCCESS,
                    help="IoU above which an object succeeds (default 0.2, the benchmark's)")
    ap.add_argument("first")
    ap.add_argument("second")
    a = ap.parse_args(argv)
    if a.all:
        rows = run_all(a.first, a.second, a.lenient, a.match, a.threshold)
        return 0 if rows and all(r.ok for r, _, _ in rows) else 1
    r = check(a.first, a.second, a.lenient, a.match, a.threshold)
    if a.json:
        print(json.dumps(r.as_dict(), indent=2))
    else:
        _print_report(r, a.threshold)
    return 0 if r.ok else 1


if __name__ == "__main__":
    sys.exit(main())
