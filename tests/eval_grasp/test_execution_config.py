"""The evaluation's ``[execution]`` table: its defaults are the grasp as evaluated before it
existed (so no row changes), a config file sets it as a sub-table, it is part of the resume
check, and the pinch defaults to the mode every published figure used."""

import json
from dataclasses import replace

import pytest

from paintlabel.config import check_bounds, from_table
from paintlabel.errors import PaintlabelError
from paintlabel.eval_grasp.config import EvalGraspConfig, ExecutionConfig
from paintlabel.eval_grasp.stage import _manifest, _prepare
from sim_robot.grasp_settings import ATTACHED, FRICTION


@pytest.mark.parametrize("pinch, base", [("attached", ATTACHED), ("friction", FRICTION)])
def test_the_defaults_are_the_grasp_as_it_was_evaluated(pinch, base):
    # the values execution_settings() hard-coded before the table (the rows depend on them)
    before = replace(base, start_from_park=False, approach_height_m=0.04,
                     descend_speed_m_s=0.05, slide_speed_m_s=0.05, lift_speed_m_s=0.25,
                     settle_s=0.1, hold_s=0.3)
    assert EvalGraspConfig(pinch=pinch).execution_settings() == before


def test_the_pinch_defaults_to_attached_as_every_pipeline_and_figure():
    assert EvalGraspConfig().pinch == "attached"
    assert EvalGraspConfig().execution_settings().mode == "attached"


def test_a_config_file_sets_the_execution_table():
    config = from_table(EvalGraspConfig, {"pinch": "friction", "execution": {"hold_s": 0.5}})
    assert config.execution == ExecutionConfig(hold_s=0.5)
    settings = config.execution_settings()
    assert settings.hold_s == 0.5 and settings.mode == "friction"
    assert settings.grasp_timestep_s == FRICTION.grasp_timestep_s  # the mode's own, kept
    with pytest.raises(PaintlabelError, match="execution.descend_speed"):
        from_table(EvalGraspConfig, {"execution": {"descend_speed": 0.1}})


def test_a_bad_execution_value_names_its_key():
    config = EvalGraspConfig(execution=ExecutionConfig(settle_s=-1.0))
    with pytest.raises(PaintlabelError, match="execution.settle_s"):
        check_bounds(config)


def test_the_execution_table_is_part_of_the_resume_check(tmp_path):
    base = EvalGraspConfig(segmenter="oracle", out=tmp_path / "eval")
    assert base.fingerprint()["execution"]["descend_speed_m_s"] == 0.05
    faster = replace(base, execution=ExecutionConfig(lift_speed_m_s=0.5))
    assert faster.fingerprint() != base.fingerprint()
    _prepare(base, _manifest(base, "oracle"))
    resumed = replace(faster, resume=True)
    with pytest.raises(PaintlabelError, match="execution"):
        _prepare(resumed, _manifest(resumed, "oracle"))


def test_an_output_from_before_the_table_resumes_with_its_defaults(tmp_path):
    config = EvalGraspConfig(segmenter="oracle", out=tmp_path / "eval")
    _prepare(config, _manifest(config, "oracle"))
    path = tmp_path / "eval" / "eval.json"
    manifest = json.loads(path.read_text())
    del manifest["settings"]["execution"]  # as written before the table existed
    path.write_text(json.dumps(manifest))
    resumed = replace(config, resume=True)
    _prepare(resumed, _manifest(resumed, "oracle"))  # no error: it ran with the defaults
    slower = replace(resumed, execution=ExecutionConfig(hold_s=1.0))
    with pytest.raises(PaintlabelError, match="execution"):
        _prepare(slower, _manifest(slower, "oracle"))
