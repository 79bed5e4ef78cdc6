"""The notebooks' exercises check themselves (read statically; the test suite also runs them).

Every numbered exercise of a teaching notebook has a check cell, ``answer = ...`` followed by
``check("N.k ...", answer, ...)`` (:mod:`ogahc_nx.exercises`), which prints "not yet" and
never fails *Run All*. Its solutions notebook fills the same checks in and makes them
strict, so a wrong solution fails the test suite when it runs the notebook. Notebooks are
committed without outputs.
"""
import json
import re
from pathlib import Path

import pytest

NOTEBOOKS = Path(__file__).resolve().parent.parent / "notebooks"
TEACHING = sorted(p for p in NOTEBOOKS.glob("*.ipynb"))
SOLUTIONS = sorted((NOTEBOOKS / "solutions").glob("*.ipynb"))
CHECK = re.compile(r"""check\(\s*["'](\d+[a-z]?)\.(\d+) """)


def _cells(path):
    return [(c["cell_type"], "".join(c["source"]), c) for c in json.loads(path.read_text())["cells"]]


def _number(path):
    """'01_transition_graph.ipynb' -> '1', '04a_options.ipynb' -> '4a'."""
    return re.match(r"0*(\d+[a-z]?)_", path.name).group(1)


def _exercises(path):
    """The numbers of the exercises: listed under a '## Exercises' heading, or each in its
    own markdown cell that opens with '**Exercise N'."""
    for kind, text, _ in _cells(path):
        if kind == "markdown" and re.search(r"^## Exercises", text, re.M):
            listed = [int(k) for k in re.findall(r"^(\d+)\. ", text[text.index("## Exercises"):], re.M)]
            if listed:
                return listed
    return [int(k) for kind, text, _ in _cells(path) if kind == "markdown"
            for k in re.findall(r"^\*\*Exercise (\d+)", text, re.M)]


def _checks(path):
    """{(notebook, k): source of the code cell} for every check cell."""
    out = {}
    for kind, text, _ in _cells(path):
        if kind == "code":
            for number, k in CHECK.findall(text):
                out[number, int(k)] = text
    return out


def test_the_notebooks_are_found():
    assert len(TEACHING) >= 8 and len(SOLUTIONS) >= 8


@pytest.mark.parametrize("path", TEACHING, ids=lambda p: p.name)
def test_every_exercise_of_a_teaching_notebook_ends_with_a_check_that_waits_for_an_answer(path):
    number, exercises = _number(path), _exercises(path)
    checks = _checks(path)
    assert sorted(k for n, k in checks if n == number) == exercises, (
        f"{path.name}: exercises {exercises}, check cells for {sorted(checks)}")
    for key, text in checks.items():
        # the answer is left to the student: the check prints "not yet" on Run All, never "ok"
        assert re.search(r"^answer = \.\.\.\s*(#.*)?$", text, re.M), f"{path.name}, exercise {key}: {text!r}"
        assert "strict=True" not in text and "STRICT" not in text


@pytest.mark.parametrize("path", [p for p in TEACHING if _exercises(p)], ids=lambda p: p.name)
def test_every_teaching_notebook_has_a_strict_solutions_notebook_with_the_same_checks(path):
    solution = NOTEBOOKS / "solutions" / f"{path.name.split('_')[0]}_solutions.ipynb"
    assert solution.exists(), f"no {solution.name} for {path.name}"
    code = [text for kind, text, _ in _cells(solution) if kind == "code"]
    assert "ogahc_nx.exercises.STRICT = True" in code[0], f"{solution.name}: the first code cell is not strict"
    taught, solved = _checks(path), _checks(solution)
    assert sorted(solved) == sorted(taught)
    for key, text in solved.items():
        assert not re.search(r"^answer = \.\.\.\s*(#.*)?$", text, re.M), f"{solution.name}, exercise {key} is not answered"
        # the same check call as in the teaching notebook
        call = lambda source: source[source.index("check("):].strip()
        assert call(text) == call(taught[key]), f"{solution.name}, exercise {key}: the check differs"


@pytest.mark.parametrize("path", TEACHING + SOLUTIONS, ids=lambda p: p.name)
def test_notebooks_are_committed_without_outputs(path):
    for kind, text, cell in _cells(path):
        if kind == "code":
            assert cell["outputs"] == [] and cell["execution_count"] is None, f"{path.name}: {text[:60]!r}"


def test_the_answers_are_stored_not_shown():
    """No check cell shows its answer; every stored answer is one exercise's."""
    from ogahc_nx.exercises import _answers, _stored_answer

    keys = set()
    for path in TEACHING:
        for (number, k), text in _checks(path).items():
            keys.add(f"{number}.{k}")
            assert "expected=" not in text, f"{path.name}, exercise {number}.{k} shows its answer"
            if "test=" not in text:
                assert "expected" in _stored_answer(f"{number}.{k}")
    assert set(_answers()) <= keys
