"""``paintlabel.train.loop.train`` stopped right after its training steps, with the weights it
then holds written out: what tests/train/test_ddp.py compares, in one process and in each
of two.

``python -m tests.train.ddp_worker DATASET OUT BATCH`` (from the repository root) is one
process; under the environment ``torchrun`` gives its workers (RANK, WORLD_SIZE, LOCAL_RANK,
MASTER_ADDR, MASTER_PORT) it is one rank of a data-parallel run. The loop itself is run
unchanged; its ``evaluate`` — where the loop hands the bare network to the epoch's
validation, the first thing after the epoch's last step — is wrapped to save the network's
state as ``OUT.rank<R>.pt`` and end the run there (only rank 0 writes the run folder, and
every rank would later reload rank 0's weights, so nothing left at the end shows what rank 1
held; what comes after — validation, thresholds, ONNX export — is tested elsewhere and
would cost each test process seconds).
"""

from __future__ import annotations

import os
import sys
from dataclasses import replace
from pathlib import Path


class Stopped(Exception):
    """Raised from inside the loop once the weights are saved (train's own ``finally`` then
    leaves the process group as at a normal end)."""


def ddp_config(dataset: Path, out: Path | None, batch_size: int):
    """The settings under which two processes of ``batch_size`` must equal one process of
    twice that (tests/train/test_ddp.py says why each is needed)."""
    from tests.tiny_training import tiny_config

    return replace(tiny_config(dataset, out, epochs=1, max_batches=2, batch_size=batch_size,
                               augment=False, dice_weight=0.0, precision="fp32",
                               lr_schedule="step"), rrd_captures=0)


def weights_after_training(dataset: Path, out: Path, batch_size: int) -> Path:
    """Train (1 epoch of 2 batches) and return the saved state's path; ``loop.evaluate`` is
    restored afterwards, so this can run inside a test process too."""
    import torch

    from paintlabel.train import loop

    target = Path(f"{out}.rank{os.environ.get('RANK', '0')}.pt")
    validate = loop.evaluate

    def save_and_stop(net, *args, **kwargs):
        torch.save({k: v.detach().clone() for k, v in net.state_dict().items()}, target)
        raise Stopped

    loop.evaluate = save_and_stop
    try:
        loop.train(ddp_config(Path(dataset), Path(out), int(batch_size)))
    except Stopped:
        return target
    finally:
        loop.evaluate = validate
    raise AssertionError("the loop finished without validating")


if __name__ == "__main__":
    weights_after_training(*sys.argv[1:])
