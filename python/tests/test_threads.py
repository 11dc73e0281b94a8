"""solve releases the GIL, and SIGINT stops a running solve with KeyboardInterrupt."""

import os
import signal
import subprocess
import sys
import textwrap
import threading
import time

import pytest

import mapf_sat
from conftest import HARD_AGENTS, HARD_MAP, HARD_SCEN, assert_limit_with_plan


def test_the_main_thread_runs_during_a_solve_in_another(hard):
    started = time.monotonic()
    res = []
    solver = threading.Thread(target=lambda: res.append(mapf_sat.solve(hard, timeout=1.5)))
    solver.start()
    time.sleep(0.3)  # the solve is under way
    ticks = []
    while solver.is_alive():
        ticks.append(time.monotonic())
        time.sleep(0.01)
    solver.join()
    assert_limit_with_plan(hard, res[0])
    assert time.monotonic() - started >= 1.4
    # The main thread kept waking up while the solve ran.
    assert len(ticks) > 20


def test_pure_python_progresses_during_a_solve_in_the_main_thread(hard):
    counter = [0]
    stop = threading.Event()

    def count():
        while not stop.is_set():
            counter[0] += 1  # pure Python: needs the GIL

    t = threading.Thread(target=count)
    t.start()
    time.sleep(0.1)
    before = counter[0]
    assert mapf_sat.solve(hard, timeout=1.0).status == "limit"
    during = counter[0] - before
    stop.set()
    t.join()
    assert during > 100_000


CHILD = textwrap.dedent(
    f"""
    import signal, sys, time
    import mapf_sat
    # A child started from a shell without job control (`tests &` in a script) inherits
    # SIGINT ignored, and Python then installs no handler: restore Python's own.
    signal.signal(signal.SIGINT, signal.default_int_handler)
    inst = mapf_sat.Instance.from_movingai({str(HARD_MAP)!r}, {str(HARD_SCEN)!r}, agents={HARD_AGENTS})
    solver = sys.argv[1] if len(sys.argv) > 1 else None
    print("solving", flush=True)
    try:
        mapf_sat.solve(inst, solver=solver)
    except KeyboardInterrupt:
        print("interrupted", time.monotonic(), flush=True)
    else:
        print("not interrupted", flush=True)
        sys.exit(1)
    # The next solve runs: the interrupt is over.
    res = mapf_sat.solve(mapf_sat.Instance(["...."], [(0, 0)], [(0, 3)]), solver=solver)
    print("after", res.status, res.sum_of_costs, flush=True)
    # And an uncaught one ends the script like any KeyboardInterrupt.
    print("again", flush=True)
    mapf_sat.solve(inst, solver=solver)
    """
)


def interrupt_twice(extra_args=()):
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD, *extra_args],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        assert child.stdout.readline().strip() == "solving"
        time.sleep(1.5)
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        line = child.stdout.readline().split()
        assert line[0] == "interrupted", line
        assert float(line[1]) - sent < 1.0
        assert child.stdout.readline().split() == ["after", "solved", "3"]
        assert child.stdout.readline().strip() == "again"
        time.sleep(1.0)
        sent = time.monotonic()
        child.send_signal(signal.SIGINT)
        child.wait(timeout=10)
        assert time.monotonic() - sent < 1.5
    finally:
        child.kill()
        child.wait()
    stderr = child.stderr.read()
    assert "KeyboardInterrupt" in stderr, stderr
    assert "panicked" not in stderr
    assert child.returncode != 0


def test_sigint_stops_a_solve_with_keyboardinterrupt():
    interrupt_twice()


def test_sigint_stops_a_solver_process():
    from conftest import has, require

    require("kissat", has("kissat"))
    interrupt_twice(["kissat"])


def test_a_handler_that_does_not_raise_lets_the_solve_go_on():
    script = CHILD.split('print("solving"')[0] + textwrap.dedent(
        """
        import signal
        seen = []
        signal.signal(signal.SIGINT, lambda *a: seen.append(1))
        print("solving", flush=True)
        res = mapf_sat.solve(inst, timeout=2.5)
        print(res.status, len(seen), bool(mapf_sat.validate(inst, res)), flush=True)
        """
    )
    proc = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True)
    try:
        assert proc.stdout.readline().strip() == "solving"
        time.sleep(1.0)
        proc.send_signal(signal.SIGINT)
        assert proc.stdout.readline().split() == ["limit", "1", "True"]
        assert proc.wait(timeout=10) == 0
    finally:
        proc.kill()
        proc.wait()


class Alarm(Exception):
    pass


def test_an_exception_in_one_thread_stops_its_solve_alone(hard):
    # A solve in another thread, and one in the main thread that a SIGALRM handler's
    # exception stops: only the main thread's stops.
    other = {}

    def run():
        other["res"] = mapf_sat.solve(hard, timeout=2.0)

    t = threading.Thread(target=run)
    t.start()

    def ring(signum, frame):
        raise Alarm()

    old = signal.signal(signal.SIGALRM, ring)
    try:
        signal.setitimer(signal.ITIMER_REAL, 0.5)
        with pytest.raises(Alarm):
            mapf_sat.solve(hard, timeout=10.0)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, old)
    t.join()
    res = other["res"]
    assert res.status == "limit", res
    assert res.reason == "time limit reached (timeout=2 s)", res.reason
    assert_limit_with_plan(hard, res)
