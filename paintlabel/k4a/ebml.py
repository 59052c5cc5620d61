"""EBML, the binary container under Matroska: element ids, variable-length integers, elements.

Only what Azure Kinect recordings need. Reading works on byte strings (a cluster header, a
block header) so that the reader can fetch small pieces of a large file with ``os.pread``
and never hold the whole recording in memory. Writing builds elements as ``bytes``.
"""

from __future__ import annotations

import struct

# A size field whose value bits are all ones means "unknown size" (a live-written element).
UNKNOWN_SIZE = -1


class EbmlError(ValueError):
    """The bytes are not valid EBML at this position."""


def vint_length(first_byte: int) -> int:
    """Length in bytes (1..8) of a variable-length integer, from its first byte."""
    if first_byte == 0:
        raise EbmlError("invalid EBML variable-length integer (leading byte 0x00)")
    return 9 - first_byte.bit_length()


def read_element_id(buf: bytes | memoryview, pos: int) -> tuple[int, int]:
    """The element id at ``pos`` (marker bits kept, as ids are written) and its length."""
    if pos >= len(buf):
        raise EbmlError("unexpected end of data in an element id")
    length = vint_length(buf[pos])
    if length > 4:
        raise EbmlError(f"element id longer than 4 bytes at offset {pos}")
    if pos + length > len(buf):
        raise EbmlError("unexpected end of data in an element id")
    return int.from_bytes(buf[pos : pos + length], "big"), length


def read_element_size(buf: bytes | memoryview, pos: int) -> tuple[int, int]:
    """The data size at ``pos`` (``UNKNOWN_SIZE`` when all value bits are set) and its length."""
    if pos >= len(buf):
        raise EbmlError("unexpected end of data in an element size")
    length = vint_length(buf[pos])
    if pos + length > len(buf):
        raise EbmlError("unexpected end of data in an element size")
    raw = int.from_bytes(buf[pos : pos + length], "big")
    value = raw & ((1 << (7 * length)) - 1)
    if value == (1 << (7 * length)) - 1:
        return UNKNOWN_SIZE, length
    return value, length


def read_header(buf: bytes | memoryview, pos: int) -> tuple[int, int, int]:
    """(element id, data size, header length) of the element starting at ``pos``."""
    element_id, id_len = read_element_id(buf, pos)
    size, size_len = read_element_size(buf, pos + id_len)
    return element_id, size, id_len + size_len


def iter_children(buf: bytes | memoryview, start: int = 0, end: int | None = None):
    """Yield (id, data_start, data_end) for each child element in ``buf[start:end]``.

    Used on master elements small enough to read whole (Info, Tracks, Tags, ...). A child
    that claims to run past ``end`` is an error: those elements are never truncated legally.
    """
    end = len(buf) if end is None else end
    pos = start
    while pos < end:
        element_id, size, header_len = read_header(buf, pos)
        data_start = pos + header_len
        if size == UNKNOWN_SIZE:
            raise EbmlError(f"element 0x{element_id:X} of unknown size inside a sized element")
        data_end = data_start + size
        if data_end > end:
            raise EbmlError(f"element 0x{element_id:X} runs past its parent")
        yield element_id, data_start, data_end
        pos = data_end


def decode_uint(data: bytes | memoryview) -> int:
    if len(data) > 8:
        raise EbmlError("unsigned integer element longer than 8 bytes")
    return int.from_bytes(data, "big")


def decode_int(data: bytes | memoryview) -> int:
    if len(data) > 8:
        raise EbmlError("signed integer element longer than 8 bytes")
    return int.from_bytes(data, "big", signed=True)


def decode_float(data: bytes | memoryview) -> float:
    if len(data) == 4:
        return struct.unpack(">f", data)[0]
    if len(data) == 8:
        return struct.unpack(">d", data)[0]
    if len(data) == 0:
        return 0.0
    raise EbmlError("float element must be 4 or 8 bytes")


def decode_string(data: bytes | memoryview) -> str:
    """EBML strings may be zero-padded; UTF-8 errors are replaced, not fatal (tags are text)."""
    return bytes(data).split(b"\x00", 1)[0].decode("utf-8", errors="replace")


# ---------------------------------------------------------------------------------------
# Writing


def encode_id(element_id: int) -> bytes:
    length = (element_id.bit_length() + 7) // 8
    return element_id.to_bytes(length, "big")


def encode_size(size: int, length: int | None = None) -> bytes:
    """A data size as a vint; ``length`` forces a wider field (used to patch sizes later)."""
    if length is None:
        length = 1
        # all-ones is reserved for "unknown", hence the -1
        while size >= (1 << (7 * length)) - 1:
            length += 1
    if not 1 <= length <= 8 or size >= (1 << (7 * length)) - 1:
        raise ValueError(f"size {size} does not fit a {length}-byte EBML vint")
    return ((1 << (7 * length)) | size).to_bytes(length, "big")


def encode_unknown_size(length: int = 8) -> bytes:
    marker = 1 << (7 * length)
    return (marker | ((1 << (7 * length)) - 1)).to_bytes(length, "big")


def element(element_id: int, payload: bytes) -> bytes:
    return encode_id(element_id) + encode_size(len(payload)) + payload


def uint_element(element_id: int, value: int) -> bytes:
    length = max(1, (value.bit_length() + 7) // 8)
    return element(element_id, value.to_bytes(length, "big"))


def int_element(element_id: int, value: int) -> bytes:
    length = max(1, (value.bit_length() + 8) // 8)
    return element(element_id, value.to_bytes(length, "big", signed=True))


def float_element(element_id: int, value: float) -> bytes:
    return element(element_id, struct.pack(">d", value))


def string_element(element_id: int, value: str) -> bytes:
    return element(element_id, value.encode("utf-8"))


def void_element(total_length: int) -> bytes:
    """A Void element of exactly ``total_length`` bytes (header included), for reserved space."""
    from paintlabel.k4a import matroska_ids as ids

    if total_length < 2:
        raise ValueError("a Void element needs at least 2 bytes")
    # 1 byte id; the size field takes the rest up to 8 bytes, so small gaps fit exactly
    for size_len in range(1, 9):
        payload = total_length - 1 - size_len
        if payload >= 0 and payload < (1 << (7 * size_len)) - 1:
            return encode_id(ids.VOID) + encode_size(payload, size_len) + bytes(payload)
    raise ValueError(f"cannot build a Void of {total_length} bytes")
