"""Typed errors. Library code raises these; only qplan.cli turns them into exit codes.

Each error carries the exit code the CLI should use: 2 for bad input or usage
(the user can fix the command), 1 for a run that failed.
"""


class QplanError(Exception):
    """Base class of every error qplan raises on purpose."""

    exit_code = 1


class UsageError(QplanError):
    """The command or its input is wrong; fixing the input fixes it."""

    exit_code = 2


class InputFileError(UsageError):
    """A file the user named is missing or unreadable."""


class PDDLError(UsageError):
    """A PDDL domain or problem cannot be read, or uses what qplan does not support."""


class UnknownPlannerError(UsageError):
    """The planner name is not in the registry."""


class UnknownDomainError(UsageError):
    """The domain name has no generator or world model."""


class ActionSyntaxError(UsageError):
    """Text that should name an action cannot be read as one."""


class PlanFileError(UsageError):
    """A plan file cannot be read."""


class MissingDependencyError(UsageError):
    """An optional dependency or bundled binary is not installed."""


class InfrastructureError(QplanError):
    """Something outside qplan and the user's input failed: a cluster that cannot be reached or
    went away. Rerunning the same command later resumes."""


class InvalidAction(QplanError):
    """The world model refused an action in a state (precondition not met, unknown action)."""


class BudgetExhausted(QplanError):
    """A charged query would take the world-model query count past the budget."""

    def __init__(self, budget: int):
        super().__init__(f"world-model query budget of {budget} exhausted")
        self.budget = budget


class PlannerFailure(QplanError):
    """A planner could not run to completion (its backend failed)."""


class LLMError(QplanError):
    """A model call failed for good (after any retries); the message never holds secrets."""


class LLMAuthError(LLMError):
    """The provider refused the credentials or the request; retrying cannot help."""

    exit_code = 2


class CacheMissError(LLMError):
    """``--cache only`` was asked for and the request is not in the cache."""


class TranscriptError(LLMError):
    """A recorded-model transcript is missing, unreadable, or has no reply left."""


class DeadlineExceeded(QplanError):
    """A run passed its wall-clock deadline (``--deadline``); it ends as an infrastructure error."""


class ContextExhaustedError(LLMError):
    """A request does not fit the model's context window even after trimming old turns.

    Retrying the same request cannot succeed, so it never is; the run ends with status
    ``context_exhausted``.
    """


class WorldServiceError(QplanError):
    """A world model served over HTTP did not answer usably (refused connection, timeout,
    malformed reply, a state it does not know). Like a model server's failure it is an
    infrastructure error: the run ends, and a resumed bench runs it again."""


class WorldAuthError(WorldServiceError):
    """The world server refused the token (``$QPLAN_WORLD_TOKEN``); retrying cannot help."""

    exit_code = 2
