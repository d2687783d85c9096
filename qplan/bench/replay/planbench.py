"""Replaying a PlanBench results file through qplan's PlanBench planners.

Every row of the file is run again with the recorded model ``planbench/<file>`` and compared
with the recording: the prompt (byte for byte), the plan PlanBench extracted, its verdict
(``correct``), and for back-prompting every feedback message (after whitespace normalisation),
the number of rounds (``steps``) and the stop flags. The planner and its settings come from the
file: rows with ``messages`` are back-prompting; a PDDL prompt has a ``[DOMAIN]`` block; a
one-shot prompt shows an example (two ``[STATEMENT]`` blocks, or a ``[PROBLEM]``); the
introduction and the final newline are read off the first row's prompt.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from qplan.bench.run import RunOptions, run_planner
from qplan.core.errors import InputFileError, QplanError
from qplan.core.records import LLMCallEvent, NoteEvent, StepEvent
from qplan.domains.load import load_problem
from qplan.llm.planbench_runs import read_results, replies_of
from qplan.llm.store import Store
from qplan.planners.planbench import prompts


def is_planbench_results(path: Path) -> bool:
    """Whether a JSON file looks like a PlanBench results file (a dict with ``instances`` rows)."""
    try:
        with path.open(encoding="utf-8", errors="replace") as handle:
            head = handle.read(4096)
    except OSError:
        return False
    return head.lstrip().startswith("{") and '"instances"' in head


@dataclass
class Settings:
    planner: str
    options: dict[str, str]
    domain: str


def first_prompt(row: dict) -> str:
    if isinstance(row.get("messages"), list):
        users = [m for m in row["messages"] if isinstance(m, dict) and m.get("role") == "user"]
        return str(users[0].get("content") or "") if users else ""
    return str(row.get("query") or "")


def infer(path: Path, data: dict) -> Settings:
    """The planner and options that made the file, from its name and contents."""
    rows = data["instances"]
    if not rows:
        raise InputFileError(f"{path} has no instances")
    text = " ".join([str(data.get("domain", "")), path.name, str(path.parent.parent.name)]).lower()
    domain = "logistics" if "logistics" in text else "blocksworld" if "blocksworld" in text else ""
    if not domain:
        raise InputFileError(f"cannot tell the domain of {path} (Blocksworld or Logistics)")
    loop = any(isinstance(r.get("messages"), list) for r in rows)
    sample = next((first_prompt(r) for r in rows if first_prompt(r)), "")
    form = "pddl" if "[DOMAIN]" in sample else "nl"
    layout = "runs"
    if form == "pddl":
        one_shot = "[PROBLEM]" in sample
        code = "; cost = " in sample if one_shot else sample.startswith(prompts.pddl_instruction(False, "code"))
        layout = "code" if code else "runs"
        final_newline = sample.endswith("\n\n\n") if not (code and not one_shot) else sample.endswith("\n")
    else:
        one_shot = sample.count("[STATEMENT]") >= 2
        final_newline = sample.endswith("\n")
    tracked = form == "nl" and "Current State:" in sample
    options = {"prompt": "state_tracking" if tracked else "one_shot" if one_shot else "zero_shot", "form": form,
               "final_newline": "yes" if final_newline else "no"}
    if layout != "runs":
        options["layout"] = layout
    if form == "nl":
        variants = sorted(prompts.INTROS[domain], key=lambda v: -len(prompts.intro(domain, v)))
        options["intro"] = next((v for v in variants if sample.startswith(prompts.intro(domain, v) + "\n[")),
                                prompts.default_intro(domain, options["prompt"], loop))
    if loop:
        options.pop("form")
    elif one_shot and any(isinstance(r.get("ground_truth_plan"), list) for r in rows):
        options["example_plans"] = str(path)  # PlanBench's own plans of the example problems
    return Settings(planner="backprompt" if loop else "planbench", options=options, domain=domain)


def normal(text: str) -> str:
    return " ".join(str(text).split())


@dataclass
class Replayed:
    instance: int
    prompt_same: bool
    plan_same: bool
    verdict_same: bool
    recorded_correct: bool
    correct: bool
    recorded_plan: object
    plan: object
    feedback_same: bool = True
    rounds_same: bool = True
    recorded_rounds: int | None = None
    rounds: int | None = None
    flags_same: bool = True
    error: str | None = None
    first_prompt_difference: int | None = None
    feedback_differences: list[str] = field(default_factory=list)
    llm_calls: int = 0
    prompt_tokens: int = 0
    wmq: int = 0
    requests: list[list[dict[str, str]]] = field(default_factory=list)  # every call's messages

    @property
    def reproduced(self) -> bool:
        return (self.error is None and self.prompt_same and self.plan_same and self.verdict_same
                and self.feedback_same and self.rounds_same and self.flags_same)

    def differences(self) -> list[str]:
        out = []
        if self.error:
            out.append(f"error: {self.error}")
        if not self.prompt_same:
            out.append(f"prompt differs from character {self.first_prompt_difference}")
        if not self.plan_same:
            out.append(f"plan recorded {self.recorded_plan!r}, replayed {self.plan!r}")
        if not self.verdict_same:
            out.append(f"correct recorded {self.recorded_correct}, replayed {self.correct}")
        if not self.rounds_same:
            out.append(f"rounds recorded {self.recorded_rounds}, replayed {self.rounds}")
        if not self.feedback_same:
            out.append("feedback: " + "; ".join(self.feedback_differences))
        if not self.flags_same:
            out.append("could_not_extract or context_window_hit differs")
        return out


def first_difference(a: str, b: str) -> int:
    for index, (x, y) in enumerate(zip(a, b, strict=False)):
        if x != y:
            return index
    return min(len(a), len(b))


def problem_files(path: Path, rows: list[dict], problems: Path) -> dict[int, Path]:
    """Each row's problem file; a missing folder or file is an error before anything runs."""
    if not problems.is_dir():
        raise InputFileError(f"problem folder not found: {problems} (pass --problems)")
    files = {}
    for row in rows:
        try:
            number = int(row["instance_id"])
        except (TypeError, ValueError):
            raise InputFileError(f"{path}: instance_id {row.get('instance_id')!r} is not a number") from None
        file = problems / f"instance-{number}.pddl"
        if not file.is_file():
            raise InputFileError(f"{path}: instance {number} has no problem file {file}")
        files[number] = file
    return files


