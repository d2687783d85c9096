"""Tree of Interaction: the model as a heuristic inside a search (beam search and DFS).

Two model modules drive the search. *Propose* picks k actions to try from a state (when a
state has k valid actions or fewer, all of them are taken without asking). *Rate* judges each
new state sure / maybe / impossible. ``toi-bfs`` keeps the best ``beam`` states of the old
beam and the new children each iteration; ``toi-dfs`` pops the newest state from a stack and
pushes the children rated at or above ``threshold``, best on top.

Options (``qplan planners --details``): ``k``, ``beam`` (BFS), ``threshold`` (DFS), and one
named option for each way the paper's published code searched differently; ``profile=paper``
sets them all. One iteration is one decision of ``--max-steps``.
"""

from __future__ import annotations

from collections.abc import Hashable
from dataclasses import dataclass
from typing import Literal

from pydantic import Field

from qplan.core.words import count_of
from qplan.planners.base import Outcome, PlanningTask
from qplan.planners.llm_base import LLMPlanner, PaperReadingOptions, Unparseable
from qplan.planners.paper_reading import paper_actions, paper_rating
from qplan.planners.parsing import ParseError, parse_rating
from qplan.planners.prompts import render
from qplan.planners.reprompt import Reasker, error_line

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


class ToIOptions(PaperReadingOptions):
    k: int = Field(2, ge=1, description="actions the model proposes per state (with k or fewer offered, "
                   "all are taken without a call)")
    exact_count: bool = Field(False, description="a proposal must name exactly k actions, else it is re-asked "
                              "(a repeated action counts twice and is executed once)")
    offer: Literal["all", "untried"] = Field(
        "all", description="the actions offered from a state: all valid ones, or those not yet taken from it; "
        "the skip rule applies to what is offered")
    rate_cache: bool = Field(True, description="rate each state once (a goal is 'sure' without a call), or "
                             "every child with its own call, repeats and goals included")
    goal_check: Literal["generated", "selected"] = Field(
        "generated", description="generated: a child is tested when it is generated and the search stops there; "
        "selected: only the state the search selects is tested (DFS: the stack top after each rating; "
        "BFS: the new beam), so a goal child may be missed")
    failed_rating: Literal["maybe", "stop"] = Field(
        "maybe", description="a rating unreadable after every re-prompt counts as maybe, or ends this "
        "iteration's ratings (the children not rated yet are dropped)")


class ToIBFSOptions(ToIOptions):
    beam: int = Field(2, ge=1, description="states kept on the beam each iteration")
    beam_from: Literal["all", "children"] = Field(
        "all", description="all: the best of old beam and new children, unexpanded states first, refilled from "
        "earlier states when stuck; children: the best `beam` new children only (rating, then the earliest), "
        "impossible ones and repeats included")
    revisit: bool = Field(False, description="children at states seen before are dropped, or kept as candidates")
    failed_proposal: Literal["next", "stop"] = Field(
        "next", description="after a proposal fails every attempt, go on with the next beam state, or end the "
        "proposal phase (with nothing proposed the beam is kept)")


class ToIDFSOptions(ToIOptions):
    threshold: Literal["sure", "maybe", "impossible"] = Field(
        "maybe", description="children rated below this are pruned")
    rate_order: Literal["first", "last"] = Field("first", description="rate children first-to-last or last-to-first")
    push: Literal["by_rating", "as_rated"] = Field(
        "by_rating", description="push kept children worst first (the best is popped next) or as they were rated")
    revisit: bool = Field(False, description="children at states seen before are dropped, or rated and pushed again")


# How the paper's code ran ToI (../shared/specs/paper_toi_react.md); docs/faithfulness.md
# measures each option's effect on its recorded runs.
_PAPER_TOI = {"parse": "paper", "exact_count": True, "offer": "untried", "retry": "fresh", "format_retries": 4,
              "carry_feedback": True, "rate_cache": False, "goal_check": "selected", "failed_rating": "stop"}


