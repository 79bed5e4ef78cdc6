"""Pausing Python's garbage collector while bulk-building large graphs."""
import gc
from contextlib import contextmanager

__all__ = ["gc_paused"]


@contextmanager
def gc_paused():
    """No garbage collection inside the block (restored afterwards, also on error).

    Building many long-lived containers at once (the dicts of a large ``nx.DiGraph``,
    the entries of a cluster graph) otherwise triggers full collections that rescan
    everything built so far, again and again: about half the time of ingesting 10**7
    transitions. Nothing inside creates reference cycles that would need collecting.
    """
    enabled = gc.isenabled()
    gc.disable()
    try:
        yield
    finally:
        if enabled:
            gc.enable()
