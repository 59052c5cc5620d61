"""The depth camera's pose travels simulate -> extract -> label, so ``paintlabel grasp`` gives
world-frame grasp poses on a simulated dataset (world: z up, table top at z = 0, metres)."""

import json
import shutil

import numpy as np
import pyarrow.parquet as pq

from paintlabel.grasp.dataset import camera_of, split_shards
from schemas.labels import SPLITS
from sim_robot.config import SceneConfig
from tests.helpers import run_cli


def captures(dataset):
    """(split, index within the split, capture_index) of every row."""
    for split in SPLITS:
        shards, _ = split_shards(dataset, split)
        indices = pq.read_table(shards, columns=["capture_index"])["capture_index"]
        for index, capture_index in enumerate(indices.to_pylist()):
            yield split, index, capture_index


def test_grasp_prints_world_poses_on_the_table(simulated_dataset, tmp_path):
    truth = pq.read_table(simulated_dataset.parent / "recordings" / "sim.truth.parquet",
                          columns=["capture_index", "vertex_xyz"]).to_pylist()
    vertices = {r["capture_index"]: np.reshape(r["vertex_xyz"], (-1, 3)) for r in truth}
    _, metadata = split_shards(simulated_dataset, "train")
    pose = np.array(metadata["recordings"]["sim"]["camera_pose"])
    np.testing.assert_allclose(pose[:3, 3], [0.0, 0.0, 0.7])  # 0.7 m above the table
    np.testing.assert_allclose(pose[:3, 2], [0.0, 0.0, -1.0])  # looking straight down
    # the captures where the cloth lies on the table (each segment starts flat)
    flat = [(split, index, capture) for split, index, capture in captures(simulated_dataset)
            if vertices[capture][:, 2].max() < 0.1]
    assert flat
    half = SceneConfig().workspace_m / 2
    for split, index, capture in flat:
        result = run_cli("grasp", simulated_dataset, "--split", split, "--index", index,
                         "--out", tmp_path / "fig.png", "--overwrite")
        assert result.returncode == 0, result.stderr
        body = json.loads(result.stdout)
        assert body["capture_index"] == capture and body["found"], body
        poses = body["poses"]
        point = np.array(poses["point"])
        assert -0.01 <= point[2] <= 0.1, point  # on the table top, under 10 cm of cloth
        assert (np.abs(point[:2]) <= half).all(), point  # inside the workspace
        # on the cloth: within one vertex spacing (30.5 cm / 12) of the true mesh
        assert np.linalg.norm(vertices[capture] - point, axis=1).min() < 0.03, point
        pregrasp = np.array(poses["pregrasp"])
        np.testing.assert_allclose(pregrasp[:3, 3], point + [0, 0, 0.10], atol=1e-6)
        np.testing.assert_allclose(pregrasp[:3, 2], [0, 0, -1], atol=1e-6)  # top-down
        assert abs(poses["direction"][2]) < 1e-9  # the slide is horizontal


def test_without_a_camera_pose_there_are_no_poses(simulated_dataset, tmp_path):
    _, metadata = split_shards(simulated_dataset, "train")
    assert camera_of(metadata, "sim").camera_to_world is not None
    # the same dataset as a real recording's would be: no camera_pose (unknown)
    unposed = tmp_path / "labels"
    shutil.copytree(simulated_dataset, unposed)
    for shard in (unposed / "data").glob("*.parquet"):
        table = pq.read_table(shard)
        schema_metadata = dict(table.schema.metadata)
        body = json.loads(schema_metadata[b"paintlabel"])
        del body["recordings"]["sim"]["camera_pose"]
        schema_metadata[b"paintlabel"] = json.dumps(body).encode()
        pq.write_table(table.replace_schema_metadata(schema_metadata), shard)
    _, metadata = split_shards(unposed, "train")
    camera = camera_of(metadata, "sim")
    assert camera is not None and camera.camera_to_world is None
    result = run_cli("grasp", unposed, "--split", "train", "--index", "0", "--out",
                     tmp_path / "fig.png")
    assert result.returncode == 0, result.stderr
    body = json.loads(result.stdout)
    assert body["found"] and "poses" not in body  # as before: pixel and direction only


def test_the_grasp_point_is_on_the_cloths_surface_not_the_table(simulated_dataset, tmp_path):
    """Issue 23: the README said the point "comes out on the table top"; it is where the depth
    camera saw the cloth, so its z is the cloth's height there (0.067 m in the issue's capture;
    up to 0.24 m here, where a hand holds the cloth up)."""
    from paintlabel.grasp.config import GraspConfig
    from paintlabel.grasp.stage import run
    from tests.conftest import REPO

    truth = pq.read_table(simulated_dataset.parent / "recordings" / "sim.truth.parquet",
                          columns=["capture_index", "vertex_xyz"]).to_pylist()
    vertices = {r["capture_index"]: np.reshape(r["vertex_xyz"], (-1, 3)) for r in truth}
    heights = []
    for split, index, capture in captures(simulated_dataset):
        body = run(GraspConfig(dataset=simulated_dataset, split=split, index=index,
                               out=tmp_path / "fig.png", overwrite=True)).body
        if not body["found"]:
            continue
        point = np.array(body["poses"]["point"])
        # on the cloth: within about one vertex spacing (30.5 cm / 12) of the true mesh
        assert np.linalg.norm(vertices[capture] - point, axis=1).min() < 0.02, point
        heights.append(point[2])
    assert len(heights) >= 6 and max(heights) > 0.1  # the cloth's height, not the table's 0
    readme = (REPO / "README.md").read_text()
    grasp = readme.split("### `paintlabel grasp", 1)[1].split("\n### ", 1)[0]
    assert "on the table top" not in grasp
    assert "on the cloth's surface" in " ".join(grasp.split())
