"""``paintlabel extract``: an Azure Kinect recording to ``frames/1`` Parquet shards."""

from paintlabel.extract.config import ExtractConfig
from paintlabel.extract.encode import RawCapture, encode_capture
from paintlabel.extract.stage import ExtractSummary, extract

__all__ = ["ExtractConfig", "ExtractSummary", "RawCapture", "encode_capture", "extract"]
