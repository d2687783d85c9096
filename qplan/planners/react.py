"""One action at a time: ReAct, ReAct-Select and Reflexion.

``react`` acts from the current state with the whole history (thought, action, observation)
in the conversation; a refused action comes back as feedback and costs no WMQ.
``react-select`` chooses both a visited state (by number) and an action from it.
``reflexion`` is ReAct that, when it comes back to a state it already visited in the current
attempt, writes a lesson on the failure and starts over from the start with its lessons in
the prompt. Every model answer counts as one decision of ``--max-steps``.
"""

from __future__ import annotations

from collections import deque
from collections.abc import Hashable
from typing import Literal

from pydantic import Field

from qplan.core.search import backtrack
from qplan.core.words import count_of
from qplan.planners.base import Outcome, PlanningTask
from qplan.planners.llm_base import LLMPlanner, PaperReadingOptions, Unparseable
from qplan.planners.paper_reading import paper_action
from qplan.planners.parsing import ParseError, marked_text, parse_state_id
from qplan.planners.prompts import render
from qplan.planners.reprompt import Reasker, error_line

ACTION_FORMAT = "end with a line 'Action: <one valid action>'"


class ReActOptions(PaperReadingOptions):
    plan: Literal["path", "shortest"] = Field(
        "path", description="the plan returned: the actions taken, or the shortest start-to-goal path over the "
        "explored transitions")


class ReAct(LLMPlanner):
    Options = ReActOptions
    # How the paper's code ran ReAct (../shared/specs/paper_toi_react.md).
    paper_profile = {"parse": "paper", "retry": "fresh", "format_retries": 4, "carry_feedback": True,
                     "plan": "shortest"}
    reflect = False

    def start(self, task: PlanningTask) -> None:
        super().start(task)
        o = self.opts
        self.shortest_plan = o.plan == "shortest"
        self.reasker = (Reasker(self, o.format_retries + 1, o.retry, o.carry_feedback)
                        if o.retry == "fresh" or o.carry_feedback else None)

    def search(self, task: PlanningTask) -> Outcome:
        self.start(task)
        start = self.oracle.initial_state
        lessons: list[str] = []
        messages = self.fresh_conversation(lessons)
        state, path, visited = start, [], {start}
        edges: dict[Hashable, list[tuple[str, Hashable]]] = {}
        feedback = ""
        for step in range(task.max_steps):
            self.step_index = step
            if self.oracle.is_goal(state):
                return Outcome(status="solved", plan=self.plan(path, edges, start, state), steps=step)
            observation = self.observation(state, feedback)
            if self.reasker is not None:
                action, messages = self.reasker.decide(
                    "act", _asking(messages, observation), self.action_reader(state), ACTION_FORMAT, chat=True)
                if action is None:
                    feedback = ""
                    self.record_step(feedback="no usable action after every attempt", data={"unparseable": True})
                    continue
            else:
                messages = messages + [{"role": "user", "content": observation}]
                try:
                    action, _, messages = self.ask(messages, self.action_reader(state), "act", ACTION_FORMAT)
                except Unparseable as exc:
                    messages = messages + [{"role": "assistant", "content": exc.reply}]
                    feedback = f"Observation: no action could be read from your answer ({exc}).\n"
                    self.record_step(feedback=feedback.strip(), data={"unparseable": True})
                    continue
            answer = self.oracle.query(state, action)
            if not answer.ok:
                feedback = f"Observation: {answer.action} was refused: {answer.error}.\n"
                self.record_step(proposal=[action], failed_index=0, feedback=feedback.strip())
                continue
            edges.setdefault(state, []).append((answer.action, answer.next_state))
            state = answer.next_state
            path.append(answer.action)
            self.record_step(proposal=[action], executed=[answer.action], reached_goal=self.oracle.is_goal(state))
            if self.oracle.is_goal(state):
                return Outcome(status="solved", plan=self.plan(path, edges, start, state), steps=step + 1)
            if self.reflect and state in visited:
                lessons.append(self.reflection(messages))
                self.record_step(feedback="cycle: reset to the start", data={"lesson": lessons[-1]})
                messages = self.fresh_conversation(lessons)
                state, path, visited, feedback = start, [], {start}, ""
                continue
            visited.add(state)
            feedback = f"Observation: {answer.action} was carried out.\n"
        return Outcome(status="step_limit", steps=task.max_steps, failure_mode="step_limit",
                       error=f"the goal was not reached within {count_of(task.max_steps, 'decision')}")

    def plan(self, path: list[str], edges, start: Hashable, goal: Hashable) -> list[str]:
        """The actions taken, or (``plan=shortest``) the fewest explored actions from the start."""
        return shortest_path(edges, start, goal) if self.shortest_plan else path

    def action_reader(self, state: Hashable):
        if self.paper_spelling:
            valid = self.oracle.valid_actions(state)
            spelled = dict(zip(self.spelled(valid), valid, strict=True))
            return lambda text: paper_action(text, spelled)
        return lambda text: self.read_actions(text, ("Action",))[0]

    def fresh_conversation(self, lessons: list[str]) -> list[dict[str, str]]:
        system = render("react_system", domain=self.domain_text())
        if lessons:
            system += "\n\n" + render("reflexion_lessons", lessons="\n".join(f"- {x}" for x in lessons))
        return [{"role": "system", "content": system}]

    def observation(self, state: Hashable, feedback: str) -> str:
        return render("react_step", feedback=feedback, state=self.state_text(state),
                      valid=self.bullet(self.spelled(self.oracle.valid_actions(state))), goal=self.goal_text())

    def reflection(self, messages: list[dict[str, str]]) -> str:
        conversation = messages + [{"role": "user", "content": render("reflexion_reflect")}]
        try:
            lesson, _, _ = self.ask(conversation, _lesson, "reflect", "end with a line 'Reflection: <lesson>'")
        except Unparseable as exc:
            lesson = " ".join(exc.reply.split())[:400]
        return lesson


