"""The values a lab can have. A number outside them is a typo or a broken sensor, never a
measurement, and letting it in breaks what comes later (a 1e308 m position overflows the
picture's transforms, a plan prints a 309-digit coordinate), so every input refuses it:
scene files, detections and bags, lab files, command-line options. docs/scene-format.md lists
them for users. The limits are generous on purpose: a lab, a warehouse or a campus fits.
"""

from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class Bound:
    what: str  # "a position coordinate", for messages
    unit: str
    low: float
    high: float
    low_open: bool = False  # low itself is refused (a size or a mass of 0)

    def problem(self, value: float) -> str | None:
        """Why ``value`` (a finite number) is not one a lab has, or None."""
        too_low = value <= self.low if self.low_open else value < self.low
        if too_low or value > self.high:
            return f"{_shown(value)} {self.unit} is outside what pmk accepts for {self.what} ({self.span()})".replace("  ", " ")

    def span(self) -> str:
        return f"{_shown(self.low)} {'<' if self.low_open else '<='} value <= {_shown(self.high)} {self.unit}".rstrip()


def _shown(value: float) -> str:
    return f"{int(value):,}" if float(value).is_integer() and abs(value) < 1e15 else f"{value:g}"


POSITION = Bound("a position coordinate", "m", -1_000.0, 1_000.0)  # from the world frame's origin
SIZE = Bound("a size", "m", 1e-6, 100.0)  # full extents: a micrometre to a hall
MASS = Bound("a mass", "kg", 0.0, 100_000.0, low_open=True)
FORCE = Bound("a force", "N", 0.0, 100_000.0)
RANGE = Bound("a distance", "m", 0.0, 10_000.0)  # sensor ranges, --max-distance
TOLERANCE = Bound("a tolerance", "m", 0.0, 1.0)  # --eps: beyond a metre every relation holds
FRICTION = Bound("a friction coefficient", "", 0.0, 10.0)
ANGLE = Bound("an angle", "rad", -100.0, 100.0)  # rpy: a few turns either way
QUATERNION = Bound("a quaternion component", "", -1.001, 1.001)  # a unit quaternion's, within the norm's 1e-3
STAMP = Bound("a time stamp", "s", -1e11, 1e11)  # about 3,000 years either side of 1970
OPENING = Bound("a gripper's opening", "m", 0.0, 10.0)
NANOSECONDS = Bound("a stamp's nanoseconds", "ns", 0, 1e9)
TAG = Bound("a tag id", "", 0, 2**31 - 1)  # ROS fiducial ids are int32
SIGMA = Bound("a position's standard deviation", "m", 0.0, 1.0)  # uncertainty.md: beyond a metre a pose says nothing
SIGMA_ANGLE = Bound("an angle's standard deviation", "rad", 0.0, math.pi)

ALL = (OPENING, POSITION, SIZE, MASS, FORCE, RANGE, TOLERANCE, FRICTION, ANGLE, QUATERNION, STAMP, NANOSECONDS, TAG, SIGMA, SIGMA_ANGLE)


def check(value: float, bound: Bound) -> str | None:
    """None when ``value`` is finite and within ``bound``, else why not."""
    try:
        number = float(value)
    except OverflowError:  # an integer of hundreds of digits
        return f"an integer of {len(str(abs(int(value))))} digits is outside what pmk accepts for {bound.what} ({bound.span()})"
    if not math.isfinite(number):
        return f"{value} is not finite (NaN and infinity are never accepted)"
    return bound.problem(number)
