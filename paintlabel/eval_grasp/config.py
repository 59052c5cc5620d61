"""Settings of ``paintlabel eval-grasp``, checked before anything is simulated."""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from pathlib import Path
from typing import Literal

from paintlabel.config import check_bounds, require_ray, setting
from paintlabel.errors import PaintlabelError
from paintlabel.workspace import DEFAULT_WORKSPACE, eval_in
from sim_robot.cloth import MAX_VERTICES, MEASURED_YOUNG_PA, MIN_VERTICES

ORACLE, SHIPPED = "oracle", "shipped"
# the paper's cloth: what the shipped segmenter was trained on (paintlabel simulate defaults)


@dataclass(frozen=True)
class ExecutionConfig:
    """How the arm executes each grasp in the evaluation: the ``[execution]`` table of an
    eval-grasp config file (``[eval-edges.execution]`` in a pipeline). Its values override the
    pinch mode's own settings (``sim_robot.grasp_settings.FRICTION`` / ``ATTACHED``: the step,
    the pads, the squeeze), which ``pinch`` chooses.

    The grasp as evaluated (its reliability measured by bench/bench_pinch.py and
    bench/bench_pinch_perturb.py): started above the pre-slide pose (the arm's free move from
    its park pose touches nothing), 4 cm above it, descending at 5 cm/s, sliding at 5 cm/s,
    closing as sim_robot's modes do, lifting 30 cm at 25 cm/s (each Cartesian move eased to
    rest), 0.1 s settling after each move, held 0.3 s before judging. Descending at 10 cm/s
    the servos were still up to 8 mm off the plan 0.1 s after the descent on 3 of 10 dropped
    cloths (the arm then reported blocked)."""

    # False: the arm is placed above the pre-slide pose, not moved there from its park pose
    start_from_park: bool = False
    # the descent's length: shorter than the 10 cm pre-grasp clearance of a free move
    # (sim_robot.grasp_settings.PREGRASP_HEIGHT_M), as the arm is placed there, not moved
    approach_height_m: float = setting(0.04, gt=0, flag="execution.approach_height_m")
    descend_speed_m_s: float = setting(0.05, gt=0, flag="execution.descend_speed_m_s")
    slide_speed_m_s: float = setting(0.05, gt=0, flag="execution.slide_speed_m_s")
    lift_speed_m_s: float = setting(0.25, gt=0, flag="execution.lift_speed_m_s")
    settle_s: float = setting(0.1, ge=0, flag="execution.settle_s")  # still after each move
    hold_s: float = setting(0.3, ge=0, flag="execution.hold_s")  # held after the lift

    def settings(self, pinch: str):
        """The executor's settings (``sim_robot.grasp_settings.ExecutionSettings``) for the
        pinch mode ``pinch``, with this table's values."""
        from sim_robot.grasp_settings import ATTACHED, FRICTION

        base = FRICTION if pinch == "friction" else ATTACHED
        return replace(base, **{f.name: getattr(self, f.name) for f in fields(self)})


