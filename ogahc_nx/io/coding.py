"""Coding column values to integers, and making logged values hashable.

Internal to :mod:`ogahc_nx.io`. A column of a chunk (a numpy or pyarrow array) becomes an
``int64`` array of codes: integer columns are their own codes, other values (floats,
booleans, strings) get ids in order of first appearance, kept by a :class:`ValueCoder`
across the chunks of a file. :class:`StateCoder` codes one or several state columns
(several give tuple states). :func:`hashable` is how values logged by an agent (numpy
scalars, arrays, lists) become states and actions, for the episode readers and
:class:`ogahc_nx.TransitionRecorder`.
"""
import numpy as np

from .chunks import shown

__all__ = ["hashable", "to_numpy", "describe", "arrow_kind", "ValueCoder", "StateCoder",
           "KIND_NAMES"]


def hashable(x):
    """A logged value as a hashable state or action.

    numpy scalars become Python scalars, arrays and lists (nested) tuples; anything else
    is returned as it is (and may still be unhashable, e.g. a dict: callers check).

    Parameters
    ----------
    x : object
        An observation or action as an environment or a log gives it.

    Returns
    -------
    object
        ``x`` as a Python scalar or (nested) tuple.

    Examples
    --------
    >>> import numpy as np
    >>> from ogahc_nx.io.coding import hashable
    >>> hashable(np.int64(3)), hashable(np.array([[0, 1], [2, 3]])), hashable([1, [2]])
    (3, ((0, 1), (2, 3)), (1, (2,)))
    """
    if isinstance(x, np.ndarray):
        x = x.tolist()
    elif isinstance(x, np.generic):
        return x.item()
    if isinstance(x, list):
        return tuple(hashable(v) for v in x)
    return x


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


class ValueCoder:
    """Codes one column to int64: integers are their own codes, other values get ids."""

    def __init__(self):
        self.kind = None  # "int", "float", "bool", "str"
        self.column = None
        self.values = []  # code -> value (not for identity-coded integers)
        self.index = {}  # value -> code
        # Integers are their own codes until one does not fit int64: from then on
        # ("wide") they are coded by the table like other values.
        self.wide = False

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
        for j, v in enumerate(uniques.tolist()):
            code = index.get(v)
            if code is None:
                code = index[v] = len(table)
                table.append(v)
            local_to_global[j] = code
        return local_to_global[inverse.reshape(-1)]

    def encode(self, chunk, column, *, allow_missing=False):
        values, missing = to_numpy(chunk, column, allow_missing=allow_missing)
        if missing is not None and missing.all():
            # Only missing values (allowed where they are dropped): no type to check.
            return np.zeros(len(missing), dtype=np.int64), missing
        kind = {"i": "int", "u": "int", "f": "float", "b": "bool", "O": "str"}[values.dtype.kind]
        if kind == "str" and not isinstance(values, StringColumn):
            kind = _object_kind(chunk, column, values)
        if self.kind is None:
            self.kind, self.column = kind, column
        elif kind != self.kind:
            raise chunk.error(
                0, column,
                f"holds {_CODER_KIND_NAMES[kind]} but column {self.column!r} holds "
                f"{_CODER_KIND_NAMES[self.kind]} up to here; a column must keep one type",
            )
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
        sub = np.column_stack([p.encode(chunk, c)[0] for p, c in zip(self.parts, columns)])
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
