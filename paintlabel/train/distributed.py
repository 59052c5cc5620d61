"""Running under ``torchrun``: one process per GPU (or CPU, with gloo), rank 0 writes."""

from __future__ import annotations

import os
from dataclasses import dataclass


@dataclass(frozen=True)
class Distributed:
    rank: int = 0
    world: int = 1
    local_rank: int = 0

    @property
    def enabled(self) -> bool:
        return self.world > 1

    @property
    def main(self) -> bool:
        return self.rank == 0


def start(device: str) -> Distributed:
    """Join the process group torchrun set up (RANK / WORLD_SIZE in the environment)."""
    world = int(os.environ.get("WORLD_SIZE", "1"))
    if world <= 1:
        return Distributed()
    import torch.distributed as dist

    if not dist.is_initialized():
        dist.init_process_group("nccl" if device == "cuda" else "gloo")
    return Distributed(dist.get_rank(), dist.get_world_size(),
                       int(os.environ.get("LOCAL_RANK", "0")))


def barrier(state: Distributed) -> None:
    if state.enabled:
        import torch.distributed as dist

        dist.barrier()


def stop(state: Distributed) -> None:
    if state.enabled:
        import torch.distributed as dist

        dist.barrier()
        dist.destroy_process_group()


def all_reduce_sum(array, state: Distributed):
    """Sum a numpy array over the processes (metrics counters)."""
    if not state.enabled:
        return array
    import numpy as np
    import torch
    import torch.distributed as dist

    tensor = torch.from_numpy(np.ascontiguousarray(array, dtype=np.float64))
    dist.all_reduce(tensor)
    return tensor.numpy().astype(array.dtype)
