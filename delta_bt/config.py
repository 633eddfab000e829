"""Typed YAML loading: YAML data into frozen dataclasses, with file, line and key in every error.

Files are read with ``yaml.safe_load`` only. Line numbers come from composing the same text
with PyYAML's safe composer (nodes only, nothing is constructed from them).
"""

from __future__ import annotations

import dataclasses
import types
import typing
from pathlib import Path
from typing import Any, TypeVar

import yaml

from delta_bt.errors import ConfigError

T = TypeVar("T")

#: Where the configuration shipped with delta-bt lives (robots, scenes, objects, prompts).
CONFIG_ROOT = Path(__file__).resolve().parent.parent / "config"


@dataclasses.dataclass(frozen=True)
class YamlDoc:
    """A parsed YAML document with the line (1-based) of every key path."""

    data: Any
    source: str
    lines: dict[tuple[str | int, ...], int]

    def line(self, path: tuple[str | int, ...]) -> int | None:
        """Line of ``path``, or of its nearest ancestor that has one."""
        while path:
            if path in self.lines:
                return self.lines[path]
            path = path[:-1]
        return self.lines.get((), None)

    def error(self, path: tuple[str | int, ...], message: str, cls: type[ConfigError] = ConfigError) -> ConfigError:
        """A ConfigError of type ``cls`` located at ``path``."""
        return cls(message, source=self.source, key=format_key(path) or None, line=self.line(path))


def format_key(path: tuple[str | int, ...]) -> str:
    """``('objects', 2, 'pose')`` -> ``objects[2].pose``."""
    out = ""
    for part in path:
        if isinstance(part, int):
            out += f"[{part}]"
        else:
            out += ("." if out else "") + str(part)
    return out


def _index_lines(node: yaml.Node, path: tuple[str | int, ...], lines: dict) -> None:
    lines.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        for key_node, value_node in node.value:
            child = path + (str(key_node.value),)
            lines[child] = key_node.start_mark.line + 1
            _index_lines(value_node, child, lines)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            _index_lines(item, path + (i,), lines)


def parse_yaml(text: str, source: str) -> YamlDoc:
    """Parse YAML text; a syntax error becomes a ConfigError with its line."""
    try:
        data = yaml.safe_load(text)
        node = yaml.compose(text, Loader=yaml.SafeLoader)
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        line = mark.line + 1 if mark is not None else None
        problem = getattr(exc, "problem", None) or str(exc)
        raise ConfigError(f"invalid YAML: {problem}", source=source, line=line) from None
    lines: dict[tuple[str | int, ...], int] = {}
    if node is not None:
        _index_lines(node, (), lines)
    return YamlDoc(data=data, source=source, lines=lines)


