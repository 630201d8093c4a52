"""Type stubs of trackopt.dask (docstrings: `help(trackopt.dask.p_go)`)."""

from typing import Any, List, Optional

import xarray as xr

from . import DesignArg, ProblemLike

__all__: List[str]

#: How many times this process has parsed a shipped problem into a Problem.
builds: int

def payload(problem: ProblemLike, design: DesignArg) -> str: ...
def p_go(
    problem: ProblemLike,
    design: DesignArg,
    dataset: xr.Dataset,
    *,
    samples: int = 4096,
    seed: int = 1,
) -> xr.DataArray: ...
def map_units(
    problem: ProblemLike,
    design: DesignArg,
    frame: Any,
    *,
    samples: int = 4096,
    seed: int = 1,
    confidence: float = 0.95,
    unit_field: Optional[str] = None,
    crs: Optional[str] = None,
) -> Any: ...
