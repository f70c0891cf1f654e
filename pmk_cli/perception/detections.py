"""What detections mean, from the knowledge base: which individual (tag ids, detector class
ids), which sensor (the frame_id, or --sensor), where in the world (the sensor's pose, for a
fixed camera or one mounted on an arm; REP-103 optical frames; a tag sits at the centre of the
object's top face, so the box centre is (0, 0, -height/2) in the tag frame: ioc-lab.md), and
whether to believe them (the sensor's range and observed region, the detector's score).

The result is ordinary scenes in the world frame, each object carrying its provenance, plus a
report of what was skipped and why.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field

from pmk_cli.errors import Problem
from pmk_cli.perception.ros.messages import Detection, Message
from pmk_cli.perception.scene import Provenance, Scene, SceneObject
from pmk_cli.situation.geometry import IDENTITY, Quat, Vec3, aabb, compose
from pmk_cli.storage import terms as t
from pmk_cli.storage.reader import Reader

SENSOR, WSUBJECT = t.pmk("Sensor"), t.pmk("WSubject")
Pose = tuple[Vec3, Quat]


@dataclass
class Options:
    sensor: str | None = None  # --sensor: the frame every detection is in
    min_score: float | None = None
    strict: bool = False  # an unknown tag or class is an error, not a skip
    force: bool = False  # assert detections outside the sensor's range or region
    mount_pose: Pose | None = None  # --mount-pose: where the mounted sensor's part is


@dataclass
class Report:
    messages: int = 0
    detections: int = 0
    asserted: int = 0
    low_score: int = 0
    skipped: list[dict[str, object]] = field(default_factory=list)

    def skip(self, msg: Message, det: Detection, reason: str) -> None:
        self.skipped.append({"source": msg.source, "message": msg.index, "field": det.field, "reason": reason})

    def as_json(self) -> dict[str, object]:
        return {"messages": self.messages, "detections": self.detections, "asserted": self.asserted,
                "low_score": self.low_score, "skipped": self.skipped}


@dataclass
class Perceived:
    scene: Scene | None  # the last observation of each individual, in the world frame
    timeline: list[tuple[float, dict[str, Pose]]]  # (stamp, individual IRI -> world box pose) in time order
    report: Report


class _Sensor:
    def __init__(self, view: Reader, term: str) -> None:
        self.term, self.id = term, t.local_name(term)
        self.pose = view.pose(term)
        self.mount = view.value(term, t.pmk("mountedOn"))
        self.mount_pose = view.pose(term, t.pmk("mountPose")) or ((0.0, 0.0, 0.0), IDENTITY)
        self.mount_frames = {t.local_name(self.mount), *(str(t.value(f)) for f in view.values(self.mount, t.pmk("frameId")))} \
            if self.mount else set()
        self.process = view.value(term, t.pmk("usesProcess"))
        self.min_range, self.max_range = view.number(term, t.pmk("minRange")), view.number(term, t.pmk("maxRange"))
        regions = view.values(term, t.pmk("observedRegion"))  # every surface it observes
        self.regions = [t.local_name(r) for r in regions]
        boxes = [(view.pose(r), view.size(r)) for r in regions]
        self.region_boxes = [aabb(pose[0], size, pose[1]) for pose, size in boxes if pose and size]


class Interpreter:
    """Detections to world-frame scene objects, with the knowledge base's meaning."""

    def __init__(self, view: Reader, classes, opts: Options) -> None:
        self.view, self.classes, self.opts = view, classes, opts
        self.sensors: dict[str, _Sensor | None] = {}
        self.flange: dict[str, Pose] = {}  # mounted parts' latest poses seen in TF
        self.sizes: dict[str, tuple[float, float, float] | None] = {}
        tags: dict[int, list[str]] = defaultdict(list)
        for _g, s in view.store.subjects_with(t.pmk("tagId")):
            value = view.value(s, t.pmk("tagId"))
            if value is not None:
                tags[int(t.number(value))].append(s)
        self.tags = {k: sorted(set(v)) for k, v in tags.items()}

    def sensor(self, frame: str) -> _Sensor | None:
        name = self.opts.sensor or frame
        if name not in self.sensors:
            found = [s for _, s in self.view.store.subjects(t.pmk("frameId"), t.string(name))]
            found += [s for s in self.view.store.lookup(name) if SENSOR in self.view.types(s)]
            self.sensors[name] = _Sensor(self.view, sorted(set(found))[0]) if found else None
        return self.sensors[name]

    def sensor_pose(self, sensor: _Sensor) -> Pose | None:
        if sensor.mount is None:
            return sensor.pose
        part = next((self.flange[f] for f in sorted(sensor.mount_frames) if f in self.flange), None) \
            or self.opts.mount_pose or self.view.pose(sensor.mount)
        return compose(part, sensor.mount_pose) if part else None

    def object(self, msg: Message, det: Detection, k: int, report: Report, problems: list[Problem]) -> tuple[str, SceneObject] | None:
        where = f"message {msg.index}"
        sensor = self.sensor(det.frame)
        if sensor is None:
            problems.append(Problem(msg.source, where, f"{det.field} frame_id",
                                    f"unknown frame '{det.frame}': no sensor has this pmk:frameId or id; name it with --sensor"))
            return None
        if self.opts.min_score is not None and det.score is not None and det.score < self.opts.min_score:
            report.low_score += 1
            return None
        if det.tag is not None:
            matches = self.tags.get(det.tag, [])
            if len(matches) != 1:
                why = f"tag {det.tag} is not on any known object" if not matches else \
                    f"tag {det.tag} is on {len(matches)} objects ({', '.join(t.local_name(m) for m in matches)})"
                if self.opts.strict:
                    problems.append(Problem(msg.source, where, f"{det.field}.id", why + " (--strict)"))
                else:
                    report.skip(msg, det, why)
                return None
            term, cls = matches[0], None
            if term not in self.sizes:
                self.sizes[term] = self.view.size(term)
            size = self.sizes[term]
            if size is None:
                problems.append(Problem(msg.source, where, f"{det.field}.id", f"{t.local_name(term)} has no size: its box centre is unknown"))
                return None
            box_in_tag = ((0.0, 0.0, -size[2] / 2), IDENTITY)
            local = compose((det.position, det.orientation), box_in_tag)
            ident = t.local_name(term)
        else:
            cls, why = self.classes.find(det.label)
            if why or cls is None:
                why = f"detector class '{det.label}' is no class of the knowledge base" + (f" ({why})" if why else "")
                if self.opts.strict:
                    problems.append(Problem(msg.source, where, f"{det.field}.results", why + " (--strict)"))
                else:
                    report.skip(msg, det, why)
                return None
            term, ident, size = None, det.instance or f"{det.label}_{k}", det.size
            local = (det.position, det.orientation)
        distance = math.sqrt(sum(v * v for v in det.position))
        if not self.opts.force and ((sensor.min_range is not None and distance < sensor.min_range)
                                    or (sensor.max_range is not None and distance > sensor.max_range)):
            report.skip(msg, det, f"{distance:.2f} m from {sensor.id}, outside its range "
                                  f"{sensor.min_range or 0:g}..{sensor.max_range if sensor.max_range is not None else math.inf:g} m")
            return None
        pose = self.sensor_pose(sensor)
        if pose is None:
            problems.append(Problem(msg.source, where, f"{det.field} frame_id",
                                    f"{sensor.id} is mounted on {t.local_name(sensor.mount or '')}, whose pose at {msg.stamp} is unknown: "
                                    "give --mount-pose, or a /tf transform of that part"))
            return None
        position, orientation = compose(pose, local)
        # one sign for one rotation (w >= 0), and no negative zeros in what is stored
        orientation = tuple((-v if orientation[3] < 0 else v) + 0.0 for v in orientation)  # type: ignore[assignment]
        inside = [box for box in sensor.region_boxes if box[0][0] - 0.01 <= position[0] <= box[1][0] + 0.01
                  and box[0][1] - 0.01 <= position[1] <= box[1][1] + 0.01]
        if sensor.region_boxes and not self.opts.force and not inside:
            what = "the regions" if len(sensor.regions) > 1 else "the region"
            report.skip(msg, det, f"at ({position[0]:.2f}, {position[1]:.2f}), outside {' or '.join(sensor.regions)}, "
                        f"{what} {sensor.id} observes")
            return None
        source = Provenance(sensor.term, sensor.process, msg.stamp, f"{msg.source} #{msg.index} {det.field}")
        covariance = None
        if det.covariance is not None:  # in the camera's frame: turned into the world's with it
            from pmk_cli.situation.uncertain import rotated

            covariance = rotated(det.covariance, pose[1])
        obj = SceneObject(ident, t.lexical(cls) if cls else None, position, orientation, size if term is None else None,  # type: ignore[arg-type]
                          None, None, None, k, source, covariance)
        return (term or ident), obj

    def read(self, messages: list[Message], name: str, problems: list[Problem]) -> Perceived:
        report = Report(messages=len(messages))
        last: dict[str, SceneObject] = {}
        timeline: list[tuple[float, dict[str, Pose]]] = []
        ordered = sorted(messages, key=lambda m: (m.stamp is None, m.stamp or 0.0, m.source, m.index))
        for msg in ordered:
            for parent, child, position, orientation in msg.transforms:
                if parent in ("", "world"):
                    self.flange[child] = (position, orientation)
            seen: dict[str, Pose] = {}
            for k, det in enumerate(msg.detections, 1):
                report.detections += 1
                found = self.object(msg, det, k, report, problems)
                if found:
                    key, obj = found
                    last[obj.id] = obj
                    seen[key] = (obj.position, obj.orientation)
            if seen and msg.stamp is not None:
                timeline.append((msg.stamp, seen))
        report.asserted = len(last)
        stamps = [m.stamp for m in ordered if m.stamp is not None]
        scene = Scene(name, None, "world", max(stamps) if stamps else None, tuple(last.values())) if last else None
        return Perceived(scene, timeline, report)
