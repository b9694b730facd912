"""Safe YAML reading that remembers where every key and value came from.

``read_yaml(text)`` returns plain ``dict``/``list``/scalars, except that mappings are
:class:`MarkedMap` and sequences :class:`MarkedList`: they carry the 1-based line and column of
each key and value. Duplicate keys are an error (PyYAML would keep the last silently). Only YAML's
safe types are constructed: no object tags, ever.
"""

from __future__ import annotations

import os
import re
import stat

import yaml

#: larger input files are refused unread (a circuit or study is a few kB)
MAX_FILE_BYTES = 16 * 2**20
#: deeper nesting of YAML lists and mappings is refused (a circuit needs 5 levels)
MAX_DEPTH = 64


class MarkedMap(dict):
    """A dict that knows the line and column of its keys and values.

    ``mark`` is where the mapping itself starts; ``name_mark`` where the key that names it is
    written (``ram:`` above a block mapping), which is where a problem of the whole mapping, such
    as a missing key, is reported."""

    mark: tuple[int, int] = (0, 0)
    name_mark: tuple[int, int] | None = None

    def __init__(self, *args, **kwargs):
        super().__init__(*args, **kwargs)
        self.key_marks: dict = {}
        self.value_marks: dict = {}

    def where(self, key=None) -> tuple[int, int]:
        if key is not None:
            if key in self.value_marks:
                return self.value_marks[key]
            if key in self.key_marks:
                return self.key_marks[key]
        return self.name_mark or self.mark


class MarkedList(list):
    """A list that knows the line and column of its items."""

    mark: tuple[int, int] = (0, 0)

    def __init__(self, *args):
        super().__init__(*args)
        self.item_marks: list = []

    def where(self, index=None) -> tuple[int, int]:
        if index is not None and 0 <= index < len(self.item_marks):
            return self.item_marks[index]
        return self.mark


class DuplicateKey(Exception):
    def __init__(self, key, first, second):
        self.key, self.first, self.second = key, first, second
        super().__init__(f"duplicate key {key!r}")


def _pos(node) -> tuple[int, int]:
    return node.start_mark.line + 1, node.start_mark.column + 1


class _Loader(yaml.SafeLoader):
    pass


def _construct_map(loader: _Loader, node: yaml.MappingNode):
    """Explicit keys win over merged ones; among ``<<: [*a, *b]`` the earlier mapping wins (YAML 1.1).

    Merge sources are taken as constructed mappings (their own merges already resolved), never
    as flattened node pairs, so a template that extends another keeps its own overrides."""
    out = MarkedMap()
    out.mark = _pos(node)
    merged: list = []
    explicit_pairs = []
    for key_node, value_node in node.value:
        if key_node.tag == "tag:yaml.org,2002:merge":
            sources = value_node.value if isinstance(value_node, yaml.SequenceNode) else [value_node]
            for src in sources:
                if not isinstance(src, yaml.MappingNode):
                    raise yaml.constructor.ConstructorError(
                        "while constructing a mapping",
                        node.start_mark,
                        f"expected a mapping for merging, but found {src.id}",
                        src.start_mark,
                    )
                merged.append(loader.construct_object(src, deep=True))
        else:
            explicit_pairs.append((key_node, value_node))
    explicit: set = set()
    for key_node, value_node in explicit_pairs:
        key = loader.construct_object(key_node, deep=True)
        try:
            hash(key)
        except TypeError:
            raise yaml.constructor.ConstructorError(
                "while constructing a mapping",
                node.start_mark,
                "found a key that is a list or mapping",
                key_node.start_mark,
            ) from None
        if key in explicit:
            raise DuplicateKey(key, out.key_marks[key], _pos(key_node))
        explicit.add(key)
        out[key] = loader.construct_object(value_node, deep=True)
        out.key_marks[key] = _pos(key_node)
        out.value_marks[key] = _pos(value_node)
        if isinstance(out[key], MarkedMap) and out[key].name_mark is None:  # an alias keeps its first name
            out[key].name_mark = _pos(key_node)
    for src in merged:
        for key, value in src.items():
            if key not in out:
                out[key] = value
                out.key_marks[key] = src.key_marks.get(key, src.mark)
                out.value_marks[key] = src.value_marks.get(key, src.mark)
    return out


def _construct_seq(loader: _Loader, node: yaml.SequenceNode):
    out = MarkedList(loader.construct_object(child, deep=True) for child in node.value)
    out.mark = _pos(node)
    out.item_marks = [_pos(child) for child in node.value]
    return out


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_map)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_seq)


def read_yaml(text: str):
    """Parse YAML text safely into marked containers. Raises yaml.YAMLError or DuplicateKey."""
    return yaml.load(text, Loader=_Loader)  # noqa: S506 - _Loader derives from SafeLoader


class InputFileError(Exception):
    """An input file that cannot be read as UTF-8 text; ``line`` and ``column`` are 1-based where known."""

    def __init__(self, message: str, line: int | None = None, column: int | None = None, hint: str | None = None):
        self.line, self.column, self.hint = line, column, hint
        super().__init__(message)