class TreeOfInteraction(LLMPlanner):
    Options = ToIOptions

    def start(self, task: PlanningTask) -> None:
        super().start(task)
        o = self.opts
        self.k = o.k
        self.exact_count = o.exact_count
        self.offer_untried = o.offer == "untried"
        self.rate_cache = o.rate_cache
        self.goal_check = o.goal_check
        self.stop_rating = o.failed_rating == "stop"
        self.reasker = (Reasker(self, o.format_retries + 1, o.retry, o.carry_feedback)
                        if o.retry == "fresh" or o.carry_feedback else None)
        self._propose_system = render("toi_propose_system", domain=self.domain_text())
        self._rate_system = render("toi_rate_system", domain=self.domain_text())
        self._ratings: dict[Hashable, str] = {}
        self._tried: dict[Hashable, set[str]] = {}
        self._made = 0

    def node(self, state, parent=None, action=None) -> Node:
        self._made += 1
        return Node(state, parent, action, order=self._made)

    def offered(self, state: Hashable) -> list[str]:
        """The actions offered from ``state``, in the run's order (``offer=untried``: not taken yet)."""
        valid = self.oracle.valid_actions(state)
        if self.offer_untried:
            tried = self._tried.get(state, set())
            valid = [a for a in valid if a not in tried]
        return self.task.action_order.arrange(valid)

    def propose(self, state: Hashable) -> list[str] | None:
        """At most k distinct offered actions for ``state``; None when no answer was usable."""
        offered = self.offered(state)
        if len(offered) <= self.k:
            return offered
        spelled = dict(zip(self.spelled(offered), offered, strict=True))

        def build(error: str) -> list[dict[str, str]]:
            prompt = render("toi_propose", k=self.k, state=self.state_text(state), valid=self.bullet(list(spelled)),
                            goal=self.goal_text())
            return [{"role": "system", "content": self._propose_system},
                    {"role": "user", "content": error_line(error) + prompt}]

        def read(text: str) -> list[str]:
            if self.paper_spelling:
                return paper_actions(text, spelled, self.k if self.exact_count else None)
            actions = self.read_actions(text, ("Actions", "Action"))
            if self.exact_count and len(actions) != self.k:
                raise ParseError(f"{len(actions)} actions were given but {self.k} were asked for")
            unique: list[str] = []
            for action in actions:
                if action not in unique:
                    unique.append(action)
            return unique[: self.k]

        return self.decide("propose", build, read, f"end with a line 'Actions: <action 1>, ..., <action {self.k}>'")

    def rate(self, state: Hashable) -> str | None:
        """sure / maybe / impossible; None when unreadable and ``failed_rating=stop``."""
        if self.goal_check == "generated" and self.oracle.is_goal(state):
            return "sure"
        if self.rate_cache and state in self._ratings:
            return self._ratings[state]

        def build(error: str) -> list[dict[str, str]]:
            prompt = render("toi_rate", state=self.state_text(state), goal=self.goal_text())
            return [{"role": "system", "content": self._rate_system},
                    {"role": "user", "content": error_line(error) + prompt}]

        rating = self.decide("rate", build, paper_rating if self.paper_spelling else parse_rating,
                             "end with a line 'Rating: sure|maybe|impossible'")
        if rating is None:
            if self.stop_rating:
                return None
            rating = "maybe"
        if self.rate_cache:
            self._ratings[state] = rating
        return rating

    def decide(self, purpose: str, build, read, answer_format: str):
        if self.reasker is not None:
            return self.reasker.decide(purpose, build, read, answer_format)[0]
        try:
            return self.ask(build(""), read, purpose, answer_format)[0]
        except Unparseable:
            return None

    def expand(self, node: Node, proposed: list[str] | None = None) -> tuple[list[Node], Node | None]:
        """Query the proposed actions of ``node``: (children, a child at the goal or None).

        With ``goal_check=generated`` the first child at the goal ends the expansion.
        """
        node.expanded = True
        if proposed is None:
            proposed = self.propose(node.state) or []
        children, executed, refused = [], [], []
        for action in proposed:
            answer = self.oracle.query(node.state, action)
            if not answer.ok:
                refused.append(f"{action}: {answer.error}")
                continue
            self._tried.setdefault(node.state, set()).add(answer.action)
            child = self.node(answer.next_state, node, answer.action)
            executed.append(answer.action)
            if self.goal_check == "generated" and self.oracle.is_goal(child.state):
                self.record_step(proposal=proposed, executed=executed, reached_goal=True)
                return children + [child], child
            children.append(child)
        self.record_step(proposal=proposed, executed=executed, feedback="; ".join(refused) or None,
                         data={"state_id": self.oracle.state_id(node.state)})
        return children, None

    def rate_all(self, children: list[Node]) -> list[Node]:
        """Rate ``children`` in order; those after a rating that failed (``failed_rating=stop``) are dropped."""
        rated = []
        for child in children:
            rating = self.rate(child.state)
            if rating is None:
                break
            child.rating = rating
            rated.append(child)
        return rated

    def solved(self, node: Node, step: int) -> Outcome:
        return Outcome(status="solved", plan=node.plan(), steps=step + 1)

    def out_of_steps(self) -> Outcome:
        return Outcome(status="step_limit", steps=self.task.max_steps, failure_mode="step_limit",
                       error=f"the search did not reach the goal within {count_of(self.task.max_steps, 'iteration')}")


