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
    def form_closure_witness(
        self, features: Sequence[tuple[str, int]], mu: tuple[int, int] | None = None,
        second_order: bool = False,
    ) -> tuple[bool, list[FingerTuple] | None]: ...
    # Every enumeration call is form closure, force closure when mu = (num, den) is
    # given (then max_fingers is 2 or 3), or second-order immobility with
    # second_order=True (no mu, max_fingers 2 or 3, no include_redundant).
    # rank/top/min_margin (form closure only): most robust region per row, best first.
    # sample/seed (form closure only): sample rows drawn uniformly, in output order.
    def enumerate_form(
        self, include_redundant: bool = False, max_fingers: int = 4, witnesses: bool = True,
        fast_routines: bool = True, mu: tuple[int, int] | None = None,
        second_order: bool = False, rank: bool = False, top: int | None = None,
        min_margin: float | None = None, sample: int | None = None, seed: int = 0,
    ) -> dict[str, npt.NDArray[Any]]: ...
    def iter_form(
        self, include_redundant: bool, max_fingers: int, batch_size: int,
        mu: tuple[int, int] | None = None, second_order: bool = False, rank: bool = False,
        top: int | None = None, min_margin: float | None = None,
        sample: int | None = None, seed: int = 0,
    ) -> FormBatches: ...
    def count_form(
        self, include_redundant: bool = False, max_fingers: int = 4, fast_routines: bool = True,
        progress: Callable[[int, int], Any] | None = None, mu: tuple[int, int] | None = None,
        second_order: bool = False, rank: bool = False, top: int | None = None,
        min_margin: float | None = None, sample: int | None = None, seed: int = 0,
    ) -> dict[str, int]: ...
    def feature_counts_form(
        self, include_redundant: bool = False, max_fingers: int = 4,
        progress: Callable[[int, int], Any] | None = None,
    ) -> dict[str, list[int]]: ...
    def write_form(
        self, path: str | None, format: str = "jsonl", include_redundant: bool = False,
        max_fingers: int = 4, progress: Callable[[int, int], Any] | None = None,
        mu: tuple[int, int] | None = None, append: bool = False, second_order: bool = False,
        rank: bool = False, top: int | None = None, min_margin: float | None = None,
        sample: int | None = None, seed: int = 0,
    ) -> int: ...
    def region(
        self, features: Sequence[tuple[str, int]]
    ) -> tuple[float, list[tuple[float, float] | None] | None, list[FingerTuple]] | None: ...
    def region_holds(
        self, features: Sequence[tuple[str, int]], intervals: Sequence[tuple[float, float] | None]
    ) -> bool: ...
    def patch_grid(self, edge: int, epsilon: float) -> npt.NDArray[np.float64]: ...
    def patch_regions(self, epsilon: float, max_fingers: int = 4) -> dict[str, npt.NDArray[Any]]: ...
    def count_patch_regions(
        self, epsilon: float, max_fingers: int = 4,
        progress: Callable[[int, int], Any] | None = None,
    ) -> dict[str, int]: ...
    def write_patch_regions(
        self, path: str | None, epsilon: float, format: str = "jsonl", max_fingers: int = 4,
        progress: Callable[[int, int], Any] | None = None,
    ) -> int: ...

class FormBatches:
    def __iter__(self) -> FormBatches: ...
    def __next__(self) -> dict[str, npt.NDArray[Any]]: ...
