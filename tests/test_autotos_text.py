"""qplan's AutoToS prompts are AutoToS's to the byte (checked against ../shared/autotos when present)."""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

from qplan.planners import autotos_text as say
from qplan.planners.autotos_code import prepared

SRC = Path(__file__).resolve().parents[1].parent / "shared" / "autotos" / "src"


def returned_string(path: Path, function: str) -> str:
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.FunctionDef) and node.name == function:
            for inner in ast.walk(node):
                if isinstance(inner, ast.Return) and isinstance(inner.value, ast.Constant):
                    return inner.value.value
    raise AssertionError(f"{function} not found in {path}")


@pytest.fixture(scope="module")
def src() -> Path:
    if not SRC.is_dir():
        pytest.skip(f"AutoToS's reference code is not at {SRC} (../shared/autotos)")
    return SRC


def test_blocksworld_and_sokoban_prompts_are_the_references(src):
    blocks = src / "blocksworld" / "blocksworld_experiments.py"
    sokoban = src / "sokoban" / "sokoban_experiment.py"
    assert say.BLOCKSWORLD_SUCCESSOR == returned_string(blocks, "get_initial_successor_prompt")
    assert say.BLOCKSWORLD_GOAL == returned_string(blocks, "get_initial_goal_prompt")
    assert say.SOKOBAN_SUCCESSOR == returned_string(sokoban, "get_initial_successor_prompt")
    assert say.SOKOBAN_GOAL == returned_string(sokoban, "get_initial_goal_prompt")


def test_system_message_and_fixed_sentences_appear_in_the_reference(src):
    base = (src / "domain_base_class.py").read_text()
    assert f'"""{say.SYSTEM}"""' in base
    tests = (src / "utils" / "unit_tests.py").read_text() + (src / "utils" / "search.py").read_text()
    for line in (say.input_changed("S", "T") + say.missing_successors("S", "M") + say.too_long("successor function")
                 + say.SEARCH_TIMEOUT).splitlines():
        fixed = line.replace("S", "").replace("T", "").replace("M", "")
        assert any(fixed[:30] in src_line.replace("S", "").replace("T", "").replace("M", "")
                   for src_line in tests.splitlines()), line


def test_a_reply_is_cut_and_rewritten_as_autotos_does():
    reply = "Here it is:\n```python\nimport copy\n\ndef successor(state):\n    return [copy.deepcopy(state)]\n```\nDone."
    assert prepared(reply) == "@exit_after(1)\ndef successor(state):\n    import copy\n    \n    return [copy.deepcopy(state)]"
    assert prepared("no code here") is None
    assert prepared("```\ndef helper(x):\n    return x\n```") is None  # neither a successor nor a goal
