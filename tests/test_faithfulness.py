"""The paper's own GPT-4-turbo Boomerang runs, replayed through qplan's boomerang."""

import json

import pytest

from qplan.bench.replay.paper_runs import replay_transcripts
from qplan.planners.parsing import paper_sequence, parse_action_list
from tests.conftest import SHARED, need_shared


@pytest.fixture
def transcripts():
    need_shared(SHARED / "planbench" / "blocksworld")
    return need_shared(SHARED / "paper_runs" / "boomerang_blocksworld_transcripts.jsonl")


def test_paper_reading_equals_the_recorded_repo_style_parse(transcripts):
    rows = [json.loads(line) for line in transcripts.read_text().splitlines()]
    pairs = [(resp, repo) for r in rows for resp, repo in zip(r["responses"], r["action_sequences_repo_style"],
                                                              strict=True)]
    assert len(pairs) == 736
    assert all(paper_sequence(resp) == repo for resp, repo in pairs)


def test_tolerant_reading_finds_the_actions_the_model_meant(transcripts):
    rows = [json.loads(line) for line in transcripts.read_text().splitlines()]
    names = ["pick-up", "put-down", "stack", "unstack"]
    same = 0
    total = 0
    for row in rows:
        for resp, meant in zip(row["responses"], row["action_sequences"], strict=True):
            total += 1
            ours = [a.replace(":default", "").replace(" ", "") for a in parse_action_list(
                resp, ("Action Sequence", "Actions"), names)]
            same += ours == [a.replace(":default", "").replace(" ", "") for a in meant]
    assert same >= total - 1  # one answer quotes a valid action in prose before its plan


@pytest.mark.slow
def test_boomerang_reproduces_the_recorded_outcomes(transcripts):
    replayed = replay_transcripts(transcripts, SHARED / "planbench" / "blocksworld", parse="paper")
    assert len(replayed) == 250
    matches = sum(r.matches for r in replayed)
    assert matches / len(replayed) >= 0.98
    assert matches == 250  # every mismatch would need explaining in docs/faithfulness.md
    assert sum(r.goal for r in replayed) == 243


@pytest.mark.slow
def test_tolerant_parsing_changes_only_a_few_outcomes(transcripts):
    replayed = replay_transcripts(transcripts, SHARED / "planbench" / "blocksworld", parse="tolerant")
    changed = [r for r in replayed if not r.matches]
    assert len(changed) == 11
    assert sum(r.goal for r in replayed) == 246  # three recorded failures were parsing failures
