"""Azure Kinect recordings without the SDK: EBML/Matroska reading and writing, the SDK's
capture pairing, image formats and modes."""

from paintlabel.k4a.mkv_writer import K4ARecordingWriter, RecordingLayout
from paintlabel.k4a.recording import CaptureRef, K4ARecording, RecordingInfo, open_recording

__all__ = ["CaptureRef", "K4ARecording", "K4ARecordingWriter", "RecordingInfo",
           "RecordingLayout", "open_recording"]
