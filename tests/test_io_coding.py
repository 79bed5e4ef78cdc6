"""Tests of ogahc_nx.io.coding: column values to integer codes, logged values to states."""
import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from ogahc_nx.io.chunks import Chunk
from ogahc_nx.io.coding import StateCoder, ValueCoder, hashable


def test_hashable():
    assert hashable(np.int64(3)) == 3 and type(hashable(np.int64(3))) is int
    assert type(hashable(np.float32(0.5))) is float
    assert hashable(np.array([[0, 1], [2, 3]])) == ((0, 1), (2, 3))
    assert hashable([1, [2, np.int8(3)]]) == (1, (2, 3))
    assert hashable("s") == "s" and hashable((1, 2)) == (1, 2)
    d = {"a": 1}
    assert hashable(d) is d  # not made hashable: callers check


def chunks_of(values, sizes):
    out, start = [], 0
    for n in sizes:
        if start >= len(values):
            break
        out.append(values[start:start + n])
        start += n
    if start < len(values):
        out.append(values[start:])
    return out


@settings(max_examples=60, deadline=None)
@given(
    values=st.one_of(
        st.lists(st.integers(-2**63, 2**63 - 1), min_size=1, max_size=40),
        st.lists(st.text(min_size=1, max_size=3), min_size=1, max_size=40),
        st.lists(st.booleans(), min_size=1, max_size=40),
        st.lists(st.floats(allow_nan=False, allow_infinity=False), min_size=1, max_size=40),
    ),
    sizes=st.lists(st.integers(1, 9), min_size=1, max_size=8),
)
def test_value_coder_round_trips_across_chunks(values, sizes):
    coder = ValueCoder()
    codes = []
    first = 0
    for piece in chunks_of(values, sizes):
        arr = np.array(piece, dtype=object if isinstance(piece[0], str) else None)
        c, missing = coder.encode(Chunk("t.csv", {"v": arr}, first), "v")
        assert missing is None
        codes.append(c)
        first += len(piece)
    codes = np.concatenate(codes)
    assert coder.decode_many(codes) == list(values)
    # equal values, equal codes; different values, different codes
    pairs = dict(zip(codes.tolist(), values))
    assert len(pairs) == len(set(values))


@settings(max_examples=40, deadline=None)
@given(rows=st.lists(st.tuples(st.integers(0, 3), st.sampled_from("ab")), min_size=1,
                     max_size=30))
def test_state_coder_tuples(rows):
    coder = StateCoder(2, as_tuple=True)
    xs = np.array([r[0] for r in rows])
    ys = np.array([r[1] for r in rows], dtype=object)
    codes = coder.encode(Chunk("t.csv", {"x": xs, "y": ys}, 0), ["x", "y"])
    assert coder.decode_many(codes) == rows
