"""EusLisp's reader syntax: S-expressions with positions, so errors can say file, line and column.

Symbols are case-insensitive in EusLisp; they are kept lower-case here, as irteusgl prints them.
`#f(...)` float vectors and `#2f(...)` matrices are read as numpy arrays.
"""
import re
from dataclasses import dataclass

import numpy as np


class EusLispError(ValueError):
    """Input outside what this reader handles; the message starts with FILE:LINE:COLUMN."""


@dataclass(frozen=True)
class Position:
    source: str
    line: int
    column: int

    def __str__(self):
        return f"{self.source}:{self.line}:{self.column}"


class Symbol(str):
    """A symbol; keywords keep their leading colon (`:name`)."""

    position = None
    package = None  # 'ros' for ros::get-param

    @property
    def is_keyword(self):
        return self.startswith(":")

    def __repr__(self):
        return f"Symbol({str(self)!r})"


class SList(list):
    """A parenthesised list that remembers where it opened."""

    position = None


def symbol(name, position=None):
    out = Symbol(name.lower())
    out.position = position
    return out


NIL = symbol("nil")
T = symbol("t")
_NUMBER = re.compile(r"^[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?$")
_DELIMITERS = set("()'\";` \t\r\n")


class _Reader:
    def __init__(self, text, source, on_unclosed=None):
        self.text, self.source = text, source
        self.index, self.line, self.column = 0, 1, 1
        self.on_unclosed = on_unclosed

    def position(self):
        return Position(self.source, self.line, self.column)

    def fail(self, position, message):
        raise EusLispError(f"{position}: {message}")

    def peek(self, offset=0):
        i = self.index + offset
        return self.text[i] if i < len(self.text) else ""

    def advance(self, count=1):
        for _ in range(count):
            if self.text[self.index] == "\n":
                self.line, self.column = self.line + 1, 1
            else:
                self.column += 1
            self.index += 1

    def skip_blanks(self):
        while self.index < len(self.text):
            char = self.peek()
            if char in " \t\r\n":
                self.advance()
            elif char == ";":
                while self.index < len(self.text) and self.peek() != "\n":
                    self.advance()
            elif char == "#" and self.peek(1) == "|":
                start = self.position()
                self.advance(2)
                while not (self.peek() == "|" and self.peek(1) == "#"):
                    if self.index >= len(self.text):
                        self.fail(start, "unterminated #| comment")
                    self.advance()
                self.advance(2)
            else:
                return

    def read_all(self):
        forms = []
        while True:
            self.skip_blanks()
            if self.index >= len(self.text):
                return forms
            forms.append(self.read())

    def read(self):
        self.skip_blanks()
        start = self.position()
        char = self.peek()
        if char == "":
            self.fail(start, "unexpected end of file")
        if char == "(":
            return self.read_list(start)
        if char == ")":
            self.fail(start, "unbalanced ')': no list is open here")
        if char == "'":
            self.advance()
            return self._wrap(start, [symbol("quote", start), self.read()])
        if char == '"':
            return self.read_string(start)
        if char == "`":
            self.advance()
            return self._wrap(start, [symbol("backquote", start), self.read()])
        if char == ",":
            spliced = self.peek(1) == "@"
            self.advance(2 if spliced else 1)
            return self._wrap(start, [symbol("comma-at" if spliced else "comma", start), self.read()])
        if char == "#":
            return self.read_dispatch(start)
        return self.read_atom(start)

    def _wrap(self, position, items):
        out = SList(items)
        out.position = position
        return out

    def read_list(self, start):
        self.advance()
        items = []
        while True:
            self.skip_blanks()
            if self.index >= len(self.text):
                if self.on_unclosed is None:
                    self.fail(start, "unbalanced '(': the list opened here is never closed")
                self.on_unclosed(start)  # EusLisp's own reader closes it at the end of the file
                return self._wrap(start, items)
            if self.peek() == ")":
                self.advance()
                return self._wrap(start, items)
            item = self.read()
            if isinstance(item, Symbol) and item == "." and items:
                # (a . b): JSK's :objects alists; read as the two-element list (a b)
                items.append(self.read())
                self.skip_blanks()
                if self.peek() != ")":
                    self.fail(start, "a dotted pair needs exactly one item after '.'")
                continue
            items.append(item)

    def read_string(self, start):
        self.advance()
        chars = []
        while True:
            if self.index >= len(self.text):
                self.fail(start, "unterminated string")
            char = self.peek()
            self.advance()
            if char == "\\":
                chars.append(self.peek())
                self.advance()
            elif char == '"':
                return "".join(chars)
            else:
                chars.append(char)

    def read_dispatch(self, start):
        following = self.peek(1)
        if following == "\\":  # #\a: a character, kept as its code as EusLisp does
            self.advance(2)
            begin = self.index
            self.advance()
            while self.index < len(self.text) and self.peek() not in _DELIMITERS:
                self.advance()
            name = self.text[begin:self.index]
            named = {"space": " ", "newline": "\n", "tab": "\t", "return": "\r"}
            if len(name) != 1 and name.lower() not in named:
                self.fail(start, f"unknown character name '#\\{name}'")
            return ord(name if len(name) == 1 else named[name.lower()])
        if following == "'":
            self.advance(2)
            return self._wrap(start, [symbol("function", start), self.read()])
        if following == "f" and self.peek(2) == "(":
            self.advance(2)
            return self.numbers(self.read_list(self.position()), start, "#f")
        if following == "2" and self.peek(2) == "f" and self.peek(3) == "(":
            self.advance(3)
            rows = self.read_list(self.position())
            matrix = [self.numbers(row, start, "#2f") if isinstance(row, list) else None for row in rows]
            if not matrix or any(row is None for row in matrix) or len({len(row) for row in matrix}) != 1:
                self.fail(start, "#2f needs a list of equally long rows of numbers")
            return np.array(matrix)
        self.fail(start, f"reader macro '#{following}' is outside the subset this reader handles")

    def numbers(self, items, start, what):
        if not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in items):
            self.fail(start, f"{what}(...) holds only numbers")
        return np.array(items, dtype=float)

    def read_atom(self, start):
        begin = self.index
        while self.index < len(self.text) and self.peek() not in _DELIMITERS:
            self.advance()
        token = self.text[begin:self.index]
        if _NUMBER.match(token):
            return float(token) if any(c in token for c in ".eE") else int(token)
        if "|" in token:
            self.fail(start, f"'|' in symbol '{token}' is outside the subset this reader handles")
        if "::" in token or (":" in token[1:] and not token.startswith(":")):
            # package prefixes (unix::getenv) are dropped from the name and kept beside it
            out = symbol(token.split(":")[-1], start)
            out.package = token.split(":")[0].lower()
            return out
        return symbol(token, start)


def read_text(text, source="<string>", on_unclosed=None):
    """Every top-level form of `text`.  A list still open at the end is an error, or, with
    `on_unclosed` (called with where it opened), closed there as EusLisp's reader does."""
    return _Reader(text, source, on_unclosed).read_all()


def read_file(path):
    try:
        with open(path, encoding="utf-8") as stream:
            text = stream.read()
    except OSError as error:
        raise EusLispError(f"{path}: cannot read: {error.strerror}") from error
    return read_text(text, str(path))
