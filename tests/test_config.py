from dataclasses import dataclass, field
from typing import Literal

import pytest

from delta_bt import config
from delta_bt.errors import ConfigError


@dataclass(frozen=True)
class Inner:
    size: tuple[float, float]
    kind: Literal["a", "b"] = "a"


@dataclass(frozen=True)
class Outer:
    name: str
    count: int
    inner: Inner
    items: tuple[Inner, ...] = ()
    extra: dict[str, float] = field(default_factory=dict)


def load(text: str, tmp_path):
    path = tmp_path / "thing.yaml"
    path.write_text(text)
    return config.load(Outer, path)


def test_valid_file_loads_into_dataclasses(tmp_path):
    value = load("name: x\ncount: 3\ninner: {size: [1, 2.5]}\nitems:\n  - {size: [0, 1], kind: b}\n", tmp_path)
    assert value == Outer("x", 3, Inner((1.0, 2.5)), (Inner((0.0, 1.0), "b"),))


def test_unknown_key_names_file_line_key_and_valid_keys(tmp_path):
    with pytest.raises(ConfigError) as err:
        load("name: x\ncount: 3\ninner:\n  size: [1, 2]\n  colour: red\n", tmp_path)
    message = str(err.value)
    assert "thing.yaml:5" in message and "inner.colour" in message and "valid keys here: size, kind" in message


def test_missing_key(tmp_path):
    with pytest.raises(ConfigError, match=r"thing.yaml:1: key 'count': missing required key"):
        load("name: x\ninner: {size: [1, 2]}\n", tmp_path)


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ("name: x\ncount: 2.5\ninner: {size: [1, 2]}\n", r"thing.yaml:2: key 'count': expected an integer"),
        ("name: x\ncount: 2\ninner: {size: [1, 2, 3]}\n", r"key 'inner.size': expected 2 items"),
        ("name: x\ncount: 2\ninner: {size: [1, 2], kind: c}\n", r"key 'inner.kind': expected one of 'a', 'b'"),
        ("name: x\ncount: 2\ninner: {size: [1, 2]}\nitems:\n  - {size: [1, true]}\n", r"items\[0\].size\[1\]"),
        ("name: x\ncount: true\ninner: {size: [1, 2]}\n", "expected an integer, got True"),
    ],
)
def test_wrong_types_are_reported_with_their_key(tmp_path, text, expected):
    with pytest.raises(ConfigError, match=expected):
        load(text, tmp_path)


def test_yaml_syntax_error_has_a_line(tmp_path):
    with pytest.raises(ConfigError, match=r"thing.yaml:3: invalid YAML: mapping values are not allowed"):
        load("name: x\ncount: 2\n  inner: {size: [1, 2]}\n", tmp_path)


def test_missing_file(tmp_path):
    with pytest.raises(ConfigError, match="file not found"):
        config.load(Outer, tmp_path / "nope.yaml")


def test_unsafe_tags_are_refused(tmp_path):
    with pytest.raises(ConfigError, match="invalid YAML"):
        load("name: !!python/object/apply:os.system ['true']\ncount: 1\ninner: {size: [1, 2]}\n", tmp_path)
