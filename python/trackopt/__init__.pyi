"""Type stubs of the package trackopt (docstrings: `help(trackopt.evaluate)` and friends)."""

import os
from pathlib import Path
from typing import Any, Dict, List, Mapping, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

from ._native import (
    Problem as Problem,
    ProblemError as ProblemError,
    design_fields as design_fields,
    metrics as metrics,
    presets as presets,
    schema as schema,
)
from .results import Calibration, Evaluation, MapResult, Sensitivity, SolveResult, Sweep, Validation

__version__: str
__all__: List[str]

ProblemLike = Union[Problem, str, "os.PathLike[str]", Mapping[str, Any]]
DesignArg = Union[None, str, "os.PathLike[str]", Mapping[str, Any]]

def evaluate(problem: ProblemLike, design: DesignArg = None, slip: Optional[float] = None) -> Evaluation: ...
def solve(
    problem: ProblemLike, seed: Optional[int] = None, progress: bool = False, time_limit_s: Optional[float] = None
) -> SolveResult: ...
class ManyResult(Dict[str, npt.NDArray[Any]]):
    """The result of evaluate_many: arrays of one shape, by metric name, plus ok, reason,
    feasible and margin_METRIC."""

    @property
    def shape(self) -> Tuple[int, ...]: ...
    @property
    def ok(self) -> npt.NDArray[np.bool_]: ...
    @property
    def feasible(self) -> npt.NDArray[np.bool_]: ...
    @property
    def reason(self) -> npt.NDArray[np.object_]: ...
    @property
    def margins(self) -> Dict[str, npt.NDArray[np.float64]]: ...

def evaluate_many(
    problem: ProblemLike,
    designs: Union[None, Mapping[str, npt.ArrayLike], npt.ArrayLike] = None,
    names: Optional[Sequence[str]] = None,
    metrics: Union[None, str, Sequence[str]] = None,
    slip: Optional[npt.ArrayLike] = None,
    base: Union[DesignArg, Problem] = None,
    *,
    margins: bool = True,
) -> ManyResult: ...
def problems() -> List[str]: ...
def init(folder: Union[str, "os.PathLike[str]"] = ".", overwrite: bool = False) -> Dict[str, Path]: ...
def p_go(
    problem: ProblemLike,
    design: DesignArg,
    fields: Mapping[str, npt.ArrayLike],
    *,
    samples: int = 4096,
    seed: int = 1,
    index: Optional[npt.ArrayLike] = None,
    confidence: Optional[float] = None,
) -> Any: ...
#: The columns map_units adds (or replaces), in order.
MAP_UNITS_COLUMNS: Tuple[str, ...]

def map_units(
    problem: ProblemLike,
    design: DesignArg,
    units: Any,
    *,
    samples: int = 4096,
    seed: int = 1,
    confidence: float = 0.95,
    unit_field: Optional[str] = None,
    crs: Optional[str] = None,
) -> Any: ...
def sensitivity(
    problem: ProblemLike,
    design: DesignArg = None,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    progress: bool = False,
) -> Sensitivity: ...
def sweep(
    problem: ProblemLike, design: DesignArg = None, start: float = 0.01, stop: float = 0.50, step: float = 0.01
) -> Sweep: ...
def calibrate(problem: ProblemLike, progress: bool = False) -> Calibration: ...
def validate(problem: ProblemLike) -> Validation: ...
def go_map(
    problem: ProblemLike,
    x: Optional[str] = None,
    y: Optional[str] = None,
    *,
    units: Union[None, str, "os.PathLike[str]"] = None,
    design: DesignArg = None,
    samples: Optional[int] = None,
    seed: Optional[int] = None,
    confidence: Optional[float] = None,
    unit_field: Optional[str] = None,
    crs: Optional[str] = None,
    progress: bool = False,
) -> MapResult: ...
def _problem(problem: ProblemLike) -> Problem: ...
def _refuse(message: str, field: Optional[str]) -> ProblemError: ...
