import pytest

from paintlabel.k4a import matroska_ids as ids
from paintlabel.k4a.ebml import (
    UNKNOWN_SIZE,
    EbmlError,
    element,
    encode_size,
    encode_unknown_size,
    iter_children,
    read_element_id,
    read_element_size,
    read_header,
    uint_element,
    void_element,
)


@pytest.mark.parametrize("value", [0, 1, 126, 127, 128, 16382, 16383, 2**21, 2**35, 2**56 - 2])
def test_size_round_trip(value):
    encoded = encode_size(value)
    decoded, length = read_element_size(encoded, 0)
    assert (decoded, length) == (value, len(encoded))


def test_all_ones_is_unknown_size_and_never_written_for_a_real_size():
    assert read_element_size(encode_unknown_size(8), 0) == (UNKNOWN_SIZE, 8)
    assert read_element_size(b"\xff", 0) == (UNKNOWN_SIZE, 1)
    assert encode_size(127) == b"\x40\x7f"  # 127 would be all ones in one byte


def test_forced_width_for_patching():
    assert encode_size(5, 8) == bytes([1, 0, 0, 0, 0, 0, 0, 5])
    with pytest.raises(ValueError):
        encode_size(300, 1)


def test_ids_keep_their_marker_bits():
    assert read_element_id(bytes.fromhex("1a45dfa3"), 0) == (ids.EBML, 4)
    assert read_element_id(bytes([ids.SIMPLE_BLOCK]), 0) == (ids.SIMPLE_BLOCK, 1)


def test_invalid_and_short_data_raise():
    with pytest.raises(EbmlError):
        read_element_id(b"\x00\x01", 0)
    with pytest.raises(EbmlError):
        read_element_size(b"\x40", 0)  # a 2-byte size with one byte present
    with pytest.raises(EbmlError):
        read_element_id(b"\x08\x00\x00\x00\x00", 0)  # 5-byte id


@pytest.mark.parametrize("total", [2, 3, 9, 10, 127, 128, 129, 130, 1024, 70000])
def test_void_element_has_exact_length(total):
    void = void_element(total)
    element_id, size, header = read_header(void, 0)
    assert len(void) == total and element_id == ids.VOID and header + size == total


def test_children_of_a_master_element():
    body = uint_element(ids.TRACK_NUMBER, 3) + element(ids.CODEC_ID, b"V_MS/VFW/FOURCC")
    children = list(iter_children(body))
    assert [c[0] for c in children] == [ids.TRACK_NUMBER, ids.CODEC_ID]
    with pytest.raises(EbmlError):
        list(iter_children(body[:-1]))  # the last child runs past the end
