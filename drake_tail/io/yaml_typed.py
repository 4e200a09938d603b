"""Strict typed YAML: Drake's ``yaml_load_typed``, with every error naming its dotted key.

``yaml_load_typed`` already refuses unknown keys, but its messages do not say where the key sits
(``The fields ['foo'] were unknown``), a bad number reads ``could not convert string to float``,
and a key given twice silently keeps the last value. :func:`load_typed` first reads the text with
a YAML loader that refuses duplicate keys, checks the mapping against the dataclass schema (unknown
keys, values that are not numbers where numbers are expected) and names the dotted key
(``appendage.m1``), then lets ``yaml_load_typed`` build the typed object.
"""

import dataclasses
import math
import types
import typing
from pathlib import Path

import yaml
from pydrake.common.yaml import yaml_load_typed

from drake_tail.model.errors import DrakeTailError

__all__ = ["YamlError", "load_typed"]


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


def load_typed(schema, *, filename=None, data: "str | None" = None, what: str = "YAML file"):
    """Load ``schema`` (a dataclass) from a YAML ``filename`` or text ``data``.

    Raises:
        YamlError: the file is missing or unreadable, a key is unknown or given twice, or a value
            has the wrong type; ``field`` is the dotted key.
    """
    if (filename is None) == (data is None):
        raise YamlError("give exactly one of filename or data")
    if filename is not None:
        path = Path(filename)
        try:
            data = path.read_text()
        except OSError as err:
            raise YamlError(f"cannot read the {what} {str(path)!r}: {err.strerror}",
                            field="filename") from None
    try:
        raw = yaml.load(data, Loader=_UniqueKeyLoader)
    except yaml.YAMLError as err:
        raise YamlError(f"the {what} is not valid YAML: {err}") from None
    _check(schema, raw if raw is not None else {}, "", what)
    try:
        return yaml_load_typed(schema=schema, data=data)
    except (RuntimeError, ValueError, TypeError) as err:
        if isinstance(err, DrakeTailError):
            raise
        raise YamlError(f"the {what} does not fit its schema: {err}") from None
