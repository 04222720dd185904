"""Type stubs for the compiled core (see docs/binding-contract.md).

Users import :mod:`immobilize`; this module is its engine.
"""

from typing import Any, Callable, Sequence

import numpy as np
import numpy.typing as npt

__version__: str
MAX_FINGERS: int

class InvalidPartError(ValueError):
    kind: str
    vertices: tuple[int, ...]
    edges: tuple[int, ...]

class InvalidGraspError(ValueError):
    kind: str
    finger: int | None
    grasp: int | None

FingerTuple = tuple[str, int, int, int] | tuple[str, int]

class Polygon:
    def __init__(self, vertices: npt.NDArray[np.float64]) -> None: ...
    @property
    def n(self) -> int: ...
    @property
    def vertices(self) -> npt.NDArray[np.float64]: ...
    @property
    def orientation(self) -> str: ...
    @property
    def is_rectilinear(self) -> bool: ...
    @property
    def bbox(self) -> tuple[float, float, float, float]: ...
    def concave_vertices(self) -> npt.NDArray[np.int64]: ...
    def straight_vertices(self) -> npt.NDArray[np.int64]: ...
    def edge_lengths(self) -> npt.NDArray[np.float64]: ...
    def check(
        self,
        fingers: Sequence[FingerTuple],
        mu: tuple[int, int] | None = None,
        second_order: bool = True,
        margin: bool = True,
    ) -> dict[str, Any]: ...
    def check_batch(
        self,
        features: npt.NDArray[np.int64],
        t: npt.NDArray[np.float64],
        is_vertex: npt.NDArray[np.bool_] | None = None,
        mu: float | None = None,
        second_order: bool = False,
        margin: bool = False,
    ) -> dict[str, npt.NDArray[Any]]: ...
    def finger_wrenches(
        self, fingers: Sequence[FingerTuple], mu: tuple[int, int] | None = None
    ) -> list[list[str]]: ...
    def witness(
        self, features: Sequence[tuple[str, int]], kind: str = "form",
        mu: tuple[int, int] | None = None,
    ) -> tuple[bool, list[FingerTuple] | None]: ...
    # One method per question; the options of an enumeration travel in one Query.
    def count(
        self, query: Query, progress: Callable[[int, int], Any] | None = None
    ) -> dict[str, int]: ...
    def feature_counts(
        self, query: Query, progress: Callable[[int, int], Any] | None = None
    ) -> dict[str, list[int]]: ...
    def enumerate(self, query: Query) -> dict[str, npt.NDArray[Any]]: ...
    def iter(self, query: Query, batch_size: int) -> GraspBatches: ...
    def write(
        self, query: Query, path: str | None, format: str = "jsonl",
        progress: Callable[[int, int], Any] | None = None, append: bool = False,
    ) -> int: ...
    def region(
        self, features: Sequence[tuple[str, int]], mu: tuple[int, int] | None = None
    ) -> tuple[float, list[tuple[float, float] | None] | None, list[FingerTuple]] | None: ...
    def region_holds(
        self,
        features: Sequence[tuple[str, int]],
        intervals: Sequence[tuple[float, float] | None],
        mu: tuple[int, int] | None = None,
    ) -> bool: ...
    def patch_grid(self, edge: int, epsilon: float) -> npt.NDArray[np.float64]: ...
    def patches(self, epsilon: float, max_fingers: int = 4) -> dict[str, npt.NDArray[Any]]: ...
    def patch_counts(
        self, epsilon: float, max_fingers: int = 4,
        progress: Callable[[int, int], Any] | None = None,
    ) -> dict[str, int]: ...
    def write_patches(
        self, path: str | None, epsilon: float, format: str = "jsonl", max_fingers: int = 4,
        progress: Callable[[int, int], Any] | None = None,
    ) -> int: ...

class Query:
    """One question about a part's grasps, validated when made."""
    def __init__(
        self, kind: str = "form", mu: tuple[int, int] | None = None,
        max_fingers: int | None = None, include_redundant: bool = False, rank: bool = False,
        top: int | None = None, min_margin: float | None = None, sample: int | None = None,
        seed: int = 0, algorithm: str = "auto", witnesses: bool = True,
        min_quality: float | None = None, by_quality: bool = False,
    ) -> None: ...
    @property
    def kind(self) -> str: ...
    @property
    def max_fingers(self) -> int: ...
    @property
    def ranked(self) -> bool: ...

class GraspBatches:
    def __iter__(self) -> GraspBatches: ...
    def __next__(self) -> dict[str, npt.NDArray[Any]]: ...
