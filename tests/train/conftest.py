"""The train tests need PyTorch; their tiny dataset and run (``tiny_dataset``, ``tiny_run``)
are tests/conftest.py's, shared with the predict tests."""

import pytest

pytest.importorskip("torch")