def _asking(history: list[dict[str, str]], observation: str):
    """The messages of one ReAct decision, with an error line on top of the observation."""
    return lambda error: history + [{"role": "user", "content": error_line(error) + observation}]


def _lesson(text: str) -> str:
    found = marked_text(text, ("Reflection", "Lesson"), lambda s: bool(s.strip()))
    if not found:
        raise ParseError("no line starting with 'Reflection:'")
    return " ".join(found.split())


class Reflexion(ReAct):
    paper_profile = None  # the paper published no Reflexion code
    reflect = True


class ReActSelect(LLMPlanner):
    def search(self, task: PlanningTask) -> Outcome:
        self.start(task)
        start = self.oracle.initial_state
        states: list[Hashable] = [start]
        edges: dict[Hashable, list[tuple[str, Hashable]]] = {start: []}
        messages = [{"role": "system", "content": render("react_select_system", domain=self.domain_text())}]
        feedback = ""
        for step in range(task.max_steps):
            self.step_index = step
            messages = messages + [{"role": "user", "content": self.observation(states, feedback)}]
            try:
                (sid, action), _, messages = self.ask(messages, self._choice, "select",
                                                      "end with the lines 'State: <number>' and 'Action: <action>'")
            except Unparseable as exc:
                messages = messages + [{"role": "assistant", "content": exc.reply}]
                feedback = f"Observation: no state and action could be read from your answer ({exc}).\n"
                self.record_step(feedback=feedback.strip(), data={"unparseable": True})
                continue
            if not 0 <= sid < len(states):
                feedback = f"Observation: there is no visited state {sid}; choose one of 0 to {len(states) - 1}.\n"
                self.record_step(proposal=[action], failed_index=0, feedback=feedback.strip(), data={"state": sid})
                continue
            origin = states[sid]
            answer = self.oracle.query(origin, action)
            if not answer.ok:
                feedback = f"Observation: from state {sid}, {answer.action} was refused: {answer.error}.\n"
                self.record_step(proposal=[action], failed_index=0, feedback=feedback.strip(), data={"state": sid})
                continue
            child = answer.next_state
            edges[origin].append((answer.action, child))
            if child not in edges:
                edges[child] = []
                states.append(child)
            number = states.index(child)
            reached = self.oracle.is_goal(child)
            self.record_step(proposal=[action], executed=[answer.action], reached_goal=reached,
                             data={"state": sid, "new_state": number})
            if reached:
                return Outcome(status="solved", plan=shortest_path(edges, start, child), steps=step + 1)
            feedback = f"Observation: from state {sid}, {answer.action} led to state {number}.\n"
        return Outcome(status="step_limit", steps=task.max_steps, failure_mode="step_limit",
                       error=f"the goal was not reached within {count_of(task.max_steps, 'decision')}")

    def _choice(self, text: str) -> tuple[int, str]:
        sid = parse_state_id(text)
        action = self.read_actions(text, ("Action",))[0]
        return sid, action

    def observation(self, states: list[Hashable], feedback: str) -> str:
        blocks = []
        for number, state in enumerate(states):
            text = "\n".join("    " + line for line in self.state_text(state).splitlines())
            valid = ", ".join(self.oracle.valid_actions(state)) or "none"
            blocks.append(f"[{number}]\n{text}\n    Valid Actions: {valid}")
        return render("react_select_step", feedback=feedback, states="\n".join(blocks), goal=self.goal_text())


def shortest_path(edges: dict[Hashable, list[tuple[str, Hashable]]], start: Hashable, goal: Hashable) -> list[str]:
    """Fewest actions from start to goal over the transitions explored so far."""
    parent: dict[Hashable, tuple[Hashable, str] | None] = {start: None}
    queue = deque([start])
    while queue:
        state = queue.popleft()
        if state == goal:
            break
        for action, child in edges.get(state, []):
            if child not in parent:
                parent[child] = (state, action)
                queue.append(child)
    return backtrack(parent, goal)
