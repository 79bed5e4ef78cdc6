"""Typing the text columns of CSV and TSV files, the same with and without pyarrow.

Internal to :mod:`ogahc_nx.io`. Both CSV readers hand over their columns as text;
:class:`TextColumnTypes` decides each column's type on its first :data:`TYPE_SAMPLE`
values (whatever the chunk size; columns that share states, like ``state`` and
``next_state``, are decided together) and converts every chunk by the same rules, so the
two readers give the same states:

* a column of integers (optionally signed, blanks or tabs around) gives Python-exact
  integers whatever their size (``int64`` while they fit, Python ints beyond);
* a column of numbers (integers and decimals, ``inf``) gives floats; an integer that a
  float cannot hold exactly is an error, as is a non-finite value (``inf``, ``1e999``);
* any other column gives strings, kept as they are;
* the texts of :data:`MISSING_TEXT` are missing values in every column.

A later value that does not fit the column's type is an error naming its line.
"""
import re

import numpy as np

from .chunks import SHOWN_CHARS, shown

__all__ = ["MISSING_TEXT", "TYPE_SAMPLE", "TextColumnTypes"]

#: Number of values of a column (or group of columns) its type is decided on.
TYPE_SAMPLE = 1000

#: Texts read as missing values (an exact match; quoted or not).
MISSING_TEXT = ("", "NA", "N/A", "n/a", "#N/A", "null", "NULL", "None", "NaN", "nan", "-nan",
                "-NaN")

_INT = r"[ \t]*[+-]?[0-9]+[ \t]*"
_NUMBER = r"[ \t]*[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?[ \t]*"
_NONFINITE = r"[ \t]*[+-]?(?:[iI][nN][fF](?:[iI][nN][iI][tT][yY])?|[nN][aA][nN])[ \t]*"
_PATTERNS = {"int": _INT, "float": f"(?:{_NUMBER}|{_NONFINITE})"}
_COMPILED = {k: re.compile(p) for k, p in _PATTERNS.items()}
_INT64 = (-(2**63), 2**63 - 1)
_EXACT_DIGITS = 15  # integers with more digits are checked to be exact as floats


class TextColumnTypes:
    """The type of each text column of one file, decided on its first values.

    Parameters
    ----------
    groups : list of list of str
        Columns whose values are of one kind (e.g. ``["state", "next_state"]``).
    """

    def __init__(self, groups):
        self.group_of = {name: tuple(g) for g in groups for name in g}
        self.kinds = {}  # group -> "int", "float" or "str"
        self.seen = {g: [0, True, True] for g in set(self.group_of.values())}  # n, int?, num?

    @property
    def decided(self):
        return len(self.kinds) == len(self.seen)

    def observe(self, chunk):
        """Take the chunk's values into the sample of the groups not decided yet."""
        for group, state in self.seen.items():
            if group in self.kinds:
                continue
            rest = TYPE_SAMPLE - state[0]
            for name in group:
                texts = chunk.columns[name][:rest]
                arrow = not isinstance(texts, np.ndarray)
                present = ~(_arrow_missing(texts) if arrow else np.isin(texts, MISSING_TEXT))
                state[0] += int(present.sum()) if name == group[0] else 0
                if state[1]:
                    state[1] = bool((_matches(texts, "int", arrow) | ~present).all())
                if state[2] and not state[1]:
                    state[2] = bool((_matches(texts, "float", arrow) | ~present).all())
            if state[0] >= TYPE_SAMPLE:
                self._decide(group)

    def finish(self):
        """Decide the groups still open (the file had fewer values than the sample)."""
        for group, (n, _, _) in self.seen.items():
            if group not in self.kinds and n:
                self._decide(group)

    def _decide(self, group):
        _, ints, numbers = self.seen[group]
        self.kinds[group] = "int" if ints else "float" if numbers else "str"

    def convert(self, chunk, name):
        """Replace ``chunk.columns[name]`` (text) by typed values; record missing ones."""
        texts = chunk.columns[name]
        arrow = not isinstance(texts, np.ndarray)
        missing = _arrow_missing(texts) if arrow else np.isin(texts, MISSING_TEXT)
        kind = self.kinds.get(self.group_of[name], "str")
        if kind == "str" or missing.all():
            if not arrow:
                chunk.columns[name] = texts.astype(object)
            if missing.any():
                chunk.missing[name] = missing
            return
        if arrow and kind == "int" and _fast_ints(chunk, name, texts, missing):
            return
        fits = _matches(texts, kind, arrow) | missing
        if not fits.all():
            i = int(np.flatnonzero(~fits)[0])
            what = "an integer" if kind == "int" else "a number"
            raise chunk.error(i, name, f"{shown(_text(texts, i, arrow))} is not {what} like the "
                              "values before it; a column must keep one type")
        cleaned = None if arrow else [None if m else t.strip(" \t")
                                      for t, m in zip(texts.tolist(), missing.tolist())]
        if kind == "int":
            values = _ints(chunk, name, texts, missing, arrow, cleaned)
        else:
            values = _floats(chunk, name, texts, missing, arrow, cleaned)
        chunk.columns[name] = values
        if missing.any():
            chunk.missing[name] = missing