VERDICT_KEYS = ("correct", "llm_correct", "act_correct")  # the shipped files, PlanBench's I/O and loop code


def verdict_of(row: dict) -> bool | None:
    for key in VERDICT_KEYS:
        if key in row:
            return bool(row[key])
    return None


def evaluated(row: dict) -> bool:
    """Whether PlanBench judged the row: it skips rows whose model gave no reply and sets no verdict."""
    return verdict_of(row) is not None or bool(row.get("llm_raw_response")) or isinstance(row.get("messages"), list)


def check_replies(path: Path, rows: list[dict]) -> None:
    """Every judged row must hold its replies as text (an I/O reply, or a conversation's turns)
    and its verdict."""
    for row in rows:
        if isinstance(row.get("messages"), list):
            turns = row["messages"]
            if not all(isinstance(m, dict) and isinstance(m.get("content"), str) for m in turns) \
                    or not replies_of(row):
                raise InputFileError(f"{path}: instance {row['instance_id']}: its conversation cannot be read")
        elif not isinstance(row.get("llm_raw_response"), str):
            raise InputFileError(f"{path}: instance {row['instance_id']}: its reply (llm_raw_response) is not text")
        if verdict_of(row) is None:
            raise InputFileError(f"{path}: instance {row['instance_id']} has no recorded verdict "
                                 f"({', '.join(VERDICT_KEYS)})")


def default_problems(path: Path, domain: str) -> Path:
    """``../planbench/<domain>/generated_basic`` beside the runs folder (shared/planbench_runs/<domain>/<model>/)."""
    resolved = path.resolve()
    base = resolved.parents[3] if len(resolved.parents) > 3 else resolved.parent
    return base / "planbench" / domain / "generated_basic"


def load_file(path: Path, problems: Path | None) -> tuple[dict, Settings, dict[int, Path]]:
    """Read and check a results file and its problems; every usage error is raised here."""
    try:
        data = read_results(path)
    except QplanError as exc:
        raise InputFileError(str(exc)) from None
    settings = infer(path, data)
    rows = [r for r in data["instances"] if evaluated(r)]
    data = {**data, "instances": rows, "skipped": len(data["instances"]) - len(rows)}
    check_replies(path, rows)
    files = problem_files(path, rows, problems or default_problems(path, settings.domain))
    return data, settings, files


