"""``paintlabel label``: frames of a painted cloth -> a Hugging Face–ready ``labels/1`` dataset.

Per capture (:func:`label_capture`): register the color image into the depth camera, threshold
each paint in HSV, clean the masks up, encode. Splits are contiguous time blocks dealt 4:1:1
(:class:`SplitRule`). Thresholds live in a TOML file (:func:`load_paint`).
"""

from paintlabel.label.capture import LabeledCapture, RecordingFacts, label_capture
from paintlabel.label.config import LabelConfig
from paintlabel.label.hsv import paint_mask
from paintlabel.label.paint_file import PaintThresholds, load_paint, parse_paint
from paintlabel.label.splits import SplitRule
from paintlabel.label.stage import label
from paintlabel.label.summary import LabelSummary

__all__ = ["LabelConfig", "LabelSummary", "LabeledCapture", "PaintThresholds", "RecordingFacts",
           "SplitRule", "label", "label_capture", "load_paint", "paint_mask", "parse_paint"]
