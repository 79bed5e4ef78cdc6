"""OGAHC checks its parameters on assignment and the count invariant of a loaded graph."""
import math

import pytest

import ogahc_nx as ox
from ogahc_nx.online import _FORMAT
from ogahc_nx.persistence import read_checked_json, write_json_atomic

ROOMS = [(u, 0 if v > u else 1, v) for r in ((0, 1, 2), (3, 4, 5)) for u in r for v in r
         if u != v] + [(2, 0, 3), (3, 1, 2)]


@pytest.mark.parametrize("name, value, exc, match", [
    ("rho", -5, ValueError, "rho must be a finite number >= 0, got -5"),
    ("rho", math.inf, ValueError, "rho must be a finite number >= 0"),
    ("rho", "1", TypeError, "rho must be a finite number >= 0, got '1'"),
    ("psi", math.nan, ValueError, "psi must not be NaN"),
    ("psi", None, TypeError, "psi must be a real number"),
])
def test_parameters_set_on_a_loaded_clusterer_are_checked(tmp_path, name, value, exc, match):
    c = ox.OGAHC(psi=-0.6, rho=0)
    c.update(ROOMS)
    c.save(tmp_path / "c.json")
    loaded = ox.OGAHC.load(tmp_path / "c.json")
    with pytest.raises(exc, match=match):
        setattr(loaded, name, value)
    assert (loaded.rho, loaded.psi) == (0, -0.6)
    assert loaded.update(ROOMS) == c.update(ROOMS)


def test_valid_assignments_take_effect():
    c = ox.OGAHC(psi=-0.6, rho=0)
    c.rho, c.psi = 2, -0.5
    assert (c.rho, c.psi) == (2, -0.5)
    assert "rho=2" in repr(c)


def edited(tmp_path, edit):
    c = ox.OGAHC(psi=-0.6, rho=1)
    c.update(ROOMS)
    c.save(tmp_path / "good.json")
    payload = read_checked_json(tmp_path / "good.json", kind=_FORMAT)
    edit(payload["graph"])
    path = tmp_path / "edited.json"
    write_json_atomic(path, payload, kind=_FORMAT)  # a valid checksum
    return path


def add_edge_action(graph):
    """An edge gets a count of an action its state never took (as a hand edit would)."""
    graph["edges"][0][2].append([7, 1])
    graph["actions"].append(7)


def raise_a_node_count(graph):
    graph["nodes"][0][1][0][1] += 1


def drop_an_action(graph):
    graph["actions"].remove(1)


@pytest.mark.parametrize("edit, match", [
    (add_edge_action, r"action 7: the saved count N\(s, a\) is missing, but its edges' counts "
                      "add up to 1"),
    (raise_a_node_count, "the saved count N\\(s, a\\) is 3, but its edges' counts add up to 2"),
    (drop_an_action, "has a count of action 1, which is not among the saved actions"),
])
def test_a_graph_whose_counts_do_not_add_up_is_refused_on_load(tmp_path, edit, match):
    path = edited(tmp_path, edit)
    with pytest.raises(ox.StateFileError, match=match) as info:
        ox.OGAHC.load(path)
    assert str(info.value).startswith(f"{path}: ")
