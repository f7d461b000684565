# Types of the anemone module (the compiled part is anemone._anemone).
from os import PathLike
from typing import Optional, Sequence, TypedDict

import numpy as np
import numpy.typing as npt

class Diagnostic:
    file: str
    line: int
    column: int
    key_path: str
    message: str
    is_error: bool

class SceneError(Exception):
    path: str
    diagnostics: list[Diagnostic]

class Scene:
    name: str
    description: str
    duration: float
    fiber_count: int
    node_count: int
    singularity_names: list[str]

def load_scene(path: str | PathLike[str], allow_unknown_keys: bool = ...,
               allow_outside_files: bool = ...) -> Scene: ...

def meadow_benchmark(blades: int = ..., nodes: int = ..., fish: int = ..., threads: int = ...,
                     precision: str = ...) -> World: ...

class WorldState:
    time: float
    bytes: int

class Field:
    singularity_names: list[str]
    carrier_names: list[str]
    def velocity(self, points: npt.ArrayLike, time: float) -> npt.NDArray[np.float64]: ...
    def add_singularity(self, kind: str, center: Sequence[float] = ..., phi: float = ...,
                        phi_max: float = ..., axis: Sequence[float] = ...,
                        name: str = ...) -> int: ...
    def set_center(self, index: int, center: Sequence[float]) -> None: ...
    def set_phi(self, index: int, phi: float) -> None: ...
    def set_phi_max(self, index: int, phi_max: float) -> None: ...
    def set_axis(self, index: int, axis: Sequence[float]) -> None: ...
    def set_carrier_position(self, index: int, position: Sequence[float]) -> None: ...
    def center_at(self, index: int, time: float) -> list[float]: ...

class StepReport(TypedDict):
    time: float
    node_steps: int
    ok: bool
    clamp_count: int
    nan_guard_count: int
    breaks: list[dict]

class World:
    time: float
    fiber_count: int
    node_count: int
    fiber_offsets: npt.NDArray[np.int64]
    field: Field
    instruction_set: str
    settings: dict
    def __init__(self, scene: Scene, threads: int = ..., instruction_set: str = ...) -> None: ...
    def add_fiber(self, nodes: npt.ArrayLike, radii: npt.ArrayLike, stiffness: float = ...,
                  exponent: float = ..., density: float = ...) -> int: ...
    def step(self, dt: Optional[float] = ...) -> StepReport: ...
    def run(self, steps: int, every: int = ...) -> npt.NDArray[np.float64]: ...
    def positions(self) -> npt.NDArray[np.float64]: ...
    def transmitted_moments(self) -> npt.NDArray[np.float64]: ...
    def root_forces(self) -> npt.NDArray[np.float64]: ...
    def frames(self) -> npt.NDArray[np.float64]: ...
    def save_state(self) -> WorldState: ...
    def restore_state(self, state: WorldState) -> None: ...
    def copy(self) -> World: ...
    def set_solver_mode(self, mode: str) -> None: ...
