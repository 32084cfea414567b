"""No exercise is answered before it is asked (issue 18).

A grader's right verdict carries its answer in the output's metadata (``exercises.Feedback``),
so each notebook's committed solutions say what every graded exercise's answer is. For each
one, this test looks at everything a student sees before the question (the markdown, the code
and the text outputs of every earlier cell) for the answer as the solution prints it, at its
printed precision, and for the words that would state it (the grader's ``reveals``: a small
integer or a name says nothing as bare digits). It covers every notebook there is, and every
exercise with a self-check cell.
"""

import re

import nbformat
import pytest

from discrete_actions.exercises import ANSWER_KEY
from tests.test_notebooks import NOTEBOOKS, exercises_of

NUMBER = re.compile(r"(?<![\w.])-?\d+(?:\.\d+)?(?:e-?\d+)?")


def text_of(cell) -> str:
    """What a student reads of one cell: its source and its text outputs."""
    parts = [cell.source]
    for o in cell.get("outputs", []):
        if "text" in o:
            parts.append(o["text"])
        for mime in ("text/plain", "text/markdown", "text/html"):
            if mime in o.get("data", {}):
                parts.append(o["data"][mime])
    return "\n".join(parts)


def graded(cells):
    """The answer and the reveals of the solution cells' right verdicts."""
    for c in cells:
        if "solution" not in c.metadata.get("tags", []) or c.cell_type != "code":
            continue
        for o in c.outputs:
            if ANSWER_KEY in o.get("metadata", {}):
                yield c, o["metadata"][ANSWER_KEY]


def printed_forms(answer: float, solution) -> set[str]:
    """The answer as the solution prints it: every number in the solution's outputs that is the
    answer rounded to that number's own precision (two significant digits at least), and its
    3-significant-digit form."""
    forms = {f"{answer:.3g}"}
    for o in solution.outputs:
        for s in NUMBER.findall(text_of(nbformat.from_dict({"source": "", "outputs": [o]}))):
            digits = len(s.split(".")[1]) if "." in s and "e" not in s else 0
            if len(s.lstrip("-0.").replace(".", "")) < 2:
                continue
            if abs(float(s) - answer) <= 0.5 * 10**-digits + 1e-12:
                forms.add(s)
    return {f for f in forms if len(f.lstrip("-0.").replace(".", "")) >= 2}


def leaks(nb) -> list[str]:
    """Every place where an exercise's answer is given before the exercise."""
    found = []
    for ex, i, cells in exercises_of(nb):
        before = "\n".join(text_of(c) for c in nb.cells[:i])
        for solution, meta in graded(cells):
            answer, reveals = meta["answer"], meta["reveals"]
            for pattern in reveals:
                if m := re.search(pattern, before):
                    found.append(f"{ex}: {m.group(0)!r} states the answer")
            if isinstance(answer, float) and not float(answer).is_integer():
                for form in printed_forms(answer, solution):
                    if re.search(rf"(?<![\d.]){re.escape(form)}(?!\d)", before):
                        found.append(f"{ex}: the answer {form} is printed before the question")
    return found


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_no_exercise_is_answered_before_it_is_asked(path):
    assert leaks(nbformat.read(path, as_version=4)) == []


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.stem)
def test_every_self_check_has_a_committed_right_answer(path):
    """Each exercise with a self-check cell has a solution whose verdict is Right and carries
    its answer, so that the test above has something to look for."""
    nb = nbformat.read(path, as_version=4)
    for ex, _, cells in exercises_of(nb):
        checks = [c for c in cells if c.cell_type == "code" and "exercises." in c.source
                  and "solution" not in c.metadata.get("tags", [])]  # fmt: skip
        if checks:
            assert list(graded(cells)), f"exercise {ex}: no solution cell shows a right verdict"
            for _, meta in graded(cells):
                assert "answer" in meta and isinstance(meta["reveals"], list)


def fake(cells):
    nb = nbformat.v4.new_notebook()
    nb.cells = cells
    return nb


def test_the_detector_finds_an_answer_given_before_its_question():
    """The check can fail: a number printed early, or words that state the answer."""
    from discrete_actions import exercises

    right = exercises.kl_one_cell(36, 3.5835)
    data, meta = right._repr_mimebundle_()
    solution = nbformat.v4.new_code_cell("print(f'{D:.3f}'); check", metadata={"tags": ["solution"]})
    verdict = nbformat.v4.new_output("execute_result", data=data, metadata=meta, execution_count=1)
    solution.outputs = [nbformat.v4.new_output("stream", text="3.584\n"), verdict]
    question = nbformat.v4.new_markdown_cell("**7.3** What is D for one cell?")
    check = nbformat.v4.new_code_cell("D = ...\nexercises.kl_one_cell(36, D)")
    early = nbformat.v4.new_code_cell("print(D)")
    early.outputs = [nbformat.v4.new_output("stream", text="D = 3.584 for one cell\n")]
    assert leaks(fake([early, question, check, solution])) == ["7.3: the answer 3.584 is printed before the question"]
    assert leaks(fake([question, check, solution, early])) == []
    band = exercises.band_for_euclidean(0)
    data, meta = band._repr_mimebundle_()
    solution.outputs = [nbformat.v4.new_output("execute_result", data=data, metadata=meta, execution_count=1)]
    intro = nbformat.v4.new_markdown_cell("With a band of radius 0 DTW is the Euclidean distance.")
    question.source = "**3.2** Which band gives the Euclidean distance?"
    assert "3.2: 'band of radius 0' states the answer" in leaks(fake([intro, question, check, solution]))
