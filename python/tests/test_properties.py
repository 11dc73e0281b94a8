"""Random bad inputs at every entry point: each either works or raises a Python error
(ValueError and its InputError, OSError, TypeError, OverflowError), never a Rust panic
(pyo3's PanicException, which `except Exception` does not catch)."""

import math

import pytest
from conftest import in_ci

try:
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st
except ImportError:
    # scripts/test-python.sh installs it: under CI=true its absence fails the run.
    if in_ci():
        raise
    pytest.skip("hypothesis is missing", allow_module_level=True)

import mapf_sat  # noqa: E402

EXPECTED = (ValueError, OSError, TypeError, OverflowError)
SETTINGS = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])

cells = st.tuples(st.integers(-3, 9), st.integers(-3, 9))
numbers = st.one_of(
    st.floats(allow_nan=True, allow_infinity=True),
    st.integers(-(2**70), 2**70),
    st.sampled_from([0, 1e-12, 1e9, 1e9 + 1, 1e300, -0.0]),
)
rows = st.lists(st.text(alphabet=".@TGSW\x00é", min_size=0, max_size=7), min_size=0, max_size=6)


def attempt(call):
    """Runs `call`; returns its value, or None if it raised an expected Python error."""
    try:
        return call()
    except EXPECTED:
        return None
    except BaseException as e:  # a panic would land here
        if isinstance(e, Exception):
            return None
        raise AssertionError(f"not a Python error: {type(e).__name__}: {e}") from e


@SETTINGS
@given(rows, st.lists(cells, max_size=4), st.lists(cells, max_size=4))
def test_instances_from_random_grids_and_cells(grid, starts, goals):
    attempt(lambda: mapf_sat.Instance(grid, starts, goals))


@SETTINGS
@given(
    st.sampled_from(["optimal", "bounded", "unbounded", "makespan", "", "fast", "OPTIMAL"]),
    st.one_of(st.none(), numbers),
    st.one_of(st.none(), numbers),
    st.one_of(st.none(), st.integers(-5, 2**40)),
    st.sampled_from(["standard", "pebble", "chess"]),
    st.integers(-1, 2**65),
)
def test_solve_with_random_keywords(algorithm, eps, timeout, max_delta, model, seed):
    inst = mapf_sat.Instance(["....", ".@..", "...."], [(0, 0), (2, 3)], [(2, 3), (0, 0)])
    if timeout is not None and isinstance(timeout, (int, float)) and not math.isnan(timeout) and timeout > 5:
        timeout = 5  # a valid long limit only makes the test slow
    res = attempt(
        lambda: mapf_sat.solve(
            inst, algorithm=algorithm, eps=eps, timeout=timeout, model=model, max_delta=max_delta, seed=seed
        )
    )
    if res is not None and res.sum_of_costs is not None:
        assert mapf_sat.validate(inst, res.paths, model=model if model != "chess" else "standard")


@SETTINGS
@given(st.lists(st.lists(st.one_of(cells, st.integers(), st.text(max_size=2)), max_size=5), max_size=4))
def test_validate_with_random_paths(paths):
    inst = mapf_sat.Instance(["....", "...."], [(0, 0), (1, 3)], [(1, 3), (0, 0)])
    attempt(lambda: mapf_sat.validate(inst, paths))


@SETTINGS
@given(st.integers(-3, 2**40), st.sampled_from(["optimal", "bounded", "x"]), st.one_of(st.none(), numbers))
def test_encode_with_random_keywords(delta, algorithm, eps):
    inst = mapf_sat.Instance(["...", "..."], [(0, 0)], [(1, 2)])
    attempt(lambda: mapf_sat.encode(inst, delta=delta, algorithm=algorithm, eps=eps))
