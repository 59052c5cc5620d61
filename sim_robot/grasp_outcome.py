"""What came of one executed grasp: the execution contract between ``sim_robot`` and the grasp
evaluation (``paintlabel.eval_grasp``) and benches.

:class:`GraspStatus` names every way an execution can end, with the strings that
``attempts.parquet`` stores (``status``), and says once what counts as the cloth *held*;
:class:`GraspOutcome` is everything the executor measured. Importing it does not load MuJoCo.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:  # pinch.py loads MuJoCo; the outcome only carries its points
    from sim_robot.pinch import PinchedPoints

__all__ = ["GraspOutcome", "GraspStatus"]


class GraspStatus(StrEnum):
    """How an execution ended. The values are the rows' ``status`` strings: never rename one
    (published attempts tables and saved bench rows hold them)."""

    # cloth between the closed pads after the 30 cm lift and hold, hanging from them
    LIFTED = "lifted"
    # cloth between the closed pads after the lift, but bunched up round the fingers instead
    # of hanging (a crumpled cloth does not always unfold as it hangs)
    TANGLED = "tangled"
    DROPPED = "dropped"  # a pad touched the cloth, but nothing was held after the lift
    MISSED = "missed"  # neither pad touched the cloth
    UNREACHABLE = "unreachable"  # a planned pose had no IK solution; the arm never moved
    BLOCKED = "blocked"  # the arm stopped short of the plan (a link against pedestal or table)
    UNSTABLE = "unstable"  # the simulation failed

    @property
    def held(self) -> bool:
        """The cloth was lifted between the pads: what the evaluation's judge calls *lifted*
        (docs/grasp_evaluation.md) and what a row's ``held_by`` reports. Hanging or bunched
        up, it was held by the gripper 30 cm above the table; whether what is held is the
        border, in one layer, is the judge's to say."""
        return self in (GraspStatus.LIFTED, GraspStatus.TANGLED)

    @property
    def reached(self) -> bool:
        """The arm got where the plan put it (what the judge calls *reachable*)."""
        return self not in (GraspStatus.UNREACHABLE, GraspStatus.BLOCKED)


@dataclass
class GraspOutcome:
    mode: str  # what held the cloth in the lift: "attached" vertices, or "friction" alone
    reached: bool  # every planned pose had an IK solution
    status: GraspStatus
    unreachable: str | None = None  # which pose was out of reach
    instability: str | None = None
    pads_touched: tuple[bool, bool] = (False, False)  # inner faces, at the end of the close
    pinched: bool = False  # both touched with the pads still apart (no cloth pushed through)
    attached: np.ndarray = field(default_factory=lambda: np.zeros(0, np.intp))
    between: np.ndarray = field(default_factory=lambda: np.zeros(0, np.intp))  # after lift
    off_table: bool = False  # every vertex above the table after the lift and hold
    lowest_z_m: float = math.nan
    opening_m: float = math.nan  # pad distance at the end
    images: dict[str, Path] = field(default_factory=dict)
    # where the pads' inner faces touch the cloth after the lift and hold (UV on the flat cloth)
    pinched_points: PinchedPoints | None = None
    # the same at the end of the close: what the attached fallback attached (its pads need not
    # press the cloth afterwards, as it follows them)
    closed_points: PinchedPoints | None = None
    simulated_s: float = 0.0  # simulated time of the execution

    @property
    def held(self) -> bool:
        return self.status.held

    @property
    def held_by(self) -> str | None:
        """What held the lifted cloth ("attached" or "friction"), None when nothing did."""
        return self.mode if self.held else None