def read_yaml(path: str | Path) -> YamlDoc:
    """Read and parse a YAML file; a missing or unreadable file is a ConfigError."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except FileNotFoundError:
        raise ConfigError("file not found", source=str(path)) from None
    except (OSError, UnicodeDecodeError) as exc:
        raise ConfigError(f"cannot read file: {exc}", source=str(path)) from None
    return parse_yaml(text, str(path))


def _type_name(tp: Any) -> str:
    origin = typing.get_origin(tp)
    if origin is typing.Literal:
        return " or ".join(repr(a) for a in typing.get_args(tp))
    if origin in (typing.Union, types.UnionType):
        return " or ".join(_type_name(a) for a in typing.get_args(tp))
    if origin is not None:
        return f"{getattr(origin, '__name__', str(origin))}[{', '.join(_type_name(a) for a in typing.get_args(tp))}]"
    if dataclasses.is_dataclass(tp):
        return f"mapping ({tp.__name__})"
    return getattr(tp, "__name__", str(tp))


def build(cls: type[T], doc: YamlDoc, path: tuple[str | int, ...] = (), value: Any = dataclasses.MISSING,
          error_cls: type[ConfigError] = ConfigError) -> T:
    """Convert YAML data (``doc.data`` at ``path``, or ``value``) into type ``cls``.

    Supports dataclasses, ``float``, ``int``, ``str``, ``bool``, ``list[X]``, ``tuple[X, ...]``,
    fixed tuples, ``dict[str, X]``, ``X | None`` and ``Literal``. Dataclass fields without a
    default are required; keys that are not fields are rejected, listing the valid ones.
    """
    if value is dataclasses.MISSING:
        value = doc.data
        for part in path:
            value = value[part]
    return _convert(cls, value, doc, path, error_cls)


def _convert(tp: Any, value: Any, doc: YamlDoc, path: tuple, error_cls: type[ConfigError]) -> Any:
    origin = typing.get_origin(tp)
    args = typing.get_args(tp)
    if tp is Any:
        return value
    if origin in (typing.Union, types.UnionType):
        if value is None and type(None) in args:
            return None
        errors = []
        for arg in args:
            if arg is type(None):
                continue
            try:
                return _convert(arg, value, doc, path, error_cls)
            except ConfigError as exc:
                errors.append(exc)
        if len(errors) == 1:
            raise errors[0]
        raise doc.error(path, f"expected {_type_name(tp)}, got {value!r}", error_cls)
    if origin is typing.Literal:
        if value not in args:
            raise doc.error(path, f"expected one of {', '.join(repr(a) for a in args)}, got {value!r}", error_cls)
        return value
    if dataclasses.is_dataclass(tp):
        return _convert_dataclass(tp, value, doc, path, error_cls)
    if origin in (list, tuple):
        if not isinstance(value, list):
            raise doc.error(path, f"expected a list ({_type_name(tp)}), got {value!r}", error_cls)
        if origin is tuple and args and args[-1] is not Ellipsis:
            if len(value) != len(args):
                raise doc.error(path, f"expected {len(args)} items ({_type_name(tp)}), got {len(value)}", error_cls)
            return tuple(_convert(a, v, doc, path + (i,), error_cls) for i, (a, v) in enumerate(zip(args, value)))
        item = args[0] if args else Any
        items = [_convert(item, v, doc, path + (i,), error_cls) for i, v in enumerate(value)]
        return tuple(items) if origin is tuple else items
    if origin is dict:
        if not isinstance(value, dict):
            raise doc.error(path, f"expected a mapping ({_type_name(tp)}), got {value!r}", error_cls)
        key_tp, val_tp = args if args else (Any, Any)
        return {_convert(key_tp, k, doc, path, error_cls): _convert(val_tp, v, doc, path + (str(k),), error_cls)
                for k, v in value.items()}
    if tp is float:
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            raise doc.error(path, f"expected a number, got {value!r}", error_cls)
        return float(value)
    if tp is int:
        if isinstance(value, bool) or not isinstance(value, int):
            raise doc.error(path, f"expected an integer, got {value!r}", error_cls)
        return value
    if tp is bool:
        if not isinstance(value, bool):
            raise doc.error(path, f"expected true or false, got {value!r}", error_cls)
        return value
    if tp is str:
        if not isinstance(value, str):
            raise doc.error(path, f"expected a string, got {value!r}", error_cls)
        return value
    raise TypeError(f"config type {tp!r} is not supported")  # a programming error, not a user's


def _convert_dataclass(cls: Any, value: Any, doc: YamlDoc, path: tuple, error_cls: type[ConfigError]) -> Any:
    if not isinstance(value, dict):
        raise doc.error(path, f"expected a mapping with keys {', '.join(_field_names(cls))}, got {value!r}",
                        error_cls)
    hints = typing.get_type_hints(cls)
    fields = {f.name: f for f in dataclasses.fields(cls) if f.init}
    unknown = [k for k in value if k not in fields]
    if unknown:
        raise doc.error(path + (str(unknown[0]),),
                        f"unknown key; valid keys here: {', '.join(_field_names(cls))}", error_cls)
    kwargs = {}
    for name, f in fields.items():
        if name in value:
            kwargs[name] = _convert(hints[name], value[name], doc, path + (name,), error_cls)
        elif f.default is dataclasses.MISSING and f.default_factory is dataclasses.MISSING:
            raise doc.error(path + (name,), f"missing required key (in {cls.__name__})", error_cls)
    try:
        return cls(**kwargs)
    except ValueError as exc:  # a dataclass's own validation
        raise doc.error(path, str(exc), error_cls) from None


def _field_names(cls: Any) -> list[str]:
    return [f.name for f in dataclasses.fields(cls) if f.init]


def load(cls: type[T], path: str | Path, error_cls: type[ConfigError] = ConfigError) -> T:
    """Read the YAML file at ``path`` into dataclass ``cls``."""
    doc = read_yaml(path)
    return build(cls, doc, error_cls=error_cls)
