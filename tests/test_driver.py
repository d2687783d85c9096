"""The bench driver on its own: one loop over any executor that has the small interface."""

from __future__ import annotations

import json
import signal
import threading

import pytest

from qplan.bench.driver import Bench, check_manifest
from qplan.bench.executors.base import Finished
from qplan.bench.executors.local import LocalExecutor
from qplan.bench.job import run_job
from qplan.bench.keys import result_key
from qplan.bench.plan import BenchConfig
from qplan.bench.results import iter_results
from qplan.bench.signals import last_signal, terminate_as_interrupt
from qplan.core.errors import UsageError
from qplan.core.records import RunResult
from qplan.core.settings import RESUME_FIELDS, ROW_FIELDS, RunSettings
from qplan.llm.fake import scripted
from tests.bench_helpers import plan_reply, problem_folder


class InlineExecutor:
    """A third executor, written against the interface alone: runs each job when waited on."""

    name = "inline"

    def __init__(self, capacity: int = 2, lose_after: int | None = None):
        self.capacity = capacity
        self.lost = None
        self.queued: list = []
        self.most_in_flight = 0
        self.lose_after = lose_after
        self.finished = 0
        self.started = self.closed = False

    def start(self):
        self.started = True

    def submit(self, job):
        self.queued.append(job)
        self.most_in_flight = max(self.most_in_flight, len(self.queued))

    def wait(self, timeout):
        if self.lose_after is not None and self.finished >= self.lose_after:
            self.lost = "the cluster went away"
            lost, self.queued = self.queued, []
            return [Finished(job.spec, error="lost with it") for job in lost]
        job = self.queued.pop(0)
        self.finished += 1
        return [Finished(job.spec, run_job(job))]

    def cancel(self):
        self.queued.clear()

    def close(self):
        self.closed = True


def config(tmp_path, count=3, **extra) -> BenchConfig:
    return BenchConfig(problems=[str(problem_folder(tmp_path, count=count))], planners=["bfs", "classical"],
                       out=tmp_path / "run", **extra)


def test_any_executor_with_the_interface_runs_a_whole_bench(tmp_path):
    made = []
    launched = []

    def executor(cfg, runs):
        made.append(InlineExecutor(capacity=2))
        return made[0]

    outcome = Bench(config(tmp_path), executor=executor).run(on_launch=launched.append)
    inline = made[0]
    rows = list(iter_results(tmp_path / "run" / "results.jsonl"))
    assert outcome.tally.done == len(rows) == 6 and len(launched) == 6
    assert inline.started and inline.closed and inline.most_in_flight == 2  # the driver kept to its capacity
    assert {result_key(r) for r in rows} == {spec.key for spec in launched}
    assert all((tmp_path / "run" / r.trace_file).is_file() for r in rows)


def test_an_executor_that_goes_away_stops_the_bench_and_its_runs_are_retried(tmp_path):
    cfg = config(tmp_path)
    outcome = Bench(cfg, executor=lambda c, r: InlineExecutor(capacity=3, lose_after=2)).run()
    rows = list(iter_results(tmp_path / "run" / "results.jsonl"))
    assert outcome.executor_lost == "the cluster went away"
    assert len(rows) == 2 and outcome.infra_errors == 3  # three in flight when it went; three never started
    assert len((tmp_path / "run" / "infra_errors.jsonl").read_text().splitlines()) == 3
    resumed = Bench(cfg, executor=lambda c, r: InlineExecutor()).run()
    assert resumed.tally.skipped == 2 and resumed.tally.done == 4
    keys = [result_key(r) for r in iter_results(tmp_path / "run" / "results.jsonl")]
    assert len(keys) == len(set(keys)) == 6


def test_local_jobs_bound_every_run_in_flight_threads_and_processes_together(tmp_path):
    scripted("driver").default = plan_reply
    cfg = BenchConfig(problems=[str(problem_folder(tmp_path, count=3))], planners=["bfs", "io"],
                      model="fake/driver", out=tmp_path / "run", jobs=2, cache="off")
    in_flight, most = [0], [0]
    lock = threading.Lock()

    def launched(_spec):
        with lock:
            in_flight[0] += 1
            most[0] = max(most[0], in_flight[0])

    def finished(_result, _tally):
        with lock:
            in_flight[0] -= 1

    made = []

    def local(c, runs):
        made.append(LocalExecutor(c))
        return made[0]

    outcome = Bench(cfg, executor=local).run(on_result=finished, on_launch=launched)
    assert outcome.tally.done == 6 and made[0].capacity == 2
    assert most[0] == 2  # --jobs 2: two runs at once in all, not two threads plus two processes


