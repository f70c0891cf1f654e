"""What a lab file describes, as values: the classes (schema layer) and the individuals
(instance layer) the compiler turns into triples."""

from __future__ import annotations

from dataclasses import dataclass, field

from pmk_cli.situation.geometry import IDENTITY, Quat, Vec3
from pmk_cli.storage import terms as t


@dataclass
class Part:
    id: str
    label: str
    width: float | None = None
    approach: str | None = None  # a term
    axis: str | None = None  # a grasp part's closing axis: "x", "y" or "z" of the object's own box


@dataclass
class Pose:
    position: Vec3
    orientation: Quat = IDENTITY


@dataclass
class LabClass:
    name: str
    parents: list[str]  # terms
    values: dict[str, object] = field(default_factory=dict)  # key -> value (numbers, terms)
    grasp: list[Part] = field(default_factory=list)
    push: list[Part] = field(default_factory=list)
    placement: list[str] = field(default_factory=list)
    label: str | None = None
    comment: str | None = None


@dataclass
class Entry:
    """An individual of the lab: a robot, arm, gripper, sensor, process, furniture, region,
    object, task or reach area, with what the compiler needs of it."""

    id: str
    cls: str  # a term
    kind: str = ""  # robot, arm, gripper, sensor, process, furniture, region, object, task, step, area
    label: str | None = None
    comment: str | None = None
    pose: Pose | None = None
    values: dict[str, object] = field(default_factory=dict)  # pmk property local name -> number / text / term
    links: dict[str, list[str]] = field(default_factory=dict)  # pmk property local name -> ids or terms


@dataclass
class Lab:
    file: str
    name: str
    namespace: str
    prefix: str
    label: str | None = None
    comment: str | None = None
    classes: list[LabClass] = field(default_factory=list)
    entries: list[Entry] = field(default_factory=list)
    observes: dict[str, list[str]] = field(default_factory=dict)  # feature of interest term -> observable property terms
    depends: list[tuple[str, str]] = field(default_factory=list)  # (file, sha256): the URDFs and SRDFs it names

    def iri(self, ident: str) -> str:
        return t.iri(self.namespace + ident)
