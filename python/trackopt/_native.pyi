"""Type stubs of trackopt's native module (use the package `trackopt`)."""

import os
from typing import Any, Dict, List, Literal, Mapping, Optional, Sequence, Tuple, TypedDict, Union

import numpy as np
import numpy.typing as npt

__version__: str

class ProblemError(ValueError):
    """A problem, design or argument that trackopt refuses (the command line's exit code 2)."""

    field: Optional[str]
    exit_code: int

class Variable(TypedDict):
    name: str
    min: float
    max: float
    integer: bool

class Constraint(TypedDict):
    metric: str
    min: Optional[float]
    max: Optional[float]
    unit: str

class Objective(TypedDict):
    metric: str
    unit: str
    sense: Literal["maximize", "minimize"]
    slip: Optional[float]
    peak_over_slip: Optional[Tuple[float, float]]

class Optimisation(TypedDict):
    """Problem.optimisation(): the optimisation problem as the adapters read it."""

    variables: List[Variable]
    fixed: Dict[str, float]
    constraints: List[Constraint]
    objective: Objective
    reliability: bool

class DesignField(TypedDict):
    name: str
    integer: bool
    min: Optional[float]
    max: Optional[float]

class MetricInfo(TypedDict):
    name: str
    unit: str
    equation: str
    description: str

class Problem:
    """A checked problem: a problem file (a path) or the same JSON as a dict."""

    def __init__(self, path_or_dict: Union[str, "os.PathLike[str]", Mapping[str, Any]]) -> None: ...
    @property
    def name(self) -> str: ...
    @property
    def path(self) -> Optional[str]: ...
    def to_dict(self) -> Dict[str, Any]: ...
    def optimisation(self) -> Optimisation: ...

DesignArg = Union[None, str, "os.PathLike[str]", Mapping[str, Any]]

def evaluate(problem: Problem, design: DesignArg = None, slip: Optional[float] = None) -> Dict[str, Any]: ...
def evaluate_many_columns(
    problem: Problem,
    names: Sequence[str],
    columns: Sequence[npt.NDArray[np.float64]],
    base: Any = None,
    metrics: Optional[Sequence[str]] = None,
    slip: Optional[float] = None,
    slips: Optional[npt.NDArray[np.float64]] = None,
    margins: bool = True,
) -> Dict[str, npt.NDArray[Any]]: ...
def p_go_columns(
    problem: Problem,
    design: DesignArg,
    names: Sequence[str],
    columns: Sequence[npt.NDArray[np.float64]],
    index: npt.NDArray[np.uint64],
    samples: int,
    seed: int,
    confidence: Optional[float] = None,
) -> Tuple[npt.NDArray[np.float64], Optional[npt.NDArray[np.float64]]]: ...
def map_units_columns(
    problem: Problem,
    design: DesignArg,
    names: Sequence[str],
    columns: Sequence[np.ndarray],
    index: Any,
    rows: int,
    unit_field: Optional[str],
    geo: bool,
    geometry: Optional[Sequence[Optional[bytes]]],
    geometry_column: Optional[str],
    crs: Optional[str],
    samples: int,
    seed: int,
    confidence: float,
) -> Dict[str, Any]: ...
def solve(
    problem: Problem, seed: Optional[int] = None, progress: bool = False, time_limit_s: Optional[float] = None
) -> Dict[str, Any]: ...
def sensitivity(
    problem: Problem,
    design: DesignArg = None,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    progress: bool = False,
) -> Dict[str, Any]: ...
def sweep(
    problem: Problem, design: DesignArg = None, start: float = 0.01, stop: float = 0.50, step: float = 0.01
) -> Dict[str, Any]: ...
def calibrate(problem: Problem, progress: bool = False) -> Dict[str, Any]: ...
def validate(problem: Problem) -> Dict[str, Any]: ...
def go_map(
    problem: Problem,
    x: Optional[str],
    y: Optional[str],
    units: Optional[str],
    design: Any,
    samples: Any,
    seed: Any,
    confidence: Optional[float],
    unit_field: Optional[str],
    crs: Optional[str],
    progress: bool,
) -> Dict[str, Any]: ...
def presets() -> List[Dict[str, Any]]: ...
def schema() -> Dict[str, Any]: ...
def metrics() -> List[MetricInfo]: ...
def design_fields() -> List[DesignField]: ...
def feasibility_tolerance() -> float: ...
def row_scale(limit: float) -> float: ...
def unknown_field_message(name: str) -> str: ...
def bundled_problems() -> List[Dict[str, str]]: ...
def write_bundled(folder: str, overwrite: bool = False) -> List[str]: ...
