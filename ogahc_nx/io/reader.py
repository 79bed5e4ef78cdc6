"""The transition reader: one file, chunk by chunk, coded to integer triples.

Internal to :mod:`ogahc_nx.io`. :class:`TransitionReader` checks the column arguments,
picks the format module by the file's extension (or ``format=``), codes each chunk's
state, action and successor columns with :mod:`~ogahc_nx.io.coding` and, for episode
rows, pairs consecutive rows with :class:`~ogahc_nx.io.episodes.EpisodeRows`.
"""
import os

import numpy as np

from ..errors import ParameterError, TransitionFileError
from ..validation import check_arguments
from .chunks import CodedChunk
from .coding import StateCoder, ValueCoder, describe, to_numpy
from .delimited import csv_chunks
from .episodes import EpisodeRows
from .jsonl import jsonl_chunks
from .npz import load_npz, npz_chunks, split_state_members
from .parquet import parquet_chunks
from .streams import STDIN, STDIN_NAME, StreamCopy, is_stream
from .textfile import COMPRESSIONS, compression_of, strip_suffix

__all__ = ["FORMATS", "FORMAT_NAMES", "TransitionReader", "resolve_format"]

#: Default number of rows per chunk.
DEFAULT_CHUNK_SIZE = 1 << 18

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
            raise ParameterError(f"format must be one of {FORMAT_NAMES}, got {format!r}", "format")
        fmt = format.lower()
    elif path == STDIN:
        raise ParameterError(f"standard input ({STDIN!r}) has no file name to tell its format "
                             f"from: pass {{format=}} one of {FORMAT_NAMES}", "format")
    elif os.path.isdir(path):
        return "parquet"
    else:
        ext = os.path.splitext(strip_suffix(path).lower())[1]
        if ext not in FORMATS:
            raise ParameterError(
                f"cannot tell the format of {path!r} from its extension {ext!r}: "
                f"pass {{format=}} one of {FORMAT_NAMES}", "format"
            )
        fmt = FORMATS[ext]
    if fmt in ("npz", "parquet") and compression_of(path) and not os.path.isdir(path):
        raise ParameterError(
            f"{path!r}: compressed {fmt} files are not read (they compress their data "
            f"themselves); only csv, tsv and jsonl files may be compressed "
            f"({', '.join(COMPRESSIONS)})"
        )
    return fmt


def column_list(value, argument):
    """A column argument (a name or a non-empty list of names) as a list of names."""
    if isinstance(value, str):
        return [value]
    if isinstance(value, (list, tuple)) and value and all(isinstance(v, str) for v in value):
        return list(value)
    raise ParameterError(f"{argument} must be a column name or a non-empty list of names, got {value!r}",
                         argument)


