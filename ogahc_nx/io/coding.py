"""Coding column values to integers, and making logged values hashable.

Internal to :mod:`ogahc_nx.io`. A column of a chunk (a numpy or pyarrow array) becomes an
``int64`` array of codes: integer columns are their own codes, other values (floats,
booleans, strings) get ids in order of first appearance, kept by a :class:`ValueCoder`
across the chunks of a file. :class:`StateCoder` codes one or several state columns
(several give tuple states). :func:`hashable` (defined in :mod:`ogahc_nx.observations`)
is how values logged by an agent (numpy scalars, arrays, lists) become states and
actions, for the episode readers and :class:`ogahc_nx.TransitionRecorder`.
"""
import numpy as np

from ..observations import hashable  # noqa: F401  (re-exported: the readers' name for it)
from .chunks import shown

__all__ = ["hashable", "to_numpy", "describe", "arrow_kind", "ValueCoder", "StateCoder",
           "KIND_NAMES"]


KIND_NAMES = {"i": "integers", "u": "integers", "f": "floats", "b": "booleans", "U": "strings",
               "O": "strings"}


def describe(arr):
    return KIND_NAMES.get(arr.dtype.kind, f"values of dtype {arr.dtype}")


def arrow_kind(typ):
    import pyarrow as pa

    if pa.types.is_dictionary(typ):
        typ = typ.value_type
    if pa.types.is_integer(typ):
        return "i"
    if pa.types.is_floating(typ):
        return "f"
    if pa.types.is_boolean(typ):
        return "b"
    if pa.types.is_string(typ) or pa.types.is_large_string(typ):
        return "O"
    if pa.types.is_null(typ):
        return None
    return str(typ)


def to_numpy(chunk, column, *, allow_missing):
    """The column as a numpy array (int64, float64, bool or object of str) + missing mask.

    Missing values (null, empty, NaN) raise unless ``allow_missing``; then they are
    returned as a mask (None if there are none) and replaced by a placeholder.
    """
    arr = chunk.columns[column]
    missing = chunk.missing.get(column)
    if isinstance(arr, np.ndarray):
        kind = arr.dtype.kind
        if kind in "iu":
            out = _exact_ints(arr)
        elif kind == "f":
            out = arr.astype(np.float64, copy=False)
            bad = ~np.isfinite(out)
            if bad.any():
                missing = bad if missing is None else (missing | bad)
        elif kind == "b":
            out = arr
        elif kind in "US":
            out = arr.astype(str).astype(object) if kind == "S" else arr.astype(object)
            bad = out == ""
            if bad.any():
                missing = bad if missing is None else (missing | bad)
        elif kind == "O":
            out = arr
        else:
            raise chunk.error(
                None, column, f"has dtype {arr.dtype}: expected integers, floats, strings or booleans"
            )
    else:  # pyarrow array
        import pyarrow as pa
        import pyarrow.compute as pc

        kind = arrow_kind(arr.type)
        if kind is None:  # all null
            raise chunk.error(0, column, MISSING_MESSAGE)
        if len(kind) > 1:
            raise chunk.error(
                None, column, f"has type {kind}: expected integers, floats, strings or booleans"
            )
        if arr.null_count:
            missing = arr.is_null().to_numpy(zero_copy_only=False)
        if kind == "O":
            if pa.types.is_dictionary(arr.type):
                arr = arr.cast(arr.type.value_type)
            empty = pc.equal(arr, "").fill_null(False).to_numpy(zero_copy_only=False)
            if empty.any():
                missing = empty if missing is None else (missing | empty)
            out = StringColumn(arr)
        else:
            if pa.types.is_dictionary(arr.type):
                arr = arr.cast(arr.type.value_type)
            if missing is not None:
                fill = {"i": 0, "f": 0.0, "b": False}[kind]
                arr = arr.fill_null(fill)
            out = arr.to_numpy(zero_copy_only=False)
            if kind == "i":
                out = _exact_ints(out)
            elif kind == "f":
                out = out.astype(np.float64, copy=False)
                nan = ~np.isfinite(out)
                if nan.any():
                    missing = nan if missing is None else (missing | nan)
    if missing is not None and not allow_missing:
        i = int(np.flatnonzero(missing)[0])
        raise chunk.error(i, column, MISSING_MESSAGE)
    return out, missing


#: The error of a missing or non-finite value, the same for every format.
MISSING_MESSAGE = "missing or non-finite value (empty, NA, null, NaN or inf)"
_INT64_MAX = np.iinfo(np.int64).max


def _exact_ints(arr):
    """An integer array as int64 if every value fits, else unchanged (uint64 kept exact)."""
    if arr.dtype.kind == "u" and arr.size and arr.max() > _INT64_MAX:
        return arr
    return arr.astype(np.int64, copy=False)


def _needs_table(values):
    """Whether integer ``values`` do not fit int64 (so cannot be their own codes)."""
    return values.dtype.kind in "uO"


def _object_kind(chunk, column, values):
    """"str" or "int" for an object column of Python strings or ints; else an error."""
    first = values[0]
    want = str if isinstance(first, str) else int
    for i, v in enumerate(values):
        if not isinstance(v, want) or isinstance(v, bool):
            what = "a string" if want is str else "an integer"
            raise chunk.error(i, column, f"{shown(v)} is not {what} like the rest")
    return "str" if want is str else "int"