def read_text_file(path: str | os.PathLike, max_bytes: int = MAX_FILE_BYTES) -> str:
    """The text of a regular UTF-8 file, refusing what would hang or mislead.

    A FIFO, device or directory is refused without blocking (opened non-blocking and checked with
    fstat before anything is read); a file over ``max_bytes`` is refused unread; UTF-16/32 (by their
    byte-order mark) and bytes that are not UTF-8 are reported with the line and column of the first
    bad byte. A UTF-8 byte-order mark is dropped."""
    flags = os.O_RDONLY | getattr(os, "O_NONBLOCK", 0)
    try:
        fd = os.open(path, flags)
    except OSError as exc:
        raise InputFileError(f"{exc.strerror or exc}") from None
    try:
        st = os.fstat(fd)
        if not stat.S_ISREG(st.st_mode):
            kind = _file_kind(st.st_mode)
            raise InputFileError(f"it is {kind}, not a regular file", hint="give the path of a .yaml file")
        if st.st_size > max_bytes:
            raise InputFileError(
                f"it is {st.st_size / 2**20:.1f} MiB, more than the {max_bytes / 2**20:.0f} MiB an input file may have",
                hint="is this the right file?",
            )
        chunks = []
        while True:
            chunk = os.read(fd, 1 << 20)
            if not chunk:
                break
            chunks.append(chunk)
            if sum(map(len, chunks)) > max_bytes:
                raise InputFileError(f"it grew beyond {max_bytes / 2**20:.0f} MiB while being read")
    except OSError as exc:
        raise InputFileError(f"{exc.strerror or exc}") from None
    finally:
        os.close(fd)
    return decode_text(b"".join(chunks))


def _file_kind(mode: int) -> str:
    for test, name in (
        (stat.S_ISDIR, "a directory"),
        (stat.S_ISFIFO, "a FIFO (named pipe)"),
        (stat.S_ISCHR, "a character device"),
        (stat.S_ISBLK, "a block device"),
        (stat.S_ISSOCK, "a socket"),
    ):
        if test(mode):
            return name
    return "not a regular file"


def decode_text(data: bytes) -> str:
    """``data`` as UTF-8 text; InputFileError with the line and column of the first bad byte."""
    for bom, name in (
        (b"\xff\xfe\x00\x00", "UTF-32"),
        (b"\x00\x00\xfe\xff", "UTF-32"),
        (b"\xff\xfe", "UTF-16"),
        (b"\xfe\xff", "UTF-16"),
    ):
        if data.startswith(bom):
            raise InputFileError(
                f"it is encoded as {name}, not UTF-8",
                1,
                1,
                hint="save the file as UTF-8 (your editor's encoding menu)",
            )
    if data.startswith(b"\xef\xbb\xbf"):
        data = data[3:]
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        before = data[: exc.start]
        line = before.count(b"\n") + 1
        column = len(before[before.rfind(b"\n") + 1 :].decode("utf-8", "replace")) + 1
        raise InputFileError(
            f"it is not UTF-8 text: byte 0x{data[exc.start]:02x} here (a Latin-1 or Windows-1252 file?)",
            line,
            column,
            hint="save the file as UTF-8 (your editor's encoding menu)",
        ) from None


def deep_flow(text: str) -> tuple[int, int, int] | None:
    """Like :func:`nesting_problem` for flow brackets (``[[[...``), in linear time: PyYAML's scanner
    takes seconds over 100 000 open brackets before its parser would stop. A bracket count that
    passes MAX_DEPTH is confirmed by the parser on the text up to that bracket (a quoted bracket
    is not nesting)."""
    depth = 0
    for m in re.finditer(r"[\[\]{}]", text):
        depth += 1 if m.group() in "[{" else -1
        if depth > MAX_DEPTH:
            return nesting_problem(text[: m.end()])
        depth = max(depth, 0)
    return None


def nesting_problem(text: str) -> tuple[int, int, int] | None:
    """(depth, line, column) where ``text`` nests lists and mappings deeper than MAX_DEPTH, else None.

    Read from PyYAML's event stream, which keeps its own stack (no recursion), so even 100 000
    levels are located at once."""
    depth = 0
    try:
        for event in yaml.parse(text, Loader=yaml.SafeLoader):
            if isinstance(event, (yaml.MappingStartEvent, yaml.SequenceStartEvent)):
                depth += 1
                if depth > MAX_DEPTH:
                    return depth, event.start_mark.line + 1, event.start_mark.column + 1
            elif isinstance(event, (yaml.MappingEndEvent, yaml.SequenceEndEvent)):
                depth -= 1
    except yaml.YAMLError:
        return None
    return None


def surrogate_problem(tree, path: str = "") -> tuple[str, tuple[int, int] | None] | None:
    """(YAML path, (line, column)) of the first text that holds a lone surrogate (``"\\ud800"``),
    which no file or terminal can encode; None if there is none."""
    stack = [(tree, path, None, None)]
    while stack:
        node, p, parent, key = stack.pop()
        if isinstance(node, str):
            if _has_surrogate(node):
                return _printable(p), parent.where(key) if hasattr(parent, "where") else None
        elif isinstance(node, dict):
            for k, v in node.items():
                sub = f"{p}.{k}" if p else str(k)
                if isinstance(k, str) and _has_surrogate(k):
                    return _printable(sub), getattr(node, "key_marks", {}).get(k)
                stack.append((v, sub, node, k))
        elif isinstance(node, list):
            for i, v in enumerate(node):
                stack.append((v, f"{p}[{i}]", node, i))
    return None


def _has_surrogate(text: str) -> bool:
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return True
    return False


def _printable(text: str) -> str:
    """``text`` with lone surrogates written as ``\\ud800`` escapes."""
    return text.encode("utf-8", "backslashreplace").decode("utf-8")


def describe(raw) -> str:
    """How a found YAML value is named in a message: ``a list``, ``the number 5``, ``'abc'``."""
    if raw is None:
        return "nothing (an empty value)"
    if isinstance(raw, bool):
        return f"the boolean {raw!r}"
    if isinstance(raw, (int, float)):
        return f"the number {raw!r}"
    if isinstance(raw, str):
        return repr(raw)
    if isinstance(raw, dict):
        return "a mapping"
    if isinstance(raw, list):
        return "a list"
    return type(raw).__name__
