"""Can MuJoCo render headless here? One check and one message for every command that renders
(``paintlabel simulate``, ``paintlabel eval-grasp``), so a missing GL library is reported the
same way, with the same install hint, wherever it is found."""

from __future__ import annotations

import os

from paintlabel.errors import PaintlabelError

__all__ = ["GL_BACKENDS", "check_gl", "gl_error"]

GL_BACKENDS = ("egl", "osmesa", "glfw")  # what MUJOCO_GL may name (MuJoCo's own list)
# Debian/Ubuntu package names: EGL is the default (sim_robot/__init__.py), OSMesa the fallback
# for machines whose EGL has no usable device
INSTALL_HINT = ("install Mesa's EGL (Debian: libegl1 libgl1-mesa-dri), or OSMesa (libosmesa6) "
                "and set MUJOCO_GL=osmesa")


def gl_error(reason: object) -> PaintlabelError:
    """The one error for "MuJoCo cannot render here", naming the backend tried and why."""
    backend = os.environ.get("MUJOCO_GL", "egl")
    return PaintlabelError(f"MuJoCo cannot render headless with MUJOCO_GL={backend} "
                           f"({reason}); {INSTALL_HINT}")


def check_gl() -> None:
    """MuJoCo imports and opens an offscreen OpenGL context, or one clear error
    (:func:`gl_error`). Call it before anything is written or simulated."""
    backend = os.environ.setdefault("MUJOCO_GL", "egl")
    if backend not in GL_BACKENDS:
        raise gl_error(f"not a backend MuJoCo knows: {', '.join(GL_BACKENDS)}")
    try:
        import mujoco

        context = mujoco.GLContext(16, 16)
        context.make_current()
        context.free()
    except Exception as exc:  # each backend (and a missing library) fails in its own way
        raise gl_error(exc) from None
