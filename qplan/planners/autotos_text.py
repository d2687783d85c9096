"""What AutoToS says to the model: its prompts and feedback messages, as data.

AutoToS (Cao et al., 2024; IBM/AutoToS, MIT licence) is reproduced here to the byte, because
its recorded runs are compared with what qplan says: a feedback message that differs by one
space is a different conversation. The texts follow the rules of the reference code's loop
(``domain_base_class.py``), unit tests (``utils/unit_tests.py``), search (``utils/search.py``)
and per-domain classes; docs/autotos.md cites them. ``tests/test_autotos_text.py`` checks
them against the reference at ``../shared/autotos`` when it is there.
"""

from __future__ import annotations

SYSTEM = ("You are Python coding assistant. Help me generate my Python functions based on the task descriptions. "
          "Please always generate only a single function and keep all imports in it. If you need to define any "
          "additional functions, define them as inner functions. Do not generate examples of how to invoke the "
          "function. Please do not add any print statements outside the function. Provide the complete function "
          "and do not include any ellipsis notation.")

REMEMBER = "Remember how you fixed the previous mistakes, if any. Keep the same function signature."
SAME_SIGNATURE = "Keep the same function signature."

# -- extracting a function from a reply ------------------------------------------------------
SUCCESSOR_ASK = "Please provide only the complete Python function that returns a list of successor states for a state."
GOAL_ASK = "Please provide only the complete Python function that tests whether a given state is already a goal state."


def syntax_error(error: str, ask: str) -> str:
    return f"The code contains syntax error: {error}\nPlease fix the error. {ask}"


def not_extracted(ask: str) -> str:
    return f"Could not extract the function from your response. {ask}"


# -- exceptions and time limits ---------------------------------------------------------------
def exception_in_test(function: str, trace: str) -> str:
    """An exception escaped a test; ``function`` is "goal" or "successor"."""
    if function == "goal":
        return (f"The following exception was produced when testing the goal function: \n {trace}. "
                "Please fix this exception in the goal function.")
    return (f"The following exception was produced when testing the successor function: \n{trace}. "
            "Please fix this exception in the successor function.")


def too_long(function: str) -> str:
    """``function`` is "goal test function" or "successor function"."""
    return (f"{function[0].upper()}{function[1:]} execution took too long.\n"
            f"Please provide a different implementation of the {function}.\n"
            f"{SAME_SIGNATURE}\n")


SEARCH_TIMEOUT = ("Timeout occurred during search with the successor function.\n"
                  "Please provide a different implementation of the successor function.\n"
                  f"{SAME_SIGNATURE}\n")


# -- goal soundness ---------------------------------------------------------------------------
def goal_wrong(state: str, expected: bool) -> str:
    """The goal test said the opposite of ``expected`` on ``state``."""
    said, want = ("non-goal", "true") if expected else ("goal", "false")
    return (f"The goal test function failed on the following input state {state}, incorrectly reporting it as "
            f"a {said} state.\n"
            "First think step by step what it means for a state to be a goal state in this domain. Then think "
            f"through in words why the goal test function incorrectly reported input state: {state} as a {said} "
            f"state. Now, revise the goal test function and ensure it returns {want} for the input state.\n"
            f"{REMEMBER}\n")


def goal_crashed(state: str, trace: str, expected: bool) -> str:
    # AutoToS ends the message about a goal state with its usual reminder, about a non-goal
    # state with the signature line alone.
    last = REMEMBER if expected else SAME_SIGNATURE
    return (f"The goal test function failed to execute on the following input state {state}.\n"
            f"The follow exception occurred: {trace}.\n"
            "Please rewrite the goal function entirely.\n"
            f"{last}\n")


# -- successor soundness (the search over the unit-test instances) ---------------------------
def input_changed(before: str, after: str) -> str:
    return ("Input state should not change as a result of applying the successor function.\n"
            f"State before successor function applied: {before}\n"
            f"State after successor function applied: {after}\n"
            "Let's think step by step. First, think of the possible reasons why the input state may change as a "
            "result of applying the successor function, such as the use of shallow copy.\n"
            "Then, provide the complete Python code for the revised successor function that returns a list of "
            "successor states and ensure it does not change the input state.\n"
            f"{REMEMBER}\n")


def wrong_successor(feedback: str, state: str, successor: str) -> str:
    return f"{feedback}\nInput state: {state}\nExample wrong successor state: {successor}\n"


# -- successor completeness ----------------------------------------------------------------
def missing_successors(state: str, missing: str) -> str:
    return (f"Successor function when run on the state {state} failed to produce all successors.\n"
            f"Missing successors are: {missing}\n"
            "First think step by step why the successor function failed to produce all successors of the state.\n"
            "Then, fix the successor function.\n"
            f"{REMEMBER}\n")