class ToIBFS(TreeOfInteraction):
    Options = ToIBFSOptions
    paper_profile = {**_PAPER_TOI, "beam_from": "children", "revisit": True, "failed_proposal": "stop"}

    def update_beam(self, pool: list[Node], width: int) -> list[Node]:
        ranked = sorted(pool, key=self._rank)
        return [n for n in ranked if n.rating != "impossible"][:width] or ranked[:width]

    def search(self, task: PlanningTask) -> Outcome:
        self.start(task)
        beam_width = self.opts.beam
        children_only = self.opts.beam_from == "children"
        revisit = self.opts.revisit
        stop_on_failure = self.opts.failed_proposal == "stop"
        root = self.node(self.oracle.initial_state)
        if self.oracle.is_goal(root.state):
            return Outcome(status="solved", plan=[])
        beam = [root]
        seen = {root.state}
        generated = [root]
        for step in range(task.max_steps):
            self.step_index = step
            if not beam:
                return Outcome(status="no_plan", steps=step, failure_mode="search_exhausted",
                               error="every beam state had no action left to try")
            expanded: list[list[Node]] = []
            pending: list[tuple[Node, list[str]]] = []
            for node in beam:
                proposed = self.propose(node.state)
                if proposed is None and stop_on_failure:
                    break
                if self.goal_check == "generated":
                    new, goal = self.expand(node, proposed or [])
                    if goal is not None:
                        return self.solved(goal, step)
                    expanded.append(new)
                else:
                    pending.append((node, proposed or []))
            # With goal_check=selected every proposal is made before any action is executed, as
            # in the paper's code: a state holding both beam slots is offered the same actions twice.
            expanded += [self.expand(node, actions)[0] for node, actions in pending]
            if not expanded:
                continue  # nothing was proposed at all: the beam stays for the next iteration
            children: list[Node] = []
            for new in expanded:
                for child in new:
                    if revisit or child.state not in seen:
                        seen.add(child.state)
                        children.append(child)
            children = self.rate_all(children)
            generated += children
            if children_only:
                # Best rating first, the earliest child on ties (a stable sort).
                beam = sorted(children, key=lambda n: -SCORE[n.rating])[:beam_width]
            else:
                beam = self.update_beam(beam + children, beam_width)
                if all(n.expanded for n in beam):
                    # Nothing new on the beam: expanding it again would repeat the same proposals,
                    # so take the best states generated earlier and not expanded yet.
                    fresh = [n for n in generated if not n.expanded]
                    if fresh:
                        beam = self.update_beam(fresh, beam_width)
            if self.goal_check == "selected":
                for node in beam:
                    if self.oracle.is_goal(node.state):
                        return self.solved(node, step)
        return self.out_of_steps()

    @staticmethod
    def _rank(node: Node) -> tuple:
        # Best rating first; then states not expanded yet; then the newest, so the search moves on.
        return (-SCORE[node.rating], node.expanded, -node.order)


class ToIDFS(TreeOfInteraction):
    Options = ToIDFSOptions
    paper_profile = {**_PAPER_TOI, "rate_order": "last", "push": "as_rated", "revisit": True}

    def search(self, task: PlanningTask) -> Outcome:
        self.start(task)
        threshold = self.opts.threshold
        last_first = self.opts.rate_order == "last"
        by_rating = self.opts.push == "by_rating"
        revisit = self.opts.revisit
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
                return self.solved(goal, step)
            kept = []
            for child in reversed(children) if last_first else children:
                if not revisit:
                    if child.state in seen:
                        continue
                    seen.add(child.state)
                rating = self.rate(child.state)
                if rating is None:
                    break
                child.rating = rating
                if SCORE[child.rating] >= SCORE[threshold]:
                    if by_rating:
                        kept.append(child)
                    else:
                        stack.append(child)
                if self.goal_check == "selected" and not by_rating and stack and self.oracle.is_goal(stack[-1].state):
                    # The stack top is the search's current state; the other children go unrated.
                    return self.solved(stack[-1], step)
            # Push the worst first so the best child is popped next.
            for child in sorted(kept, key=lambda n: (SCORE[n.rating], -n.order)):
                stack.append(child)
            if self.goal_check == "selected" and stack and self.oracle.is_goal(stack[-1].state):
                return self.solved(stack[-1], step)
        return self.out_of_steps()
