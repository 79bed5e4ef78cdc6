"""Progress bars of the analysis (tqdm, on stderr, only on a terminal)."""
import sys

__all__ = ["progress_bar"]


def progress_bar(enabled, **kwargs):
    """A tqdm bar, shown only if ``enabled`` and stderr is a terminal.

    Parameters
    ----------
    enabled : bool
        False hides the bar; True shows it when stderr is a terminal.
    **kwargs
        Passed to ``tqdm`` (``total``, ``desc``, ``unit``, ...).

    Examples
    --------
    >>> from ogahc_nx.analysis.progress import progress_bar
    >>> with progress_bar(False, total=3) as bar:
    ...     bar.update(3)
    """
    from tqdm.auto import tqdm

    return tqdm(disable=True if not enabled else None, leave=False, file=sys.stderr, **kwargs)
