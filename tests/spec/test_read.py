"""Reading spec files: refusals before validation (size, encoding, YAML, alias bombs), source and hash."""

from __future__ import annotations

import hashlib
import os
import time
from pathlib import Path

import pytest

import certify.spec.load
from certify.errors import SpecError
from certify.spec import load_spec, parse_spec

from .test_load import VALID


def refused(text: str) -> SpecError:
    with pytest.raises(SpecError) as info:
        parse_spec(text, "spec.yaml")
    assert (info.value.file, info.value.path) == ("spec.yaml", "")
    return info.value


def refused_file(path: Path) -> SpecError:
    with pytest.raises(SpecError) as info:
        load_spec(path)
    assert (info.value.file, info.value.path) == (str(path), "")
    return info.value


def test_load_spec_sets_source_and_sha256(tmp_path: Path) -> None:
    path = tmp_path / "arm.yaml"
    path.write_text(VALID, encoding="utf-8")
    for given in (path, str(path)):
        spec = load_spec(given)
        assert spec.source == str(path)
        assert spec.sha256 == hashlib.sha256(VALID.encode()).hexdigest()
        assert spec.name == "planar2-test"


def test_errors_name_the_file_as_given(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.chdir(tmp_path)
    Path("arm.yaml").write_text(VALID.replace("mass: 1.0,", "mass: -1,"), encoding="utf-8")
    with pytest.raises(SpecError) as info:
        load_spec("arm.yaml")
    assert (info.value.file, info.value.path) == ("arm.yaml", "robot.links[0].mass")


# -- the file ----------------------------------------------------------------------------------------------


def test_a_2_mib_file_is_refused_before_reading(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "big.yaml"
    path.write_bytes(VALID.encode() + b"# padding\n" * (2 * 1024 * 1024 // 10))
    assert path.stat().st_size > 2 * 1024 * 1024

    def no_open(*args: object, **kwargs: object) -> None:
        raise AssertionError("the file was opened although its size is known to be too large")

    monkeypatch.setattr(certify.spec.load, "open", no_open, raising=False)
    assert "1 MiB" in refused_file(path).message


def test_a_1_mib_file_is_still_read(tmp_path: Path) -> None:
    path = tmp_path / "padded.yaml"
    data = VALID.encode()
    path.write_bytes(data + b"#" * (1024 * 1024 - len(data)))
    assert load_spec(path).name == "planar2-test"


def test_a_long_text_is_refused() -> None:
    assert "1 MiB" in refused(VALID + "#" * (1024 * 1024)).message


def test_non_utf8_bytes_are_refused(tmp_path: Path) -> None:
    path = tmp_path / "latin1.yaml"
    path.write_bytes(VALID.replace("two-link arm", "bras à deux segments").encode("latin-1"))
    assert "not UTF-8" in refused_file(path).message


@pytest.mark.parametrize("data", [b"name: a\x00b\n", "name: x\n".encode("utf-16"), bytes(range(256))])
def test_binary_files_are_refused(tmp_path: Path, data: bytes) -> None:
    path = tmp_path / "binary.yaml"
    path.write_bytes(data)
    message = refused_file(path).message
    assert "NUL" in message or "UTF-8" in message


def test_random_bytes_are_refused(tmp_path: Path) -> None:
    path = tmp_path / "random.bin"
    for seed in range(20):
        path.write_bytes(hashlib.sha512(bytes([seed])).digest() * 64)
        refused_file(path)


def test_nul_in_text_is_refused() -> None:
    assert "NUL" in refused("name: a\x00b\n").message


def test_control_characters_are_refused_with_line_and_column() -> None:
    assert "line 2, column 7" in refused("a: 1\nname: \x07\n").message


def test_utf8_byte_order_mark_is_fine(tmp_path: Path) -> None:
    path = tmp_path / "bom.yaml"
    path.write_bytes(b"\xef\xbb\xbf" + VALID.encode())
    assert load_spec(path).name == "planar2-test"


@pytest.mark.parametrize("kind", ["missing", "directory"])
def test_unreadable_paths(tmp_path: Path, kind: str) -> None:
    path = tmp_path / "nothing.yaml"
    if kind == "directory":
        path.mkdir()
    assert "cannot read the spec" in refused_file(path).message


# -- the YAML ----------------------------------------------------------------------------------------------


def test_syntax_errors_say_line_and_column() -> None:
    error = refused("name: x\nrobot: {kind: planar\n")
    assert "invalid YAML at line 3, column 1" in error.message
    error = refused("name: x\n  robot: 1\n")
    assert "line 2, column 8" in error.message


def test_duplicate_keys_are_refused() -> None:
    error = refused(VALID + "name: again\n")
    assert "duplicate key 'name'" in error.message and f"line {VALID.count(chr(10)) + 1}" in error.message
    error = refused(VALID.replace("{length: 1.0,", "{length: 1.0, length: 2.0,"))
    assert "duplicate key 'length'" in error.message and "line 7" in error.message


def test_a_merge_key_may_be_overridden() -> None:
    text = VALID.replace("payload: {mass: [0.0, 1.0]}", "payload: {<<: {mass: 1}, mass: [0.0, 1.0]}")
    assert parse_spec(text).robot.payload is not None


def test_multiple_documents_are_refused() -> None:
    error = refused(VALID + "---\nname: second\n")
    assert "single YAML document" in error.message


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("", "the spec is empty"),
        ("# only a comment\n", "the spec is empty"),
        ("---\n", "the spec is empty"),
        ("- name: x\n", "expected a mapping at the top level"),
        ("just text\n", "expected a mapping at the top level"),
        ("42\n", "expected a mapping at the top level"),
    ],
)
def test_top_level_must_be_a_mapping(text: str, expected: str) -> None:
    assert expected in refused(text).message


@pytest.mark.parametrize(
    "text",
    [
        "name: !!python/object/apply:os.system ['echo owned']\n",
        "name: !!python/name:os.system\n",
        "name: !!binary aGVsbG8=\n",
        "name: !!set {a, b}\n",
        "name: !!timestamp 2001-12-14\n",
        "name: !custom x\n",
        "name: !!float abc\n",
        "name: !!int 0x1f\n",
    ],
)
def test_tags_beyond_plain_data_are_refused(text: str) -> None:
    assert "line 1" in refused(text).message


def test_dates_are_plain_strings() -> None:
    assert parse_spec(
        VALID.replace("description: two-link arm in a vertical plane", "description: 2001-12-14")
    )


def test_billion_laughs_is_refused_fast() -> None:
    levels = ['a: &a ["lol","lol","lol","lol","lol","lol","lol","lol","lol","lol"]']
    for i in range(1, 30):  # 10**30 nodes once expanded
        this, prev = chr(ord("a") + i), chr(ord("a") + i - 1)
        levels.append(f"{this}: &{this} [{', '.join([f'*{prev}'] * 10)}]")
    text = "\n".join(levels) + "\n"
    start = time.perf_counter()
    error = refused(text)
    elapsed = time.perf_counter() - start
    assert "100000 YAML nodes once aliases are expanded" in error.message
    # A hang guard, not a benchmark: expanding even a millionth of the 10**30 nodes would take hours.
    assert elapsed < 10.0


def test_a_bomb_inside_a_valid_spec_is_refused() -> None:
    bomb = "&x [&y [&z [1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]"
    bomb += ", *z" * 80 + "]" + ", *y" * 80 + "]"  # 150985 nodes expanded
    text = VALID.replace("description: two-link arm in a vertical plane", f"description: {bomb}")
    assert "alias bomb" in refused(text).message


def test_many_nodes_without_aliases_are_refused() -> None:
    text = VALID + "extra: [" + ", ".join(["0"] * 150_000) + "]\n"
    assert "100000 YAML nodes" in refused(text).message


def test_recursive_aliases_are_refused() -> None:
    assert "recursive" in refused("name: &a [*a]\n").message
    assert "recursive" in refused("a: &a {b: *a}\n").message


def test_deep_nesting_is_refused() -> None:
    assert "nested more than" in refused("name: " + "[" * 100_000 + "\n").message
    assert (
        "nested more than"
        in refused("name:" + "".join(f"\n{' ' * i}- " for i in range(0, 200, 2)) + "1\n").message
    )


def test_long_numbers_are_refused() -> None:
    assert "at most 100 characters" in refused("a: " + "1" * 5000 + "\n").message
    assert "at most 100 characters" in refused("a: 0." + "1" * 5000 + "\n").message


def test_a_pipe_is_refused_without_waiting_for_a_writer(tmp_path: Path) -> None:
    """A FIFO with no writer once blocked the read forever (a hang); a pipe or device is refused unread."""
    if not hasattr(os, "mkfifo"):
        pytest.skip("no FIFOs here")
    path = tmp_path / "fifo.yaml"
    os.mkfifo(path)
    assert "not a regular file" in refused_file(path).message
