"""A streaming Matroska demuxer for Azure Kinect recordings.

The file is never loaded whole: the top-level structure is found by walking element
headers with ``os.pread``, small metadata elements (Info, Tracks, Tags, Attachments) are
parsed in memory, and blocks are yielded as references (offset, size) whose payload the
caller reads when it needs it. Memory use therefore does not grow with recording length.

Damage is handled the way a user wants: anything wrong *before* the first cluster (not
EBML, not Matroska, broken Tracks) is an error; a file that ends early or turns to garbage
*inside* the clusters keeps every complete block before the fault and reports how many
bytes were lost (``MatroskaFile.damage``).
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

from paintlabel.errors import RecordingError
from paintlabel.k4a import matroska_ids as ids
from paintlabel.k4a.ebml import (
    UNKNOWN_SIZE,
    EbmlError,
    decode_string,
    decode_uint,
    iter_children,
    read_element_size,
    read_header,
    vint_length,
)
from paintlabel.k4a.mkv_metadata import (
    Attachment,
    Tag,
    TrackInfo,
    parse_attachments,
    parse_info,
    parse_tags,
    parse_tracks,
)

# Metadata elements are small (the calibration attachment is ~10 kB); a larger size is a
# corrupt length field, and reading it would only waste memory.
MAX_METADATA_BYTES = 64 << 20
# libmatroska's default, used only when a recording has no Info element (k4arecorder writes
# its Info last, so a recording cut off while recording has none; it always uses 1 µs).
K4A_TIMECODE_SCALE_NS = 1000

# what a recording is, for every "not a recording" message: what is accepted, what makes one
RECORDING_HINT = "an Azure Kinect recording is a .mkv from k4arecorder or paintlabel simulate"


@dataclass(frozen=True)
class BlockRef:
    """One frame of one track: where its payload lies in the file and when it was taken."""

    track_number: int
    timestamp_ns: int  # (cluster timecode + block timecode) * TimecodeScale
    offset: int
    size: int
    frame_count: int  # > 1 only for laced blocks (IMU); image tracks have 1


@dataclass
class Damage:
    """Where a damaged recording stops being readable."""

    at_byte: int
    lost_bytes: int
    reason: str


@dataclass
class MatroskaFile:
    path: Path
    file_size: int
    timecode_scale: int = K4A_TIMECODE_SCALE_NS
    has_info: bool = False
    tracks: list[TrackInfo] = field(default_factory=list)
    tags: list[Tag] = field(default_factory=list)
    attachments: list[Attachment] = field(default_factory=list)
    clusters: list[tuple[int, int]] = field(default_factory=list)  # (data start, data end)
    damage: Damage | None = None
    _fd: int = -1

    # -- reading -------------------------------------------------------------------------
    def read(self, offset: int, size: int) -> bytes:
        data = os.pread(self._fd, size, offset)
        if len(data) != size:
            raise RecordingError(f"short read at byte {offset}", self.path)
        return data

    def close(self) -> None:
        if self._fd >= 0:
            os.close(self._fd)
            self._fd = -1

    def __enter__(self) -> MatroskaFile:
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def iter_blocks(self) -> Iterator[BlockRef]:
        """Every SimpleBlock / Block of every track, in file order (the SDK's order)."""
        for start, end in self.clusters:
            yield from self._cluster_blocks(start, end)

    def cluster_timecode(self, index: int) -> int | None:
        """The Timecode of cluster ``index`` (a cheap look at its first children), if readable."""
        start, end = self.clusters[index]
        pos = start
        try:
            while pos < end:
                header = self._header(pos, end)
                if header is None or header[1] == UNKNOWN_SIZE:
                    return None
                element_id, size, header_len = header
                if element_id == ids.CLUSTER_TIMECODE and size <= 8:
                    return decode_uint(self.read(pos + header_len, size))
                if element_id not in (ids.CRC32, ids.VOID):
                    return None  # the timecode comes first, after an optional CRC-32
                pos += header_len + size
        except (EbmlError, RecordingError):
            return None
        return None

    # -- internals -----------------------------------------------------------------------
    def _note_damage(self, at: int, reason: str, end: int | None = None) -> None:
        if self.damage is None:
            lost = (end if end is not None and end > self.file_size else self.file_size) - at
            self.damage = Damage(at_byte=at, lost_bytes=max(lost, 0), reason=reason)

    def _header(self, pos: int, limit: int) -> tuple[int, int, int] | None:
        """(id, size, header length) at ``pos``, or None if the header itself is cut."""
        chunk = os.pread(self._fd, min(12, max(limit - pos, 0)), pos)
        try:
            return read_header(chunk, 0)
        except EbmlError:
            if len(chunk) < 12 and chunk and _header_incomplete(chunk):
                return None
            raise

    def _cluster_blocks(self, start: int, end: int) -> Iterator[BlockRef]:
        cluster_timecode: int | None = None
        pos = start
        while pos < end:
            try:
                header = self._header(pos, end)
            except EbmlError as exc:
                self._note_damage(pos, f"corrupt cluster data ({exc})")
                return
            if header is None:
                self._note_damage(pos, "recording ends inside a cluster")
                return
            element_id, size, header_len = header
            if size == UNKNOWN_SIZE:
                self._note_damage(pos, "element of unknown size inside a cluster")
                return
            data_start = pos + header_len
            data_end = data_start + size
            if data_end > self.file_size:
                self._note_damage(pos, "recording ends inside a block", data_end)
                return
            if element_id == ids.CLUSTER_TIMECODE:
                cluster_timecode = decode_uint(self.read(data_start, size))
            elif element_id in (ids.SIMPLE_BLOCK, ids.BLOCK_GROUP):
                if cluster_timecode is None:
                    self._note_damage(pos, "block before the cluster timecode")
                    return
                try:
                    block = self._block(element_id, data_start, data_end, cluster_timecode)
                except EbmlError as exc:
                    self._note_damage(pos, f"corrupt block ({exc})")
                    return
                if block is not None:
                    yield block
            pos = data_end

    def _block(self, element_id: int, start: int, end: int, cluster_timecode: int):
        if element_id == ids.BLOCK_GROUP:
            # A BlockGroup wraps one Block (plus durations, references); find the Block.
            pos = start
            while pos < end:
                header = self._header(pos, end)
                if header is None or header[1] == UNKNOWN_SIZE:
                    raise EbmlError("broken BlockGroup")
                child_id, size, header_len = header
                if pos + header_len + size > end:
                    raise EbmlError("Block runs past its BlockGroup")
                if child_id == ids.BLOCK:
                    return self._block(ids.SIMPLE_BLOCK, pos + header_len, pos + header_len + size,
                                       cluster_timecode)
                pos += header_len + size
            return None
        head = os.pread(self._fd, min(12, end - start), start)
        track_len = vint_length(head[0]) if head else 0
        if track_len == 0 or track_len > 8 or len(head) < track_len + 3:
            raise EbmlError("block header too short")
        track_number, _ = read_element_size(head, 0)
        relative = int.from_bytes(head[track_len : track_len + 2], "big", signed=True)
        flags = head[track_len + 2]
        frames_start = start + track_len + 3
        frame_count = 1
        if flags & 0x06:
            # Laced: only the IMU track uses lacing; its frame count is the next byte + 1.
            frame_count = head[track_len + 3] + 1 if len(head) > track_len + 3 else 0
        timestamp_ns = (cluster_timecode + relative) * self.timecode_scale
        return BlockRef(track_number, timestamp_ns, frames_start, end - frames_start, frame_count)


def _header_incomplete(chunk: bytes) -> bool:
    """True when ``chunk`` is the start of a valid header that was cut by the end of data."""
    try:
        id_len = vint_length(chunk[0])
        if len(chunk) < id_len + 1:
            return id_len <= 4
        size_len = vint_length(chunk[id_len])
        return len(chunk) < id_len + size_len
    except EbmlError:
        return False


def open_matroska(path: str | Path) -> MatroskaFile:
    """Open and index a Matroska file; raises RecordingError with one clear line."""
    path = Path(path)
    if path.is_dir():
        raise RecordingError("is a directory, not a recording", path)
    try:
        fd = os.open(path, os.O_RDONLY)
    except FileNotFoundError:
        raise RecordingError("no such file", path) from None
    except IsADirectoryError:
        raise RecordingError("is a directory, not a recording", path) from None
    except OSError as exc:
        raise RecordingError(f"cannot open ({exc.strerror})", path) from None
    mkv = MatroskaFile(path=path, file_size=os.fstat(fd).st_size, _fd=fd)
    try:
        _index(mkv)
    except RecordingError:
        mkv.close()
        raise
    except EbmlError as exc:
        mkv.close()
        raise RecordingError(f"corrupt Matroska structure ({exc})", path) from None
    return mkv


def _index(mkv: MatroskaFile) -> None:
    path = mkv.path
    if mkv.file_size == 0:
        raise RecordingError(f"empty file, not a recording ({RECORDING_HINT})", path)
    head = os.pread(mkv._fd, 4, 0)
    if head != ids.EBML.to_bytes(4, "big"):
        raise RecordingError(f"not a Matroska file: no EBML header ({RECORDING_HINT})", path)
    header = mkv._header(0, mkv.file_size)
    if header is None:
        raise RecordingError(f"not a Matroska file: EBML header is cut off ({RECORDING_HINT})",
                             path)
    _, size, header_len = header
    if size == UNKNOWN_SIZE or header_len + size > mkv.file_size or size > 4096:
        raise RecordingError(f"not a Matroska file: broken EBML header ({RECORDING_HINT})", path)
    _check_doc_type(mkv.read(header_len, size), path)

    pos = header_len + size
    segment = None
    while pos < mkv.file_size:
        header = mkv._header(pos, mkv.file_size)
        if header is None:
            break
        element_id, size, header_len = header
        if element_id == ids.SEGMENT:
            segment = (pos + header_len, size)
            break
        if size == UNKNOWN_SIZE:
            break
        pos += header_len + size
    if segment is None:
        raise RecordingError("Matroska file without a Segment (no recording data)", path)
    _index_segment(mkv, *segment)


def _check_doc_type(data: bytes, path: Path) -> None:
    doc_type, read_version = "", 1
    for child_id, start, end in iter_children(data):
        if child_id == ids.DOC_TYPE:
            doc_type = decode_string(data[start:end])
        elif child_id == ids.DOC_TYPE_READ_VERSION:
            read_version = decode_uint(data[start:end])
    if doc_type != "matroska":
        raise RecordingError(f"EBML DocType is {doc_type!r}, not 'matroska'", path)
    if read_version > 2:
        # the SDK's reader refuses these too
        raise RecordingError(f"Matroska DocTypeReadVersion {read_version} > 2 is not supported",
                             path)


def _index_segment(mkv: MatroskaFile, start: int, size: int) -> None:
    path = mkv.path
    if size == UNKNOWN_SIZE:
        end = mkv.file_size
    else:
        end = start + size
        if end > mkv.file_size:
            mkv._note_damage(mkv.file_size,
                             "the file is truncated (shorter than its Segment declares)", end)
            end = mkv.file_size
    pos = start
    while pos < end:
        try:
            header = mkv._header(pos, end)
        except EbmlError as exc:
            if not mkv.clusters:
                raise RecordingError(f"corrupt Matroska structure at byte {pos} ({exc})",
                                     path) from None
            mkv._note_damage(pos, f"corrupt data at byte {pos} ({exc})")
            return
        if header is None:
            mkv._note_damage(pos, "recording ends inside an element header")
            return
        element_id, size, header_len = header
        data_start = pos + header_len
        if size == UNKNOWN_SIZE:
            if element_id != ids.CLUSTER:
                raise RecordingError(f"element 0x{element_id:X} of unknown size", path)
            data_end = _unknown_cluster_end(mkv, data_start, end)
        else:
            data_end = data_start + size
        if element_id == ids.CLUSTER:
            if data_end > end:
                mkv._note_damage(data_start, "recording ends inside a cluster", data_end)
            mkv.clusters.append((data_start, min(data_end, end)))
        elif element_id in _METADATA_PARSERS:
            if data_end > end or size > MAX_METADATA_BYTES:
                if not mkv.clusters and element_id in (ids.TRACKS, ids.INFO):
                    raise RecordingError("recording ends inside its track headers", path)
                mkv._note_damage(pos, "recording ends inside a metadata element", data_end)
                return
            try:
                _METADATA_PARSERS[element_id](mkv, mkv.read(data_start, size))
            except (EbmlError, IndexError, ValueError) as exc:
                what = _ELEMENT_NAMES[element_id]
                if mkv.clusters and element_id in (ids.TAGS, ids.ATTACHMENTS):
                    mkv._note_damage(pos, f"corrupt {what} after the clusters ({exc})")
                    return
                raise RecordingError(f"corrupt {what} element ({exc})", path) from None
        elif data_end > end and element_id not in ids.SEGMENT_CHILDREN:
            # an unknown id whose size runs off the end: garbage, not a real element
            if not mkv.clusters:
                raise RecordingError(f"corrupt Matroska structure at byte {pos}", path)
            mkv._note_damage(pos, f"corrupt data at byte {pos}")
            return
        pos = data_end
    if not mkv.has_info:
        mkv.timecode_scale = K4A_TIMECODE_SCALE_NS


def _unknown_cluster_end(mkv: MatroskaFile, pos: int, end: int) -> int:
    """A live-written cluster has no size: it ends where the next top-level element starts."""
    while pos < end:
        header = mkv._header(pos, end)
        if header is None:
            return end
        element_id, size, header_len = header
        if element_id in ids.SEGMENT_CHILDREN and element_id not in (ids.VOID, ids.CRC32):
            return pos
        if size == UNKNOWN_SIZE:
            return end
        pos += header_len + size
    return min(pos, max(end, pos))


def _apply_info(mkv: MatroskaFile, data: bytes) -> None:
    mkv.has_info = True
    scale = parse_info(data)
    if scale is not None:
        mkv.timecode_scale = scale


_METADATA_PARSERS = {
    ids.INFO: _apply_info,
    ids.TRACKS: lambda mkv, data: mkv.tracks.extend(parse_tracks(data)),
    ids.TAGS: lambda mkv, data: mkv.tags.extend(parse_tags(data)),
    ids.ATTACHMENTS: lambda mkv, data: mkv.attachments.extend(parse_attachments(data)),
}
_ELEMENT_NAMES = {ids.INFO: "Info", ids.TRACKS: "Tracks", ids.TAGS: "Tags",
                  ids.ATTACHMENTS: "Attachments"}
