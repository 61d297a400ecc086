"""certify.files: the one reader of files users name (spec, certificate, counterexample)."""

from __future__ import annotations

import json
import os

import pytest

from certify.files import DuplicateKey, IsFolder, NotRegular, TooLarge, read_regular, unique_keys


def test_a_regular_file_is_read_up_to_its_limit(tmp_path):
    f = tmp_path / "a.json"
    f.write_bytes(b"x" * 10)
    assert read_regular(f, 10) == b"x" * 10
    with pytest.raises(TooLarge, match="larger than 9 bytes"):
        read_regular(f, 9)


def test_a_folder_a_fifo_and_a_missing_file_are_refused_without_blocking(tmp_path):
    with pytest.raises(IsFolder):
        read_regular(tmp_path, 100)
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)
    with pytest.raises(NotRegular):  # no writer: a blocking open would wait forever
        read_regular(fifo, 100)
    with pytest.raises(FileNotFoundError):
        read_regular(tmp_path / "missing", 100)


def test_a_key_named_twice_is_refused():
    assert json.loads('{"a": 1, "b": {"a": 2}}', object_pairs_hook=unique_keys) == {"a": 1, "b": {"a": 2}}
    with pytest.raises(DuplicateKey) as exc:
        json.loads('{"a": 1, "a": 2}', object_pairs_hook=unique_keys)
    assert exc.value.key == "a"