class StringColumn:
    """A pyarrow string array, coded with ``dictionary_encode`` (no Python str per row)."""

    __slots__ = ("arr",)
    dtype = np.dtype(object)

    def __init__(self, arr):
        self.arr = arr

    def __len__(self):
        return len(self.arr)


def local_codes(values):
    """``(uniques list, inverse int64 array)`` of a numpy array or a :class:`StringColumn`."""
    if isinstance(values, StringColumn):
        enc = values.arr.dictionary_encode()
        indices = enc.indices.fill_null(0).to_numpy(zero_copy_only=False).astype(np.int64)
        return enc.dictionary.to_pylist(), indices
    if values.dtype == object:
        table = {}
        inverse = np.fromiter(
            (table.setdefault(v, len(table)) for v in values), dtype=np.int64, count=len(values)
        )
        return list(table), inverse
    uniques, inverse = np.unique(values, return_inverse=True)
    return uniques.tolist(), inverse.reshape(-1).astype(np.int64)


_CODER_KIND_NAMES = {"int": "integers", "float": "floats", "bool": "booleans", "str": "strings"}
_EXACT_FLOAT_INT = 2**53  # every integer up to this size is a float exactly


def float_type(arr):
    """The float dtype of a numpy or pyarrow column (None if not of floats)."""
    if isinstance(arr, np.ndarray):
        return arr.dtype if arr.dtype.kind == "f" else None
    import pyarrow as pa

    typ = arr.type.value_type if pa.types.is_dictionary(arr.type) else arr.type
    if not pa.types.is_floating(typ):
        return None
    return np.dtype(typ.to_pandas_dtype())


def _inexact_int(values):
    """The first integer of ``values`` that a float cannot hold exactly, or None."""
    if values.dtype == object:
        big = [v for v in values.tolist() if not -_EXACT_FLOAT_INT <= v <= _EXACT_FLOAT_INT]
    else:
        big = values[(values > _EXACT_FLOAT_INT) | (values < -_EXACT_FLOAT_INT)].tolist()
    return next((v for v in big if not _float_holds(v)), None)


def _float_holds(v):
    try:
        return int(float(v)) == v
    except OverflowError:
        return False


