"""AutoToS and Thought of Search: the model writes the world model's code, qplan tests it.

``autotos`` asks for a successor function and a goal test in Python, unit-tests them against
the true world (through the budgeted oracle), feeds failures back with AutoToS's messages and
limits, then solves the problem by breadth-first (or depth-first) search over the model's own
functions, run inside the sandbox (qplan.sandbox). ``tos`` is the single-shot original: one
reply per function, no tests, straight to the search.

What is charged (docs/accounting.md): each true successor a unit test needs is a query, each
goal label one goal check, and the found plan is played through the oracle (one query per
action, plus a goal check at its end). The search over the model's code costs no WMQ; its
expansions and generated states are reported as the run's search statistics.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable
from typing import Literal

from pydantic import Field

from qplan.core.errors import QplanError
from qplan.core.records import SearchStats
from qplan.planners import autotos_text as say
from qplan.planners.autotos_domains import (
    blocks_goal,
    blocks_plan,
    blocks_state,
    fact_parts,
    generic_goal,
    generic_key,
    generic_state,
)
from qplan.planners.autotos_loop import (
    AutoToS,
    CompletenessCase,
    EvalCase,
    GoalCase,
    Judged,
    SearchCase,
    Suite,
)
from qplan.planners.base import Outcome, PlanningTask
from qplan.planners.llm_base import LLMOptions, LLMPlanner
from qplan.sandbox.jail import Sandbox


class AutoToSOptions(LLMOptions):
    complex_validation: bool = Field(False, description="AutoToS's extra check of every successor in the soundness "
                                     "test (Blocksworld: arm and tower counts)")
    tries: int = Field(10, ge=1, description="replies allowed per function (AutoToS: 10)")
    search: Literal["bfs", "dfs"] = Field("bfs", description="the search over the model's functions")
    test_states: int = Field(3, ge=1, description="states whose true successors the completeness test asks for")
    search_timeout_s: float = Field(60.0, gt=0, description="wall-clock limit of the search over the model's code")


class _TaskSuite(Suite):
    """AutoToS's tests built from the task's own world, asked through its oracle."""

    def __init__(self, task: PlanningTask, opts: AutoToSOptions):
        self.task = task
        self.oracle = task.oracle
        self.view = task.view
        self.opts = opts
        self.blocks = self.view.style == "blocksworld"
        self.search_timeout_s = opts.search_timeout_s
        self.depth_first = opts.search == "dfs"
        self.check_name = "blocksworld" if self.blocks else None
        facts = self.view.state_facts(self.oracle.initial_state) + self.view.goal_facts()
        self.predicates = {}
        for fact in facts:
            name, args = fact_parts(fact)
            self.predicates.setdefault(name, len(args))
        self.goal = blocks_goal(self.view.goal_facts()) if self.blocks else generic_goal(self.view.goal_facts())
        start = self.state(self.oracle.initial_state)
        if self.blocks:
            self.successor_prompt, self.goal_prompt = say.BLOCKSWORLD_SUCCESSOR, say.BLOCKSWORLD_GOAL
        else:
            self.successor_prompt = say.GENERIC_SUCCESSOR.format(domain=self.view.describe_domain(), example=start)
            self.goal_prompt = say.GENERIC_GOAL.format(goal=self.goal)
        self.found_plan: list[str] = []

    def state(self, world_state: Hashable) -> dict:
        facts = self.view.state_facts(world_state)
        return blocks_state(facts) if self.blocks else generic_state(facts, self.predicates)

    def _explored(self) -> list[Hashable]:
        """The first states breadth-first from the start (their successors are asked later)."""
        out, queue, seen = [], deque([self.oracle.initial_state]), {self.oracle.initial_state}
        while queue and len(out) < self.opts.test_states:
            state = queue.popleft()
            out.append(state)
            if len(out) + len(queue) >= self.opts.test_states:
                continue
            for world_state in self._true_successors(state):
                if world_state not in seen:
                    seen.add(world_state)
                    queue.append(world_state)
        return out

    def _true_successors(self, state: Hashable) -> list[Hashable]:
        return [self.oracle.query(state, a).next_state for a in sorted(self.oracle.valid_actions(state))]

    def goal_cases(self):
        start = self.oracle.initial_state
        own = self.state(start)
        partial = {k: v for k, v in own.items() if k in self.goal} if self.blocks else generic_goal(
            self.view.state_facts(start))
        # A goal made of the state's own facts holds in it by definition: no question to the world.
        yield GoalCase(state=own, args=[partial], label=lambda: True)
        yield GoalCase(state=own, args=[self.goal], label=lambda: self.oracle.check_goal(start))

    def soundness_cases(self):
        yield SearchCase(start=self.state(self.oracle.initial_state), successor_args=[], goal_args=[self.goal])

    def completeness_cases(self):
        for world_state in self._explored():
            yield CompletenessCase(state=self.state(world_state), args=[],
                                   truth=lambda s=world_state: [self.state(t) for t in self._true_successors(s)])

    def eval_cases(self):
        yield EvalCase(name=self.task.problem.key, start=self.state(self.oracle.initial_state), successor_args=[],
                       goal_args=[self.goal], optimal=self.task.problem.optimal_length)

    def judge(self, case: EvalCase, path: list | None) -> Judged:
        if path is None:
            return Judged(False, ["The search over the model's functions found no goal state."])
        plan = blocks_plan(path) if self.blocks else self._matched(path)
        if plan is None or None in plan:
            return Judged(False, ["A step of the found path is not an action of the domain."], plan)
        rollout = self.oracle.rollout(plan)
        if rollout.failed_index is not None:
            return Judged(False, [f"Step {rollout.failed_index + 1} of the found plan is refused: {rollout.error}"],
                          plan)
        if not self.oracle.check_goal(rollout.final_state):
            return Judged(False, ["The found plan does not reach the goal."], plan)
        self.found_plan = rollout.actions
        return Judged(True, plan=rollout.actions)

    def _matched(self, path: list) -> list[str | None]:
        """Each step's action: the valid action whose true next state has the step's facts."""
        state, plan = self.oracle.initial_state, []
        for target in path[1:]:
            wanted = generic_key(target)
            chosen = None
            for action in sorted(self.oracle.valid_actions(state)):
                answer = self.oracle.query(state, action)
                if generic_key(self.state(answer.next_state)) == wanted:
                    chosen, state = action, answer.next_state
                    break
            if chosen is None:
                return [*plan, None]
            plan.append(chosen)
        return plan


class AutoToSPlanner(LLMPlanner):
    Options = AutoToSOptions
    problem_kinds = frozenset({"pddl"})
    feedback = True

    def search(self, task: PlanningTask) -> Outcome:
        self.start(task)
        suite = _TaskSuite(task, self.opts)
        suite.search_timeout_s = self.opts.search_timeout_s
        messages = [{"role": "system", "content": say.SYSTEM}]

        def ask(prompt: str) -> str:
            messages.append({"role": "user", "content": prompt})
            text = self.complete(list(messages), purpose="autotos")
            messages.append({"role": "assistant", "content": text})
            self.step_index += 1
            return text

        with Sandbox() as box:
            loop = AutoToS(suite, ask, box, complex_validation=self.opts.complex_validation,
                           feedback=self.feedback, max_goal_tries=self.opts.tries,
                           max_successor_tries=self.opts.tries)
            result = loop.run()
        for kind, text in loop.events:
            if kind == "system":
                self.oracle.note(text)
        if result.stop is not None:
            return Outcome(status="no_plan", failure_mode="untested_functions", error=result.stop,
                           steps=self.step_index)
        case, judged, counts = result.judged[0]
        stats = SearchStats(expanded=int(counts["expansions"]), generated=int(counts["generated"]),
                            evaluated=int(counts["generated"]) + 1)
        if judged.success:
            return Outcome(status="solved", plan=suite.found_plan, search_stats=stats, steps=self.step_index)
        return Outcome(status="no_plan", failure_mode="goal_not_reached", search_stats=stats, steps=self.step_index,
                       error=" ".join(judged.lines) or "no plan")


class ThoughtOfSearch(AutoToSPlanner):
    feedback = False


__all__ = ["AutoToSPlanner", "ThoughtOfSearch", "QplanError"]
