"""What the scene is made of, as a plain dataclass (importing it does not load MuJoCo)."""

from __future__ import annotations

from dataclasses import dataclass, field

from sim_robot.camera import KinectRig
from sim_robot.cloth import ClothConfig
from sim_robot.paint import Paint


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
    # 50 CG iterations: half the cost of 100 with no more penetration in crumpled drops
    solver_iterations: int = 50

    def validate(self) -> list[str]:
        problems = self.cloth.validate()
        if self.cloth.side_m > self.workspace_m:
            problems.append(f"cloth ({self.cloth.side_m} m) is larger than the workspace "
                            f"({self.workspace_m} m)")
        if not 0.2 <= self.workspace_m <= 1.0:
            problems.append(f"workspace {self.workspace_m} m is outside 0.2..1.0 m")
        return problems
