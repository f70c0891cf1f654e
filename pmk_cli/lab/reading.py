"""A lab file's sections read into typed values, every problem collected (docs/lab-format.md).

Each section is checked as strictly as a scene: unknown keys with the close one, names, numbers
within the bounds of docs/scene-format.md, and every reference (a parent class, a material, a
region's surface, an arm's sensor) resolved against the lab itself and the metaontology's
vocabulary, whatever order the sections come in.
"""

from __future__ import annotations

import math

from pmk_cli import bounds
from pmk_cli.lab.document import Document, keys, kind, mapping, name, names, number, suggest, text, vector
from pmk_cli.lab.equipment import Equipment
from pmk_cli.lab.model import Entry, Lab, LabClass, Part, Pose
from pmk_cli.reasoning.vocabulary import Vocabulary
from pmk_cli.situation.geometry import IDENTITY, Quat, aabb, quat_from_rpy
from pmk_cli.storage import terms as t
from pmk_cli.world.objects import AXES, SYMMETRIES  # what pmk reads of pmk:symmetry and pmk:closingAxis: the keys' values

TOP = ("pmk-lab", "lab", "label", "comment", "namespace", "prefix", "classes", "robots", "sensors", "furniture", "regions",
       "objects", "tasks")
COMMON = ("label", "comment")
PLURALS = {"furniture": "furniture", "process": "processes", "class": "classes"}
CLASS_KEYS = ("parent", "size", "mass", "content_mass", "material", "friction", "grasp", "push", "detector_label",
              "placement", "symmetry", "payload", "min_aperture", "max_aperture", "max_push_force", *COMMON)
FURNITURE_KEYS = ("class", "pose", "size", *COMMON)
REGION_KEYS = ("on", "min", "max", *COMMON)
OBJECT_KEYS = ("class", "tag", "regions", "pose", "size", "mass", *COMMON)
TASK_KEYS = ("class", "for", "steps", "uses", *COMMON)
APPROACHES = {"side": "SideApproach", "top": "TopApproach"}
GRASP_KEYS = ("part", "width", "approach", "axis", "id")


