"""Where a figure was made: the software and the CPU that produced it.

MuJoCo's results are reproducible byte for byte for the same seed on the same machine and
software, but their last bits differ between CPUs (SIMD code paths, fused multiply-adds) and
between library versions; a marginal contact then goes the other way (docs/reproducibility.md).
So every evaluation records this next to its figures.
"""

from __future__ import annotations

import platform
import sys
from importlib import metadata
from pathlib import Path

__all__ = ["SIMD_FLAGS", "cpu_model", "machine_facts", "simd_flags"]

# the instruction-set extensions that change floating-point code paths (x86 and Arm names)
SIMD_FLAGS = ("sse2", "sse4_1", "sse4_2", "avx", "avx2", "fma", "f16c", "avx512f", "avx512dq",
              "avx512bw", "avx512vl", "avx512_vnni", "avx512_bf16", "avx512_fp16", "amx_tile",
              "amx_bf16", "amx_int8", "neon", "asimd", "sve", "sve2")
PACKAGES = ("mujoco", "numpy", "opencv-python-headless", "onnxruntime", "torch", "pyarrow")


def _cpuinfo() -> dict[str, str]:
    path = Path("/proc/cpuinfo")
    facts: dict[str, str] = {}
    if not path.is_file():
        return facts
    for line in path.read_text(errors="replace").splitlines():
        key, _, value = line.partition(":")
        key = key.strip()
        if not key:
            break  # the first processor's block is enough
        facts.setdefault(key, value.strip())
    return facts


def cpu_model() -> str:
    info = _cpuinfo()
    return info.get("model name") or info.get("Model") or platform.processor() or \
        platform.machine()


def simd_flags() -> list[str]:
    info = _cpuinfo()
    flags = set((info.get("flags") or info.get("Features") or "").split())
    return [flag for flag in SIMD_FLAGS if flag in flags]


def machine_facts() -> dict:
    """Versions of the packages results depend on, the Python, the OS and the CPU."""
    versions = {}
    for name in PACKAGES:
        try:
            versions[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            versions[name] = None
    return {"packages": versions, "python": sys.version.split()[0],
            "os": f"{platform.system()} {platform.release()}", "machine": platform.machine(),
            "cpu": cpu_model(), "simd": simd_flags()}
