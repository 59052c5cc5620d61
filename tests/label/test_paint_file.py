"""The paint-threshold TOML: the shipped defaults are the authors', bad files say what is wrong."""

import pytest

from paintlabel.errors import PaintlabelError
from paintlabel.label.paint_file import builtin_paint_text, load_paint, parse_paint


def test_default_is_the_authors_thresholds():
    paint = load_paint()
    assert paint.source == "authors" and paint == load_paint("authors")
    assert [(r.low, r.high) for r in paint.corner.ranges] == [
        ((0, 175, 70), (7, 255, 255)), ((170, 150, 70), (180, 255, 255))]
    assert [(r.low, r.high) for r in paint.outer_edge.ranges] == [((20, 100, 70), (31, 255, 255))]
    assert [(r.low, r.high) for r in paint.inner_edge.ranges] == [((31, 50, 70), (100, 255, 255))]
    assert paint.corner.morphology == ("close", "open")
    assert paint.outer_edge.morphology == paint.inner_edge.morphology == ("open", "close")
    assert paint.kernel == 5 and paint.min_component_px == 100


def test_the_sim_preset_and_a_users_file_load(tmp_path):
    sim = load_paint("sim")
    assert sim.source == "sim" and sim.kernel == 3 and sim != load_paint()
    path = tmp_path / "mine.toml"
    path.write_text(builtin_paint_text("sim").replace("min_component_px = 20",
                                                      "min_component_px = 7"))
    mine = load_paint(path)
    assert mine.min_component_px == 7 and mine.source == str(path)
    assert "min_component_px = 7" in mine.text  # kept verbatim for the dataset card


@pytest.mark.parametrize("edit, message", [
    (("[cleanup]", "[cleanup]\nradius = 3"), "unknown key cleanup.radius"),
    (("[corner]", "[corners]\nx = 1\n[corner]"), "unknown key corners"),
    (("high = [7, 255, 255]", "high = [7, 255, 255]\nmid = 1"), "unknown key corner.range[1].mid"),
    (("low = [20, 100, 70]", "low = [200, 100, 70]"), "H = 200 is outside 0..180"),
    (("low = [20, 100, 70]", "low = [20, 300, 70]"), "S = 300 is outside 0..255"),
    (("low = [20, 100, 70]", "low = [40, 100, 70]"), "low [40, 100, 70] is above high"),
    (("low = [20, 100, 70]", "low = [20, 100]"), "must be three integers"),
    (('morphology = ["open", "close"]', 'morphology = ["erode"]'), "'open' / 'close'"),
    (("kernel = 5", "kernel = 0"), "cleanup.kernel must be an integer >= 1"),
    (("kernel = 5", "kernel = [5"), "not a valid TOML paint file"),
])
def test_a_bad_file_names_the_file_and_the_key(tmp_path, edit, message):
    path = tmp_path / "bad.toml"
    old, new = edit
    text = builtin_paint_text("authors")
    assert old in text
    path.write_text(text.replace(old, new, 1))
    with pytest.raises(PaintlabelError, match=r"bad\.toml") as error:
        load_paint(path)
    assert message in str(error.value)


def test_a_missing_class_or_file():
    with pytest.raises(PaintlabelError, match="missing table \\[inner_edge\\]"):
        parse_paint(builtin_paint_text().split("[inner_edge]")[0], "x.toml")
    with pytest.raises(PaintlabelError, match="cannot read the paint file"):
        load_paint("/no/such/paint.toml")
