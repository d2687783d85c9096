"""Every registered planner, in pyperplan's style: each one solves small problems (driven by a
scripted model that answers from the true distances where it needs a model), and every plan
it returns is replayed through a fresh, unbudgeted oracle."""

from __future__ import annotations

import re
from collections import deque

import pytest

from qplan.bench.run import RunOptions, run_planner
from qplan.core.errors import UsageError
from qplan.core.plans import check_plan
from qplan.domains.load import load_problem
from qplan.llm.fake import scripted
from qplan.planners import registry
from tests.conftest import DOMAINS
from tests.planner_helpers import counts_agree, small_problem
from tests.plugin_helpers import TILES, example_installed, example_planners

COOKING = DOMAINS / "cooking" / "base_cook.json"


class Guide:
    """Answers every prompt of every LLM planner with the move a perfect planner would make.

    It knows the world (the test does; the planner does not): states are recognised by their
    description in the prompt, and distances to the goal come from a search of the whole
    reachable graph.
    """

    def __init__(self, world):
        self.world = world
        start = world.initial_state()
        edges, seen, queue = {}, {start}, deque([start])
        while queue:
            state = queue.popleft()
            edges[state] = [(a, world.step(state, a)) for a in world.valid_actions(state)]
            for _, child in edges[state]:
                if child not in seen:
                    seen.add(child)
                    queue.append(child)
        back: dict = {}
        for state, out in edges.items():
            for _action, child in out:
                back.setdefault(child, []).append(state)
        self.distance = {s: 0 for s in edges if world.is_goal(s)}
        queue = deque(self.distance)
        while queue:
            state = queue.popleft()
            for parent in back.get(state, []):
                if parent not in self.distance:
                    self.distance[parent] = self.distance[state] + 1
                    queue.append(parent)
        self.edges = edges
        # Cooking descriptions do not show timers, so several states may read the same: take
        # the one nearest the goal (its best action moves the others on too).
        self.by_text = {}
        for state in sorted(edges, key=lambda s: -self.distance.get(s, 10**6)):
            self.by_text[world.describe_state(state)] = state

    def ranked(self, state) -> list[str]:
        far = len(self.edges) + 1
        return [a for a, child in sorted(self.edges[state], key=lambda e: self.distance.get(e[1], far))]

    def plan_from(self, state) -> list[str]:
        plan = []
        while not self.world.is_goal(state):
            action = self.ranked(state)[0]
            plan.append(action)
            state = dict(self.edges[state])[action]
        return plan

    def state_in(self, text: str, label: str):
        block = text.split(label + ":\n", 1)[1]
        block = re.split(r"\n(?:Valid Actions|Goal State):", block, maxsplit=1)[0].strip()
        return self.by_text[block]

    def __call__(self, messages: list[dict]) -> str:
        prompt = messages[-1]["content"]
        if "Python code for the successor function" in prompt:
            return CODE_SUCCESSORS
        if "tests whether a state is a goal state" in prompt:
            return CODE_GOAL
        if "Reflection:" in prompt:
            return "Reflection: follow the shortest route."
        if "Visited States:" in prompt:
            blocks = re.findall(r"^\[(\d+)\]\n(.*?)\n    Valid Actions:", prompt, re.S | re.M)
            states = {int(n): self.by_text["\n".join(line.strip() for line in body.splitlines())]
                      for n, body in blocks}
            number = min(states, key=lambda n: (self.distance.get(states[n], 10**6), -n))
            return f"State: {number}\nAction: {self.ranked(states[number])[0]}"
        if "Number of Actions:" in prompt:
            k = int(re.search(r"Number of Actions: (\d+)", prompt).group(1))
            return "Actions: " + ", ".join(self.ranked(self.state_in(prompt, "Current State"))[:k])
        if "Current State:" in prompt and "Valid Actions:" not in prompt:
            state = self.state_in(prompt, "Current State")
            best = min(self.distance.get(s, 10**6) for s in self.edges)
            return "Rating: " + ("sure" if self.distance.get(state) == best else "maybe")
        if "Current State:" in prompt:
            return "Action: " + self.ranked(self.state_in(prompt, "Current State"))[0]
        if "[STATEMENT]" in prompt:  # PlanBench's prompts: the plan in its English wording
            from qplan.core.actions import split_action
            from qplan.planners.planbench.vocab import BLOCKSWORLD

            steps = [split_action(a) for a in self.plan_from(self.world.initial_state())]
            return "\n".join(BLOCKSWORLD.action(name, args) for name, args in steps) + "\n[PLAN END]"
        if "Starting State:" in prompt:
            return "Action Sequence: " + ", ".join(self.plan_from(self.world.initial_state()))
        raise AssertionError(f"the guide cannot answer: {prompt[:200]}")


