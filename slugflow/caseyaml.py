"""Bounded, strict YAML reading for case files and ``--set`` values.

A case file is small, hand-written YAML; anything far outside that is refused with one line
(``CaseYAMLError``) before it can cost memory or time:

* at most ``MAX_BYTES`` of UTF-8 text (a byte-order mark is allowed);
* nesting at most ``MAX_DEPTH`` levels, and at most ``MAX_NODES`` nodes with every alias expanded
  (an "alias bomb" of nested anchors is refused before anything walks or prints it);
* no duplicate keys in a mapping (PyYAML would silently keep the last one);
* integers of at most ``MAX_INT_DIGITS`` digits;
* only the safe YAML tags (``yaml.SafeLoader``), plus exponent floats without a dot (5e-4, 1E3)
  read as numbers, as YAML 1.2 does.

``short(value)`` formats a value for an error message in bounded time and length.
"""
from __future__ import annotations

import re
import reprlib

import yaml

MAX_BYTES = 1 << 20
MAX_DEPTH = 40
MAX_NODES = 200_000
MAX_INT_DIGITS = 30


class CaseYAMLError(ValueError):
    """The text is not a usable case document; the message is one line."""


_short = reprlib.Repr()
_short.maxlevel = 3
_short.maxlist = _short.maxtuple = _short.maxdict = _short.maxset = 8
_short.maxstring = 60
_short.maxother = 60
_short.maxlong = 40


def short(value) -> str:
    """repr() of ``value`` bounded in length and nesting (safe on shared, deeply aliased data)."""
    return _short.repr(value)


def _where(mark) -> str:
    return f"line {mark.line + 1}, column {mark.column + 1}" if mark is not None else "?"


class _Loader(yaml.SafeLoader):
    def __init__(self, stream):
        super().__init__(stream)
        self._depth = 0

    def compose_node(self, parent, index):
        self._depth += 1
        try:
            if self._depth > MAX_DEPTH:
                raise CaseYAMLError(f"{_where(self.peek_event().start_mark)}: nested deeper than "
                                    f"{MAX_DEPTH} levels")
            return super().compose_node(parent, index)
        finally:
            self._depth -= 1

    def construct_mapping(self, node, deep=False):
        if isinstance(node, yaml.MappingNode):
            seen = {}
            for key_node, _ in node.value:
                if key_node.tag == "tag:yaml.org,2002:merge":
                    continue
                key = self.construct_object(key_node, deep=True)
                try:
                    hash(key)
                except TypeError:
                    raise CaseYAMLError(f"{_where(key_node.start_mark)}: a mapping key must be a "
                                        "plain value")
                if key in seen:
                    raise CaseYAMLError(f"{_where(key_node.start_mark)}: duplicate key {short(key)} "
                                        f"(first at {_where(seen[key])})")
                seen[key] = key_node.start_mark
        return super().construct_mapping(node, deep=deep)

    def construct_yaml_int(self, node):
        digits = sum(ch.isdigit() for ch in str(node.value))
        if digits > MAX_INT_DIGITS:
            raise CaseYAMLError(f"{_where(node.start_mark)}: integer of {digits} digits "
                                f"(at most {MAX_INT_DIGITS})")
        return super().construct_yaml_int(node)


_Loader.add_implicit_resolver(
    "tag:yaml.org,2002:float",
    re.compile(r"^[-+]?(?:[0-9][0-9_]*)(?:\.[0-9_]*)?[eE][-+]?[0-9]+$"),
    list("-+0123456789"))
_Loader.add_constructor("tag:yaml.org,2002:int", _Loader.construct_yaml_int)


def _expanded_size(root) -> int:
    """Number of nodes with every alias expanded (memoised, so bounded by the distinct nodes)."""
    size = {}
    stack = [(root, False)]
    while stack:
        node, done = stack.pop()
        if id(node) in size:
            continue
        kids = []
        if isinstance(node, yaml.SequenceNode):
            kids = node.value
        elif isinstance(node, yaml.MappingNode):
            kids = [n for pair in node.value for n in pair]
        if done:
            size[id(node)] = 1 + sum(size.get(id(k), 0) for k in kids)
            if size[id(node)] > MAX_NODES:
                return size[id(node)]
        else:
            stack.append((node, True))
            stack.extend((k, False) for k in kids if id(k) not in size)
    return size[id(root)]


def decode(data: bytes) -> str:
    """UTF-8 text of a case file, or CaseYAMLError naming the first bad byte."""
    if len(data) > MAX_BYTES:
        raise CaseYAMLError(f"file of {len(data)} bytes; a case file has at most {MAX_BYTES} bytes")
    try:
        return data.decode("utf-8-sig")
    except UnicodeDecodeError as exc:
        line = data[:exc.start].count(b"\n") + 1
        raise CaseYAMLError(f"line {line}: not UTF-8 text (byte 0x{data[exc.start]:02x} at offset "
                            f"{exc.start})")


def load(text: str):
    """Parse one YAML document under the bounds above; CaseYAMLError on any problem."""
    if len(text) > MAX_BYTES:
        raise CaseYAMLError(f"text of {len(text)} characters (at most {MAX_BYTES})")
    loader = None
    try:
        loader = _Loader(text)
        node = loader.get_single_node()
        if node is None:
            return None
        n = _expanded_size(node)
        if n > MAX_NODES:
            raise CaseYAMLError(f"more than {MAX_NODES} values once its aliases are expanded "
                                "(nested anchors?)")
        return loader.construct_document(node)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        what = exc.problem or exc.context or "syntax error"
        raise CaseYAMLError(f"{_where(mark)}: {what}")
    except yaml.reader.ReaderError as exc:
        line = text[:exc.position].count("\n") + 1
        raise CaseYAMLError(f"line {line}: unacceptable character #x{exc.character:04x}"
                            if isinstance(exc.character, int) else f"line {line}: {exc.reason}")
    except yaml.YAMLError as exc:
        raise CaseYAMLError(str(exc).replace("\n", " ")[:200])
    except RecursionError:
        raise CaseYAMLError(f"nested deeper than {MAX_DEPTH} levels")
    finally:
        if loader is not None:
            loader.dispose()