def _number(text):
    """A number's text for a message, cut if long."""
    return text if len(text) <= SHOWN_CHARS else shown(text)


def _fast_ints(chunk, name, texts, missing):
    """Convert plain int64 texts with one cast; False if some text needs the full rules.

    pyarrow's cast accepts a subset of the integer texts (no sign ``+``, no blanks), so
    a successful cast gives what the full rules would.
    """
    import pyarrow as pa
    import pyarrow.compute as pc

    try:
        values = pc.cast(texts.fill_null("0"), pa.int64())
    except pa.ArrowInvalid:
        return False
    chunk.columns[name] = values.to_numpy(zero_copy_only=False)
    if missing.any():
        chunk.missing[name] = missing
    return True


def _arrow_missing(texts):
    return texts.is_null().to_numpy(zero_copy_only=False)


def _placeholder(texts, arrow):
    return texts if arrow else texts.astype(object)


def _text(texts, i, arrow):
    return texts[i].as_py() if arrow else str(texts[i])


def _matches(texts, kind, arrow):
    if arrow:
        import pyarrow.compute as pc

        hit = pc.match_substring_regex(texts, f"^(?:{_PATTERNS[kind]})$")
        return hit.fill_null(False).to_numpy(zero_copy_only=False)
    pattern = _COMPILED[kind]
    return np.fromiter((pattern.fullmatch(t) is not None for t in texts.tolist()), dtype=bool,
                       count=len(texts))


def _ints(chunk, name, texts, missing, arrow, cleaned):
    if arrow:
        import pyarrow as pa
        import pyarrow.compute as pc

        clean = pc.replace_substring_regex(pc.utf8_trim(texts, " \t"), r"^\+", "")
        try:
            return pc.cast(clean.fill_null("0"), pa.int64()).to_numpy(zero_copy_only=False)
        except pa.ArrowInvalid:  # beyond int64: exact Python ints
            cleaned = clean.to_pylist()
    values = []
    for i, t in enumerate(cleaned):
        if t is None:
            values.append(0)
            continue
        try:
            values.append(int(t))
        except ValueError:  # more digits than Python converts
            raise chunk.error(i, name, f"an integer of {len(t)} digits is too long to read "
                              "exactly") from None
    if all(_INT64[0] <= v <= _INT64[1] for v in values):
        return np.array(values, dtype=np.int64)
    out = np.empty(len(values), dtype=object)
    out[:] = values
    return out


def _floats(chunk, name, texts, missing, arrow, cleaned):
    if arrow:
        import pyarrow as pa
        import pyarrow.compute as pc

        clean = pc.utf8_trim(texts, " \t")
        try:
            values = pc.cast(clean.fill_null("0"), pa.float64()).to_numpy(zero_copy_only=False)
        except pa.ArrowInvalid:
            values = np.array([0.0 if t is None else float(t) for t in clean.to_pylist()])
        long_int = (_matches(texts, "int", arrow)
                    & (pc.utf8_length(clean).fill_null(0).to_numpy(zero_copy_only=False)
                       > _EXACT_DIGITS))
        cleaned = None
    else:
        values = np.array([0.0 if t is None else float(t) for t in cleaned], dtype=np.float64)
        long_int = _matches(texts, "int", arrow) & np.array(
            [t is not None and len(t) > _EXACT_DIGITS for t in cleaned], dtype=bool)
    for i in np.flatnonzero(long_int & ~missing).tolist():
        text = _text(texts, i, arrow).strip(" \t")
        if not np.isfinite(values[i]) or len(text) > 4000 or int(text) != int(values[i]):
            raise chunk.error(i, name, f"the integer {_number(text)} cannot be kept exactly in a "
                              "column of floats")
    return values
