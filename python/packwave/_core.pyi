# Types of packwave._core (python/src/module.cpp), checked against the module by
# python/tests/test_typing.py; the documented API is the package's (packwave/__init__.py).
from typing import Any, Callable, Dict, List, Optional, Sequence, Tuple

import numpy as np
import numpy.typing as npt

__version__: str

class InputError(ValueError): ...

class Config:
    def __init__(self) -> None: ...
    def to_toml(self) -> str: ...
    @property
    def threads(self) -> int: ...

def parse_config(text: str, source: str, base: Optional[Config] = None) -> Config: ...
def load_config(path: str) -> Config: ...
def default_config_toml() -> str: ...
def declared_value_error(key: str, text: str) -> str: ...
def enum_names(what: str) -> List[str]: ...

class State:
    """A packing: arrays are copies, SI units (m, kg, s, Pa, N)."""

    @property
    def grains(self) -> int: ...
    @property
    def positions(self) -> npt.NDArray[np.float64]: ...  # (N, 3) [m], H s
    @property
    def reduced_positions(self) -> npt.NDArray[np.float64]: ...  # (N, 3) [-]
    @property
    def radii(self) -> npt.NDArray[np.float64]: ...  # (N,) [m]
    @property
    def masses(self) -> npt.NDArray[np.float64]: ...  # (N,) [kg]
    @property
    def velocities(self) -> npt.NDArray[np.float64]: ...  # (N, 3) fluctuating velocity v~ [m/s]
    @property
    def angular_velocities(self) -> npt.NDArray[np.float64]: ...  # (N, 3) [rad/s]
    @property
    def forces(self) -> npt.NDArray[np.float64]: ...  # (N, 3) net force [N]
    @property
    def torques(self) -> npt.NDArray[np.float64]: ...  # (N, 3) [N m]
    @property
    def cell(self) -> npt.NDArray[np.float64]: ...  # (3, 3) H, columns the cell vectors [m]
    @property
    def stress(self) -> npt.NDArray[np.float64]: ...  # (3, 3) [Pa], compression positive
    @property
    def velocity_gradient(self) -> npt.NDArray[np.float64]: ...  # (3, 3) L [1/s]
    @property
    def pressure(self) -> float: ...  # [Pa]
    @property
    def phi(self) -> float: ...
    @property
    def step(self) -> int: ...
    @property
    def time(self) -> float: ...  # [s]
    @property
    def friction(self) -> float: ...
    @property
    def time_step(self) -> float: ...  # [s]
    @property
    def threads(self) -> int: ...
    @property
    def file(self) -> str: ...
    @property
    def renumbered(self) -> bool: ...  # the last run or compress renumbered the grains (Morton curve)
    def set_threads(self, threads: int) -> None: ...
    def contacts(self) -> Dict[str, npt.NDArray[Any]]: ...
    def info(self) -> Dict[str, Any]: ...
    def save(self, path: str) -> None: ...
    def copy(self) -> "State": ...

ProgressCallback = Optional[Callable[[Dict[str, Any]], Optional[bool]]]

def load(path: str, config: Config, threads: int) -> State: ...
def prepare(
    protocol: str, config: Config, progress: ProgressCallback, output: str = "", resume: bool = False, from_state: str = ""
) -> Tuple[State, Dict[str, Any]]: ...
def laboratory(
    config: Config, progress: ProgressCallback, output: str, resume: bool = False, deposit_only: bool = False
) -> Dict[str, Any]: ...
class PulseParams:
    axis: int
    wave: str
    signal: str
    copies: int
    damping_ratio: Optional[float]
    duration: float
    inverted_pair: bool
    def __init__(self, config: Config) -> None: ...
    def set_scale(self, wavelength: Optional[float], frequency: Optional[float]) -> None: ...

def pulse(
    state: State,
    params: PulseParams,
    allow_unrelaxed: bool,
    config: Config,
    progress: ProgressCallback,
    output: str = "",
) -> Dict[str, Any]: ...
def bridge_force(
    gap: npt.NDArray[np.float64],
    radius1: npt.NDArray[np.float64],
    radius2: npt.NDArray[np.float64],
    volume: npt.NDArray[np.float64],
    surface_tension: float,
    contact_angle: float,
    law: str,
) -> npt.NDArray[np.float64]: ...
def moduli(state: State, config: Config, directions: List[npt.NDArray[np.float64]], probe: bool) -> Dict[str, Any]: ...
def run(
    state: State,
    steps: int,
    pressure: Optional[float],
    strain_rate: Optional[float],
    friction: Optional[float],
    config: Config,
    progress: ProgressCallback,
    output: str = "",
) -> Dict[str, Any]: ...
def compress(
    state: State,
    path: str,
    axis: Optional[int],
    pressures: Sequence[float],
    cycle: bool,
    axial_strain: Optional[float],
    strain_steps: Optional[int],
    moduli: bool,
    config: Config,
    progress: ProgressCallback,
    output: str = "",
    resume: bool = False,
) -> str: ...