class Reader(Equipment):
    """The lab as values; ``doc.problems`` says what is wrong."""

    def __init__(self, doc: Document, vocab: Vocabulary, package_path: tuple[str, ...] = ()) -> None:
        self.doc, self.vocab, self.package_path = doc, vocab, package_path
        self.depends: list[tuple[str, str]] = []  # (file, sha256) of the URDFs and SRDFs the lab names
        self.lab_classes: dict[str, LabClass] = {}
        self.defined: dict[str, str] = {}  # name -> what it is ("robot", "region"...), unique in the lab
        self.later: list[tuple[tuple, str, tuple[str, ...]]] = []  # (path, name, kinds it may be): resolved at the end
        self.lab: Lab | None = None
        self.broken: set[str] = set()  # lab classes whose parent was refused

    # ---- names -----------------------------------------------------------------------------
    def define(self, path: tuple, ident: str, what: str) -> bool:
        if ident in self.defined:
            self.doc.bad(path, f"'{ident}' is already the name of a {self.defined[ident]} in this lab; names are unique")
            return False
        self.defined[ident] = what
        return True

    def refer(self, path: tuple, ident: str, *kinds: str) -> str:
        self.later.append((path, ident, kinds))
        return ident

    def pmk_class(self, path: tuple, value: object, under: str, default: str | None = None) -> str | None:
        """A class term: one of the lab's, else of the metaontology, under ``under`` (a local name)."""
        if value is None:
            return t.pmk(default) if default else None
        ident = name(self.doc, path, value)
        if ident is None:
            return None
        if ident in self.raw_classes:
            self.later.append((path, ident, (f"class:{under}",)))
            return self.lab.iri(ident) if self.lab else None
        term = self.vocab.classes.get(ident)
        if term is None:
            choices = self.vocab.subclasses(t.pmk(under)) + list(self.raw_classes)
            self.doc.bad(path, f"unknown class '{ident}'{suggest(ident, choices)}: a class of this lab or of pmk's "
                               f"metaontology under {under} ({', '.join(self.vocab.subclasses(t.pmk(under))[:8])}...)")
            return None
        if not self.vocab.is_a(term, t.pmk(under)):
            self.doc.bad(path, f"'{ident}' is not a kind of {under}")
            return None
        return term

    def individual(self, path: tuple, value: object, of: str) -> str | None:
        """An individual of the metaontology of class ``of``: a material, an approach, a feature."""
        ident = name(self.doc, path, value)
        if ident is None:
            return None
        found = self.vocab.individuals(t.pmk(of))
        if ident in found:
            return found[ident]
        by_case = {k.lower(): v for k, v in found.items()}
        if ident.lower() in by_case:
            return by_case[ident.lower()]
        self.doc.bad(path, f"unknown {of} '{ident}'{suggest(ident, sorted(found))}; pmk's are {', '.join(sorted(found))}")
        return None

    # ---- the document ----------------------------------------------------------------------
    def read(self) -> Lab | None:
        doc, data = self.doc, self.doc.data
        if not isinstance(data, dict):
            doc.bad((), f"a lab file is a mapping with 'pmk-lab: 1' and 'lab', got {kind(data)}")
            return None
        keys(doc, (), data, TOP)
        if data.get("pmk-lab") != 1 or isinstance(data.get("pmk-lab"), bool):
            doc.bad(("pmk-lab",), f"must be the integer 1, got {kind(data.get('pmk-lab'))}" if "pmk-lab" in data
                    else "missing: the format's version, write 'pmk-lab: 1'")
        lab_name = name(doc, ("lab",), data.get("lab")) if "lab" in data else None
        if "lab" not in data:
            doc.bad(("lab",), "missing: the lab's name (lab: my-lab)")
        lab_name = lab_name or "lab"
        namespace = data.get("namespace", f"https://w3id.org/pmk/lab/{lab_name}#")
        if not isinstance(namespace, str) or not namespace.startswith(("http://", "https://", "urn:")) or \
                namespace[-1] not in "#/" or any(c in namespace for c in ' <>"{}|\\^`'):
            doc.bad(("namespace",), f"{kind(namespace)} is not a namespace IRI ending in # or / (https://example.org/my-lab#)")
            namespace = f"https://w3id.org/pmk/lab/{lab_name}#"
        prefix = data.get("prefix", lab_name.lower() if lab_name[0].isalpha() else "lab")
        if not isinstance(prefix, str) or not prefix[:1].isalpha() or not all(c.isalnum() or c in "-_." for c in prefix):
            doc.bad(("prefix",), f"{kind(prefix)} is not a SPARQL prefix name (letters, digits, '-', '_', '.')")
            prefix = "lab"
        self.lab = Lab(doc.file, lab_name, namespace, prefix, text(doc, ("label",), data["label"]) if "label" in data else None,
                       text(doc, ("comment",), data["comment"]) if "comment" in data else None)
        self.raw_classes = data.get("classes") if isinstance(data.get("classes"), dict) else {}
        sections = (("classes", "class", self.a_class), ("regions", "region", self.region), ("furniture", "furniture", self.furniture),
                    ("sensors", "sensor", self.sensor), ("robots", "robot", self.robot), ("objects", "object", self.an_object),
                    ("tasks", "task", self.task))
        for section, what, read in sections:
            entries = mapping(doc, (section,), data.get(section), f"{section} by name")
            for ident, value in (entries or {}).items():
                path = (section, ident)
                if name(doc, path, ident) and self.define(path, ident, what):
                    body = mapping(doc, path, value, f"the {what}'s keys")
                    if body is not None:
                        read(path, ident, body)
        self._resolve()
        self._regions_on_their_surfaces()
        self.lab.depends = list(dict.fromkeys(self.depends))  # type: ignore[union-attr]
        return self.lab

    def _regions_on_their_surfaces(self, eps: float = 0.01) -> None:
        """A placement region lies on its surface's top: its rectangle within the surface's
        footprint (when the lab gives the surface a pose and a size, its own or its class's)."""
        entries = {e.id: e for e in self.lab.entries}  # type: ignore[union-attr]
        for region in (e for e in entries.values() if e.kind == "region" and "minX" in e.values):
            surface = entries.get(next(iter(region.links.get("onSurface", [])), ""))
            if surface is None or surface.pose is None:
                continue
            size = surface.values.get("size") or self._class_size(surface.cls)
            if not size:
                continue
            lo, hi = aabb(surface.pose.position, size, surface.pose.orientation)  # type: ignore[arg-type]
            x0, x1, y0, y1 = (region.values[k] for k in ("minX", "maxX", "minY", "maxY"))
            if x0 < lo[0] - eps or x1 > hi[0] + eps or y0 < lo[1] - eps or y1 > hi[1] + eps:
                self.doc.bad(("regions", region.id), f"the rectangle x {x0:g}..{x1:g}, y {y0:g}..{y1:g} is not on the top of "
                             f"{surface.id} (x {lo[0]:.3g}..{hi[0]:.3g}, y {lo[1]:.3g}..{hi[1]:.3g}): a region lies on its surface")

    def _class_size(self, cls: str) -> tuple[float, ...] | None:
        local = t.local_name(cls)
        seen = set()
        while local in self.lab_classes and local not in seen:
            seen.add(local)
            found = self.lab_classes[local].values.get("size")
            if found:
                return found  # type: ignore[return-value]
            parents = [t.local_name(p) for p in self.lab_classes[local].parents]
            local = next((p for p in parents if p in self.lab_classes), "")
        return None

    def _resolve(self) -> None:
        for path, ident, kinds in self.later:
            what = self.defined.get(ident)
            for k in kinds:
                if k.startswith("class:") and what == "class":
                    if ident not in self.broken and not self._class_under(ident, k[6:]):
                        self.doc.bad(path, f"'{ident}' is not a kind of {k[6:]}")
                    break
                if what == k:
                    break
            else:
                wanted = " or ".join(k[6:] + " class" if k.startswith("class:") else k for k in kinds)
                plural = ", ".join(PLURALS.get(k, k + "s") for k in kinds)
                choices = [n for n, w in self.defined.items() if any(w == k or (k.startswith("class:") and w == "class") for k in kinds)]
                self.doc.bad(path, f"'{ident}' is not a {wanted} of this lab{suggest(ident, choices)}" +
                             (f" (it is a {what})" if what else "") + (f"; its {plural}: {', '.join(sorted(choices))}" if choices else ""))

    def _class_under(self, ident: str, under: str, seen: frozenset = frozenset()) -> bool:
        if ident in seen:
            return False  # a cycle: reported where the parent is read
        cls = self.lab_classes.get(ident)
        if cls is None:
            return False
        if ident in self.broken:
            return True  # its parent was refused: say nothing more about it
        for parent in cls.parents:
            local = t.local_name(parent)
            if parent.startswith(f"<{t.PMK}") and self.vocab.is_a(parent, t.pmk(under)):
                return True
            if local in self.lab_classes and self._class_under(local, under, seen | {ident}):
                return True
        return False

    # ---- sections --------------------------------------------------------------------------
    def a_class(self, path: tuple, ident: str, body: dict) -> None:
        doc = self.doc
        keys(doc, path, body, CLASS_KEYS)
        parents = []
        for k, parent in enumerate(body.get("parent") if isinstance(body.get("parent"), list) else [body.get("parent")]):
            where = (*path, "parent", k) if isinstance(body.get("parent"), list) else (*path, "parent")
            if parent is None:
                doc.bad(where, "missing: the class it is a kind of (MovableObject, Container, Furniture, Robot, Arm...)")
            elif parent == ident:
                doc.bad(where, f"'{ident}' cannot be its own parent")
            else:
                term = self._parent(where, parent)
                if term:
                    parents.append(term)
                else:
                    self.broken.add(ident)  # refused already: what it is a kind of is unknown, not wrong
        cls = LabClass(ident, parents, label=body.get("label") if isinstance(body.get("label"), str) else None,
                       comment=body.get("comment") if isinstance(body.get("comment"), str) else None)
        figures = {"mass": ("mass", bounds.MASS), "content_mass": ("contentMass", bounds.MASS), "friction": ("friction", bounds.FRICTION),
                   "payload": ("payload", bounds.MASS), "min_aperture": ("minAperture", bounds.OPENING),
                   "max_aperture": ("maxAperture", bounds.OPENING), "max_push_force": ("maxPushForce", bounds.FORCE)}
        for key, (prop, bound) in figures.items():
            if key in body and (value := number(doc, (*path, key), body[key], bound)) is not None:
                cls.values[prop] = value
        if "size" in body and (size := vector(doc, (*path, "size"), body["size"], 3, bounds.SIZE)):
            cls.values["size"] = size
        if "material" in body and (material := self.individual((*path, "material"), body["material"], "Material")):
            cls.values["hasMaterial"] = material
        if "detector_label" in body and (label := text(doc, (*path, "detector_label"), body["detector_label"])):
            cls.values["detectorLabel"] = label
        if "symmetry" in body:
            symmetry = body["symmetry"]
            if symmetry in SYMMETRIES:
                cls.values["symmetry"] = symmetry
            else:
                close = suggest(str(symmetry).lower(), list(SYMMETRIES))
                doc.bad((*path, "symmetry"), f"must be box or cylinder, got {kind(symmetry)}{close}")
        grasp = body.get("grasp", [])
        if not isinstance(grasp, list):
            doc.bad((*path, "grasp"), f"must be a list of grasp parts ({{part: neck, width: 0.03, approach: side}}), got {kind(grasp)}")
            grasp = []
        for k, part in enumerate(grasp):
            where = (*path, "grasp", k)
            if not isinstance(part, dict):
                doc.bad(where, f"must be a mapping {{part, width, approach}}, got {kind(part)}")
                continue
            keys(doc, where, part, GRASP_KEYS)
            label = text(doc, (*where, "part"), part.get("part"))
            width = number(doc, (*where, "width"), part.get("width"), bounds.SIZE) if "width" in part else None
            if "width" not in part:
                doc.bad(where, "missing: width, the part's width across the fingers (m)")
            approach = part.get("approach", "side")
            if approach not in APPROACHES:
                doc.bad((*where, "approach"), f"must be side or top, got {kind(approach)}{suggest(str(approach), list(APPROACHES))}")
                approach = "side"
            axis = part.get("axis")
            if axis is not None and axis not in AXES:
                close = suggest(str(axis).lower(), list(AXES))
                doc.bad((*where, "axis"), f"must be x, y or z (an axis of the object's own box), got {kind(axis)}{close}")
                axis = None
            if label:
                part_id = self._part_id(where, ident, label, part.get("id"))
                cls.grasp.append(Part(part_id, label, width, t.pmk(APPROACHES[approach]), axis))
        push = body.get("push", [])
        for k, region in enumerate(push if isinstance(push, list) else [push]):
            where = (*path, "push", k) if isinstance(push, list) else (*path, "push")
            if isinstance(region, dict):
                keys(doc, where, region, ("region", "id"))
                label, given = text(doc, (*where, "region"), region.get("region")), region.get("id")
            else:
                label, given = text(doc, where, region), None
            if label:
                cls.push.append(Part(self._part_id(where, ident, label, given, push=True), label))
        cls.placement = [self.refer((*path, "placement"), r, "region") for r in names(doc, (*path, "placement"), body["placement"])] \
            if "placement" in body else []
        self.lab_classes[ident] = cls
        self.lab.classes.append(cls)  # type: ignore[union-attr]

    def _parent(self, path: tuple, value: object) -> str | None:
        ident = name(self.doc, path, value)
        if ident is None:
            return None
        if ident in self.raw_classes:
            return self.lab.iri(ident)  # type: ignore[union-attr]
        term = self.vocab.classes.get(ident)
        if term is None:
            self.doc.bad(path, f"unknown class '{ident}'{suggest(ident, list(self.vocab.classes) + list(self.raw_classes))}: "
                               "a class of this lab or of pmk's metaontology (MovableObject, Container, Furniture, Robot, "
                               "Arm, ParallelGripper, Camera2D, Task...)")
        return term

    def _part_id(self, path: tuple, owner: str, label: str, given: object, push: bool = False) -> str:
        if given is not None:
            ident = name(self.doc, (*path, "id"), given)
        else:  # the class's name and the part's words: CupRimWall for "rim wall" (or rim_wall, rim-wall)
            import re

            ident = owner + "".join(w[:1].upper() + w[1:] for w in re.split(r"[^A-Za-z0-9]+", label) if w)
            if push and ident in self.defined:  # a push region called as a grasp part of the class: JarBodyPush
                ident += "Push"
        if ident and self.define((*path, "id") if given is not None else path, ident, "part"):
            return ident
        return ident or owner

    def pose(self, path: tuple, value: object) -> Pose | None:
        body = mapping(self.doc, path, value, "a pose {position, orientation or rpy}")
        if body is None:
            return None
        keys(self.doc, path, body, ("position", "orientation", "rpy"))
        position = vector(self.doc, (*path, "position"), body.get("position"), 3, bounds.POSITION) if "position" in body else None
        if "position" not in body:
            self.doc.bad(path, "missing: position [x, y, z] in metres")
        orientation: Quat = IDENTITY
        if "orientation" in body and "rpy" in body:
            self.doc.bad(path, "give either orientation or rpy, not both")
        elif "orientation" in body:
            q = vector(self.doc, (*path, "orientation"), body["orientation"], 4, bounds.QUATERNION)
            if q is not None:
                norm = math.hypot(*q)
                if abs(norm - 1) > 1e-3:
                    self.doc.bad((*path, "orientation"), f"quaternion norm is {norm:.6g}, not 1: give x, y, z, w of a unit quaternion")
                else:
                    orientation = tuple(v / norm for v in q)  # type: ignore[assignment]
        elif "rpy" in body:
            rpy = vector(self.doc, (*path, "rpy"), body["rpy"], 3, bounds.ANGLE)
            if rpy is not None:
                orientation = quat_from_rpy(*rpy)
        return Pose(position, orientation) if position else None  # type: ignore[arg-type]

    def _common(self, entry: Entry, path: tuple, body: dict) -> Entry:
        for key in COMMON:
            if key in body:
                setattr(entry, key, text(self.doc, (*path, key), body[key]))
        self.lab.entries.append(entry)  # type: ignore[union-attr]
        return entry

    def region(self, path: tuple, ident: str, body: dict) -> None:
        keys(self.doc, path, body, REGION_KEYS)
        entry = Entry(ident, t.pmk("PlacementRegion"), "region")
        if "on" not in body:
            self.doc.bad(path, "missing: on, the furniture (or object) whose top it lies on")
        else:
            entry.links["onSurface"] = [self.refer((*path, "on"), n, "furniture", "object") for n in names(self.doc, (*path, "on"), body["on"])]
        lo, hi = (vector(self.doc, (*path, k), body.get(k), 2, bounds.POSITION) if k in body else None for k in ("min", "max"))
        for k in ("min", "max"):
            if k not in body:
                self.doc.bad(path, f"missing: {k} [x, y], a corner of the rectangle in the world frame")
        if lo and hi:
            if not (lo[0] < hi[0] and lo[1] < hi[1]):
                self.doc.bad((*path, "max"), f"max {list(hi)} must be above min {list(lo)} on x and y")
            entry.values.update({"minX": lo[0], "maxX": hi[0], "minY": lo[1], "maxY": hi[1]})
        self._common(entry, path, body)

    def furniture(self, path: tuple, ident: str, body: dict) -> None:
        keys(self.doc, path, body, FURNITURE_KEYS)
        entry = Entry(ident, self.pmk_class((*path, "class"), body.get("class"), "WSubject", "Furniture") or t.pmk("Furniture"), "furniture")
        if "pose" not in body:
            self.doc.bad(path, "missing: pose {position: [x, y, z]}, its box centre in the world frame")
        else:
            entry.pose = self.pose((*path, "pose"), body["pose"])
        if "size" in body and (size := vector(self.doc, (*path, "size"), body["size"], 3, bounds.SIZE)):
            entry.values["size"] = size
        self._common(entry, path, body)

    def an_object(self, path: tuple, ident: str, body: dict) -> None:
        keys(self.doc, path, body, OBJECT_KEYS)
        if "class" not in body:
            self.doc.bad(path, "missing: class, what it is (a class of this lab or MovableObject...)")
        entry = Entry(ident, self.pmk_class((*path, "class"), body.get("class"), "WSubject") or t.pmk("MovableObject"), "object")
        if "tag" in body:
            tag = body["tag"]
            if type(tag) is not int or bounds.check(tag, bounds.TAG):
                self.doc.bad((*path, "tag"), f"must be a fiducial id, an integer 0 to 2,147,483,647, got {kind(tag)}")
            else:
                entry.values["tagId"] = tag
        if "regions" in body:
            entry.links["hasPlacementRegion"] = [self.refer((*path, "regions"), r, "region") for r in names(self.doc, (*path, "regions"), body["regions"])]
        if "pose" in body:
            entry.pose = self.pose((*path, "pose"), body["pose"])
        if "size" in body and (size := vector(self.doc, (*path, "size"), body["size"], 3, bounds.SIZE)):
            entry.values["size"] = size
        if "mass" in body and (mass := number(self.doc, (*path, "mass"), body["mass"], bounds.MASS)) is not None:
            entry.values["mass"] = mass
        self._common(entry, path, body)

    def task(self, path: tuple, ident: str, body: dict) -> None:
        doc = self.doc
        keys(doc, path, body, TASK_KEYS)
        entry = Entry(ident, self.pmk_class((*path, "class"), body.get("class"), "Task", "Task") or t.pmk("Task"), "task")
        if "for" in body and (target := self._parent((*path, "for"), body["for"])):
            entry.values["targetClass"] = target
        steps = body.get("steps", [])
        if not isinstance(steps, list) or not steps:
            doc.bad((*path, "steps"), f"must be a list of sub-task classes ([FindObject, Move, PickUp, MoveHolding, Place]), got {kind(steps)}")
            steps = []
        functions = self.vocab.individuals(t.pmk("AtomicFunction"))  # the metaontology's (MotionPlanning...) or the lab's processes
        uses = [functions[u] if u in functions and u not in self.defined else self.refer((*path, "uses"), u, "process")
                for u in names(doc, (*path, "uses"), body["uses"])] if "uses" in body else []
        entry.links["hasSubTask"] = []
        for k, step in enumerate(steps, 1):
            where = (*path, "steps", k - 1)
            suffix, cls = (next(iter(step.items())) if isinstance(step, dict) and len(step) == 1 else (None, step))
            term = self.pmk_class(where, cls, "SubTask")
            if term is None:
                continue
            step_id = f"{ident}_{suffix or t.local_name(term).lower()}"
            if name(doc, where, step_id) and self.define(where, step_id, "step"):
                sub = Entry(step_id, term, "step", values={"order": k})
                if uses and self.vocab.is_a(term, t.pmk("FindObject")):
                    sub.links["hasAtomicFunction"] = list(uses)
                self.lab.entries.append(sub)  # type: ignore[union-attr]
                entry.links["hasSubTask"].append(step_id)
        self._common(entry, path, body)
