"""mapf_sat: multi-agent path finding as SAT (MDD-SAT), from Python.

Build an :class:`Instance` (from MovingAI files or from a grid and the agents' cells),
:func:`solve` it (optimal, bounded, unbounded or makespan-optimal), check plans with
:func:`validate` and write the formula of one iteration with :func:`encode`.

Cells are ``(row, col)`` everywhere, as numpy indexes a grid: ``row`` is MovingAI's
``y`` and ``col`` its ``x``; ``(0, 0)`` is the top-left cell.
"""

from ._mapf_sat import (
    InputError,
    Instance,
    Result,
    SolverError,
    Validation,
    __version__,
    encode,
    solve,
    validate,
)

__all__ = [
    "InputError",
    "Instance",
    "Result",
    "SolverError",
    "Validation",
    "__version__",
    "encode",
    "solve",
    "validate",
]
