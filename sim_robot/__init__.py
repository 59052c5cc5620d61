"""The MuJoCo side of paintlabel: table, cloth, the Azure Kinect rig, scripted hands.

Importing the package selects headless rendering (EGL) unless ``MUJOCO_GL`` is already set:
it has to happen before MuJoCo is first imported.
"""

import os

os.environ.setdefault("MUJOCO_GL", "egl")
