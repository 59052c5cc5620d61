"""The paint thresholds: HSV ranges per cloth region and the mask cleanup, from a TOML file.

Two files ship with the package: ``authors`` (``paint_authors.toml``, the default: the
authors' values) and ``sim`` (``paint_sim.toml``, tuned for ``paintlabel simulate``). A
recording may carry its own file (``paintlabel simulate`` stores ``paint_sim.toml`` in the
recordings it paints; extract keeps it in the frames' ``paint`` metadata): with no paint file
given, ``paintlabel label`` uses that, else ``authors`` (:func:`recording_paint`). A
file is checked completely before any frame is touched: an unknown key, a range outside
OpenCV's HSV cube or with low > high, or an unknown morphology step is one clear error that
names the file and the key.
"""

from __future__ import annotations

import tomllib
from dataclasses import asdict, dataclass
from importlib import resources
from pathlib import Path

from paintlabel.errors import PaintlabelError
from schemas.labels import MASK_CLASSES

HSV_MAX = (180, 255, 255)  # OpenCV's 8-bit HSV: hue in half degrees
MORPHOLOGY_STEPS = ("open", "close")
BUILTIN_PAINTS = {"authors": "paint_authors.toml", "sim": "paint_sim.toml"}
DEFAULT_PAINT = "authors"


@dataclass(frozen=True)
class HsvRange:
    low: tuple[int, int, int]
    high: tuple[int, int, int]


@dataclass(frozen=True)
class ClassThresholds:
    ranges: tuple[HsvRange, ...]
    morphology: tuple[str, ...]  # applied in order, e.g. ("close", "open")


@dataclass(frozen=True)
class PaintThresholds:
    """Everything that turns a registered color image into a mask (hashable: workers cache
    per thresholds)."""

    corner: ClassThresholds
    outer_edge: ClassThresholds
    inner_edge: ClassThresholds
    kernel: int = 5
    min_component_px: int = 100
    source: str = DEFAULT_PAINT  # where they came from, for the dataset card
    text: str = ""  # the TOML they were read from, kept verbatim for the dataset card

    def classes(self) -> tuple[ClassThresholds, ClassThresholds, ClassThresholds]:
        """In mask-channel order: corner, outer edge, inner edge."""
        return self.corner, self.outer_edge, self.inner_edge

    def to_dict(self) -> dict:
        return asdict(self)


def builtin_paint_text(name: str = DEFAULT_PAINT) -> str:
    return resources.files("paintlabel.label").joinpath(BUILTIN_PAINTS[name]).read_text()


def load_paint(spec: str | Path | None = None) -> PaintThresholds:
    """Thresholds from a built-in name (``authors``, ``sim``; None = ``authors``) or a TOML
    file; PaintlabelError if the file is unreadable or wrong."""
    if spec is None or str(spec) in BUILTIN_PAINTS:
        name = DEFAULT_PAINT if spec is None else str(spec)
        return parse_paint(builtin_paint_text(name), name)
    path = Path(spec)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        reason = exc.strerror if isinstance(exc, OSError) else "not UTF-8 text"
        raise PaintlabelError(f"cannot read the paint file ({reason}); --paint takes a built-in "
                              f"name ({', '.join(BUILTIN_PAINTS)}) or a TOML file's path",
                              path) from None
    return parse_paint(text, str(path))


RECORDING_PAINT = "the recording's own"


def recording_paint(text: str) -> PaintThresholds:
    """Thresholds from the paint file a recording carries. Their ``source`` says so, and
    names the built-in file it is a verbatim copy of: ``the recording's own (sim)``."""
    name = next((name for name in BUILTIN_PAINTS if builtin_paint_text(name) == text), None)
    return parse_paint(text, RECORDING_PAINT if name is None else f"{RECORDING_PAINT} ({name})")


def parse_paint(text: str, source: str) -> PaintThresholds:
    try:
        document = tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise PaintlabelError(f"not a valid TOML paint file ({exc})", source) from None
    _only_keys(document, {"cleanup", *MASK_CLASSES}, "", source)
    cleanup = document.get("cleanup", {})
    _require_table(cleanup, "cleanup", source)
    _only_keys(cleanup, {"kernel", "min_component_px"}, "cleanup.", source)
    kernel = _integer(cleanup.get("kernel", 5), "cleanup.kernel", source, minimum=1)
    min_component = _integer(cleanup.get("min_component_px", 100), "cleanup.min_component_px",
                             source, minimum=0)
    classes = {}
    for name in MASK_CLASSES:
        if name not in document:
            raise PaintlabelError(f"missing table [{name}]", source)
        classes[name] = _class(document[name], name, source)
    return PaintThresholds(**classes, kernel=kernel, min_component_px=min_component,
                           source=source, text=text)


def _class(table, name: str, source: str) -> ClassThresholds:
    _require_table(table, name, source)
    _only_keys(table, {"range", "morphology"}, f"{name}.", source)
    ranges = table.get("range")
    if not isinstance(ranges, list) or not ranges:
        raise PaintlabelError(f"[{name}] needs at least one [[{name}.range]] with low and high",
                              source)
    parsed = []
    for number, entry in enumerate(ranges, 1):
        key = f"{name}.range[{number}]"
        _require_table(entry, key, source)
        _only_keys(entry, {"low", "high"}, f"{key}.", source)
        low = _hsv(entry.get("low"), f"{key}.low", source)
        high = _hsv(entry.get("high"), f"{key}.high", source)
        for channel, (lo, hi) in enumerate(zip(low, high, strict=True)):
            if lo > hi:
                raise PaintlabelError(f"{key}: low {list(low)} is above high {list(high)} in "
                                      f"{'HSV'[channel]} (split a wrapping hue range in two)",
                                      source)
        parsed.append(HsvRange(low, high))
    steps = table.get("morphology", [])
    if not isinstance(steps, list) or any(step not in MORPHOLOGY_STEPS for step in steps):
        raise PaintlabelError(f"{name}.morphology must be a list of 'open' / 'close' "
                              f"(got {steps!r})", source)
    return ClassThresholds(tuple(parsed), tuple(steps))


def _hsv(value, key: str, source: str) -> tuple[int, int, int]:
    if (not isinstance(value, list) or len(value) != 3
            or not all(isinstance(v, int) and not isinstance(v, bool) for v in value)):
        raise PaintlabelError(f"{key} must be three integers [H, S, V] (got {value!r})", source)
    for channel, (v, top) in enumerate(zip(value, HSV_MAX, strict=True)):
        if not 0 <= v <= top:
            raise PaintlabelError(f"{key}: {'HSV'[channel]} = {v} is outside 0..{top} "
                                  "(OpenCV HSV: hue 0..180, saturation and value 0..255)",
                                  source)
    return tuple(value)


def _integer(value, key: str, source: str, minimum: int) -> int:
    if not isinstance(value, int) or isinstance(value, bool) or value < minimum:
        raise PaintlabelError(f"{key} must be an integer >= {minimum} (got {value!r})", source)
    return value


def _require_table(value, key: str, source: str) -> None:
    if not isinstance(value, dict):
        raise PaintlabelError(f"{key} must be a table", source)


def _only_keys(table: dict, allowed: set[str], prefix: str, source: str) -> None:
    for key in table:
        if key not in allowed:
            raise PaintlabelError(f"unknown key {prefix}{key} (known: "
                                  f"{', '.join(sorted(allowed))})", source)
