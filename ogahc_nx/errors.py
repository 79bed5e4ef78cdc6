"""The errors a user can act on: bad input files, bad state files, bad arguments.

Library code raises these at its boundaries (where a file is read, a state file loaded,
or the arguments of a pipeline checked). The command line catches only
:class:`InputError` (one line on stderr, exit code 2); any other exception is a bug and
shows its traceback. Each type also derives from ``ValueError``, which these errors were
before they had types of their own, so ``except ValueError`` keeps working.
"""
import os

__all__ = ["InputError", "TransitionFileError", "PartitionFileError", "StateFileError",
           "ParameterError", "ObservationError"]


class InputError(Exception):
    """Base class of the errors caused by the user's input, not by a bug.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> issubclass(ox.TransitionFileError, ox.InputError)
    True
    >>> issubclass(ox.StateFileError, ox.InputError), issubclass(ox.InputError, ValueError)
    (True, False)
    """


class TransitionFileError(InputError, ValueError):
    """A transition file cannot be read as transitions.

    The message names the file, the line (text formats, counted from 1 with the header as
    line 1) or row (binary formats, counted from 0) and the column. They are also kept as
    attributes.

    Parameters
    ----------
    path : str or os.PathLike
        The file (for a Parquet data set: the file inside it).
    problem : str
        What is wrong, as a phrase that follows the location.
    location : str, optional
        ``"line N"`` or ``"row N"``; None if the problem concerns the whole file.
    column : str, optional
        The column concerned, if any.

    Attributes
    ----------
    path : str
    location : str or None
    column : str or None

    Examples
    --------
    >>> from ogahc_nx.errors import TransitionFileError
    >>> err = TransitionFileError("log.csv", "missing value", location="line 3", column="action")
    >>> print(err)
    log.csv, line 3, column 'action': missing value
    >>> err.location, err.column
    ('line 3', 'action')
    """

    def __init__(self, path, problem, *, location=None, column=None):
        self.path = os.fspath(path)
        self.problem = problem
        self.location = location
        self.column = column
        where = [self.path]
        if location is not None:
            where.append(location)
        if column is not None:
            where.append(f"column {column!r}")
        super().__init__(f"{', '.join(where)}: {problem}")

    def __reduce__(self):  # picklable (raised on a Dask worker, re-raised on the client)
        return _transition_file_error, (self.path, self.problem, self.location, self.column)


def _transition_file_error(path, problem, location, column):
    return TransitionFileError(path, problem, location=location, column=column)


class PartitionFileError(TransitionFileError):
    """A partition file (state columns, then ``cluster``) cannot be read.

    Named like :class:`TransitionFileError`: file, line, column.

    Examples
    --------
    >>> from ogahc_nx.errors import PartitionFileError
    >>> print(PartitionFileError("truth.csv", "empty value", location="line 4", column="x"))
    truth.csv, line 4, column 'x': empty value
    """

    def __reduce__(self):
        return _partition_file_error, (self.path, self.problem, self.location, self.column)


def _partition_file_error(path, problem, location, column):
    return PartitionFileError(path, problem, location=location, column=column)


class StateFileError(InputError, ValueError):
    """A saved state file is missing, truncated, edited or of another format.

    Examples
    --------
    >>> import ogahc_nx as ox
    >>> from ogahc_nx.persistence import decode_value
    >>> try:
    ...     decode_value([1, 2])
    ... except ox.StateFileError as err:
    ...     print(err)
    untagged list [1, 2] where a state or action was expected
    """


class ParameterError(InputError, ValueError, TypeError):
    """An argument (of a pipeline or a command-line option) is invalid or conflicts with another.

    Raised where arguments enter a pipeline (for example
    :func:`ogahc_nx.analysis.analyse_transitions` and the commands of ``ogahc-nx``); the
    message names the argument and the bad value. It is both a ``ValueError`` and a
    ``TypeError`` (a bad value or a value of the wrong type), the types such checks
    raised before.

    The arguments a message names are also data (``parameters``), so that a caller that
    knows them by other names (the command line, by its options) can reword the message
    with :meth:`worded`, without parsing it.

    Parameters
    ----------
    message : str
        What is wrong. It names the argument at fault at its start (``"rho must be ..."``,
        ``"rho=-1 is ..."``), or marks where it names each of ``parameters``: ``{name}``
        for the name, ``{name=}`` for the keyword form ``name=``.
    parameters : str or tuple of str, optional
        The arguments the message names, the one at fault first.

    Attributes
    ----------
    parameter : str or None
        The argument at fault (the first of ``parameters``).
    parameters : tuple of str

    Examples
    --------
    >>> from ogahc_nx.analysis import analyse_transitions
    >>> from ogahc_nx.errors import ParameterError
    >>> try:
    ...     analyse_transitions([(0, 0, 1)], online_every=0)
    ... except ParameterError as err:
    ...     print(err)
    ...     print(err.parameter, "->", err.worded({"online_every": "--online-every"}))
    online_every must be a positive int, got 0
    online_every -> --online-every must be a positive int, got 0
    >>> err = ParameterError("pass {format=} one of ('csv', 'tsv')", "format")
    >>> print(err)
    pass format= one of ('csv', 'tsv')
    >>> err.worded({"format": "--format"})
    "pass --format one of ('csv', 'tsv')"
    """

    def __init__(self, message, parameters=()):
        self.parameters = (parameters,) if isinstance(parameters, str) else tuple(parameters)
        self.parameter = self.parameters[0] if self.parameters else None
        self.template = message
        super().__init__(self.worded())

    def worded(self, names=None):
        """The message with each of :attr:`parameters` named by ``names`` (a dict).

        ``names`` maps an argument to the word for it, e.g. its command-line option
        (``{"online_every": "--online-every"}``); the keyword form ``name=`` becomes the
        option followed by a space. Arguments not in ``names`` keep their own names.
        """
        names = names or {}
        text = self.template
        for i, p in enumerate(self.parameters):
            word = names.get(p)
            marks = ("{" + p + "}", "{" + p + "=}")
            if (i == 0 and not any(m in text for m in marks) and text.startswith(p)
                    and text[len(p):len(p) + 1] in (" ", "=", ":", ",")):  # named at the start
                if word is not None:
                    rest = text[len(p):]
                    text = word + (" " + rest[1:] if rest.startswith("=") else rest)
                continue
            if word is None:
                text = text.replace(marks[1], p + "=").replace(marks[0], p)
            else:
                text = text.replace(marks[1] + " ", word + " ").replace(marks[1], word + " ")
                text = text.replace(marks[0], word)
        return text


class ObservationError(ParameterError):
    """An observation cannot be made a state: it is not one-hot, or the state function failed.

    Parameters
    ----------
    message : str
    observation : object
        The observation concerned (kept as the attribute ``observation``, so that a
        reader can name the line that holds it).

    Examples
    --------
    >>> from ogahc_nx.errors import ObservationError, ParameterError
    >>> err = ObservationError("one_hot: the observation (0, 2) is not one-hot", (0, 2))
    >>> isinstance(err, ParameterError), err.observation
    (True, (0, 2))
    """

    def __init__(self, message, observation=None, parameters=()):
        super().__init__(message, parameters)
        self.observation = observation
