"""Strict typed YAML: Drake's ``yaml_load_typed``, with every error naming its dotted key.

``yaml_load_typed`` already refuses unknown keys, but its messages do not say where the key sits
(``The fields ['foo'] were unknown``), a bad number reads ``could not convert string to float``,
and a key given twice silently keeps the last value. :func:`load_typed` first reads the text with
a YAML loader that refuses duplicate keys, checks the mapping against the dataclass schema (unknown
keys, values that are not numbers where numbers are expected) and names the dotted key
(``appendage.m1``), then lets ``yaml_load_typed`` build the typed object.

Files are read safely (:func:`read_text_file`): only a regular file (a folder, a FIFO or a device
is refused from its ``stat``, without opening it for reading), at most :data:`MAX_BYTES`, not
empty, UTF-8 only; the YAML is at most :data:`MAX_DEPTH` levels deep and has no aliases (checked on
the event stream before anything is built, so a hostile file costs milliseconds, not minutes).
"""

import dataclasses
import math
import os
import stat
import types
import typing
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed

from drake_tail.model.errors import DrakeTailError

__all__ = ["MAX_BYTES", "MAX_DEPTH", "YamlError", "load_typed", "read_text_file"]

#: The largest YAML file read [bytes]: a robot file or a scenario is well under 4 kB.
MAX_BYTES = 256 * 1024
#: The deepest nesting of mappings and lists accepted (the schemas nest 2-3 levels).
MAX_DEPTH = 16


class YamlError(DrakeTailError):
    """A YAML file or text is unreadable or does not fit its schema (``field``: the dotted key)."""


class _UniqueKeyLoader(yaml.SafeLoader):
    """A safe loader that refuses a mapping key given twice."""


def _construct_mapping(loader, node, deep=False):
    seen = set()
    for key_node, _ in node.value:
        key = loader.construct_object(key_node, deep=deep)
        if key in seen:
            raise YamlError(f"{key}: the key is given twice (line {key_node.start_mark.line + 1})",
                            field=str(key))
        seen.add(key)
    return loader.construct_mapping(node, deep=deep)


_UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG,
                                 _construct_mapping)


def _strip_optional(hint):
    origin = typing.get_origin(hint)
    if origin in (typing.Union, types.UnionType):
        args = [a for a in typing.get_args(hint) if a is not type(None)]
        if len(args) == 1:
            return args[0]
    return hint


def _check(schema, data, prefix: str, what: str) -> None:
    """Unknown keys and non-numbers in ``data`` against the dataclass ``schema``."""
    if not isinstance(data, dict):
        where = prefix.rstrip(".") or what
        raise YamlError(f"{where}: expected a mapping of keys, got {data!r}",
                        field=prefix.rstrip(".") or None)
    hints = typing.get_type_hints(schema)
    names = {f.name for f in dataclasses.fields(schema)}
    for key, value in data.items():
        dotted = f"{prefix}{key}"
        if key not in names:
            raise YamlError(f"{dotted}: unknown key in the {what}; accepted keys here: "
                            f"{', '.join(sorted(names))}", field=dotted)
        hint = _strip_optional(hints[key])
        if value is None:
            continue
        if dataclasses.is_dataclass(hint):
            _check(hint, value, dotted + ".", what)
        elif hint is float:
            if isinstance(value, bool) or not isinstance(value, int | float):
                try:
                    value = float(value)
                except (TypeError, ValueError):
                    raise YamlError(f"{dotted}: {value!r} is not a number", field=dotted) from None
            if math.isnan(float(value)):
                raise YamlError(f"{dotted}: nan is not an accepted value", field=dotted)
        elif hint is bool and not isinstance(value, bool):
            raise YamlError(f"{dotted}: {value!r} is not true or false", field=dotted)
        elif typing.get_origin(hint) is list and typing.get_args(hint) == (float,):
            if not isinstance(value, list):
                raise YamlError(f"{dotted}: {value!r} is not a list of numbers", field=dotted)
            for i, item in enumerate(value):
                try:
                    number = None if isinstance(item, bool) else float(item)
                except (TypeError, ValueError):
                    number = None
                if number is None or math.isnan(number):
                    raise YamlError(f"{dotted}[{i}]: {item!r} is not a number",
                                    field=f"{dotted}[{i}]")


