"""How ``ogahc-nx analyse`` reads its input: abstraction, decoding, flags, terminal states.

The pieces of :mod:`ogahc_nx.commands.analyse` that turn the options about the input into
what the readers and the pipeline take: the state abstraction and the action labelling,
the observation decoder of ``--one-hot`` / ``--state-fn``, the terminal states of
``--terminated`` / ``--truncated`` or ``--terminal-states``, and the values of
``--env-kwargs`` and ``--terminal-states``.
"""
import json

import networkx as nx
import numpy as np

from ..errors import ParameterError

__all__ = ["state_abstraction", "action_labelling", "preprocessing_of", "with_decoder", "decoder_of",
           "read_options", "check_flag_options", "flagged_terminal_states", "decoded_log",
           "episode_ends", "check_terminal_states", "parse_env_kwargs", "parse_state",
           "column_option", "PYTHON_CONSTANTS"]


def column_option(columns):
    """One column name as a string, several as a list (a reader's ``state=`` value)."""
    return columns[0] if len(columns) == 1 else list(columns)


def state_abstraction(args):
    """The state abstraction the options ask for (None for none).

    Examples
    --------
    >>> import argparse
    >>> from ogahc_nx.commands.analyse_inputs import state_abstraction
    >>> state_abstraction(argparse.Namespace(cell_size=[0.1, 0.01], cell_origin=None,
    ...                                      kmeans=None, seed=None))
    GridAbstraction([0.1, 0.01])
    """
    from ..abstractions import GridAbstraction, KMeansAbstraction

    if args.cell_size is not None and args.kmeans is not None:
        raise ParameterError("give --cell-size or --kmeans, not both")
    if args.cell_origin is not None and args.cell_size is None:
        raise ParameterError("--cell-origin needs --cell-size")
    if args.cell_size is not None:
        size = args.cell_size[0] if len(args.cell_size) == 1 else args.cell_size
        origin = 0.0 if args.cell_origin is None else (
            args.cell_origin[0] if len(args.cell_origin) == 1 else args.cell_origin)
        return GridAbstraction(size, origin=origin)
    if args.kmeans is not None:
        return KMeansAbstraction(args.kmeans, seed=args.seed)
    return None


def action_labelling(args):
    """The action abstraction of ``--action-abstraction`` (a name, or a grid)."""
    from ..abstractions import action_abstraction

    if args.action_cell_size is not None and args.action_abstraction != "grid":
        raise ParameterError("--action-cell-size needs --action-abstraction grid")
    if args.action_abstraction == "grid":
        if args.action_cell_size is None:
            raise ParameterError("--action-abstraction grid needs --action-cell-size")
        size = args.action_cell_size
        return action_abstraction("grid", cell_size=size[0] if len(size) == 1 else size)
    return args.action_abstraction


def preprocessing_of(args, abstraction):
    from ..abstractions import describe

    if (abstraction is None and args.state_key is None and args.dims is None
            and args.state_attr is None and args.self_loops is None
            and args.action_abstraction == "auto"
            and not args.one_hot and args.state_fn is None):
        return None
    return with_decoder(
        {"state": describe(abstraction), "state_key": args.state_key,
         "dims": args.dims, "state_attr": args.state_attr,
         "actions": args.action_abstraction,
         "self_loops": args.self_loops or ("keep" if abstraction is None else "drop")}, args)


def with_decoder(preprocessing, args):
    """``preprocessing`` with ``one_hot`` and ``state_fn`` when they are given."""
    if args.one_hot or args.state_fn is not None:
        preprocessing = {**preprocessing, "one_hot": bool(args.one_hot), "state_fn": args.state_fn}
    return preprocessing


def decoder_of(args):
    """The function of ``--one-hot`` and ``--state-fn`` (one-hot index first), or None."""
    from ..observations import load_state_fn, observation_decoder

    state_fn = None if args.state_fn is None else load_state_fn(args.state_fn)
    return observation_decoder(one_hot=args.one_hot, state_fn=state_fn)


def read_options(args):
    return dict(format=args.format, state=column_option(args.state) if args.state else "state",
                action=args.action or "action",
                next_state=column_option(args.next_state) if args.next_state else None,
                episode=args.episode)


def check_flag_options(args):
    if args.truncated is not None and args.terminated is None:
        raise ParameterError("--truncated needs --terminated (a terminal state is the next "
                             "state of a row that terminated and was not truncated)")
    if args.terminated is not None and args.terminal_states is not None:
        raise ParameterError("give --terminated or --terminal-states, not both")


