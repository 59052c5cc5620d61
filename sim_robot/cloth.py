"""The cloth: a MuJoCo flex grid with settings that hold up on MuJoCo 4.x (docs/simulator.md)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

# Vertices per side a cloth may have, checked here and by every config that sets them
# (simulate's, eval-grasp's, so each says so as its own option): from 4 squares a side to 40
# (1 681 vertices, ten times the default 13 x 13's)
MIN_VERTICES, MAX_VERTICES = 5, 41


@dataclass(frozen=True)
class ClothConfig:
    """A square cloth. The defaults are a 12-inch cotton cloth like the paper's.

    ``radius`` is the flex's collision radius: the rendered surface sits 2 x radius above
    what it rests on, so 1 mm keeps a flat cloth a 2 mm step in depth, as thin as a real one.
    Bending is soft (thin elastic shell) so drops crumple and fold instead of landing flat.
    """

    side_m: float = 0.305
    vertices: int = 13  # per side: 13 x 13 keeps simulation above 2 captures/s a core
    radius_m: float = 0.001
    mass_kg: float = 0.03
    young: float = 3.4e7
    thickness_m: float = 1.5e-4
    damping: float = 1e-2
    friction: float = 1.0

    @property
    def spacing_m(self) -> float:
        return self.side_m / (self.vertices - 1)

    def validate(self) -> list[str]:
        problems = []
        if not 0.05 <= self.side_m <= 1.0:
            problems.append(f"cloth side {self.side_m} m is outside 0.05..1.0 m")
        if not MIN_VERTICES <= self.vertices <= MAX_VERTICES:
            problems.append(f"cloth vertices per side {self.vertices} is outside "
                            f"{MIN_VERTICES}..{MAX_VERTICES}")
        if self.mass_kg <= 0 or self.radius_m <= 0:
            problems.append("cloth mass and radius must be positive")
        return problems

    def flexcomp_xml(self, material: str, height_m: float) -> str:
        n, spacing = self.vertices, self.spacing_m
        return (
            f'<flexcomp name="cloth" type="grid" count="{n} {n} 1" '
            f'spacing="{spacing:.9g} {spacing:.9g} {spacing:.9g}" pos="0 0 {height_m:.6g}" '
            f'radius="{self.radius_m:.6g}" mass="{self.mass_kg:.6g}" dim="2" '
            f'material="{material}" group="0">'
            '<edge equality="false"/>'
            f'<elasticity young="{self.young:.6g}" thickness="{self.thickness_m:.6g}" '
            f'poisson="0" elastic2d="both" damping="{self.damping:.6g}"/>'
            # contacts found 2 mm early (margin) but pushing only on touch (gap): without it,
            # vertices dragged over the table can end up, and stay, a centimetre inside it
            # conaffinity 1 | 2: the table's and the robot's contacts as before, and the
            # robot's fingertips, which touch nothing else (robots/sawyer/sawyer.xml)
            f'<contact selfcollide="auto" condim="3" friction="{self.friction:.6g}" '
            'margin="0.002" gap="0.002" contype="1" conaffinity="3"/>'
            "</flexcomp>"
        )

    def vertex_uv(self) -> np.ndarray:
        """(N, 2) position of every vertex on the flat cloth, metres from a corner.

        MuJoCo's grid orders vertices x-major (index = ix * n + iy) and gives them texture
        coordinates (ix, iy) / (n - 1), so UV and the texture agree."""
        n = self.vertices
        ix, iy = np.divmod(np.arange(n * n), n)
        return np.stack([ix, iy], axis=1).astype(np.float64) * self.spacing_m
