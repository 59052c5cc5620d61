"""Dump what the Azure Kinect SDK's own playback returns for a recording, as JSON lines.

Run with a Python that has ``pyk4a`` (``pyk4a-bundle`` ships the SDK's native playback
libraries; it needs numpy < 2, so it lives in its own virtual environment):

    /path/to/k4a-venv/bin/python tests/oracle/k4a_sdk_dump.py REC.mkv > sdk.jsonl

The first line describes the recording; then one line per capture with each image's device
timestamp and the SHA-256 of its buffer (depth/IR as little-endian uint16, as the SDK hands
them out; color exactly as returned: MJPG bytes, NV12/YUY2/BGRA raw). paintlabel's tests
compare this with their own reading (tests/oracle/test_against_sdk.py).
"""

import hashlib
import json
import sys

import numpy as np
from pyk4a import PyK4APlayback


def digest(array):
    if array is None:
        return None
    return hashlib.sha256(np.ascontiguousarray(array).tobytes()).hexdigest()


def main(path):
    playback = PyK4APlayback(path)
    playback.open()
    config = playback.configuration
    print(json.dumps({
        "calibration_sha256": hashlib.sha256(playback.calibration_raw.encode()).hexdigest(),
        "color_resolution": int(config["color_resolution"]),
        "depth_mode": int(config["depth_mode"]),
        "camera_fps": int(config["camera_fps"]),
        "depth_delay_off_color_usec": int(config["depth_delay_off_color_usec"]),
        "start_timestamp_offset_usec": int(config["start_timestamp_offset_usec"]),
    }))
    while True:
        try:
            capture = playback.get_next_capture()
        except EOFError:
            break
        row = {}
        for key in ("color", "depth", "ir"):
            image = getattr(capture, key)
            row[key] = None if image is None else {
                "timestamp_us": int(getattr(capture, f"{key}_timestamp_usec")),
                "sha256": digest(image.astype("<u2") if key != "color" else image),
            }
        print(json.dumps(row))
    playback.close()


if __name__ == "__main__":
    main(sys.argv[1])
