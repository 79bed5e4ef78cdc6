"""The internal count model under the fast paths (private).

:mod:`~ogahc_nx._counts.counting` counts integer ``(s, a, s')`` rows (the one counting
routine of the vectorised paths), :mod:`~ogahc_nx._counts.model` holds the counts as
sorted arrays (:class:`TransitionCounts`: states in canonical order, the triples and
their counts, N(s, a), CSR in both directions, the weight schemes in array form) and
keeps it with the graph it came from, :mod:`~ogahc_nx._counts.growing` updates it batch by
batch with OGAHC's graph (:class:`CountArrays`: rows under ids in order of first appearance,
O(batch) per update, forming the :class:`TransitionCounts` that OGAHC's compiled SMOOTH
reads), and :mod:`~ogahc_nx._counts.export` fills an
``nx.DiGraph``'s storage dicts from counted triples. The ``nx.DiGraph`` stays the public
model.
"""
from .counting import TripleCounts, count_triples, integer_columns, ranks, run_starts, unique_triples
from .export import fill_from_triples
from .growing import MAX_TABLE_CELLS, CountArrays
from .model import TransitionCounts, attach, counts_of, off_policy_arrays

__all__ = ["TransitionCounts", "off_policy_arrays", "CountArrays", "MAX_TABLE_CELLS", "attach", "counts_of", "count_triples", "unique_triples", "TripleCounts", "fill_from_triples",
           "integer_columns", "ranks", "run_starts"]
