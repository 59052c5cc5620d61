"""The two ways a segmenter's network runs: PyTorch on a run folder's ``model.pt``, or ONNX
Runtime on a model folder's ``model.onnx``.

Each is a callable from one prepared depth image ``(H', W')`` float32 to the ``(3, H', W')``
float32 probabilities ``sigmoid(logits)``; :mod:`paintlabel.predict.segmenter` does the rest
(preprocessing, placing the maps in the depth frame, the operating point) the same way for
both. Only :class:`TorchNetwork` imports torch, and only when it is built.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from paintlabel.errors import PaintlabelError


def torch_importable() -> bool:
    """Whether PyTorch can be imported here (a broken install counts as absent)."""
    try:
        import torch  # noqa: F401
    except (ImportError, OSError):
        return False
    return True


def sigmoid(logits: np.ndarray) -> np.ndarray:
    """float32 ``1 / (1 + exp(-x))``, without overflow for large ``|x|``."""
    x = np.asarray(logits, np.float32)
    return (np.float32(0.5) + np.float32(0.5) * np.tanh(np.float32(0.5) * x)).astype(np.float32)


class TorchNetwork:
    """A run folder's ``model.pt``: the network in PyTorch, batch norm folded."""

    backend = "torch"

    def __init__(self, model, device: str) -> None:
        self.model = model  # paintlabel.train.unet.UNet, ready for inference
        self.device = device

    def __call__(self, depth: np.ndarray) -> np.ndarray:
        from paintlabel.train.evaluate import batch_probabilities

        network = batch_probabilities(self.model, depth, self.device)
        top, left, height, width = self.model.output_window(*depth.shape)
        full = np.zeros((3, *depth.shape), np.float32)
        full[:, top:top + height, left:left + width] = network
        return full


class OnnxNetwork:
    """A model folder's ``model.onnx`` in ONNX Runtime (CPU; ``intra_op_num_threads`` left
    at ONNX Runtime's default, one thread per physical core): float32 or int8 alike."""

    backend = "onnxruntime"

    def __init__(self, path: Path, input_name: str, output_name: str,
                 input_shape: tuple[int, int], device: str = "cpu") -> None:
        try:
            import onnxruntime
        except ImportError:
            raise PaintlabelError("a model folder needs ONNX Runtime: pip install onnxruntime",
                                  path) from None
        providers = ["CPUExecutionProvider"]
        if device == "cuda":
            if "CUDAExecutionProvider" not in onnxruntime.get_available_providers():
                raise PaintlabelError("--device cuda: this ONNX Runtime has no CUDA provider "
                                      "(pip install onnxruntime-gpu, or use a run folder's "
                                      "model.pt with PyTorch)", path)
            providers.insert(0, "CUDAExecutionProvider")
        options = onnxruntime.SessionOptions()
        options.log_severity_level = 3  # errors only: no warnings on stderr
        # every graph optimisation, the x86 NCHWc layout and the int8 (QDQ -> QLinearConv)
        # fusions included: ONNX Runtime's default, said here because an int8 model folder
        # (paintlabel.predict.quantize) is only fast with them (bench/bench_train.py latency)
        options.graph_optimization_level = onnxruntime.GraphOptimizationLevel.ORT_ENABLE_ALL
        try:
            self.session = onnxruntime.InferenceSession(str(path), options,
                                                        providers=providers)
        except Exception as exc:  # ONNX Runtime raises its own kinds for a bad file
            raise PaintlabelError(f"unreadable {Path(path).name} ({exc.__class__.__name__})",
                                  path) from None
        inputs = {node.name: node for node in self.session.get_inputs()}
        outputs = [node.name for node in self.session.get_outputs()]
        if input_name not in inputs or output_name not in outputs:
            raise PaintlabelError(f"onnx.json names input {input_name!r} and output "
                                  f"{output_name!r}; {Path(path).name} has inputs "
                                  f"{sorted(inputs)} and outputs {outputs}", path)
        fixed = inputs[input_name].shape[-2:]
        if all(isinstance(v, int) for v in fixed) and tuple(fixed) != tuple(input_shape):
            raise PaintlabelError(f"onnx.json's shape says input {tuple(input_shape)}, "
                                  f"{Path(path).name} takes {tuple(fixed)}", path)
        self.model = self.session
        self.input_name, self.output_name = input_name, output_name

    def __call__(self, depth: np.ndarray) -> np.ndarray:
        x = np.ascontiguousarray(depth, np.float32)[None, None]
        logits = self.session.run([self.output_name], {self.input_name: x})[0]
        if logits.shape != (1, 3, *depth.shape):
            raise PaintlabelError(f"model.onnx gave output {logits.shape} for input "
                                  f"{x.shape}: expected (1, 3, H, W)")
        return sigmoid(logits[0])