# What a model that gets AutoToS's Blocksworld prompts right writes (autotos, tos).
CODE_SUCCESSORS = """```python
def successor_states(state):
    out = []
    def copy(s):
        return {k: (list(v) if isinstance(v, list) else v) for k, v in s.items()}
    if state['arm-empty']:
        for b in state['clear']:
            t = copy(state)
            t['clear'].remove(b)
            t['arm-empty'], t['holding'] = False, b
            if b in state['on-table']:
                t['on-table'].remove(b)
                out.append(t)
                continue
            for top, below in state['on']:
                if top == b:
                    t['on'].remove((top, below))
                    t['clear'].append(below)
                    out.append(t)
    else:
        b = state['holding']
        t = copy(state)
        t['clear'].append(b)
        t['on-table'].append(b)
        t['arm-empty'], t['holding'] = True, None
        out.append(t)
        for c in state['clear']:
            t = copy(state)
            t['clear'].remove(c)
            t['clear'].append(b)
            t['on'].append((b, c))
            t['arm-empty'], t['holding'] = True, None
            out.append(t)
    return out
```"""
CODE_GOAL = """```python
def is_goal(state, goal):
    return all(all(x in state[k] for x in v) for k, v in goal.items())
```"""


def solve(problem, name: str):
    model = None
    if registry.spec(name).needs_model:
        scripted("guide").default = Guide(problem.world)
        model = "fake/guide"
    return run_planner(problem, name, RunOptions(budget=None, model=model, cache="off"))


def problems(tmp_path):
    return {"blocksworld": small_problem(tmp_path), "cooking": load_problem(COOKING)}


def plugin_problems(tmp_path):
    """With the example plugin installed: its own world beside the built-in ones."""
    return {**problems(tmp_path), "tiles": load_problem(TILES / "p01.tiles")}


# Plugin planners (the example package's) go through the same checks as the built-in ones.
@pytest.mark.parametrize("name", sorted(registry.PLANNERS) + example_planners())
def test_every_planner_solves_small_problems_and_its_plan_replays(tmp_path, name):
    if name in registry.PLANNERS:
        check_planner(tmp_path, name, problems(tmp_path))
        return
    with example_installed(tmp_path):
        check_planner(tmp_path, name, plugin_problems(tmp_path))
        assert registry.spec(name).package == "qplan-tiles"


def check_planner(tmp_path, name, problems):
    spec = registry.spec(name)
    ran = 0
    for kind, problem in problems.items():
        planner = spec.create()
        if planner.cannot_run(problem.kind, "fake/guide"):
            with pytest.raises(UsageError):
                solve(problem, name)
            continue
        result, trace = solve(problem, name)
        ran += 1
        assert result.success, (kind, result.status, result.error)
        verdict = check_plan(problem.world, result.plan)  # a fresh oracle, no budget
        assert verdict.valid and verdict.executed == result.plan_length, (kind, verdict.summary())
        if result.search_stats is None:
            counts_agree(result, trace)  # every WMQ is a charged query in the trace
        elif spec.family == "code":  # AutoToS/ToS: charged queries plus the goal checks the trace notes
            goal_checks = [e for e in trace.events if getattr(e, "text", "") == "goal check" and e.data["charged"]]
            assert result.wmq == len([q for q in trace.queries() if q.response.charged]) + len(goal_checks)
        else:  # Fast Downward searched outside the oracle: its count is evaluated states - 1
            assert result.wmq == result.search_stats.evaluated - 1 and not trace.queries()
    assert ran >= 1


def test_every_planner_declares_typed_options_and_refuses_unknown_ones():
    for name, spec in registry.PLANNERS.items():
        cls = spec.planner_class()
        for key, field in spec.option_fields().items():
            assert field.description, f"{name} option {key} has no help text"
        with pytest.raises(UsageError, match="unknown option 'no_such_option'"):
            spec.create({"no_such_option": "1"})
        assert spec.create().opts == cls.Options(**spec.preset)


def test_qplan_planners_lists_every_option_with_its_default():
    import json

    from typer.testing import CliRunner

    from qplan.cli.main import app

    result = CliRunner().invoke(app, ["planners", "--json"])
    rows = {row["name"]: row for row in json.loads(result.stdout)}
    assert set(rows) == set(registry.PLANNERS)
    assert rows["toi-bfs"]["options"]["k"]["default"] == 2 and rows["toi-bfs"]["options"]["beam"]["default"] == 2
    assert rows["toi-dfs"]["options"]["threshold"]["default"] == "maybe"
    assert rows["boomerang"]["options"]["parse"]["default"] == "tolerant"
    assert "search" not in rows["classical:astar-ff"]["options"]  # fixed by the name
    assert rows["classical:astar-ff"]["preset"] == {"search": "astar", "heuristic": "ff"}
    assert rows["classical"]["problem_kinds"] == ["pddl"] and not rows["classical"]["needs_model"]
    details = CliRunner().invoke(app, ["planners", "--details"])
    assert details.exit_code == 0 and "-o beam=2" in details.stdout