# -- status lines AutoToS logs -------------------------------------------------------------
GOAL_PASSED = "Goal Soundness Test Passed"
GOAL_LIMIT = "Maximum number of iterations reached for goal soundness test. Process stopped."
EXTRACT_LIMIT = "Maximum iterations reached for extracting a successor function. Process stopped."
SOUNDNESS = "Soundness test"
SOUNDNESS_PASSED = "Successor States Soundness Test Passed"
COMPLETENESS = "Completeness test"
COMPLETENESS_PASSED = "Successor Completeness Test Passed"
SUCCESSOR_LIMIT = "Maximum iterations reached for completeness test. Process stopped."
EVALUATING = "Evaluating the final outcome"
FIX_GOAL_MARK = "Please fix the goal test function."


def goal_iteration(n: int) -> str:
    return f"Goal Iteration {n} - Goal Soundness Test"


def successor_iteration(n: int) -> str:
    return f"Successor Iteration {n}"


def restarting(n: int) -> str:
    return f"Successor Iteration {n} - Restarting function extraction"


def outcome(success: int, failure: int, expansions: int, generated: int) -> str:
    return f"Success: {success}, failure: {failure}, total expansions {expansions}, total generated {generated}"


def sokoban_outcome(success: int, failure: int, expansions: int, generated: int) -> str:
    """The same line as AutoToS's Sokoban runs write it."""
    return "Total s" + outcome(success, failure, expansions, generated)[1:]


# -- Blocksworld ---------------------------------------------------------------------------
_BW_RULES = [
    "I can only pick up or unstack one block at a time.",
    "I can only pick up or unstack a block if my hand is empty.",
    "I can only pick up a block if the block is on the table and the block is clear. A block is clear if the "
    "block has no other blocks on top of it and if the block is not picked up.",
    "I can only unstack a block from on top of another block if the block I am unstacking was really on top of "
    "the other block.",
    "I can only unstack a block from on top of another block if the block I am unstacking is clear.",
    "Once I pick up a block, I am holding the block and it is no longer clear and no longer on the table. ",
    "Once I unstack from on top of another block, I am holding the block and it is no longer clear. Instead, "
    "the other block becomes clear.   ",
    "",
    "I can only put down a block that I am holding.",
    "I can only stack a block on top of another block if I am holding the block being stacked.",
    "I can only stack a block on top of another block if the block onto which I am stacking the block is clear.",
    "Once I put down a block, my hand becomes empty, the block becomes clear, and it is now on the table.",
    "Once I stack a block on top of another block, the block on top becomes clear and the block under it is no "
    "longer clear.",
]
_BW_ACTIONS = ["Pick up a block from the table", "Put down a block on the table",
               "Unstack a block from on top of another block", "Stack a block on top of another block"]

BLOCKSWORLD_SUCCESSOR = (
    "\nI am playing with a set of blocks where I need to arrange the blocks into stacks. Here are the actions I "
    "can do\n" + "".join(f"   {a}\n" for a in _BW_ACTIONS) + "\n   I have the following restrictions on my "
    "actions:\n" + "".join((f"   {r}\n" if r else "\n") for r in _BW_RULES)
    + "If a state is defined by a dictionary of following predicates \"clear block\", \"on-table block\", "
    "\"arm-empty\", \"holding block\", and \"on block1 block2\", how are successor states defined? \n"
    "Here is an example of the initial state:\n"
    "Init: {'clear': ['b'], 'on-table': ['d'], 'arm-empty': True, 'holding': None, 'on': [('a', 'c'), "
    "('b', 'a'), ('c', 'd')]}\n"
    "Please provide only the Python code for the successor function that returns a list of successor states.\n")

BLOCKSWORLD_GOAL = (
    "\nProvide only the python code that tests whether a state is a goal state. The goal specifies a partial "
    "state, the facts that must be true in any full goal state. Assume that the goal configuration is provided "
    "in the same dictionary format. \n"
    "Here's an example goal specification:\n"
    "Goal: {'clear': [], 'on-table': [], 'on': [('b', 'c'), ('d', 'b')]}\n")