class TransitionReader:
    """Reads a file chunk by chunk and codes it to ``(n, 3)`` integer arrays."""

    def __init__(self, path, format, state, action, next_state, reward, episode, chunk_size,
                 flags=()):
        path = os.fspath(path)
        self.path = STDIN_NAME if path == STDIN else path  # named in messages
        self.source = path  # the file read: a copy of a stream (see streams)
        self._copy = None
        stream = is_stream(path)
        if not stream and not os.path.exists(path):
            raise FileNotFoundError(2, "no such transition file", path)
        self.format = resolve_format(path, format)
        self.chunk_size = check_arguments("read_transitions", chunk_size=chunk_size)["chunk_size"]
        self.state = column_list(state, "state")
        if not isinstance(action, str):
            raise ParameterError(f"action must be a column name, got {action!r}", "action")
        self.action = action
        if reward is not None and not isinstance(reward, str):
            raise ParameterError(f"reward must be a column name or None, got {reward!r}", "reward")
        self.reward = reward
        if episode is not None and not isinstance(episode, str):
            raise ParameterError(f"episode must be a column name or None, got {episode!r}", "episode")
        self.episode = episode
        if episode is not None:
            if next_state is not None:
                raise ParameterError(
                    "next_state cannot be given with episode: in episode rows the successor "
                    "is the next row of the same episode", "next_state"
                )
            self.next_state = None
        elif next_state is None:
            if len(self.state) > 1:
                raise ParameterError(
                    f"next_state must be given as a list of {len(self.state)} columns "
                    f"matching state={self.state!r}", "next_state"
                )
            self.next_state = ["next_state"]
        else:
            self.next_state = column_list(next_state, "next_state")
            if len(self.next_state) != len(self.state):
                raise ParameterError(
                    f"next_state={next_state!r} must have as many columns as state={state!r}", "next_state"
                )
            if self.next_state == self.state:
                raise ParameterError(
                    f"next_state={next_state!r} names the same column(s) as state: every "
                    "transition would stay in its state; for successors in the next row of "
                    "an episode give episode= instead", "next_state"
                )
        needed = list(self.state) + [action]
        if self.next_state:
            needed += self.next_state
        if reward is not None:
            needed.append(reward)
        if episode is not None:
            needed.append(episode)
        self.flags = list(flags)  # columns read along, not coded (see io.scan)
        needed += self.flags
        self.needed = list(dict.fromkeys(needed))
        as_tuple = not isinstance(state, str)
        if stream:  # read once, after the arguments are checked
            self._copy = StreamCopy(path, text=self.format in ("csv", "tsv", "jsonl"))
            self.source = self._copy.path
        self._npz = None
        if self.format == "npz":
            try:
                self._npz = load_npz(self.source, self.needed)
                if split_state_members(self.source, self._npz, self.needed, self.state,
                                       self.next_state):
                    as_tuple = True
            except TransitionFileError as err:
                self.close()
                raise self._named(err) from None
        self.state_coder = StateCoder(len(self.state), as_tuple)
        self.action_coder = ValueCoder()
        self.episode_coder = ValueCoder()
        self.reward_kind = None

    # -- raw chunks per format ---------------------------------------------------------

    def _raw_chunks(self):
        fmt, source = self.format, self.source
        if fmt in ("csv", "tsv"):
            return csv_chunks(source, "\t" if fmt == "tsv" else ",", self.needed,
                              self.chunk_size, self._groups())
        if fmt == "parquet":
            return parquet_chunks(source, self.needed, self.chunk_size)
        if fmt == "jsonl":
            return jsonl_chunks(source, self.needed, self.chunk_size)
        return npz_chunks(source, self._npz, self.chunk_size)

    def close(self):
        """Remove the copy of a stream (nothing to do for a file)."""
        if self._copy is not None:
            self._copy.remove()

    def _named(self, err):
        """``err`` naming the stream instead of its copy."""
        if self._copy is None or err.path != self.source:
            return err
        return TransitionFileError(self.path, err.problem, location=err.location, column=err.column)

    def _groups(self):
        """Columns coded by one coder: their values must be of one kind."""
        groups = [[s] + ([self.next_state[j]] if self.next_state else [])
                  for j, s in enumerate(self.state)]
        groups += [[c] for c in (self.action, self.reward, self.episode, *self.flags)
                   if c is not None]
        seen, out = set(), []
        for g in groups:
            g = [c for c in dict.fromkeys(g) if c not in seen]
            seen.update(g)
            if g:
                out.append(g)
        return out

    # -- coding ------------------------------------------------------------------------

    def chunks(self):
        """Yield a :class:`CodedChunk` per chunk of the file (possibly with no triple)."""
        try:
            yield from self._coded_chunks()
        except TransitionFileError as err:
            raise self._named(err) from None
        finally:
            self.close()

    def _coded_chunks(self):
        rows = None if self.episode is None else EpisodeRows(self.episode_coder, self.action, self.episode)
        any_rows = False
        for chunk in self._raw_chunks():
            if len(chunk) == 0:
                continue
            any_rows = True
            rewards = self._rewards(chunk)
            before = self._wide()
            coded = self._encode(chunk, rows is not None)
            widened = tuple(n and not b for b, n in zip(before, self._wide()))
            if any(widened):
                # An integer beyond int64, or a float where integers mix with floats: the
                # coder now codes by table. Code the chunk
                # again (its first columns may have been coded before the switch) and
                # recode what was kept from earlier chunks.
                coded = self._encode(chunk, rows is not None)
                if rows is not None:
                    rows.recode(*(c if w else None for c, w in zip(self._coders(), widened)))
            if rows is None:
                s, a, t = coded
                yield CodedChunk(np.column_stack([s, a, t]), rewards, widened[:2])
                continue
            s, (a, a_missing), (e, _) = coded
            codes, r = rows.pair(chunk, s, a, a_missing, e, rewards)
            yield CodedChunk(codes, r, widened[:2])
        if not any_rows:
            raise TransitionFileError(self.path, "the file has no data rows")

    def _coders(self):
        return self.state_coder, self.action_coder, self.episode_coder

    def _wide(self):
        return tuple(c.wide for c in self._coders())

    def _encode(self, chunk, episode_rows):
        s = self.state_coder.encode(chunk, self.state)
        if not episode_rows:
            t = self.state_coder.encode(chunk, self.next_state)
            a, _ = self.action_coder.encode(chunk, self.action)
            return s, a, t
        a = self.action_coder.encode(chunk, self.action, allow_missing=True)
        e = self.episode_coder.encode(chunk, self.episode)
        return s, a, e

    def _rewards(self, chunk):
        """The chunk's rewards (None without a reward column), of one kind across chunks."""
        if self.reward is None:
            return None
        rewards = reward_values(chunk, self.reward)
        kind = rewards.dtype.kind
        if self.reward_kind is None:
            self.reward_kind = kind
        elif kind != self.reward_kind and not {kind, self.reward_kind} <= set("iuf"):
            raise chunk.error(0, self.reward, "the reward column changes type here")
        return rewards


def reward_values(chunk, column):
    """The reward column of a chunk as numbers (no missing value)."""
    arr, _ = to_numpy(chunk, column, allow_missing=False)
    if arr.dtype.kind not in "iuf":
        raise chunk.error(0, column, f"rewards must be numbers, got {describe(arr)}")
    return arr
