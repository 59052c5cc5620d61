"""What the scene is made of, as a plain dataclass (importing it does not load MuJoCo)."""

from __future__ import annotations

from dataclasses import dataclass, field

from sim_robot.camera import KinectRig
from sim_robot.cloth import ClothConfig
from sim_robot.paint import Paint

# MuJoCo's default sleep tolerance (m/s, the fastest vertex): 0.03 mm a frame at 30 fps
SLEEP_TOLERANCE_M_S = 1e-3


@dataclass(frozen=True)
class SceneConfig:
    cloth: ClothConfig = field(default_factory=ClothConfig)
    paint: Paint | None = field(default_factory=Paint)  # None: the plain cloth
    cloth_rgb: tuple[int, int, int] = (236, 236, 232)
    table_rgb: tuple[int, int, int] = (46, 43, 40)
    workspace_m: float = 0.6
    rig: KinectRig = field(default_factory=KinectRig)
    timestep_s: float = 0.004
    # more bodies for the same world: test markers now, the robot later
    extra_worldbody_xml: str = ""
    # The constraint solver, run to convergence (docs/simulator.md, "Solver"): with CG capped
    # at 50 iterations (the setting before issue 24) the solver never reached its tolerance on
    # a cloth lying on the table, the cloth kept creeping (0.15 m/s vertex speeds 0.4 s after
    # a drop against 0.02 m/s converged) and how far it got short of convergence grew with
    # the mesh, so the dropped cloth's look depended on its resolution. Newton converges in
    # 1-3 iterations there.
    solver: str = "Newton"  # or "CG"
    solver_iterations: int = 50
    solver_tolerance: float = 1e-6
    # MuJoCo's sleeping islands: a cloth whose every vertex moves slower than this (m/s) for
    # 10 steps stops being simulated until an awake body (the arm) touches it; it wakes as if
    # it had been awake all along. None: never (paintlabel simulate: its cloth is always held).
    sleep_tolerance_m_s: float | None = None

    def validate(self) -> list[str]:
        problems = self.cloth.validate()
        if self.cloth.side_m > self.workspace_m:
            problems.append(f"cloth ({self.cloth.side_m} m) is larger than the workspace "
                            f"({self.workspace_m} m)")
        if self.solver not in ("Newton", "CG"):
            problems.append(f"solver {self.solver!r} is not one of Newton, CG")
        if self.sleep_tolerance_m_s is not None and not self.sleep_tolerance_m_s > 0:
            problems.append("sleep tolerance must be positive (or None: no sleeping)")
        if not 0.2 <= self.workspace_m <= 1.0:
            problems.append(f"workspace {self.workspace_m} m is outside 0.2..1.0 m")
        return problems
