"""The small metadata elements of a Matroska file (Info, Tracks, Tags, Attachments).

They are read whole into memory and parsed here; the cluster data stays in the file.
"""

from __future__ import annotations

from dataclasses import dataclass

from paintlabel.k4a import matroska_ids as ids
from paintlabel.k4a.ebml import decode_string, decode_uint, iter_children


@dataclass(frozen=True)
class TrackInfo:
    number: int
    uid: int
    name: str
    track_type: int
    codec_id: str
    codec_private: bytes
    default_duration_ns: int
    width: int
    height: int


@dataclass(frozen=True)
class Tag:
    """One Matroska Tag: its first SimpleTag (the one the SDK looks at) and its target."""

    name: str
    value: str
    target_type: str = ""
    track_uid: int = 0
    attachment_uid: int = 0


@dataclass(frozen=True)
class Attachment:
    name: str
    mime_type: str
    uid: int
    data: bytes


def parse_info(data: bytes) -> int | None:
    """The TimecodeScale of an Info element (None when it does not say)."""
    scale = None
    for child_id, start, end in iter_children(data):
        if child_id == ids.TIMECODE_SCALE:
            scale = decode_uint(data[start:end])
            if scale == 0:
                raise ValueError("TimecodeScale is 0")
    return scale


def _fields(data: bytes, start: int = 0, end: int | None = None) -> dict[int, bytes]:
    """The children of a master element by id (the first of each id, as the SDK's GetChild)."""
    fields: dict[int, bytes] = {}
    for child_id, child_start, child_end in iter_children(data, start, end):
        fields.setdefault(child_id, data[child_start:child_end])
    return fields


def _each(data: bytes, wanted_id: int):
    for child_id, start, end in iter_children(data):
        if child_id == wanted_id:
            yield _fields(data, start, end)


def parse_tracks(data: bytes) -> list[TrackInfo]:
    tracks = []
    for entry in _each(data, ids.TRACK_ENTRY):
        video = _fields(entry.get(ids.VIDEO, b""))
        tracks.append(TrackInfo(
            number=decode_uint(entry.get(ids.TRACK_NUMBER, b"")),
            uid=decode_uint(entry.get(ids.TRACK_UID, b"")),
            name=decode_string(entry.get(ids.TRACK_NAME, b"")),
            track_type=decode_uint(entry.get(ids.TRACK_TYPE, b"")),
            codec_id=decode_string(entry.get(ids.CODEC_ID, b"")),
            codec_private=bytes(entry.get(ids.CODEC_PRIVATE, b"")),
            default_duration_ns=decode_uint(entry.get(ids.DEFAULT_DURATION, b"")),
            width=decode_uint(video.get(ids.PIXEL_WIDTH, b"")),
            height=decode_uint(video.get(ids.PIXEL_HEIGHT, b"")),
        ))
    return tracks


def parse_tags(data: bytes) -> list[Tag]:
    """Each Tag with its first SimpleTag, the one the SDK looks at."""
    tags = []
    for tag in _each(data, ids.TAG):
        if ids.SIMPLE_TAG not in tag:
            continue
        simple = _fields(tag[ids.SIMPLE_TAG])
        targets = _fields(tag.get(ids.TARGETS, b""))
        tags.append(Tag(
            name=decode_string(simple.get(ids.TAG_NAME, b"")),
            value=decode_string(simple.get(ids.TAG_STRING, b"")),
            target_type=decode_string(targets.get(ids.TARGET_TYPE, b"")),
            track_uid=decode_uint(targets.get(ids.TAG_TRACK_UID, b"")),
            attachment_uid=decode_uint(targets.get(ids.TAG_ATTACHMENT_UID, b"")),
        ))
    return tags


def parse_attachments(data: bytes) -> list[Attachment]:
    return [Attachment(name=decode_string(attached.get(ids.FILE_NAME, b"")),
                       mime_type=decode_string(attached.get(ids.FILE_MIME_TYPE, b"")),
                       uid=decode_uint(attached.get(ids.FILE_UID, b"")),
                       data=bytes(attached.get(ids.FILE_DATA, b"")))
            for attached in _each(data, ids.ATTACHED_FILE)]
