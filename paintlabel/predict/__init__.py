"""``paintlabel predict``: a trained segmenter on new depth, and the grasp it leads to.

:mod:`paintlabel.predict.segmenter` is the inference (depth -> probability maps -> grasp
``Observation``) that the grasp evaluation reuses; :mod:`paintlabel.predict.stage` is the
command's stage over frames, datasets, recordings and PNGs. A run folder's ``model.pt`` runs
in PyTorch (the ``train`` extra); a model folder (``model.onnx`` + ``onnx.json``,
:mod:`paintlabel.predict.model_folder`) in ONNX Runtime, without importing torch.
"""

from paintlabel.predict.segmenter import Segmenter, load_segmenter, probability_maps, segment

__all__ = ["Segmenter", "load_segmenter", "probability_maps", "segment"]