@dataclass
class EvalGraspConfig:
    # "shipped" (the model in paintlabel.models), "oracle" (the simulator's ground truth), or
    # a paintlabel train run folder / model folder
    segmenter: str = SHIPPED
    task: Literal["edges", "corners"] = "edges"
    methods: str = "all"  # "all" (every method that does the task) or "ours,canny-depth,..."
    trials: int = setting(3, ge=1)
    attempts: int = setting(10, ge=1)  # per trial and method
    seed: int = 0
    workers: int = setting(1, ge=1)
    engine: Literal["processes", "ray"] = "processes"
    out: Path | None = None  # default datasets/sim/eval/<segmenter>-<task>
    rrd: bool = False  # each attempt in Rerun: OUT/rrd/trial-T-attempt-A.rrd
    resume: bool = False
    overwrite: bool = False
    # what holds the cloth in the lift: "attached" (the SoftGym-style fallback: the cloth
    # between the closed pads follows them; every published figure and pipeline) or
    # "friction" (pads and friction alone, physical, about 3 times slower). A top-level key,
    # not part of ``execution``: it is the one execution choice users make, and what the
    # rows' pinch_mode and results.md name
    pinch: Literal["friction", "attached"] = "attached"
    # the arm's motions ([execution] table; see ExecutionConfig)
    execution: ExecutionConfig = field(default_factory=ExecutionConfig)
    replan: bool = True  # an unreachable grasp is re-planned once with the next-best one
    cloth_size_m: float = setting(0.305, gt=0, flag="--cloth-size")
    cloth_color: str = "#ECECE8"
    # Pa: the cloth's Young's modulus (sim_robot.cloth: the measured cotton's, 3.57e7)
    cloth_young: float = setting(MEASURED_YOUNG_PA, gt=0)
    # 25 per side (1.27 cm apart): the coarsest cloth whose dropped look is not told apart
    # from the 33-vertex one's by its heights and lies within 8 % of its coverage (30 seeded
    # drops each, bench/bench_cloth_convergence.py, docs/grasp_evaluation.md); 17 lies
    # 2.5 times as high. No resolution meets the 10 %-on-every-measure rule, and 33
    # costs 110 s a drop on one core. A 2.5 cm grid (simulate's 13) cannot fold less than
    # 2.5 cm of cloth, below the paper's 2 cm rule
    vertices: int = setting(25, ge=MIN_VERTICES, le=MAX_VERTICES)
    # where the Kinect is and what the baselines see: "authors" (their camera's distance, the
    # table 0.606 m from the color camera, and their baselines' input: depth registered into
    # the 720p color camera, their crop; paintlabel/eval_grasp/authors_view.py) or
    # "recordings" (paintlabel simulate's rig, 0.7 m, every method on the depth camera's
    # pixels: the evaluation before issue 24, every figure under docs/eval/). Ours and the
    # ablations see the depth camera's pixels either way (the segmenter's input)
    rig: Literal["authors", "recordings"] = "authors"
    # MuJoCo's sleeping islands (sim_robot.config.SLEEP_TOLERANCE_M_S): a dropped cloth at rest
    # is not simulated until the arm touches it. False: the cloth is stepped all along (the
    # evaluation before issue 24's profile; the same physics up to what a still cloth does)
    sleep: bool = True
    progress: bool = True

    @property
    def out_dir(self) -> Path:
        """``out``, else ``datasets/sim/eval/<segmenter>-<task>``."""
        return Path(self.out) if self.out is not None else self.out_in(DEFAULT_WORKSPACE)

    def out_in(self, workspace_dir: Path, table: str | None = None) -> Path:
        """Its folder in a workspace: ``eval/<segmenter>-<task>`` (a segmenter folder: its
        name; a pipeline table named other than ``eval-grasp``: ``eval/<table>``)."""
        segmenter = Path(self.segmenter).name if self.segmenter not in (ORACLE, SHIPPED) \
            else self.segmenter
        return eval_in(workspace_dir, table or f"{segmenter}-{self.task}")

    def method_list(self) -> list[str]:
        from paintlabel.grasp.registry import METHODS, method_names

        if self.methods.strip() == "all":
            return [name for name, method in METHODS.items() if self.task in method.tasks]
        try:
            names = method_names(self.methods)
        except ValueError as exc:
            raise PaintlabelError(f"--methods: {exc}") from None
        wrong = [name for name in names if self.task not in METHODS[name].tasks]
        if wrong:
            verb = "does" if len(wrong) == 1 else "do"
            raise PaintlabelError(f"--methods: {', '.join(wrong)} {verb} not do {self.task} "
                                  f"(only {', '.join(METHODS[wrong[0]].tasks)})")
        if len(set(names)) != len(names):
            raise PaintlabelError("--methods names a method twice")
        return names

    def validate(self) -> None:
        """One clear line for the first nonsense setting; nothing has been written yet."""
        check_bounds(self)
        if self.engine == "ray":  # found missing here, not after a progress bar or output
            require_ray("ray.util")
        if self.resume and self.overwrite:
            raise PaintlabelError("--resume and --overwrite exclude each other")
        self.method_list()
        from paintlabel.simulate.config import parse_color

        parse_color(self.cloth_color)
        problems = self.scene_config().validate()
        if problems:
            raise PaintlabelError(problems[0])
        if self.segmenter not in (ORACLE, SHIPPED) and not Path(self.segmenter).is_dir():
            raise PaintlabelError("--segmenter is not oracle, shipped or a folder",
                                  self.segmenter)
        out = self.out_dir
        if out.exists() and not out.is_dir():
            raise PaintlabelError("exists and is not a folder", out)
        if out.exists() and any(out.iterdir()) and not (self.resume or self.overwrite):
            raise PaintlabelError("exists (use --resume to continue it or --overwrite to "
                                  "replace it)", out)
        from sim_robot.gl import check_gl

        check_gl()  # the attempts render what the camera sees

    def execution_settings(self):
        """What ``sim_robot.grasp_execution.execute_grasp`` runs each grasp with."""
        return self.execution.settings(self.pinch)

    def scene_config(self):
        from paintlabel.eval_grasp.authors_view import RIGS
        from paintlabel.simulate.config import parse_color
        from sim_robot.cloth import ClothConfig
        from sim_robot.config import SLEEP_TOLERANCE_M_S, SceneConfig

        cloth = ClothConfig(side_m=self.cloth_size_m, vertices=self.vertices,
                            young=self.cloth_young)
        return SceneConfig(cloth=cloth, paint=None, cloth_rgb=parse_color(self.cloth_color),
                           rig=RIGS[self.rig](),
                           sleep_tolerance_m_s=SLEEP_TOLERANCE_M_S if self.sleep else None)

    @property
    def authors_view(self) -> bool:
        """The baselines run on the authors' input (see ``rig``)."""
        return self.rig == "authors"

    def fingerprint(self) -> dict:
        """What decides the attempts' results: a resumed run must match it (workers, engine,
        rrd, progress and the output flags do not change a result)."""
        from paintlabel.config import result_settings

        # the output folder is where the results go, not what they are
        return result_settings(self, also=("out",))
