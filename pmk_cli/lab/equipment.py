"""The equipment sections of a lab file: robots with their arms, grippers and reach areas, and
sensors with their processes (a mixin of :class:`pmk_cli.lab.reading.Reader`, which holds the
shared checks and the other sections)."""

from __future__ import annotations

from pmk_cli import bounds
from pmk_cli.lab.described import URDF_KEYS, described_arm
from pmk_cli.lab.document import keys, kind, mapping, name, names, number, suggest, text, vector
from pmk_cli.lab.model import Entry, Pose
from pmk_cli.storage import terms as t

ROBOT_KEYS = ("class", "pose", "arms", "label", "comment")
ARM_KEYS = ("class", "payload", "reach", "gripper", "carries", "label", "comment", *URDF_KEYS)
GRIPPER_KEYS = ("id", "class", "kind", "min_aperture", "max_aperture", "max_push_force")
SENSOR_KEYS = ("kind", "pose", "mount", "frame_id", "range", "observes", "process", "feature", "label", "comment")
PROCESS_KEYS = ("name", "implementation", "observes", "label", "comment")
GRIPPER_KINDS = {"parallel": "ParallelGripper"}


class Equipment:
    """Reading robots and sensors; needs the Reader's doc, vocab, lab, define, refer, pmk_class,
    individual, pose and _common."""

    def sensor(self, path: tuple, ident: str, body: dict) -> None:
        doc = self.doc
        keys(doc, path, body, SENSOR_KEYS)
        cls = self.pmk_class((*path, "kind"), body.get("kind"), "Sensor", "MeasuringDevice")
        entry = Entry(ident, cls or t.pmk("MeasuringDevice"), "sensor")
        if ("pose" in body) == ("mount" in body):
            doc.bad(path, "give pose (a fixed sensor, in the world frame) or mount (on the arm that carries it), one of them")
        if "pose" in body:
            entry.pose = self.pose((*path, "pose"), body["pose"])
        if "mount" in body:
            entry.values["mount"] = self.pose((*path, "mount"), body["mount"])
        if "frame_id" in body and (frame := text(doc, (*path, "frame_id"), body["frame_id"])):
            entry.values["frameId"] = frame.lstrip("/")
        if "range" in body and (span := vector(doc, (*path, "range"), body["range"], 2, bounds.RANGE)):
            if span[0] > span[1]:
                doc.bad((*path, "range"), f"[min, max]: {span[0]:g} is above {span[1]:g}")
            entry.values.update({"minRange": span[0], "maxRange": span[1]})
        if "observes" in body:
            entry.links["observedRegion"] = [self.refer((*path, "observes"), n, "region", "furniture", "object")
                                             for n in names(doc, (*path, "observes"), body["observes"])]
        feature = body.get("feature", "Image" if cls and self.vocab.is_a(cls, t.pmk("Camera")) else None)
        foi = self.individual((*path, "feature"), feature, "FeatureOfInterest") if feature is not None else None
        if foi:
            entry.links["hasFeatureOfInterest"] = [foi]
        if "process" in body:
            process = self.process((*path, "process"), body["process"], foi)
            if process:
                entry.links["usesProcess"] = [process]
        self._common(entry, path, body)

    def process(self, path: tuple, value: object, foi: str | None) -> str | None:
        body = mapping(self.doc, path, value, "a process {name, implementation, observes}")
        if body is None:
            return None
        keys(self.doc, path, body, PROCESS_KEYS)
        ident = name(self.doc, (*path, "name"), body.get("name"))
        if ident is None:
            return None
        entry = Entry(ident, t.pmk("PerceptionAlgorithm"), "process", label=ident)
        if "implementation" in body and (impl := text(self.doc, (*path, "implementation"), body["implementation"])):
            entry.values["implementation"] = impl
        for k, prop in enumerate(body.get("observes", []) if isinstance(body.get("observes"), list) else []):
            term = self.individual((*path, "observes", k), prop, "ObservableProperty")
            if term and foi:
                self.lab.observes.setdefault(foi, [])  # type: ignore[union-attr]
                if term not in self.lab.observes[foi]:  # type: ignore[union-attr]
                    self.lab.observes[foi].append(term)  # type: ignore[union-attr]
        known = next((e for e in self.lab.entries if e.id == ident), None)  # type: ignore[union-attr]
        if known is not None:  # two sensors may share one process: then it is described once, the same way
            if known.cls != entry.cls or (entry.values and known.values != entry.values):
                self.doc.bad(path, f"process '{ident}' is described differently elsewhere in this lab")
            return ident
        if self.define(path, ident, "process"):
            self._common(entry, path, body)
        return ident

    def robot(self, path: tuple, ident: str, body: dict) -> None:
        doc = self.doc
        keys(doc, path, body, ROBOT_KEYS)
        entry = Entry(ident, self.pmk_class((*path, "class"), body.get("class"), "Robot", "Robot") or t.pmk("Robot"), "robot")
        entry.pose = self.pose((*path, "pose"), body["pose"]) if "pose" in body else Pose((0.0, 0.0, 0.0))
        arms = mapping(doc, (*path, "arms"), body.get("arms"), "the robot's arms by name")
        if not arms:
            doc.bad((*path, "arms"), "missing: the robot's arms (arms: {my_arm: {payload, reach, gripper}})")
        entry.links["hasArm"] = []
        for arm_id, arm_body in (arms or {}).items():
            where = (*path, "arms", arm_id)
            if name(doc, where, arm_id) and self.define(where, arm_id, "arm"):
                body_ = mapping(doc, where, arm_body, "the arm's keys")
                if body_ is not None:
                    self.arm(where, arm_id, body_, entry.pose or Pose((0.0, 0.0, 0.0)))
                    entry.links["hasArm"].append(arm_id)
        self._common(entry, path, body)

    def arm(self, path: tuple, ident: str, body: dict, robot_pose: Pose) -> None:
        doc = self.doc
        keys(doc, path, body, ARM_KEYS)
        entry = Entry(ident, self.pmk_class((*path, "class"), body.get("class"), "Arm", "Arm") or t.pmk("Arm"), "arm")
        described = None
        if any(k in body for k in ("urdf", "reach_map")):  # its reach from its kinematics
            if "reach" in body:
                doc.bad((*path, "reach"), "give reach boxes or a urdf (its reach from its kinematics), not both")
            described = described_arm(doc, path, body, robot_pose, self.package_path)
            if described:
                entry.values["reachMap"] = described.reach_map
                self.depends += described.depends
        elif any(k in body for k in ("base_link", "tip_link", "srdf", "group", "resolution")):
            doc.bad(path, "base_link, tip_link, srdf, group and resolution go with urdf: (the robot's description)")
        if "payload" in body and (payload := number(doc, (*path, "payload"), body["payload"], bounds.MASS)) is not None:
            entry.values["payload"] = payload
        entry.links["reaches"] = []
        for k, area in enumerate(body.get("reach", []) if isinstance(body.get("reach"), list) else []):
            where = (*path, "reach", k)
            area_body = mapping(doc, where, area, "a box {name, min, max}")
            if area_body is None:
                continue
            keys(doc, where, area_body, ("name", "min", "max"))
            area_id = name(doc, (*where, "name"), area_body.get("name"))
            lo = vector(doc, (*where, "min"), area_body.get("min"), 3, bounds.POSITION)
            hi = vector(doc, (*where, "max"), area_body.get("max"), 3, bounds.POSITION)
            if not (area_id and lo and hi):
                continue
            if any(a > b for a, b in zip(lo, hi)):
                doc.bad((*where, "max"), f"max {list(hi)} must not be below min {list(lo)}")
            values = dict(zip(("minX", "minY", "minZ", "maxX", "maxY", "maxZ"), (*lo, *hi)))
            known = next((e for e in self.lab.entries if e.id == area_id), None)  # type: ignore[union-attr]
            if known is not None and known.values == values:  # two arms may share an area (the YuMi's middle)
                entry.links["reaches"].append(area_id)
            elif self.define((*where, "name"), area_id, "reach area"):
                self.lab.entries.append(Entry(area_id, t.pmk("ReachabilityArea"), "area", values=values))  # type: ignore[union-attr]
                entry.links["reaches"].append(area_id)
        if not isinstance(body.get("reach", []), list):
            doc.bad((*path, "reach"), f"must be a list of boxes {{name, min, max}}, got {kind(body.get('reach'))}")
        opening = described.opening if described else None
        if "gripper" in body or opening:
            gripper = self.gripper((*path, "gripper"), ident, body.get("gripper", {"kind": "parallel"}), opening)
            if gripper:
                entry.links["hasGripper"] = [gripper]
        if "carries" in body:
            entry.links["carries"] = [self.refer((*path, "carries"), s, "sensor") for s in names(doc, (*path, "carries"), body["carries"])]
        self._common(entry, path, body)

    def gripper(self, path: tuple, arm: str, value: object, opening: tuple[float, float] | None = None) -> str | None:
        """The arm's gripper; ``opening`` (from the URDF's finger joints) where the lab gives none."""
        doc = self.doc
        body = mapping(doc, path, value, "a gripper {kind, max_aperture, max_push_force}")
        if body is None:
            return None
        keys(doc, path, body, GRIPPER_KEYS)
        ident = name(doc, (*path, "id"), body["id"]) if "id" in body else f"{arm}_gripper"
        if not ident or not self.define(path, ident, "gripper"):
            return None
        default = "Gripper"
        if "kind" in body:
            if body["kind"] not in GRIPPER_KINDS:
                doc.bad((*path, "kind"), f"unknown gripper kind {kind(body['kind'])}{suggest(str(body['kind']), list(GRIPPER_KINDS))}; "
                                         f"kinds: {', '.join(GRIPPER_KINDS)} (or a class: class: MyGripper)")
            else:
                default = GRIPPER_KINDS[body["kind"]]
        entry = Entry(ident, self.pmk_class((*path, "class"), body.get("class"), "Gripper", default) or t.pmk(default), "gripper")
        for key, prop, bound in (("min_aperture", "minAperture", bounds.OPENING), ("max_aperture", "maxAperture", bounds.OPENING),
                                 ("max_push_force", "maxPushForce", bounds.FORCE)):
            if key in body and (v := number(doc, (*path, key), body[key], bound)) is not None:
                entry.values[prop] = v
        if opening and "maxAperture" not in entry.values:
            entry.values.setdefault("minAperture", round(opening[0], 6))
            entry.values["maxAperture"] = round(opening[1], 6)
        low, high = entry.values.get("minAperture"), entry.values.get("maxAperture")
        if isinstance(low, float) and isinstance(high, float) and low > high:
            doc.bad((*path, "max_aperture"), f"{high:g} m is below min_aperture {low:g} m")
        self.lab.entries.append(entry)  # type: ignore[union-attr]
        return ident
