from pathlib import Path

from paintlabel.eval_grasp.stage import EvalSummary
from paintlabel.text import count


def test_one_of_a_thing_is_singular():
    assert count(1, "attempt") == "1 attempt"
    assert count(0, "attempt") == "0 attempts"
    assert count(2, "capture") == "2 captures"
    assert count(2, "child", "children") == "2 children"


def test_the_eval_summary_counts_its_attempts_in_words():
    line = EvalSummary(Path("out"), 1, 0, 1, 3.0, "ours 1.00").line()
    assert line.startswith("eval-grasp: 1 attempt in 3 s")
