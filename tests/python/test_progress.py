"""Progress callback, GIL release and thread count."""
import threading
import time

import pytest

import lungdose
from conftest import fast_case


def test_progress_callback_sees_every_stage_and_the_long_loops():
    calls = []
    lungdose.run(fast_case(), progress=lambda stage, done, total: calls.append((stage, done, total)))
    stages = [c[0] for c in calls]
    assert calls[0] == ("run", 0, 1) and calls[-1] == ("run", 1, 1)
    assert "solving airflow" in stages and "tracking particles" in stages
    for label in ("solving airflow", "tracking particles"):
        mine = [c for c in calls if c[0] == label]
        assert mine[0][1] == 0 and mine[-1][1] == mine[-1][2]  # starts at 0, ends at total
        assert all(done <= total for _, done, total in mine)
    assert calls.count(("run", 0, 1)) == 1


def test_an_exception_in_the_callback_is_raised_after_the_stage(stages):
    seen = []

    def boom(stage, done, total):
        seen.append(stage)
        raise KeyError("stop")

    with pytest.raises(KeyError, match="stop"):
        lungdose.track(stages.case, stages.tree, stages.flow, progress=boom)
    assert seen == ["particles"]  # no call after the first failure


def test_the_gil_is_released_while_computing(case):
    ticks = []
    done = threading.Event()

    def ticker():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    subject = lungdose.build_subject(case)
    tree = lungdose.grow_tree(case, subject)
    thread = threading.Thread(target=ticker)
    thread.start()
    try:
        t0 = time.perf_counter()
        lungdose.solve_flow(case, tree)
        t1 = time.perf_counter()
    finally:
        done.set()
        thread.join()
    inside = [t for t in ticks if t0 < t < t1]
    # A held GIL would let the ticker run only at the call's boundaries.
    assert len(inside) >= 10, (len(inside), t1 - t0)


def test_threads_as_on_the_command_line():
    case = fast_case()
    default = lungdose.run(case)
    one = lungdose.run(case, threads=1)
    two = lungdose.run(case, threads=2)
    assert (one.summary["threads"], two.summary["threads"]) == (1, 2)
    assert one.outcome_hash == two.outcome_hash == default.outcome_hash
    after = lungdose.run(case)  # the previous count is restored after each call
    assert after.summary["threads"] == default.summary["threads"]