def replay_row(path: Path, row: dict, problem: Path, settings: Settings, options: dict | None = None,
               accounting: str = "unique", store: object = None) -> Replayed:
    loaded = load_problem(problem)
    options = dict(options if options is not None else settings.options)
    if options.get("prompt") in ("one_shot", "state_tracking") and "example" not in options:
        # the example the row records (PlanBench may have drawn it at random)
        shown = row.get("example_instance_id", (row.get("example_instance_ids") or [None])[0])
        if isinstance(shown, int) and (problem.parent / f"instance-{shown}.pddl").is_file():
            options["example"] = str(problem.parent / f"instance-{shown}.pddl")
    run = RunOptions(budget=None, max_steps=100, model=f"planbench/{path.resolve()}", cache="off",
                     accounting=accounting, planner_options=options, llm_store=store)
    result, trace = run_planner(loaded, settings.planner, run)
    calls = [e for e in trace.events if isinstance(e, LLMCallEvent)]
    steps = [e for e in trace.events if isinstance(e, StepEvent)]
    notes = [e for e in trace.events if isinstance(e, NoteEvent)]
    prompt = calls[0].messages[1]["content"] if calls and len(calls[0].messages) > 1 else ""
    recorded_prompt = first_prompt(row)
    correct = result.status == "solved"
    recorded_correct = bool(verdict_of(row))
    replayed = Replayed(instance=int(row["instance_id"]), prompt_same=prompt == recorded_prompt,
                        plan_same=False, verdict_same=correct == recorded_correct, recorded_correct=recorded_correct,
                        correct=correct, recorded_plan=row.get("extracted_llm_plan"), plan=None,
                        error=result.error if result.status == "error" else None,
                        llm_calls=result.llm_calls, prompt_tokens=result.prompt_tokens, wmq=result.wmq,
                        requests=[c.messages for c in calls])
    if not replayed.prompt_same:
        replayed.first_prompt_difference = first_difference(prompt, recorded_prompt)
    checked = [s for s in steps if s.data.get("extracted") is not None]
    if settings.planner == "planbench":
        # an unreadable reply leaves PlanBench's row without an extracted plan
        replayed.plan = checked[-1].data["extracted"] if checked else None
        replayed.plan_same = replayed.plan == row.get("extracted_llm_plan")
        return replayed
    # back-prompting: PlanBench keeps the last readable plan as text, one action a line
    replayed.plan = "".join(f"{a}\n" for a in checked[-1].data["readable"]) if checked else ""
    replayed.plan_same = replayed.plan == row.get("extracted_llm_plan")
    replayed.rounds, replayed.recorded_rounds = len(checked), row.get("steps")
    replayed.rounds_same = replayed.rounds == replayed.recorded_rounds
    sent = [m["content"] for m in (calls[-1].messages if calls else [])[2:] if m["role"] == "user"]
    recorded = [m["content"] for m in row["messages"][2:] if m.get("role") == "user"]
    for index in range(max(len(sent), len(recorded))):
        got = sent[index] if index < len(sent) else None
        want = recorded[index] if index < len(recorded) else None
        if got is None or want is None or normal(got) != normal(want):
            replayed.feedback_differences.append(f"message {index + 1}: recorded {want!r}, replayed {got!r}")
    replayed.feedback_same = not replayed.feedback_differences
    could_not_extract = any(s.data.get("could_not_extract") for s in steps)
    context_hit = any(n.data.get("context_window_hit") for n in notes)
    replayed.flags_same = (could_not_extract == bool(row.get("could_not_extract"))
                           and context_hit == bool(row.get("context_window_hit")))
    return replayed


@dataclass
class FileReplay:
    path: Path
    settings: Settings
    rows: list[Replayed]
    skipped: int = 0  # rows PlanBench did not judge (no reply, no verdict)

    def count(self, attribute: str) -> int:
        return sum(bool(getattr(r, attribute)) for r in self.rows)

    def summary(self) -> dict[str, object]:
        total = len(self.rows)
        out: dict[str, object] = {
            "file": str(self.path), "planner": self.settings.planner, "options": self.settings.options,
            "total": total, "skipped": self.skipped, "reproduced": self.count("reproduced"),
            "prompt_same": self.count("prompt_same"),
            "plan_same": self.count("plan_same"), "verdict_same": self.count("verdict_same"),
            "plan_and_verdict_same": sum(r.plan_same and r.verdict_same for r in self.rows),
            "recorded_correct": self.count("recorded_correct"), "correct": self.count("correct"),
        }
        if self.settings.planner == "backprompt":
            out["feedback_same"] = self.count("feedback_same")
            out["rounds_same"] = self.count("rounds_same")
            out["feedback_and_rounds_same"] = sum(r.feedback_same and r.rounds_same for r in self.rows)
        out["differing"] = [{"instance": r.instance, "differences": r.differences()}
                            for r in self.rows if not r.reproduced]
        return out


def replay_results(path: Path, problems: Path | None = None, limit: int | None = None,
                   instances: list[int] | None = None, accounting: str = "unique") -> FileReplay:
    data, settings, files = load_file(path, problems)
    rows = data["instances"]
    skipped = data["skipped"]
    if instances is not None:
        rows = [r for r in rows if int(r["instance_id"]) in instances]
    rows = rows[:limit]
    store = Store()  # one connection to the call log for the whole file, not one a row
    return FileReplay(path=path, settings=settings, skipped=skipped,
                      rows=[replay_row(path, row, files[int(row["instance_id"])], settings, accounting=accounting,
                                       store=store)
                            for row in rows])


def summary_json(replay: FileReplay) -> str:
    return json.dumps(replay.summary())
