"""Type stubs of mapf_sat (the native module mapf_sat._mapf_sat, re-exported)."""

import os
from typing import Any, Dict, List, Literal, Optional, Sequence, Tuple, Union

__version__: str

Cell = Tuple[int, int]
"""A grid cell as (row, col): row = MovingAI's y, col = its x, (0, 0) top-left."""

Algorithm = Literal["optimal", "bounded", "unbounded", "makespan"]
Model = Literal["standard", "pebble"]
PlanFormat = Literal["json", "tracker", "lacam", "eecbs"]
StrPath = Union[str, "os.PathLike[str]"]

class InputError(ValueError):
    """A malformed map, scen, grid, start or goal; the message starts with the file
    and line where there is one."""

class SolverError(RuntimeError):
    """A SAT solver gave no trustworthy answer: missing, crashed, printed garbage or a
    wrong model."""

class Instance:
    """A MAPF instance on a 4-connected grid: obstacles, and each agent's start and goal."""

    def __init__(self, grid: Any, starts: Sequence[Sequence[int]], goals: Sequence[Sequence[int]]) -> None:
        """grid: a list of str (MovingAI rows: '.', 'G', 'S' free, anything else
        blocked) or a 2-D array of bool (numpy or nested lists), True = obstacle.
        starts, goals: sequences of (row, col). Raises InputError for a bad grid,
        start or goal."""
    @staticmethod
    def from_movingai(map: Optional[StrPath], scen: StrPath, agents: Optional[int] = None) -> "Instance":
        """Reads a MovingAI .map and the first `agents` rows of a .scen (None: all).
        Raises OSError naming an unreadable file, InputError with file:line."""
    @property
    def num_agents(self) -> int: ...
    @property
    def height(self) -> int:
        """Number of rows."""
    @property
    def width(self) -> int:
        """Number of columns."""
    @property
    def starts(self) -> List[Cell]: ...
    @property
    def goals(self) -> List[Cell]: ...
    @property
    def grid(self) -> List[str]:
        """The grid as MovingAI rows: '.' free, '@' obstacle."""

class Result:
    """The outcome of solve()."""

    @property
    def status(self) -> Literal["solved", "limit", "unsolvable"]: ...
    @property
    def paths(self) -> List[List[Cell]]:
        """Each agent's cells, one per time step from t = 0 to its arrival (it stays
        at its goal afterwards); empty for a limit without a plan or unsolvable."""
    @property
    def sum_of_costs(self) -> Optional[int]: ...
    @property
    def makespan(self) -> Optional[int]: ...
    @property
    def lower_bound(self) -> Optional[int]:
        """Proven lower bound on the optimal sum of costs (makespan for "makespan")."""
    @property
    def reason(self) -> Optional[str]:
        """Why a "limit" or "unsolvable" result ended; None when solved."""
    @property
    def algorithm(self) -> Algorithm: ...
    @property
    def stats(self) -> Dict[str, Any]:
        """seconds, solver, iterations (one dict per formula solved), engine, and for
        solved results xi0, mu0, guarantee."""
    def to_json(self) -> str:
        """The plan as mapf-sat JSON, the same as `mapf-drive -o`."""
    def write(self, path: StrPath, format: PlanFormat = "json") -> None:
        """Writes the plan file ("json", "tracker", "lacam" or "eecbs")."""

class Validation:
    """The validator's verdict; true when the plan is valid."""

    @property
    def valid(self) -> bool: ...
    @property
    def sum_of_costs(self) -> Optional[int]: ...
    @property
    def makespan(self) -> Optional[int]: ...
    @property
    def error(self) -> Optional[str]:
        """The first violation in time order; cells in it are MovingAI (x,y) = (col,row)."""
    def __bool__(self) -> bool: ...

def solve(
    instance: Instance,
    algorithm: Algorithm = "optimal",
    eps: Optional[float] = None,
    timeout: Optional[float] = None,
    solver: Optional[str] = None,
    model: Model = "standard",
    *,
    max_delta: Optional[int] = None,
    anytime: bool = False,
    planner: bool = True,
    seed: int = 0,
) -> Result:
    """Runs the MDD-SAT search. The GIL is released; Ctrl-C raises KeyboardInterrupt
    within a second; a timeout gives a "limit" result with the best plan found (if
    any) and the proven lower bound. anytime: keep improving the plan until the
    timeout or a proven optimum. planner=False: the SAT search alone, the same
    answer every run. seed: the planner's random choices. Raises ValueError for unknown
    keyword values, SolverError when the solver fails."""

def validate(
    instance: Instance,
    paths: Union[Sequence[Sequence[Sequence[int]]], Result],
    model: Model = "standard",
) -> Validation:
    """Checks a plan with the library's independent validator."""

def encode(
    instance: Instance,
    delta: int = 0,
    algorithm: Algorithm = "optimal",
    eps: Optional[float] = None,
    model: Model = "standard",
) -> str:
    """The DIMACS formula F(mu0 + delta, Delta') with mapf-encode's header."""