BW_ARM = "If holding a block then the arm cannot be empty\n"
BW_NO_ARM = "If not holding a block then the arm must be empty.\n"
BW_TOWERS = "\n".join([
    "Each tower has the bottom block on the table and the top block clear.",
    "Therefore, the number of clear blocks should be the same as the number of blocks on the table.",
    "The number of elements in the clear list is not the same as the number of elements in the on-table list.",
    "Reminder: Once I pick up a block, I am holding the block and it is no longer clear and no longer on the "
    "table.",
    "Once I unstack from on top of another block, I am holding the block and it is no longer clear. Instead, "
    "the other block becomes clear.",
    "Once I put down a block, my hand becomes empty, the block becomes clear, and it is now on the table.",
    "Once I stack a block on top of another block, the block on top becomes clear and the block under it is "
    "no longer clear.",
    "Let's think step by step. First, think of how applying each action changes which blocks are clear.",
    "Then, think of how applying each action changes which blocks are on the table.",
    "Then, provide the complete Python code for the revised successor function that returns a list of "
    "successor states.",
    REMEMBER]) + "\n"

# -- Sokoban -------------------------------------------------------------------------------
SOKOBAN_SUCCESSOR = (
    "\nThis domain models the classic Sokoban game, where the robot needs to move around and push stones to "
    "specific locations while adhering to the constraints defined by the walls in the maze. \n"
    "The maze is defined by a grid of values 0,1, and 2, where 2 means it is a goal location for a stone, 1 "
    "means the cell is blocked, and either 0 or 2 means that the cell can be occupied. A cell is clear if it "
    "can be occupied, but is not occupied by either the player or any stone.\n\n"
    "The actions are:\n\n"
    "move: This action moves the player in a specified direction. To perform this action, the target location "
    "must be clear and adjacent to player's location. Performing this action will result in the player being "
    "at the target location and no longer at the starting location, meaning the starting location is now "
    "clear, while the target location is now not clear.\n\n"
    "push: This action allows the player to push a stone in a specified direction. To perform this action, the "
    "player's location, the stone location, and the target location must line up in the same direction, and "
    "the target location must be clear. Performing the action results in player being at the stone's initial "
    "location and the stone is at the target location. Further, the player's previous location is clear, "
    "while the target location is not clear.\n\n"
    "Assume that states are defined by a dictionary with keys at-player and at-stone. \n"
    "Here is an example of a state\n"
    "{'at-player': (4, 4), 'at-stone': [(2, 2), (3, 3)]}\n"
    "Here is an example of the grid:\n"
    "[[1, 1, 1, 1, 0, 0, 0, 0], [1, 0, 0, 1, 1, 0, 0, 0], [1, 0, 0, 0, 1, 1, 1, 1], [1, 0, 0, 0, 1, 0, 0, 1], "
    "[1, 1, 0, 0, 0, 0, 0, 1], [0, 1, 1, 1, 2, 2, 0, 1], [0, 0, 0, 1, 0, 1, 0, 1], [0, 0, 0, 1, 0, 0, 0, 1], "
    "[0, 0, 0, 1, 1, 1, 1, 1]]\n\n"
    "Provide a Python implementation of successor states function, receiving a state and a grid and returning "
    "a list of immediate successor states.\n")

SOKOBAN_GOAL = (
    "\nProvide only the python code that tests whether a state is a goal state for a given goal configuration. "
    "Assume that the goal configuration is provided by the 2-dimensional array as before. The function should "
    "receive a state and the 2-dimensional array and return True if the state is a goal state and False "
    "otherwise.\n")

SOKOBAN_TWO_STONES = ("Invalid transition: multiple stones at the same location.\n"
                      "Let's think step by step. First think through in words why the successor function produced "
                      "a successor that has two stones at the same location. Then provide the complete Python code "
                      "for the revised successor function that ensures that in all successors all stones are at "
                      f"different locations.\n{REMEMBER}\n")
SOKOBAN_STONE_PLAYER = ("Invalid transition: a stone and the player are at the same location.\n"
                        "Let's think step by step. First think through in words why the successor function "
                        "produced a successor that has a stone and the player at the same location. Then provide "
                        "the complete Python code for the revised successor function that ensures that in all "
                        "successors the player and the stones are at different locations.\n"
                        f"{REMEMBER}\n")


def sokoban_grid(grid: str) -> str:
    return f"Error occurred for grid configuration: {grid}\n"


# -- any other PDDL domain (qplan's own prompt in AutoToS's shape) -----------------------------
GENERIC_SUCCESSOR = """
{domain}

A state is a Python dictionary with one key per predicate of the domain. A predicate with
arguments maps to the list of argument tuples for which it holds; a predicate without arguments
maps to True or False. Every predicate appears as a key, with an empty list when nothing holds.
Here is an example of a state:
{example}
Please provide only the Python code for the successor function that receives a state and returns
the list of its immediate successor states, one for every action that can be taken in it.
"""

GENERIC_GOAL = """
Provide only the python code that tests whether a state is a goal state. The function receives a
state and a goal and returns True or False. The goal is a partial state in the same dictionary
format: the facts that must be true in any goal state (keys it does not mention do not matter).
Here's an example goal specification:
Goal: {goal}
"""
