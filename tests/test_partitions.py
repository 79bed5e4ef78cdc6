import random

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ogahc_nx.partitions import canonical_order, check_partition


@settings(max_examples=60, deadline=None)
@given(st.lists(st.one_of(st.integers(), st.text(max_size=3), st.tuples(st.integers(), st.integers())),
                unique=True, max_size=15), st.randoms())
def test_canonical_order_does_not_depend_on_insertion_order(nodes, rnd):
    shuffled = list(nodes)
    rnd.shuffle(shuffled)
    assert canonical_order(nodes) == canonical_order(shuffled)
    assert sorted(map(repr, canonical_order(nodes))) == sorted(map(repr, nodes))


def test_canonical_order_sorts_comparable_nodes_and_falls_back_to_type_and_repr():
    assert canonical_order([3, 1, 2]) == [1, 2, 3]
    assert canonical_order(["b", 1, "a", 0]) == [0, 1, "a", "b"]  # int < str by type name


def test_check_partition_returns_frozensets():
    assert check_partition([{1, 2}, [3]]) == [frozenset({1, 2}), frozenset({3})]


@pytest.mark.parametrize("partition, exc, match", [
    ("ab", TypeError, "must be an iterable of node sets"),
    (3, TypeError, "must be an iterable of node sets"),
    ([{1}, 2], TypeError, r"partition\[1\] must be a set of nodes"),
    ([{1}, set()], ValueError, r"partition\[1\] is empty"),
    ([{1, 2}, {2}], ValueError, "node 2 is in clusters 0 and 1"),
])
def test_check_partition_errors(partition, exc, match):
    with pytest.raises(exc, match=match):
        check_partition(partition)


def test_check_partition_against_a_graph():
    G = nx.DiGraph([(0, 1), (1, 2)])
    with pytest.raises(nx.NetworkXError, match=r"clusters\[0\] contains node 9, which is not in G"):
        check_partition([{0, 9}], G, name="clusters")
    with pytest.raises(ValueError, match="does not cover the graph; missing e.g. \\[2\\]"):
        check_partition([{0, 1}], G, cover=True)
    assert check_partition([{0, 1}, {2}], G, cover=True) == [frozenset({0, 1}), frozenset({2})]


def test_random_partitions_are_accepted():
    rnd = random.Random(0)
    nodes = list(range(50))
    rnd.shuffle(nodes)
    P = [set(nodes[i:i + 7]) for i in range(0, 50, 7)]
    assert [set(c) for c in check_partition(P)] == P


def test_no_function_is_defined_and_exported_by_two_modules():
    # persistence's check_partition and the experiments' write_outputs shadowed
    # partitions.check_partition and analysis.write_outputs under the same names.
    import ast
    import pathlib

    import ogahc_nx

    root = pathlib.Path(ogahc_nx.__file__).parent
    where = {}
    for path in sorted(root.rglob("*.py")):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        defined = {n.name for n in tree.body if isinstance(n, (ast.FunctionDef, ast.ClassDef))}
        exported = {c.value for n in tree.body if isinstance(n, ast.Assign)
                    and any(getattr(t, "id", None) == "__all__" for t in n.targets)
                    for c in ast.walk(n.value) if isinstance(c, ast.Constant)}
        for name in exported & defined:
            where.setdefault(name, []).append(str(path.relative_to(root)))
    twice = {name: paths for name, paths in where.items() if len(paths) > 1}
    assert set(twice) <= {"plot_online"}, twice  # plot_online: not renamed yet (two figures)