def flagged_terminal_states(args):
    """The terminal states of ``--terminated`` (and ``--truncated``) columns."""
    from ..io import read_terminal_states

    return read_terminal_states(args.path, terminated=args.terminated,
                                truncated=args.truncated, **read_options(args))


def decoded_log(data, terminal, decoder, args):
    """The transitions and terminal states with ``--one-hot``/``--state-fn`` applied."""
    from ..analysis.logs import decode_log

    return decode_log(data, terminal, decoder, args.path, self_loops=args.self_loops,
                      **read_options(args))


def episode_ends(transitions):
    """The last state of every episode of ordered transitions (a state not continued)."""
    if isinstance(transitions, np.ndarray):
        transitions = list(map(tuple, transitions.tolist()))
    ends = {t for (_, _, t), (s, _, _) in zip(transitions, transitions[1:]) if s != t}
    if transitions:
        ends.add(transitions[-1][2])
    return ends


#: Python's spellings of the JSON constants, accepted in ``--env-kwargs`` values.
PYTHON_CONSTANTS = {"True": True, "False": False, "None": None}


def check_terminal_states(terminal, data, texts):
    """Refuse ``--terminal-states`` values that are no state of the (abstracted) log."""
    if isinstance(data, nx.DiGraph):
        states = data
    elif isinstance(data, np.ndarray):
        states = set(data[:, 0].tolist()) | set(data[:, -1].tolist())
    else:
        states = {t[0] for t in data} | {t[-1] for t in data}
    unmatched = [t for t in terminal if t not in states]
    if unmatched:
        examples = ", ".join(_short(repr(s)) for s in sorted(states, key=repr)[:3])
        raise ParameterError(
            f"--terminal-states {' '.join(map(_short, texts))}: "
            f"{', '.join(_short(repr(t)) for t in unmatched)} "
            f"{'is' if len(unmatched) == 1 else 'are'} no state of the log (its states look "
            f"like {examples}); give states as JSON values (5, \"s1\", [3, 4]) or 'last'")


def parse_env_kwargs(items):
    """``KEY=VALUE`` words as a dict; VALUE is JSON when it parses as JSON, else a string.

    Python's ``True``, ``False`` and ``None`` are read as JSON's ``true``, ``false`` and
    ``null`` (the string ``"False"`` would be true). A VALUE that starts like a JSON list,
    object or string (``[``, ``{``, ``"``) but is not valid JSON is an error, not a string.

    Examples
    --------
    >>> from ogahc_nx.commands.analyse_inputs import parse_env_kwargs
    >>> parse_env_kwargs(["map_name=8x8", "is_slippery=false", "max_steps=100", "p=[1, 2]"])
    {'map_name': '8x8', 'is_slippery': False, 'max_steps': 100, 'p': [1, 2]}
    >>> parse_env_kwargs(["is_slippery=False", "desc=None"])
    {'is_slippery': False, 'desc': None}
    >>> parse_env_kwargs(['desc=["SF","FG"'])
    Traceback (most recent call last):
    ...
    ogahc_nx.errors.ParameterError: --env-kwargs desc: '["SF","FG"' is not valid JSON (expecting ',' delimiter at character 10); quote a string that starts with [, { or " as a JSON string
    """
    import json

    if items is None:
        return None
    out = {}
    for item in items:
        key, sep, value = item.partition("=")
        if not sep or not key.isidentifier():
            raise ParameterError(f"--env-kwargs takes KEY=VALUE words, got {item!r}")
        if value in PYTHON_CONSTANTS:
            out[key] = PYTHON_CONSTANTS[value]
            continue
        try:
            out[key] = json.loads(value)
        except ValueError as err:
            if value.lstrip()[:1] in ("[", "{", '"'):
                reason = f"{err.msg} at character {err.pos}".lower()
                raise ParameterError(
                    f"--env-kwargs {key}: {value!r} is not valid JSON ({reason}); quote a "
                    "string that starts with [, { or \" as a JSON string") from None
            out[key] = value
    return out


def parse_state(text):
    """A state given on the command line: a JSON value (lists become tuples), else the text."""
    value = _json_or_text(text)

    def tuples(v):
        return tuple(tuples(x) for x in v) if isinstance(v, list) else v

    return tuples(value)


def _json_or_text(text):
    import json

    try:
        return json.loads(text)
    except ValueError:
        return text


def _short(text, limit=40):
    return text if len(text) <= limit else text[:limit - 3] + "..."
