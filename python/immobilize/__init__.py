"""immobilize: decide and enumerate immobilizing grasps of parts with point fingers.

The engine decides form closure, force closure and second-order immobility exactly
(floating-point filters with exact rational fallbacks) for polygon parts touched by
point fingers on edges (``e<i>:<t>``) and at concave vertices (``v<i>``).

Examples
--------
>>> from immobilize import Polygon
>>> part = Polygon([[0, 0], [3, 0], [3, 1], [1, 1], [1, 3], [0, 3]], units="mm")
>>> result = part.check(["e0:0.5", "e1:0.5", "e4:0.5", "e5:0.5"])
>>> sorted(result.to_dict())[:2]
['form_certificate', 'form_closure']
"""

from importlib import metadata as _metadata

from immobilize.closure import CheckResult, Finger, parse_finger
from immobilize.errors import (
    ImmobilizeError,
    InvalidGraspError,
    InvalidPartError,
    PartFileError,
)
from immobilize.part import PART_KINDS, Part
from immobilize.parts import Polygon

try:
    __version__ = _metadata.version("immobilize")
except _metadata.PackageNotFoundError:  # running from a source tree that was never installed
    __version__ = "0.0.0+unknown"

__all__ = [
    "Part",
    "PART_KINDS",
    "Polygon",
    "Finger",
    "CheckResult",
    "parse_finger",
    "ImmobilizeError",
    "InvalidPartError",
    "InvalidGraspError",
    "PartFileError",
    "__version__",
]
