"""The transition reader: one file, chunk by chunk, coded to integer triples.

Internal to :mod:`ogahc_nx.io`. :class:`TransitionReader` checks the column arguments,
picks the format module by the file's extension (or ``format=``), codes each chunk's
state, action and successor columns with :mod:`~ogahc_nx.io.coding` and, for episode
rows, pairs consecutive rows with :class:`~ogahc_nx.io.episodes.EpisodeRows`.
"""
import os
from numbers import Integral

import numpy as np

from ..errors import ParameterError, TransitionFileError
from .chunks import CodedChunk
from .coding import StateCoder, ValueCoder, describe, to_numpy
from .delimited import csv_chunks
from .episodes import EpisodeRows
from .jsonl import jsonl_chunks
from .npz import load_npz, npz_chunks, split_state_members
from .parquet import parquet_chunks

__all__ = ["FORMATS", "FORMAT_NAMES", "TransitionReader", "resolve_format"]

#: File extension -> format name.
FORMATS = {
    ".csv": "csv",
    ".tsv": "tsv",
    ".tab": "tsv",
    ".jsonl": "jsonl",
    ".ndjson": "jsonl",
    ".npz": "npz",
    ".parquet": "parquet",
    ".pq": "parquet",
}
FORMAT_NAMES = ("csv", "tsv", "jsonl", "npz", "parquet")


def resolve_format(path, format):
    """The format name of ``path``: ``format`` checked, or from the extension."""
    if format is not None:
        if not isinstance(format, str) or format.lower() not in FORMAT_NAMES:
            raise ParameterError(f"format must be one of {FORMAT_NAMES}, got {format!r}")
        return format.lower()
    if os.path.isdir(path):
        return "parquet"
    name = path.lower()
    for suffix in (".gz", ".bz2"):
        if name.endswith(suffix):
            name = name[: -len(suffix)]
    ext = os.path.splitext(name)[1]
    if ext not in FORMATS:
        raise ParameterError(
            f"cannot tell the format of {path!r} from its extension {ext!r}: "
            f"pass format= one of {FORMAT_NAMES}"
        )
    return FORMATS[ext]


def column_list(value, argument):
    """A column argument (a name or a non-empty list of names) as a list of names."""
    if isinstance(value, str):
        return [value]
    if isinstance(value, (list, tuple)) and value and all(isinstance(v, str) for v in value):
        return list(value)
    raise ParameterError(f"{argument} must be a column name or a non-empty list of names, got {value!r}")


class TransitionReader:
    """Reads a file chunk by chunk and codes it to ``(n, 3)`` integer arrays."""

    def __init__(self, path, format, state, action, next_state, reward, episode, chunk_size):
        path = os.fspath(path)
        self.path = path
        if not os.path.exists(path):
            raise FileNotFoundError(2, "no such transition file", path)
        self.format = resolve_format(path, format)
        if isinstance(chunk_size, bool) or not isinstance(chunk_size, Integral) or chunk_size < 1:
            raise ParameterError(f"chunk_size must be a positive integer, got {chunk_size!r}")
        self.chunk_size = int(chunk_size)
        self.state = column_list(state, "state")
        if not isinstance(action, str):
            raise ParameterError(f"action must be a column name, got {action!r}")
        self.action = action
        if reward is not None and not isinstance(reward, str):
            raise ParameterError(f"reward must be a column name or None, got {reward!r}")
        self.reward = reward
        if episode is not None and not isinstance(episode, str):
            raise ParameterError(f"episode must be a column name or None, got {episode!r}")
        self.episode = episode
        if episode is not None:
            if next_state is not None:
                raise ParameterError(
                    "next_state cannot be given with episode: in episode rows the successor "
                    "is the next row of the same episode"
                )
            self.next_state = None
        elif next_state is None:
            if len(self.state) > 1:
                raise ParameterError(
                    f"next_state must be given as a list of {len(self.state)} columns "
                    f"matching state={self.state!r}"
                )
            self.next_state = ["next_state"]
        else:
            self.next_state = column_list(next_state, "next_state")
            if len(self.next_state) != len(self.state):
                raise ParameterError(
                    f"next_state={next_state!r} must have as many columns as state={state!r}"
                )
        needed = list(self.state) + [action]
        if self.next_state:
            needed += self.next_state
        if reward is not None:
            needed.append(reward)
        if episode is not None:
            needed.append(episode)
        self.needed = list(dict.fromkeys(needed))
        as_tuple = not isinstance(state, str)
        self._npz = None
        if self.format == "npz":
            self._npz = load_npz(self.path, self.needed)
            if split_state_members(self.path, self._npz, self.needed, self.state, self.next_state):
                as_tuple = True
        self.state_coder = StateCoder(len(self.state), as_tuple)
        self.action_coder = ValueCoder()
        self.episode_coder = ValueCoder()
        self.reward_kind = None

    # -- raw chunks per format ---------------------------------------------------------

    def _raw_chunks(self):
        fmt = self.format
        if fmt in ("csv", "tsv"):
            return csv_chunks(self.path, "\t" if fmt == "tsv" else ",", self.needed, self.chunk_size)
        if fmt == "parquet":
            return parquet_chunks(self.path, self.needed, self.chunk_size)
        if fmt == "jsonl":
            return jsonl_chunks(self.path, self.needed, self.chunk_size)
        return npz_chunks(self.path, self._npz, self.chunk_size)

    # -- coding ------------------------------------------------------------------------

    def chunks(self):
        """Yield a :class:`CodedChunk` per chunk of the file (possibly with no triple)."""
        rows = None if self.episode is None else EpisodeRows(self.episode_coder, self.action, self.episode)
        any_rows = False
        for chunk in self._raw_chunks():
            if len(chunk) == 0:
                continue
            any_rows = True
            rewards = self._rewards(chunk)
            s = self.state_coder.encode(chunk, self.state)
            if rows is None:
                t = self.state_coder.encode(chunk, self.next_state)
                a, _ = self.action_coder.encode(chunk, self.action)
                yield CodedChunk(np.column_stack([s, a, t]), rewards)
                continue
            a, a_missing = self.action_coder.encode(chunk, self.action, allow_missing=True)
            e, _ = self.episode_coder.encode(chunk, self.episode)
            codes, r = rows.pair(chunk, s, a, a_missing, e, rewards)
            yield CodedChunk(codes, r)
        if not any_rows:
            raise TransitionFileError(self.path, "the file has no data rows")

    def _rewards(self, chunk):
        """The chunk's rewards (None without a reward column), of one kind across chunks."""
        if self.reward is None:
            return None
        rewards = reward_values(chunk, self.reward)
        kind = rewards.dtype.kind
        if self.reward_kind is None:
            self.reward_kind = kind
        elif kind != self.reward_kind and not (kind in "iu" and self.reward_kind == "f"):
            raise chunk.error(0, self.reward, "the reward column changes type here")
        return rewards


def reward_values(chunk, column):
    """The reward column of a chunk as numbers (no missing value)."""
    arr, _ = to_numpy(chunk, column, allow_missing=False)
    if arr.dtype.kind not in "iuf":
        raise chunk.error(0, column, f"rewards must be numbers, got {describe(arr)}")
    return arr
