"""The encoding of a text file as spreadsheets write it (io.text_encoding)."""

from __future__ import annotations

import pytest

from equiroad.errors import InputWarning
from equiroad.io.text_encoding import HEAD_BYTES, text_encoding

TEXT = "time;a [m/s²]\n0;1\n"


@pytest.mark.parametrize(
    ("data", "codec"),
    [
        (TEXT.encode("utf-8"), "utf-8-sig"),
        (b"\xef\xbb\xbf" + TEXT.encode("utf-8"), "utf-8-sig"),
        (b"\xff\xfe" + TEXT.encode("utf-16-le"), "utf-16"),
        (b"\xfe\xff" + TEXT.encode("utf-16-be"), "utf-16"),
    ],
)
def test_marks_and_utf8(tmp_path, data, codec):
    path = tmp_path / "f.csv"
    path.write_bytes(data)
    assert text_encoding(path) == codec
    assert path.read_text(encoding=codec) == TEXT


def test_windows_1252_is_said(tmp_path):
    path = tmp_path / "f.csv"
    path.write_bytes(TEXT.encode("cp1252"))
    with pytest.warns(InputWarning, match=r"byte 0xB2 at 11\): read as Windows-1252"):
        assert text_encoding(path) == "cp1252"
    assert path.read_text(encoding="cp1252") == TEXT


def test_a_character_cut_by_the_head_is_still_utf8(tmp_path):
    path = tmp_path / "f.csv"
    path.write_bytes(b"a" * (HEAD_BYTES - 1) + "²".encode() + b"\n")
    assert text_encoding(path) == "utf-8-sig"
