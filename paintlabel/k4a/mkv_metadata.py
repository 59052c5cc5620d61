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


def parse_tracks(data: bytes) -> list[TrackInfo]:
    tracks = []
    for child_id, start, end in iter_children(data):
        if child_id != ids.TRACK_ENTRY:
            continue
        values: dict[int, bytes] = {}
        width = height = 0
        for entry_id, s, e in iter_children(data, start, end):
            if entry_id == ids.VIDEO:
                for video_id, vs, ve in iter_children(data, s, e):
                    if video_id == ids.PIXEL_WIDTH:
                        width = decode_uint(data[vs:ve])
                    elif video_id == ids.PIXEL_HEIGHT:
                        height = decode_uint(data[vs:ve])
            else:
                values[entry_id] = data[s:e]
        tracks.append(
            TrackInfo(
                number=decode_uint(values.get(ids.TRACK_NUMBER, b"")),
                uid=decode_uint(values.get(ids.TRACK_UID, b"")),
                name=decode_string(values.get(ids.TRACK_NAME, b"")),
                track_type=decode_uint(values.get(ids.TRACK_TYPE, b"")),
                codec_id=decode_string(values.get(ids.CODEC_ID, b"")),
                codec_private=bytes(values.get(ids.CODEC_PRIVATE, b"")),
                default_duration_ns=decode_uint(values.get(ids.DEFAULT_DURATION, b"")),
                width=width,
                height=height,
            )
        )
    return tracks


def parse_tags(data: bytes) -> list[Tag]:
    """Each Tag with its first SimpleTag, the one the SDK looks at."""
    tags = []
    for child_id, start, end in iter_children(data):
        if child_id != ids.TAG:
            continue
        target_type, track_uid, attachment_uid = "", 0, 0
        simple: tuple[str, str] | None = None
        for tag_child, s, e in iter_children(data, start, end):
            if tag_child == ids.TARGETS:
                for target_child, ts, te in iter_children(data, s, e):
                    if target_child == ids.TARGET_TYPE:
                        target_type = decode_string(data[ts:te])
                    elif target_child == ids.TAG_TRACK_UID:
                        track_uid = decode_uint(data[ts:te])
                    elif target_child == ids.TAG_ATTACHMENT_UID:
                        attachment_uid = decode_uint(data[ts:te])
            elif tag_child == ids.SIMPLE_TAG and simple is None:
                name = value = ""
                for simple_child, ss, se in iter_children(data, s, e):
                    if simple_child == ids.TAG_NAME:
                        name = decode_string(data[ss:se])
                    elif simple_child == ids.TAG_STRING:
                        value = decode_string(data[ss:se])
                simple = (name, value)
        if simple is not None:
            tags.append(Tag(simple[0], simple[1], target_type, track_uid, attachment_uid))
    return tags


def parse_attachments(data: bytes) -> list[Attachment]:
    attachments = []
    for child_id, start, end in iter_children(data):
        if child_id != ids.ATTACHED_FILE:
            continue
        name = mime = ""
        uid = 0
        payload = b""
        for file_child, s, e in iter_children(data, start, end):
            if file_child == ids.FILE_NAME:
                name = decode_string(data[s:e])
            elif file_child == ids.FILE_MIME_TYPE:
                mime = decode_string(data[s:e])
            elif file_child == ids.FILE_UID:
                uid = decode_uint(data[s:e])
            elif file_child == ids.FILE_DATA:
                payload = bytes(data[s:e])
        attachments.append(Attachment(name, mime, uid, payload))
    return attachments
