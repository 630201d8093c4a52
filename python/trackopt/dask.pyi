"""Type stubs of trackopt.dask (docstrings: `help(trackopt.dask.p_go)`)."""

from typing import List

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
