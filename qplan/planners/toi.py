"""Tree of Interaction: the model as a heuristic inside a search (beam search and DFS).

Two model modules drive the search. *Propose* picks k actions to try from a state (when a
state has k valid actions or fewer, all of them are taken without asking). *Rate* judges each
new state sure / maybe / impossible. ``toi-bfs`` keeps the best ``beam`` states of the old
beam and the new children each iteration; ``toi-dfs`` pops the newest state from a stack and
pushes the children rated at or above ``threshold``, best on top.

Options: ``k`` (2), ``beam`` (2, BFS), ``threshold`` (maybe, DFS), ``temperature``, ``render``.
One iteration is one decision of ``--max-steps``.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass

from qplan.core.errors import UsageError
from qplan.core.words import count_of
from qplan.planners.base import Outcome, PlanningTask
from qplan.planners.llm_base import LLMPlanner, Unparseable, option
from qplan.planners.parsing import RATINGS, parse_rating
from qplan.planners.prompts import render

SCORE = {"sure": 2, "maybe": 1, "impossible": 0}


@dataclass
class Node:
    state: Hashable
    parent: Node | None = None
    action: str | None = None
    rating: str = "maybe"
    order: int = 0
    expanded: bool = False

    def plan(self) -> list[str]:
        actions, node = [], self
        while node.parent is not None:
            actions.append(node.action)
            node = node.parent
        return actions[::-1]


class TreeOfInteraction(LLMPlanner):
    def start(self, task: PlanningTask) -> None:
        super().start(task)
        self.k = option(self.options, "k", 2, int)
        if self.k < 1:
            raise UsageError("k must be at least 1")
        self._propose_system = render("toi_propose_system", domain=self.domain_text())
        self._rate_system = render("toi_rate_system", domain=self.domain_text())
        self._ratings: dict[Hashable, str] = {}
        self._made = 0

    def node(self, state, parent=None, action=None) -> Node:
        self._made += 1
        return Node(state, parent, action, order=self._made)

    def propose(self, state: Hashable) -> list[str]:
        """At most k distinct valid actions for ``state``."""
        valid = self.oracle.valid_actions(state)
        if len(valid) <= self.k:
            return valid
        prompt = render("toi_propose", k=self.k, state=self.state_text(state), valid=self.bullet(valid),
                        goal=self.goal_text())
        messages = [{"role": "system", "content": self._propose_system}, {"role": "user", "content": prompt}]
        try:
            actions, _, _ = self.ask(messages, lambda t: self.read_actions(t, ("Actions", "Action")),
                                     "propose", f"end with a line 'Actions: <action 1>, ..., <action {self.k}>'")
        except Unparseable:
            return []
        unique: list[str] = []
        for action in actions:
            if action not in unique:
                unique.append(action)
        return unique[: self.k]

    def rate(self, state: Hashable) -> str:
        if self.oracle.is_goal(state):
            return "sure"
        if state not in self._ratings:
            prompt = render("toi_rate", state=self.state_text(state), goal=self.goal_text())
            messages = [{"role": "system", "content": self._rate_system}, {"role": "user", "content": prompt}]
            try:
                rating, _, _ = self.ask(messages, parse_rating, "rate", "end with a line 'Rating: sure|maybe|impossible'")
            except Unparseable:
                rating = "maybe"
            self._ratings[state] = rating
        return self._ratings[state]

    def expand(self, node: Node) -> tuple[list[Node], Node | None]:
        """Query the proposed actions of ``node``: (children, a child at the goal or None)."""
        node.expanded = True
        proposed = self.propose(node.state)
        children, executed, refused = [], [], []
        for action in proposed:
            answer = self.oracle.query(node.state, action)
            if not answer.ok:
                refused.append(f"{action}: {answer.error}")
                continue
            child = self.node(answer.next_state, node, answer.action)
            executed.append(answer.action)
            if self.oracle.is_goal(child.state):
                self.record_step(proposal=proposed, executed=executed, reached_goal=True)
                return children + [child], child
            children.append(child)
        self.record_step(proposal=proposed, executed=executed, feedback="; ".join(refused) or None,
                         data={"state_id": self.oracle.state_id(node.state)})
        return children, None


class ToIBFS(TreeOfInteraction):
    def update_beam(self, pool: list[Node], width: int) -> list[Node]:
        ranked = sorted(pool, key=self._rank)
        return [n for n in ranked if n.rating != "impossible"][:width] or ranked[:width]

    def solve(self, task: PlanningTask) -> Outcome:
        self.start(task)
        beam_width = option(self.options, "beam", 2, int)
        root = self.node(self.oracle.initial_state)
        if self.oracle.is_goal(root.state):
            return Outcome(status="solved", plan=[])
        beam = [root]
        seen = {root.state}
        generated = [root]
        for step in range(task.max_steps):
            self.step_index = step
            children: list[Node] = []
            for node in beam:
                new, goal = self.expand(node)
                if goal is not None:
                    return Outcome(status="solved", plan=goal.plan(), steps=step + 1)
                for child in new:
                    if child.state not in seen:
                        seen.add(child.state)
                        children.append(child)
            for child in children:
                child.rating = self.rate(child.state)
            generated += children
            beam = self.update_beam(beam + children, beam_width)
            if all(n.expanded for n in beam):
                # Nothing new on the beam: expanding it again would repeat the same proposals,
                # so take the best states generated earlier and not expanded yet.
                fresh = [n for n in generated if not n.expanded]
                if fresh:
                    beam = self.update_beam(fresh, beam_width)
        return Outcome(status="step_limit", steps=task.max_steps, failure_mode="step_limit",
                       error=f"the search did not reach the goal within {count_of(task.max_steps, 'iteration')}")


    @staticmethod
    def _rank(node: Node) -> tuple:
        # Best rating first; then states not expanded yet; then the newest, so the search moves on.
        return (-SCORE[node.rating], node.expanded, -node.order)


class ToIDFS(TreeOfInteraction):
    def solve(self, task: PlanningTask) -> Outcome:
        self.start(task)
        threshold = option(self.options, "threshold", "maybe")
        if threshold not in RATINGS:
            raise UsageError(f"threshold must be one of {', '.join(RATINGS)}, not {threshold!r}")
        root = self.node(self.oracle.initial_state)
        if self.oracle.is_goal(root.state):
            return Outcome(status="solved", plan=[])
        stack = [root]
        seen = {root.state}
        for step in range(task.max_steps):
            self.step_index = step
            if not stack:
                return Outcome(status="no_plan", steps=step, failure_mode="search_exhausted",
                               error="every state above the threshold was expanded without reaching the goal")
            node = stack.pop()
            children, goal = self.expand(node)
            if goal is not None:
                return Outcome(status="solved", plan=goal.plan(), steps=step + 1)
            kept = []
            for child in children:
                if child.state in seen:
                    continue
                seen.add(child.state)
                child.rating = self.rate(child.state)
                if SCORE[child.rating] >= SCORE[threshold]:
                    kept.append(child)
            # Push the worst first so the best child is popped next.
            for child in sorted(kept, key=lambda n: (SCORE[n.rating], -n.order)):
                stack.append(child)
        return Outcome(status="step_limit", steps=task.max_steps, failure_mode="step_limit",
                       error=f"the search did not reach the goal within {count_of(task.max_steps, 'iteration')}")
