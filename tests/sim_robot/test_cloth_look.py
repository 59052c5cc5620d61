"""The cloth-convergence bench's measures on cases with known answers
(``bench/cloth_look.py``, ``python bench/bench_cloth_convergence.py --selfcheck``): a flat
cloth covers its flat area in one layer at its collision radius, a cloth folded in half
covers half of it in two, a steep single sheet is never two, and the depth baselines'
candidate pixels on a raised flat cloth lie at its silhouette, none inside."""

import importlib.util
from pathlib import Path

BENCH = Path(__file__).resolve().parents[2] / "bench" / "cloth_look.py"


def test_the_cloth_look_measures_agree_with_known_answers():
    spec = importlib.util.spec_from_file_location("cloth_look", BENCH)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.selfcheck(13) == []
