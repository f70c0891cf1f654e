"""The rearrangement search of `pmk plan --goal` (docs/goals.md, "How pmk plans").

Objects go to their goals one at a time, each when it is ready: nothing rests on it, nothing
stands where it goes (but what it goes on), and what it goes on or into is where it will stay.
When no object is ready, one that stands in the way (another goal object, or an object the
goal does not name) goes aside to a free spot, clear of every goal place, and the search goes
on; an object set aside that has a goal of its own comes back when that is ready. This is the
monotone search with buffers of the table-rearrangement literature: one move per object in the
common case, two for an object in a cycle (swaps, a bowl standing in the place of the plate it
must go on).

Each move is made by the answers the commands give: an arm that can hold the object
(:func:`can_hold`: grasp width against the aperture, payload) and reaches both ends
(:meth:`Arm.reaches`), or two arms and a hand-over spot both reach; the turn a parallel
grip can make, or a regrasp on a free spot (:mod:`orient`); a push only along a free path on
one surface, for what no arm can hold. Every step's boxes are checked again by :mod:`replay`.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field

from pmk_cli.planning.feasibility import can_hold, can_push
from pmk_cli.planning.goals import orient
from pmk_cli.planning.goals.orient import Grip
from pmk_cli.planning.goals.places import EPS, Extent
from pmk_cli.planning.goals.state import State, half_of
from pmk_cli.planning.goals.wants import Want, holds
from pmk_cli.situation.geometry import Quat, Vec3
from pmk_cli.situation.sweep import in_the_way
from pmk_cli.world.model import Arm, Robot, World, metres
from pmk_cli.world.objects import target

ASIDE = 2  # times one object may be set aside
CLEAR = 0.005  # m between objects packed into a container, for the fingers
WALL = 0.01  # m a container's wall takes inside its box
SURFACES = 4  # nearest surfaces tried for a free spot
SPOTS = 6  # free spots tried per surface


@dataclass
class Step:
    action: str  # pick, pick-off, place, place-on, put-in, push
    arm: str
    object: str
    frm: str | None
    to: str | None
    position: Vec3 | None = None  # a place's or push's box centre after it
    orientation: Quat | None = None  # and the box's orientation
    grip: Grip | None = None  # a pick's
    why: str = ""  # "goal", "aside", "regrasp", "hand-over"


@dataclass
class Outcome:
    steps: list[Step] = field(default_factory=list)
    reasons: list[str] = field(default_factory=list)  # why there is no plan (empty: the plan reaches the goal)
    cut_off: bool = False  # the time ran out


class CutOff(Exception):
    pass


class Search:
    def __init__(self, world: World, robot: Robot, state: State, wants: dict[str, Want], keep: set[str],
                 sizes: dict[str, Vec3], symmetry: dict[str, str], regions: dict, deadline: float) -> None:
        self.world, self.robot, self.state, self.wants, self.keep = world, robot, state, wants, keep
        self.sizes, self.symmetry, self.regions, self.deadline = sizes, symmetry, regions, deadline
        self.steps: list[Step] = []
        self.done: set[str] = set()
        self.aside: dict[str, int] = {}
        self.places: dict[str, tuple[Vec3, Quat, str, str]] = {}  # chosen resting places (centre, q, support, how)
        self.why: dict[str, str] = {}  # object -> why it could not move, the last time it was tried

    # ---- the loop -------------------------------------------------------------------------
    def run(self) -> Outcome:
        for obj, w in self.wants.items():
            if holds(w, self.state.boxes, self.state, self.symmetry.get(obj, "box"), self.regions):
                self.done.add(obj)
        budget = 6 * len(self.state.movable) + 20
        while len(self.done) < len(self.wants):
            if time.monotonic() > self.deadline:
                return Outcome(self.steps, ["the search was cut off by --timeout before it reached every goal item"], cut_off=True)
            budget -= 1
            if budget < 0:
                return Outcome(self.steps, self._stuck("the search made no more progress"))
            blockers: list[tuple[str, str]] = []  # (what stands in the way, of which goal object)
            for obj in self._order():
                ready, blocking = self._ready(obj)
                if not ready:
                    blockers += [(b, obj) for b in blocking]
                    continue
                if self._go(obj):
                    break
            else:
                if not self._make_way(blockers):
                    return Outcome(self.steps, self._stuck())
        for obj in self.wants:  # a goal object's last move is to its goal, whatever first moved it
            last = [s for s in self.steps if s.object == obj]
            if last and last[-1].why == "aside":
                for s in last[-1:] if last[-1].action == "push" else last[-2:]:
                    s.why = "goal"
        return Outcome(self.steps)

    def _order(self) -> list[str]:
        """Pending goal objects, what others go on or into first, then the lowest goal first."""
        pending = [o for o in self.wants if o not in self.done]
        bases = {w.support for w in self.wants.values() if w.support}
        return sorted(pending, key=lambda o: (o not in bases, (self.wants[o].centre or (0, 0, 0))[2], o))

    def _ready(self, obj: str) -> tuple[bool, list[str]]:
        """Whether ``obj`` can go to its goal now, and else what stands in the way (empty when it
        waits for its support to be in place)."""
        w = self.wants[obj]
        riders = self.state.riders(obj)
        if riders:
            return False, riders
        if w.support and w.support in self.wants and w.support not in self.done:
            return False, []  # its support goes first
        place = self._place(obj)
        if place is None:
            return False, []
        centre, q, support, how = place
        ext = self.state.at(obj, centre, q)
        # what it may touch there: its support, the container it goes into (a second layer
        # rests on what is in it), and what a container it goes into stands on
        but = {obj, support, w.support or support} | ({self.state.support(support)[0]} if how == "inside" and self.state.support(support) else set())
        taken = self.state.overlapping(ext, but)
        return not taken, taken

    # ---- where an object goes ------------------------------------------------------------
    def _place(self, obj: str) -> tuple[Vec3, Quat, str, str] | None:
        """The resting place ``obj`` goes to: its goal position; else a spot on or in its
        support, or in its region, chosen now (clear of every other goal place)."""
        w = self.wants[obj]
        q = w.orientation or self.state.boxes[obj].orientation
        if w.centre is not None and w.support:
            return w.centre, q, w.support, w.how
        if obj in self.places:
            return self.places[obj]
        half = half_of(self.sizes[obj], q)
        avoid = self._reserved(obj)
        reach = self._reach_test(obj)
        found = None
        if w.region:  # the region's centre, as a task plan places there; else a free spot centred in it
            r = self.regions[w.region]
            middle = self.state.resting_centre(r.surface, "on", *self._centre_of(r)[:2], half)
            ext = Extent.at(middle, half)
            if reach(middle) and not self.state.overlapping(ext, {obj, r.surface}) and not any(ext.overlaps(e) for e in avoid):
                spots = [middle]
            else:  # a free spot centred in it; else its centre, and what stands there makes way
                spots = self.state.free_spots(r.surface, half, self._centre_of(r), 1, reach, avoid, (r.min_x, r.max_x, r.min_y, r.max_y)) \
                    or ([middle] if reach(middle) else [])
            found = (spots[0], q, r.surface, "on") if spots else None
        elif w.support and w.how == "inside":
            found = self._pack(obj, w.support, q, avoid)
        elif w.support and w.support in self.state.movable:  # centred on its top
            top = self.state.extents[w.support]
            x, y = (top.lo[0] + top.hi[0]) / 2, (top.lo[1] + top.hi[1]) / 2
            found = (self.state.resting_centre(w.support, "on", x, y, half), q, w.support, "on")
        elif w.support:
            spots = self.state.free_spots(w.support, half, self.state.boxes[obj].center, 1, reach, avoid)
            found = (spots[0], q, w.support, "on") if spots else None
        if found is None:
            where = f"{w.support} has no room left" if w.how == "inside" else f"no free spot {'in ' + w.region if w.region else 'on ' + str(w.support)} that an arm reaches"
            self.why[obj] = f"{w.describe()}: {where} for {obj} turned as it is ({2 * half[0]:.2f} x {2 * half[1]:.2f} m across; pmk does not turn it to fit, a position item with rpy can)"
            return None
        self.places[obj] = found
        return found

    def _pack(self, obj: str, box: str, q: Quat, avoid: list[Extent]) -> tuple[Vec3, Quat, str, str] | None:
        """A place on ``box``'s floor beside what is in it already, clear of it and of the
        container's walls by CLEAR; standing up (lowest first) where the object as it is does
        not fit, if at least half of it stands inside the container (books in a holder, not a
        shaft on end in a tray); else, where the container is deep enough, a second layer."""
        e = self.state.extents[box]
        floor = e.lo[2] + EPS
        taken = [self.state.extents[o] for o in self.state.riders(box)] + avoid
        poses = [q] + sorted(orient.upright_poses(q), key=lambda p: half_of(self.sizes[obj], p)[2])
        for pose in poses:
            half = half_of(self.sizes[obj], pose)
            if pose is not q and floor + half[2] > e.hi[2]:
                continue  # more than half of it would stand out of the container: it would topple
            step = 0.005
            y = e.lo[1] + WALL + half[1]
            while y <= e.hi[1] - WALL - half[1] + 1e-9:
                x = e.lo[0] + WALL + half[0]
                while x <= e.hi[0] - WALL - half[0] + 1e-9:
                    centre = (x, y, floor + half[2])
                    mine = Extent.at(centre, half)
                    if not any(mine.overlaps(t, gap=EPS + CLEAR) for t in taken):
                        return centre, pose, box, "inside"
                    x += step
                y += step
        return self._layer(obj, box, q, avoid)

    def _layer(self, obj: str, box: str, q: Quat, avoid: list[Extent]) -> tuple[Vec3, Quat, str, str] | None:
        """A second layer where the floor is full: centred on the top of something in the
        container that it covers no wider than, still within the container's walls (deep
        enough: its top no higher than theirs)."""
        e = self.state.extents[box]
        half = half_of(self.sizes[obj], q)
        for under in sorted(self.state.riders(box), key=lambda o: self.state.extents[o].hi[2]):
            u = self.state.extents[under]
            if self.state.riders(under) or 2 * half[0] > u.hi[0] - u.lo[0] + EPS or 2 * half[1] > u.hi[1] - u.lo[1] + EPS:
                continue
            centre = ((u.lo[0] + u.hi[0]) / 2, (u.lo[1] + u.hi[1]) / 2, u.hi[2] + half[2])
            if centre[2] + half[2] > e.hi[2] + EPS:
                continue
            mine = Extent.at(centre, half)
            if not self.state.overlapping(mine, {obj, box, under}) and not any(mine.overlaps(t) for t in avoid):
                return centre, q, under, "on"
        return None

    def _reserved(self, obj: str) -> list[Extent]:
        """The goal places of the other pending objects (a place chosen for ``obj`` must leave
        them free)."""
        out = []
        for other, w in self.wants.items():
            if other == obj or other in self.done:
                continue
            q = w.orientation or self.state.boxes[other].orientation
            if w.centre is not None:
                out.append(self.state.at(other, w.centre, q))
            elif other in self.places:
                c, pq, _s, _h = self.places[other]
                out.append(self.state.at(other, c, pq))
        return out

    def _centre_of(self, region) -> Vec3:
        return ((region.min_x + region.max_x) / 2, (region.min_y + region.max_y) / 2, region.z or 0.0)

    def _reach_test(self, obj: str):
        """Whether an arm that can move ``obj`` reaches a point: one that can hold it, else one
        that can push it."""
        thing = target(self.world, obj)
        arms = self._holders(obj) or [a for a in self.robot.arms if can_push(thing, a).feasible]
        return lambda p: any(a.reaches(p) for a in arms)

    # ---- moving ---------------------------------------------------------------------------
    def _holders(self, obj: str) -> list[Arm]:
        thing = target(self.world, obj)
        return [a for a in self.robot.arms if can_hold(thing, a).feasible]

    def _go(self, obj: str) -> bool:
        place = self._place(obj)
        assert place is not None
        centre, q, support, how = place
        w = self.wants[obj]
        goals = [q] if w.orientation is None else orient.equivalents(w.orientation, self.sizes[obj], self.symmetry.get(obj, "box"))
        if self._transfer(obj, centre, goals, support, how, "goal"):
            self.done.add(obj)
            return True
        return False

    def _transfer(self, obj: str, centre: Vec3, goals: list[Quat], support: str, how: str, why: str) -> bool:
        """The steps that bring ``obj`` to ``centre`` in one of the orientations ``goals``;
        False (and self.why[obj] says why) when no arm or pair of arms can."""
        thing = target(self.world, obj)
        now = self.state.boxes[obj]
        holders = self._holders(obj)
        if not holders:
            return self._push(obj, centre, goals, support, how, why)
        pickers = [a for a in holders if a.reaches(now.center)]
        if not pickers:
            self.why[obj] = f"{obj}: no arm of {self.robot.id} that can hold it reaches it at {_point(now.center)}"
            return False
        for arm in pickers:  # one arm all the way
            if not arm.reaches(centre):
                continue
            turned = orient.turn(now.orientation, goals, self._grips(thing, arm, obj))
            if turned is None:
                continue
            if len(turned) == 1:
                self._pick_place(arm, obj, turned[0][0], centre, turned[0][1], support, how, why)
                return True
            spot = self._spot(obj, turned[0][1], [arm], near=now.center)
            if spot is not None:
                self._pick_place(arm, obj, turned[0][0], spot[0], turned[0][1], spot[1], "on", "regrasp")
                self._pick_place(arm, obj, turned[1][0], centre, turned[1][1], support, how, why)
                return True
        placers = [a for a in holders if a.reaches(centre)]
        for first in pickers:  # a hand-over: put down where the other arm reaches it
            for second in placers:
                if second is first:
                    continue
                for mid in [now.orientation, *orient.resting(now.orientation)]:
                    g1 = next((g for g in self._grips(thing, first, obj) if orient.takes(g, now.orientation, mid)), None)
                    rest = orient.turn(mid, goals, self._grips(thing, second, obj))
                    if g1 is None or rest is None or len(rest) != 1:
                        continue
                    spot = self._spot(obj, mid, [first, second], near=now.center)
                    if spot is None:
                        continue
                    self._pick_place(first, obj, g1, spot[0], mid, spot[1], "on", "hand-over")
                    self._pick_place(second, obj, rest[0][0], centre, rest[0][1], support, how, why)
                    return True
        parts = ', '.join(p.label for p in thing.grasp) or 'none'
        if not placers:
            self.why[obj] = f"{obj}: no arm of {self.robot.id} that can hold it reaches {_point(centre)} on {support}"
        elif any(orient.turn(now.orientation, goals, self._grips(thing, a, obj)) for a in pickers):
            self.why[obj] = (f"{obj}: a regrasp would turn it as the goal asks, and no free spot that an arm reaches takes it "
                             "to be put down and grasped again")
        else:
            self.why[obj] = (f"{obj}: no grasp of its ({parts}) turns it as the goal asks, in one grasp or through a regrasp "
                             "(a parallel gripper turns what it holds about the axis it closes along, and about the vertical)")
        return False

    def _grips(self, thing, arm: Arm, obj: str) -> list[Grip]:
        g = arm.gripper
        return orient.grips(thing.grasp, self.sizes[obj], g.max_aperture if g else None, (g.min_aperture or 0.0) if g else 0.0)

    def _push(self, obj: str, centre: Vec3, goals: list[Quat], support: str, how: str, why: str) -> bool:
        """For what no arm can hold: a push along a free straight path on the surface it stands on."""
        thing = target(self.world, obj)
        now = self.state.boxes[obj]
        under = self.state.support(obj)
        if under is None or under[0] != support or how != "on" or not any(orient.difference(now.orientation, g, self.sizes[obj]) < 1e-3
                                                                           for g in goals):
            self.why[obj] = self._unholdable(obj)
            return False
        for arm in self.robot.arms:
            if not can_push(thing, arm).feasible or not arm.reaches(now.center) or not arm.reaches(centre):
                continue
            blocked = in_the_way(now, now.center, centre, list(self.state.boxes.values()), support)
            if blocked:
                to = self.wants[obj].region if obj in self.wants and self.wants[obj].region else support
                self.why[obj] = f"the push of {obj} from {self._where(obj)} to {to} would pass through {', '.join(blocked)}"
                continue
            frm = self._where(obj)
            self.state.move(obj, centre, now.orientation)
            self.steps.append(Step("push", arm.id, obj, frm, self._where(obj), centre, now.orientation, why=why))
            return True
        if obj not in self.why:
            pushes = [r for a in self.robot.arms for r in can_push(thing, a).reasons]
            self.why[obj] = self._unholdable(obj) + (f"; nor push it ({'; '.join(dict.fromkeys(pushes))})" if pushes else
                                                     "; nor push it there (no arm that can push it reaches both ends)")
        return False

    def _unholdable(self, obj: str) -> str:
        """Why no arm can hold ``obj``, with the figure: its narrowest grasp against the widest aperture."""
        thing = target(self.world, obj)
        widths = [g.width for g in thing.grasp if g.width is not None]
        apertures = [a.gripper.max_aperture for a in self.robot.arms if a.gripper and a.gripper.max_aperture is not None]
        if widths and apertures and min(widths) > max(apertures):
            return f"{obj} ({metres(min(widths))} m wide) fits no gripper of {self.robot.id} (max {metres(max(apertures))} m)"
        reasons = [r for a in self.robot.arms for r in can_hold(thing, a).reasons]
        return f"{obj} can be held by no arm of {self.robot.id} ({'; '.join(dict.fromkeys(reasons))})"

    def _spot(self, obj: str, q: Quat, arms: list[Arm], near: Vec3, clearing: bool = True, keep_clear: tuple[Extent, ...] = ()) -> tuple[Vec3, str] | None:
        """Where ``obj`` in orientation ``q`` may be put down on the way (set aside, a regrasp,
        a hand-over), reached by every one of ``arms`` and clear of every goal place: one of its
        tagged placement regions when the lab gives it some (where it may be placed, as the
        task plans keep it), emptied first if a movable object occupies it; else a free spot on
        the nearest surfaces; never in ``keep_clear`` (the place being emptied for another)."""
        half = half_of(self.sizes[obj], q)
        avoid = [*self._reserved(obj), *keep_clear]
        tagged = self.world.tagged_regions(self.world.resolve(obj))
        if tagged:
            occupied = []
            for r in tagged:
                if r.centre is None or r.surface not in self.state.extents:
                    continue
                centre = self.state.resting_centre(r.surface, "on", r.centre[0], r.centre[1], half)
                ext = Extent.at(centre, half)
                if not all(a.reaches(centre) for a in arms) or any(ext.overlaps(e) for e in avoid) or ext.overlaps(self.state.extents[obj]):
                    continue  # out of reach, in a goal place, or where it stands already
                there = self.state.overlapping(ext, {obj, r.surface})
                if not there:
                    return centre, r.surface
                occupied.append((centre, r.surface, there))
            for centre, surface, there in occupied if clearing else []:
                if self._clear(there, obj, Extent.at(centre, half)):
                    return centre, surface
            return None
        ok = lambda p: all(a.reaches(p) for a in arms)  # noqa: E731
        surfaces = sorted(self.state.furniture, key=lambda s: _distance(self.state.extents[s], near))
        for surface in surfaces[:SURFACES]:
            if self.state.extents[surface].hi[2] > near[2] + 0.5:
                continue
            spots = self.state.free_spots(surface, half, near, 1, ok, avoid)
            if spots:
                return spots[0], surface
        return None

    def _clear(self, there: list[str], obj: str, place: Extent) -> bool:
        """Set aside what occupies ``place``, which ``obj`` needs on the way, to somewhere outside
        it; all of it, or nothing (the search's state as it was)."""
        saved = (self.state.copy(), len(self.steps), set(self.done), dict(self.aside), dict(self.places))
        for other in there:
            if other in self.keep or other not in self.state.movable or self.state.riders(other) or other in self.wants:
                break
            q = self.state.boxes[other].orientation
            spot = self._spot(other, q, self._holders(other) or list(self.robot.arms), self.state.boxes[other].center, False, (place,))
            if spot is None or not self._transfer(other, spot[0], [q], spot[1], "on", "aside"):
                break
        else:
            if not self.state.overlapping(place, {obj, *self.state.furniture}):
                return True
        self.state, self.done, self.aside, self.places = saved[0], saved[2], saved[3], saved[4]
        del self.steps[saved[1]:]
        return False

    def _pick_place(self, arm: Arm, obj: str, grip: Grip, centre: Vec3, q: Quat, support: str, how: str, why: str) -> None:
        under = self.state.support(obj)
        frm = self._where(obj)
        off = under is not None and under[1] == "on" and under[0] in self.state.movable  # off another object's top
        self.steps.append(Step("pick-off" if off else "pick", arm.id, obj, frm, None, grip=grip, why=why))
        self.state.move(obj, centre, q)
        action = "put-in" if how == "inside" else "place-on" if support in self.state.movable else "place"
        self.steps.append(Step(action, arm.id, obj, frm, self._where(obj), centre, q, why=why))

    def _where(self, obj: str) -> str | None:
        """Where an object is, as people say it: the region it occupies, else what it rests on or in."""
        under = self.state.support(obj)
        e = self.state.extents[obj]
        for r in self.regions.values():
            if under and r.surface == under[0] and min(e.hi[0], r.max_x) - max(e.lo[0], r.min_x) > EPS and \
                    min(e.hi[1], r.max_y) - max(e.lo[1], r.min_y) > EPS:
                return r.id
        return under[0] if under else None

    # ---- making way -------------------------------------------------------------------------
    def _make_way(self, blockers: list[tuple[str, str]]) -> bool:
        """Set one object that stands in the way aside (on a free spot clear of every goal
        place): one the goal does not name first, then a goal object (it comes back)."""
        seen = []
        for b, _for in sorted(blockers, key=lambda bf: (bf[0] in self.wants, self.aside.get(bf[0], 0), bf[0])):
            if b in seen:
                continue
            seen.append(b)
            top = self._top(b)
            if top in self.keep or top not in self.state.movable or self.aside.get(top, 0) >= ASIDE:
                continue
            q = self.state.boxes[top].orientation
            spot = self._spot(top, q, self._holders(top) or list(self.robot.arms), near=self.state.boxes[top].center)
            if spot is None:
                self.why[top] = f"{top}: no free spot an arm reaches to put it out of the way"
                continue
            if self._transfer(top, spot[0], [q], spot[1], "on", "aside"):
                self.aside[top] = self.aside.get(top, 0) + 1
                self.done.discard(top)
                self.places.pop(top, None)
                return True
        self._blocked = blockers
        return False

    def _top(self, obj: str) -> str:
        """What must move first to move ``obj``: the topmost thing resting on it."""
        seen = {obj}
        while True:
            riders = [r for r in self.state.riders(obj) if r not in seen]
            if not riders:
                return obj
            obj = riders[0]
            seen.add(obj)

    def _stuck(self, head: str | None = None) -> list[str]:
        """Why no plan: per pending goal item, what blocks it and why that cannot move."""
        out = [head] if head else []
        blocked = getattr(self, "_blocked", [])
        for obj in self._order():
            w = self.wants[obj]
            mine = [b for b, f in blocked if f == obj]
            if obj in self.why:
                out.append(self.why[obj] if self.why[obj].startswith(w.describe()) else f"{w.describe()}: {self.why[obj]}")
            elif mine:
                riders = self.state.riders(obj)
                for b in dict.fromkeys(mine):
                    where = f"{b} rests on or in {obj}" if b in riders else f"the place is taken by {b}"
                    out.append(f"{w.describe()}: {where}, {self._cannot(b)}")
            elif w.support and w.support in self.wants and w.support not in self.done:
                out.append(f"{w.describe()}: {w.support}, which it goes {w.how}, cannot reach its own goal first")
            else:
                out.append(f"{w.describe()}: not reached")
        return list(dict.fromkeys(out)) or ["no goal item could be reached"]

    def _cannot(self, b: str) -> str:
        if b in self.keep:
            return "which the goal keeps where it is (keep:)"
        if b not in self.state.movable:
            return "which is furniture (it does not move)"
        if b in self.why:
            return f"which cannot make way ({self.why[b]})"
        thing = target(self.world, b)
        reasons = [r for a in self.robot.arms for c in (can_hold(thing, a), can_push(thing, a)) for r in c.reasons]
        if reasons:
            return f"which can be neither picked nor pushed ({'; '.join(dict.fromkeys(reasons))})"
        return f"which was set aside {self.aside.get(b, 0)} times already"


def _distance(ext: Extent, p: Vec3) -> float:
    cx, cy = (ext.lo[0] + ext.hi[0]) / 2, (ext.lo[1] + ext.hi[1]) / 2
    return (cx - p[0]) ** 2 + (cy - p[1]) ** 2


def _point(p: Vec3) -> str:
    return "(" + ", ".join(f"{v:.3f}" for v in p) + ")"
