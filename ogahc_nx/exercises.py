"""Self-checking exercises for the teaching notebooks.

Each exercise of a teaching notebook ends with a check cell::

    check("1.2 accordance of one cluster", answer)

In the teaching notebook ``answer`` starts as ``...`` (Ellipsis): the cell prints
``not yet`` and the notebook runs on, so *Run All* never fails and never shows the
answer. The solutions notebook fills ``answer`` in and calls the same check with
``strict=True`` (or sets :data:`STRICT` once at its top): a wrong answer then raises
:class:`ExerciseError`, so the test suite, which runs every notebook, fails.

The right answers of the notebooks' exercises are not in the notebooks: a check without
``expected`` or ``test`` looks its exercise up (by the number that opens ``name``, such
as ``"1.2"``) in the package's answer file (``data/exercise_answers.json``, encoded so
that a glance does not give an answer away).

Examples
--------
>>> from ogahc_nx.exercises import check
>>> check("sum of 2 and 3", ..., expected=5)
not yet: sum of 2 and 3 (replace ... with your answer)
False
>>> check("sum of 2 and 3", 5, expected=5)
ok: sum of 2 and 3
True
>>> check("a set of doors", {(1, 2)}, test=lambda a: (1, 2) in a, hint="a door joins 1 and 2")
ok: a set of doors
True
>>> check("3.2 states never visited by the biased agent", 95)  # the stored answer
not yet: 3.2 states never visited by the biased agent (not the expected answer)
False
"""
import ast
import base64
import json
import math
import re
from functools import lru_cache
from importlib import resources
from numbers import Number

import numpy as np

__all__ = ["check", "ExerciseError", "STRICT"]

#: Set to True at the top of a solutions notebook: every :func:`check` is then strict.
STRICT = False


class ExerciseError(AssertionError):
    """A strict check failed (a solutions notebook's answer is wrong)."""


def check(name, answer, expected=None, *, test=None, rel_tol=1e-9, abs_tol=0.0, hint=None,
          strict=None):
    """Check an exercise's answer; print ``ok`` or ``not yet`` and return whether it passed.

    Parameters
    ----------
    name : str
        The exercise, as the notebook numbers it.
    answer : object
        The student's answer; ``...`` (or None) means not answered yet.
    expected : object, optional
        The right answer (by default the stored answer of the exercise ``name`` numbers). Numbers (and arrays of numbers) are compared with
        :func:`math.isclose`'s tolerances ``rel_tol`` and ``abs_tol``; other values with
        ``==``.
    test : callable, optional
        ``test(answer) -> bool``, for answers that have more than one right form. Given
        with ``expected``, both must pass.
    hint : str, optional
        Printed after ``not yet`` when the answer is wrong.
    strict : bool, optional
        Raise :class:`ExerciseError` instead of printing ``not yet`` (default
        :data:`STRICT`).

    Returns
    -------
    bool
    """
    strict = STRICT if strict is None else strict
    if expected is None and test is None:
        stored = _stored_answer(name)
        expected = stored["expected"]
        rel_tol, abs_tol = stored.get("rel_tol", rel_tol), stored.get("abs_tol", abs_tol)
    if answer is ... or answer is None:
        return _not_yet(name, "replace ... with your answer", strict)
    try:
        ok = (expected is None or _equal(answer, expected, rel_tol, abs_tol)) and (
            test is None or bool(test(answer)))
    except Exception as error:  # a student's answer of the wrong kind is "not yet"
        ok, hint = False, f"{hint + '; ' if hint else ''}the check raised {error!r}"
    if ok:
        print(f"ok: {name}")
        return True
    return _not_yet(name, hint or "not the expected answer", strict)


@lru_cache(maxsize=None)
def _answers():
    text = resources.files("ogahc_nx").joinpath("data/exercise_answers.json").read_text("utf-8")
    return json.loads(text)


def _stored_answer(name):
    """The stored ``expected`` (and tolerances) of the exercise whose number opens ``name``."""
    match = re.match(r"(\d+[a-z]?\.\d+)\b", name)
    code = _answers().get(match.group(1)) if match else None
    if code is None:
        raise KeyError(f"no stored answer for exercise {name!r}: give expected= or test=")
    return ast.literal_eval(base64.b64decode(code).decode("utf-8"))


def _not_yet(name, reason, strict):
    if strict:
        raise ExerciseError(f"{name}: {reason}")
    print(f"not yet: {name} ({reason})")
    return False


def _equal(answer, expected, rel_tol, abs_tol):
    if isinstance(expected, Number) and not isinstance(expected, bool):
        return isinstance(answer, Number) and math.isclose(answer, expected, rel_tol=rel_tol,
                                                           abs_tol=abs_tol)
    if isinstance(expected, np.ndarray) or (
            isinstance(expected, (list, tuple)) and expected
            and all(isinstance(x, Number) and not isinstance(x, bool) for x in expected)):
        a, e = np.asarray(answer, dtype=float), np.asarray(expected, dtype=float)
        return a.shape == e.shape and bool(np.allclose(a, e, rtol=rel_tol, atol=abs_tol))
    return answer == expected
