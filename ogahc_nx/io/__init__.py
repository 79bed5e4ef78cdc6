r"""Read sample transition graphs (Section 3.1) from files and episode records.

Transitions logged by an agent are usually kept in files. :func:`read_transitions` turns
such a file into the sample transition graph of Section 3.1 without ever holding the rows
as Python objects (the file is read in chunks, coded to integers and counted in numpy);
:func:`iter_transition_chunks` hands out the same chunks for code that streams
transitions itself.

Two layouts are understood:

* **transition rows**: one row per transition, with columns for the state, the action and
  the successor state (``state``, ``action``, ``next_state`` by default);
* **episode rows**: one row per time step with an ``episode`` column and no successor
  column; consecutive rows of one episode make the transitions
  :math:`(s_t, a_t, s_{t+1})`.

:func:`from_episodes` does the same for episode records shaped like Minari's
``EpisodeData`` (``observations`` with one more entry than ``actions``), so Minari data
sets load without Minari being a dependency.

Formats: CSV and TSV (streamed by pyarrow when the ``io`` extra is installed, else by the
standard :mod:`csv` module, slower, with the same results), Parquet (a file, or a directory read as one data
set; needs the ``io`` extra), JSON Lines and NumPy ``.npz`` (only NumPy).

Modules
-------
transitions
    :func:`read_transitions` and :func:`iter_transition_chunks` (the public entry points).
episodes
    Episode rows of a file and Minari-shaped episode records.
arrays
    :func:`from_arrays`: transitions held as arrays (one row per transition), with
    ``terminated``/``truncated`` flags and one-hot observations.
scan
    :func:`read_terminal_states`: the terminal states of a file's ``terminated`` and
    ``truncated`` columns; the line of a state (for errors).
replay_buffer
    :func:`from_replay_buffer`: a replay buffer shaped like Stable-Baselines3's.
minari
    :func:`read_minari`: a Minari data set by id, from the local store.
reader
    One file, chunk by chunk, coded to integer triples (internal).
coding
    Column values to integer codes (internal).
counting
    Counting the coded ``(s, a, s')`` rows of a file, chunk by chunk (internal).
distributed
    Counting a Parquet data set on a Dask cluster (``scheduler=``; internal).
chunks
    The chunk of columns every format reader yields (internal).
textfile
    Opening text logs: decompression, binary data and invalid UTF-8 (internal).
textcolumns
    Typing CSV/TSV text columns, the same with and without pyarrow (internal).
streams
    Standard input (``-``) and FIFOs, read once into a temporary copy (internal).
delimited, jsonl, npz, parquet
    One module per file format (internal).
"""
from ..errors import TransitionFileError
from .episodes import episode_transitions, from_episodes
from .arrays import from_arrays
from .replay_buffer import from_replay_buffer
from .transitions import DEFAULT_CHUNK_SIZE, iter_transition_chunks, read_transitions
from .minari import read_minari
from .scan import read_terminal_states
from .partitions import read_partition

__all__ = [
    "TransitionFileError",
    "read_transitions",
    "iter_transition_chunks",
    "episode_transitions",
    "from_episodes",
    "from_arrays",
    "from_replay_buffer",
    "read_minari",
    "read_terminal_states",
    "read_partition",
    "DEFAULT_CHUNK_SIZE",
]