def read_text_file(filename, what: str = "file", *, field: str = "filename") -> str:
    """The text of ``filename``: a regular, non-empty UTF-8 file of at most :data:`MAX_BYTES`.

    The file's type and size come from ``stat`` before it is opened, so a folder, a FIFO (which
    would block) or a device (``/dev/zero``: endless) is refused without reading it.

    Raises:
        YamlError: naming the file and what is wrong with it (``field``).
    """
    path = Path(filename)
    shown = repr(str(path))
    try:
        info = os.stat(path)
    except OSError as err:
        raise YamlError(f"cannot read the {what} {shown}: {err.strerror}", field=field) from None
    if stat.S_ISDIR(info.st_mode):
        raise YamlError(f"the {what} {shown} is a folder, not a file", field=field)
    if not stat.S_ISREG(info.st_mode):
        kind = ("a FIFO" if stat.S_ISFIFO(info.st_mode) else "a device"
                if stat.S_ISCHR(info.st_mode) or stat.S_ISBLK(info.st_mode) else "a socket"
                if stat.S_ISSOCK(info.st_mode) else "not a regular file")
        raise YamlError(f"the {what} {shown} is {kind}; accepted: a regular file", field=field)
    if info.st_size > MAX_BYTES:
        raise YamlError(f"the {what} {shown} has {info.st_size} bytes; accepted at most "
                        f"{MAX_BYTES} bytes", field=field)
    if info.st_size == 0:
        raise YamlError(f"the {what} {shown} is empty", field=field)
    try:
        with open(path, "rb") as stream:
            raw = stream.read(MAX_BYTES + 1)
    except OSError as err:
        raise YamlError(f"cannot read the {what} {shown}: {err.strerror}", field=field) from None
    if len(raw) > MAX_BYTES:
        raise YamlError(f"the {what} {shown} has more than {MAX_BYTES} bytes", field=field)
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as err:
        raise YamlError(f"the {what} {shown} is not UTF-8 text (byte 0x{raw[err.start]:02x} at "
                        f"offset {err.start}); save it as UTF-8", field=field) from None


def _check_shape(data: str, what: str) -> None:
    """Refuse YAML text nested deeper than :data:`MAX_DEPTH` or using aliases, from its event
    stream (nothing is built yet)."""
    if len(data) > MAX_BYTES:
        raise YamlError(f"the {what} has {len(data)} characters; accepted at most {MAX_BYTES}")
    depth = 0
    try:
        for event in yaml.parse(data, Loader=yaml.SafeLoader):
            if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > MAX_DEPTH:
                    raise YamlError(f"the {what} nests deeper than {MAX_DEPTH} levels (line "
                                    f"{event.start_mark.line + 1})")
            elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
            elif isinstance(event, yaml.AliasEvent):
                raise YamlError(f"the {what} uses an alias (*{event.anchor}, line "
                                f"{event.start_mark.line + 1}); write the value out")
    except yaml.YAMLError as err:
        raise YamlError(f"the {what} is not valid YAML: {err}") from None


def load_typed(schema, *, filename=None, data: "str | None" = None, what: str = "YAML file"):
    """Load ``schema`` (a dataclass) from a YAML ``filename`` or text ``data``.

    Raises:
        YamlError: the file is missing or unreadable, a key is unknown or given twice, or a value
            has the wrong type; ``field`` is the dotted key.
    """
    if (filename is None) == (data is None):
        raise YamlError("give exactly one of filename or data")
    if filename is not None:
        data = read_text_file(filename, what)
    if not isinstance(data, str):
        raise YamlError(f"the {what}: expected YAML text, got {type(data).__name__}")
    _check_shape(data, what)
    try:
        raw = yaml.load(data, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as err:
        raise YamlError(f"the {what} is not valid YAML: {err}") from None
    if raw is None and filename is not None:
        raise YamlError(f"the {what} {str(filename)!r} holds no YAML document (only comments "
                        "or blank lines)", field="filename")
    _check(schema, raw if raw is not None else {}, "", what)
    try:
        return yaml_load_typed(schema=schema, data=data)
    except (RuntimeError, ValueError, TypeError) as err:
        if isinstance(err, DrakeTailError):
            raise
        raise YamlError(f"the {what} does not fit its schema: {err}") from None