class ValueCoder:
    """Codes one column to int64: integers are their own codes, other values get ids.

    Floats are coded by value, so the same number must be the same float in every
    column of the coder: floats of different precisions (``float32`` and ``float64``)
    are read only while every value is exact in the narrowest precision met (a
    ``float64`` 0.1 is not the ``float32`` 0.1), else an error names the value.
    In chunks whose integers may mix with floats (:attr:`Chunk.numbers_mix`), integers
    met before or after a float are coded as floats.
    """

    def __init__(self):
        self.kind = None  # "int", "float", "bool", "str"
        self.column = None
        self.values = []  # code -> value (not for identity-coded integers)
        self.index = {}  # value -> code
        # Integers are their own codes until one does not fit int64 or, where integers
        # mix with floats, a float comes: from then on ("wide") they are coded by the
        # table like other values.
        self.wide = False
        self.float_type = None  # the narrowest float dtype met
        self.inexact = None  # an integer met that a float cannot hold (where numbers mix)

    @property
    def identity(self):
        return self.kind == "int" and not self.wide

    def decode(self, code):
        return code if self.identity else self.values[code]

    def decode_many(self, codes):
        codes = codes.tolist()
        if self.identity:
            return codes
        vals = self.values
        return [vals[c] for c in codes]

    def recode(self, codes):
        """Codes given while integers were their own codes, as codes of the table."""
        if not len(codes):
            return codes
        uniques, inverse = np.unique(codes, return_inverse=True)
        index, table = self.index, self.values
        local_to_global = np.empty(len(uniques), dtype=np.int64)
        as_float = self.kind == "float"  # integers met before the first float
        for j, v in enumerate(uniques.tolist()):
            if as_float:
                v = float(v)
            code = index.get(v)
            if code is None:
                code = index[v] = len(table)
                table.append(v)
            local_to_global[j] = code
        return local_to_global[inverse.reshape(-1)]

    def encode(self, chunk, column, *, allow_missing=False):
        precision = float_type(chunk.columns[column])
        values, missing = to_numpy(chunk, column, allow_missing=allow_missing)
        if missing is not None and missing.all():
            # Only missing values (allowed where they are dropped): no type to check.
            return np.zeros(len(missing), dtype=np.int64), missing
        kind = {"i": "int", "u": "int", "f": "float", "b": "bool", "O": "str"}[values.dtype.kind]
        if kind == "str" and not isinstance(values, StringColumn):
            kind = _object_kind(chunk, column, values)
        if kind == "int" and chunk.numbers_mix and self.inexact is None:
            self.inexact = _inexact_int(values if missing is None else values[~missing])
        if self.kind is None:
            self.kind, self.column = kind, column
        elif kind != self.kind:
            if not (chunk.numbers_mix and {kind, self.kind} == {"int", "float"}):
                raise chunk.error(
                    0, column,
                    f"holds {_CODER_KIND_NAMES[kind]} but column {self.column!r} holds "
                    f"{_CODER_KIND_NAMES[self.kind]} up to here; a column must keep one type",
                )
            self._become_floats(chunk, column, values, missing)
            if kind == "int":
                values, kind = values.astype(np.float64), "float"
        if kind == "float":
            self._check_precision(chunk, column, values, missing, precision or np.dtype(np.float64))
        if kind == "int" and not self.wide and _needs_table(values):
            self.wide = True
        if kind == "int" and not self.wide:
            codes = values
        else:
            uniques, inverse = local_codes(values)
            if not uniques:  # only missing values, all masked
                return np.zeros(len(values), dtype=np.int64), missing
            index, table = self.index, self.values
            local_to_global = np.empty(len(uniques), dtype=np.int64)
            for j, v in enumerate(uniques):
                code = index.get(v)
                if code is None:
                    code = index[v] = len(table)
                    table.append(v)
                local_to_global[j] = code
            codes = local_to_global[inverse]
        return codes, missing

    def _become_floats(self, chunk, column, values, missing):
        """Integers and floats in one coder where they may mix: all are coded as floats."""
        if self.inexact is not None:
            where = 0 if missing is None else int(np.flatnonzero(~missing)[0])
            raise chunk.error(
                where, column,
                f"integers and floats make a column of floats, but the integer "
                f"{shown(self.inexact)} cannot be kept exactly as a float")
        if self.kind == "int":
            # Integers so far (their own codes, or a table of ints) become floats.
            self.kind = "float"
            self.values = [float(v) for v in self.values]
            self.index = {v: i for i, v in enumerate(self.values)}
            self.wide = True

    def _check_precision(self, chunk, column, values, missing, precision):
        """Raise unless the floats are exact in the narrowest float precision met."""
        known = self.float_type
        if known is None or precision == known:
            self.float_type = precision if known is None else known
            return
        if precision.itemsize < known.itemsize:  # the floats so far must fit the new one
            earlier = np.asarray(self.values, dtype=np.float64)
            bad = np.flatnonzero(_rounded(earlier, precision) != earlier)
            if len(bad):
                raise chunk.error(
                    0, column,
                    f"holds {precision} values but column {self.column!r} held the {known} "
                    f"value {float(earlier[bad[0]])!r}, which {precision} cannot hold: the "
                    "same number would be two states; save the columns with one float type")
            self.float_type = precision
            return
        narrow = _rounded(values, known) != values
        if missing is not None:
            narrow &= ~missing
        if narrow.any():
            i = int(np.flatnonzero(narrow)[0])
            raise chunk.error(
                i, column,
                f"the {precision} value {float(values[i])!r} cannot be held by {known}, the "
                f"type of column {self.column!r}: the same number would be two states; save "
                "the columns with one float type")


def _rounded(values, precision):
    """``values`` rounded to the float ``precision`` (inf where beyond its range), as float64."""
    with np.errstate(over="ignore"):
        return values.astype(precision).astype(np.float64)


class StateCoder:
    """Codes one or several state columns; several give tuple states."""

    def __init__(self, width, as_tuple):
        self.as_tuple = as_tuple
        self.parts = [ValueCoder() for _ in range(width)]
        self.values = []
        self.index = {}

    @property
    def identity(self):
        return not self.as_tuple and self.parts[0].identity

    @property
    def wide(self):
        return not self.as_tuple and self.parts[0].wide

    def recode(self, codes):
        """See :meth:`ValueCoder.recode` (tuple states are never their own codes)."""
        return codes if self.as_tuple else self.parts[0].recode(codes)

    def decode(self, code):
        return self.values[code] if self.as_tuple else self.parts[0].decode(code)

    def decode_many(self, codes):
        if not self.as_tuple:
            return self.parts[0].decode_many(codes)
        vals = self.values
        return [vals[c] for c in codes.tolist()]

    def encode(self, chunk, columns):
        if not self.as_tuple:
            return self.parts[0].encode(chunk, columns[0])[0]
        kinds = [p.kind for p in self.parts]
        sub = np.column_stack([p.encode(chunk, c)[0] for p, c in zip(self.parts, columns)])
        floated = {j for j, (k, p) in enumerate(zip(kinds, self.parts))
                   if k == "int" and p.kind == "float"}
        if floated and self.values:  # components met as integers are floats from now on
            self.values = [tuple(float(x) if j in floated else x for j, x in enumerate(key))
                           for key in self.values]
            self.index = {key: code for code, key in enumerate(self.values)}
        rows, inverse = np.unique(sub, axis=0, return_inverse=True)
        inverse = inverse.reshape(-1)
        local_to_global = np.empty(len(rows), dtype=np.int64)
        index, table = self.index, self.values
        for j, row in enumerate(rows.tolist()):
            key = tuple(p.decode(c) for p, c in zip(self.parts, row))
            code = index.get(key)
            if code is None:
                code = index[key] = len(table)
                table.append(key)
            local_to_global[j] = code
        return local_to_global[inverse]