def test_a_usage_error_in_start_is_raised_before_anything_is_written(tmp_path):
    class Refusing(InlineExecutor):
        def start(self):
            raise UsageError("no cluster there")

    with pytest.raises(UsageError, match="no cluster there"):
        Bench(config(tmp_path), executor=lambda c, r: Refusing()).run()
    assert not (tmp_path / "run").exists()


def test_the_fields_rows_carry_are_the_resume_fields_rows_have():
    assert ROW_FIELDS == tuple(f for f in RESUME_FIELDS if f in RunResult.model_fields)


def test_a_manifest_with_other_settings_is_refused_by_name(tmp_path):
    (tmp_path / "run.json").write_text('{"budget": 20, "accounting": "unique", "max_steps": 20, '
                                       '"planner_options": {}, "world": "auto"}')
    assert check_manifest(tmp_path, RunSettings()) is not None
    with pytest.raises(UsageError, match="max_steps=20, not 3"):
        check_manifest(tmp_path, RunSettings(max_steps=3))
    with pytest.raises(UsageError, match="action_order='sorted', not 'recorded:x.jsonl'"):
        check_manifest(tmp_path, RunSettings(action_order="recorded:x.jsonl"))


@pytest.mark.parametrize("bad", [{"budget": True}, {"budget": -1}, {"max_steps": 0}, {"accounting": "lavish"},
                                 {"timeout_s": 0}, {"deadline_s": True}, {"cache": "maybe"}, {"speed": 3}])
def test_run_settings_refuse_values_of_the_wrong_type_or_range(bad):
    with pytest.raises(ValueError):
        RunSettings(**bad)


@pytest.mark.parametrize("signum", [signal.SIGINT, signal.SIGTERM])
def test_a_signal_while_the_executor_closes_ends_the_bench_as_interrupted_with_every_run_kept(tmp_path, signum):
    """A Ray session takes seconds to disconnect after the last run is recorded; a Ctrl-C then
    must end the bench as one at any other moment does, not escape it."""
    made = []

    class SlowToClose(InlineExecutor):
        def close(self):
            if not self.closed:
                self.closed = True
                signal.raise_signal(signum)  # as the user's Ctrl-C landing mid-close

        def cancel(self):
            made.append("cancelled")

    cfg = config(tmp_path)
    try:
        outcome = Bench(cfg, executor=lambda c, r: SlowToClose()).run()
    except KeyboardInterrupt:
        pytest.fail("the signal escaped the bench: the CLI would print a bare 'interrupted'")
    assert outcome.interrupted and made == ["cancelled"]
    assert outcome.signal == (signal.SIGTERM if signum == signal.SIGTERM else None)
    rows = list(iter_results(tmp_path / "run" / "results.jsonl"))
    assert outcome.tally.done == len(rows) == 6
    manifest = json.loads((tmp_path / "run" / "run.json").read_text())
    assert manifest["sessions"][-1]["ended"]
    resumed = Bench(cfg, executor=lambda c, r: InlineExecutor()).run()
    assert resumed.tally.skipped == 6 and resumed.tally.done == 0 and not resumed.interrupted


def test_sigterm_inside_a_bench_is_ctrl_c_and_remembered():
    with pytest.raises(KeyboardInterrupt), terminate_as_interrupt():
        signal.raise_signal(signal.SIGTERM)
    assert last_signal() == signal.SIGTERM


def test_a_signal_while_a_run_is_recorded_waits_for_the_record_to_be_whole():
    from qplan.bench.signals import recording

    steps = []
    with pytest.raises(KeyboardInterrupt), terminate_as_interrupt():
        with recording():
            signal.raise_signal(signal.SIGINT)
            steps.append("row written")
            signal.raise_signal(signal.SIGTERM)
            steps.append("counted")
        steps.append("not reached")
    assert steps == ["row written", "counted"]
    assert last_signal() == signal.SIGTERM
