"""qplan replay on AutoToS's recorded runs (../shared/autotos/src/clean_logs): feedback and outcome."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import replace
from pathlib import Path

import pytest

from qplan.bench.replay.autotos import (
    Log,
    Replayed,
    compare,
    comparison_row,
    read_log,
    recorded_outcome,
    render,
    replay_log,
)
from qplan.planners import autotos_text as say
from qplan.sandbox.jail import Sandbox

LOGS = Path(__file__).resolve().parents[1].parent / "shared" / "autotos" / "src" / "clean_logs" / "blocks"
STOPPED = "gpt4-noval_logs/script_log_20240802_134546.txt"  # ten replies, then the iteration limit
FULL = "gpt4-noval_logs/script_log_20240802_134849.txt"  # one completeness failure, then 502 instances


def log(name: str) -> Path:
    path = LOGS / name
    if not path.is_file():
        pytest.skip(f"AutoToS's recorded runs are not at {LOGS} (../shared/autotos)")
    return path


def test_the_log_reader_finds_replies_prompts_and_the_setting():
    recorded = read_log(log(STOPPED))
    assert recorded.domain == "blocks" and not recorded.complex_validation
    assert len(recorded.replies) == 11 and recorded.system[-1].startswith("Maximum iterations")
    assert recorded.prompts[2].startswith("Successor function when run on the state")


def test_a_run_stopped_by_the_iteration_limit_is_reproduced_message_for_message():
    replayed = replay_log(log(STOPPED))
    assert replayed.reproduced, replayed.differences
    assert replayed.stop == "Maximum iterations reached for completeness test. Process stopped."
    assert replayed.llm_calls == 11 and replayed.wmq > 0  # the true successors the completeness test asked
    # What the comparison table reads: nothing searched, so every WMQ is the tests'; each call
    # sends the whole conversation so far.
    assert replayed.per_instance == [] and replayed.tests_wmq == replayed.wmq
    assert len(replayed.requests) == 11
    for before, after in zip(replayed.requests, replayed.requests[1:], strict=False):
        assert after[:len(before)] == before and len(after) == len(before) + 2
    assert [m["role"] for m in replayed.requests[1]] == ["system", "user", "assistant", "user"]
    row = comparison_row([replayed], keep={"instance-2", "instance-3"})
    assert (row["problems"], row["success"], row["expansions_per_problem"]) == (2, 0.0, 0.0)
    assert row["wmq_per_problem"] == round(replayed.wmq / 502, 3)
    assert row["llm_calls_per_problem"] == round(11 / 502, 5)


class Recording(Sandbox):
    """The real jail, noting the time limits each request carries."""

    def __init__(self):
        super().__init__()
        self.limits_seen: set[tuple] = set()

    def request(self, request, timeout_s):
        if request["op"] != "load":
            self.limits_seen.add((request["op"], request.get("timeout"), request.get("call_timeout")))
        return super().request(request, timeout_s)


@pytest.mark.parametrize("scale", [1.0, 3.0])
def test_the_time_scale_multiplies_every_limit_autotos_sets(scale):
    with Recording() as box:
        replayed = replay_log(log(STOPPED), sandbox=box, time_scale=scale)
    assert replayed.reproduced, replayed.differences  # longer limits change nothing a fast call does
    # The goal and completeness tests call the functions; the soundness test is a checked search.
    assert box.limits_seen == {("call", 1.0 * scale, None), ("checked", 600.0 * scale, 1.0 * scale)}
    assert replayed.summary()["time_scale"] == scale
    assert render(replayed)[0].endswith("x 3") == (scale == 3.0)


def test_a_time_scale_that_is_no_positive_number_is_a_usage_error(tmp_path):
    for value in ("0", "-2", "nan"):
        done = subprocess.run([sys.executable, "-m", "qplan", "replay", str(log(STOPPED)), "--time-scale", value],
                              capture_output=True, text=True, timeout=120)
        assert done.returncode == 2 and done.stderr.startswith("qplan: the time scale must be a positive number"), \
            done.stderr
        assert "Traceback" not in done.stderr
    trace = tmp_path / "notes.txt"
    trace.write_text("not a log\n")
    done = subprocess.run([sys.executable, "-m", "qplan", "replay", str(trace), "--time-scale", "2"],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2 and "--time-scale applies to AutoToS logs only" in done.stderr, done.stderr


def test_a_changed_reply_is_a_difference(tmp_path):
    source = log(STOPPED)
    folder = tmp_path / "gpt4-noval_logs"
    folder.mkdir()
    text = source.read_text().replace("if block in state['on-table']:", "if block in state['clear']:", 1)
    (folder / "changed.txt").write_text(text)
    replayed = replay_log(folder / "changed.txt")
    assert not replayed.reproduced


@pytest.mark.slow
def test_a_full_run_reproduces_its_outcome_through_the_cli():
    done = subprocess.run([sys.executable, "-m", "qplan", "replay", str(log(FULL)), "--json"],
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    summary = json.loads(done.stdout.strip().splitlines()[-1])
    assert summary["reproduced"] and (summary["success"], summary["failure"]) == (502, 0)
    assert (summary["expansions"], summary["generated"]) == (50484, 130127)
    assert summary["wmq"] > 502  # every plan is checked in the world


def _outcome_log(outcome: str) -> Log:
    events = [("system", "Successor Completeness Test Passed"), ("system", outcome)]
    return Log(path=Path("x-noval_logs/run.txt"), domain="blocks", complex_validation=False, replies=[],
               prompts=[], system=[text for _, text in events], events=events)


def _replayed(log_: Log, success: int, timed_out: int) -> Replayed:
    ours = [log_.events[0], ("system", say.outcome(success, 502 - success, 10, 20))]
    return Replayed(log=log_, events=ours, stop=None, success=success, failure=502 - success, expansions=10,
                    generated=20, wmq=0, llm_calls=4, replies_left=0, instances=502, timed_out=timed_out)


def test_the_recorded_outcome_is_read_for_both_domains():
    assert recorded_outcome(_outcome_log(say.outcome(369, 133, 259783, 448026))) == (369, 133)
    assert recorded_outcome(_outcome_log(say.sokoban_outcome(7, 3, 5, 9))) == (7, 3)
    assert recorded_outcome(_outcome_log("Maximum iterations reached for completeness test. Process stopped.")) \
        is None


def test_a_recorded_outcome_no_time_limit_can_give_is_called_so():
    recorded = _outcome_log(say.outcome(369, 133, 259783, 448026))
    beyond = compare(recorded, _replayed(recorded, success=332, timed_out=27))
    assert any("time limits here" in d for d in beyond)
    assert any("recorded 369 successes" in d and "at most 359" in d for d in beyond)
    # Had the timed-out searches been solved, the record would be reachable: only the speed is blamed.
    within = compare(recorded, _replayed(recorded, success=350, timed_out=27))
    assert within and not any("at most" in d for d in within)


@pytest.mark.parametrize("heading", [True, False])
def test_a_sokoban_outcome_in_either_published_spelling_is_the_same_line(heading):
    """AutoToS's Sokoban code writes 'Total success: ...'; the code of the recorded Blocksworld
    runs writes 'Success: ...' after an 'Evaluating the final outcome' line."""
    def events(*lines):
        return [("system", "Successor Completeness Test Passed"), *(("system", line) for line in lines)]

    def sokoban_log(logged):
        return Log(path=Path("x-noval_logs/run.txt"), domain="sokoban", complex_validation=False, replies=[],
                   prompts=[], system=[t for _, t in logged], events=logged)

    recorded = sokoban_log(events(*([say.EVALUATING] if heading else []), say.outcome(11, 0, 1516710, 3975936)))
    ours = events(say.EVALUATING, say.sokoban_outcome(11, 0, 1516710, 3975936))
    same = Replayed(log=recorded, events=ours, stop=None, success=11, failure=0, expansions=1516710,
                    generated=3975936, wmq=0, llm_calls=4, replies_left=0, instances=11)
    assert compare(recorded, same) == []
    other = events(say.EVALUATING, say.sokoban_outcome(11, 0, 1516710, 3975937))
    assert compare(recorded, replace(same, events=other)) != []
    blocks = replace(recorded, domain="blocks")  # Blocksworld's recorded spelling is known: kept strict
    assert compare(blocks, replace(same, log=blocks)) != []


def _searched(success: dict[str, bool], tests_wmq: int, calls: int, requests: list[list[dict]]) -> Replayed:
    outcomes = [{"instance": name, "success": ok, "wmq": 5 if ok else 0, "expansions": 10, "generated": 30,
                 "timed_out": not ok} for name, ok in success.items()]
    return Replayed(log=_outcome_log("Success: 1, failure: 1"), events=[], stop=None, success=sum(success.values()),
                    failure=len(success) - sum(success.values()), expansions=10 * len(success),
                    generated=30 * len(success), wmq=tests_wmq + 5 * sum(success.values()), llm_calls=calls,
                    replies_left=0, instances=len(success), per_instance=outcomes, tests_wmq=tests_wmq,
                    requests=requests)


def test_a_comparison_row_spreads_a_runs_calls_tokens_and_tests_over_its_problems():
    ask = [[{"role": "system", "content": "s"}, {"role": "user", "content": "one two three"}]]
    run = _searched({"instance-1": True, "instance-2": False, "instance-3": True}, tests_wmq=40, calls=2,
                    requests=ask * 2)
    row = comparison_row([run], keep={"instance-1", "instance-2"}, problems_per_run=4, budget=15)
    assert row["problems"] == 2 and row["success"] == 0.5
    assert row["wmq_per_problem"] == round((5 + 10 + 0 + 10) / 2, 3)  # own plan check + 40/4 of the tests
    assert row["success_within"] == 0.5  # instance-1 costs 15
    assert comparison_row([run], keep={"instance-1"}, problems_per_run=4, budget=14)["success_within"] == 0.0
    assert row["llm_calls_per_problem"] == 0.5 and row["expansions_per_problem"] == 10 and row["timed_out"] == 1
    assert row["tokens_per_problem"] == 2 * 4 / 4  # words: "s" and three, per call
    assert comparison_row([run], count=lambda messages: 100, problems_per_run=4)["tokens_per_problem"] == 50
    # A problem the run never got to is a failure; without keep, a finished run's own problems.
    assert comparison_row([run], keep={"instance-9"}, problems_per_run=4)["success"] == 0.0
    assert comparison_row([run, run], problems_per_run=4)["problems"] == 6
    stopped = replace(run, stop="Maximum iterations reached", per_instance=[], success=0)
    assert comparison_row([stopped], problems_per_run=4)["problems"] == 4
    with pytest.raises(Exception, match="plan checks"):
        comparison_row([replace(run, tests_wmq=None)])
