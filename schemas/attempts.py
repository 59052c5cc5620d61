"""``attempts/2``: one row per grasp attempt of ``paintlabel eval-grasp``.

Written as ``OUT/attempts.parquet``, sorted by trial, attempt and method (the registry's order).
An attempt is (method, trial, attempt): every method of one (trial, attempt) grasps the same
dropped cloth. Poses are world-frame 4 x 4 matrices of the gripper's tool centre point,
flattened row-major; points and directions world metres (z up, table top z = 0); UV is the
flat cloth's coordinate in metres from a corner. ``pinched_uv`` lists (u, v) pairs of where
the pads' inner faces touched the cloth after the lift (for cloth the attached fallback
carried: at the end of the close); ``pinched_pad`` which pad touched each
(0: +x jaw, 1: -x jaw); ``pinched_local`` where each touch was in the grasp frame (x, y, z
triples: x the closing line, y across the pads' width, z along the fingers), so the judge can
tell a touch directly across from one on the other pad; ``between_vertices`` the grid vertices
lying between the pads. ``attempts/1`` is the same without ``pinched_local``: such rows are
judged from UV alone (``paintlabel.eval_grasp.judge``), and ``rejudge`` reads them.
Timings are wall seconds and vary between runs; everything else is a
function of the run's settings and seed.
"""

from __future__ import annotations

import pyarrow as pa

from schemas.contract import Contract

_F64 = pa.float64()

ATTEMPTS_V1 = Contract(
    name="attempts",
    version=1,
    fields=(
        pa.field("method", pa.string(), nullable=False),
        pa.field("task", pa.string(), nullable=False),
        pa.field("trial", pa.int32(), nullable=False),
        pa.field("attempt", pa.int32(), nullable=False),
        pa.field("seed", pa.int64(), nullable=False),  # the run's --seed
        pa.field("method_seed", pa.int64(), nullable=False),  # what a random method drew from
        pa.field("segmenter", pa.string(), nullable=False),  # oracle, shipped:<name> or a path
        pa.field("pinch_mode", pa.string(), nullable=False),  # friction or attached (asked)
        pa.field("held_by", pa.string()),  # what held the cloth in the lift, when it was lifted
        pa.field("found", pa.bool_(), nullable=False),
        pa.field("reason", pa.string()),  # why there was no grasp
        pa.field("replanned", pa.bool_(), nullable=False),  # the first choice was unreachable
        pa.field("u", pa.int32()),
        pa.field("v", pa.int32()),
        pa.field("alpha", _F64),  # image direction, radians from +x toward +y
        pa.field("uncertainty", _F64),  # ours; null for methods without one
        pa.field("grasp_point", pa.list_(_F64)),  # (3,)
        pa.field("slide_direction", pa.list_(_F64)),  # (3,)
        pa.field("pre_slide", pa.list_(_F64)),  # (16,)
        pa.field("post_slide", pa.list_(_F64)),  # (16,)
        pa.field("chosen_uv", pa.list_(_F64)),  # (2,) the flat-cloth point under grasp_point
        pa.field("chosen_off_cloth_m", _F64),  # how far grasp_point was from the cloth
        pa.field("status", pa.string()),  # execution: lifted, tangled, dropped, missed, ...
        pa.field("problem", pa.string()),  # what made it unreachable, blocked or unstable
        pa.field("success", pa.bool_(), nullable=False),
        pa.field("cause", pa.string()),  # misdetection, grasp error, no grasp, unreachable,
        # unstable (null for a success)
        pa.field("detail", pa.string(), nullable=False),
        pa.field("layers", pa.int32(), nullable=False),
        pa.field("reach_m", _F64),
        pa.field("fold_m", _F64),
        pa.field("chosen_m", _F64),
        pa.field("pinched_uv", pa.list_(_F64), nullable=False),
        pa.field("pinched_pad", pa.list_(pa.int32()), nullable=False),
        # cloth vertices (row-major grid index) lying between the pads after the lift
        pa.field("between_vertices", pa.list_(pa.int32()), nullable=False),
        pa.field("drop_tries", pa.int32(), nullable=False),
        pa.field("simulated_s", _F64, nullable=False),
        pa.field("drop_wall_s", _F64, nullable=False),  # shared by the methods of an attempt
        pa.field("select_wall_s", _F64, nullable=False),
        pa.field("execute_wall_s", _F64, nullable=False),
    ),
)

ATTEMPTS_V2 = Contract(
    name="attempts",
    version=2,
    fields=ATTEMPTS_V1.fields + (pa.field("pinched_local", pa.list_(_F64), nullable=False),),
)

TIMING_COLUMNS = ("drop_wall_s", "select_wall_s", "execute_wall_s")
