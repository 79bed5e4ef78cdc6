"""The skill-kinds analysis next to Figure 4: paired with the sweep, outputs, options."""
import json

import pytest

from ogahc_nx.experiments.figure4 import multitask_experiment
from ogahc_nx.experiments.skill_kinds import SETTINGS, skill_kinds_experiment


@pytest.fixture(scope="module")
def small(tmp_path_factory):
    out = tmp_path_factory.mktemp("skill_kinds")
    return out, skill_kinds_experiment(runs=2, episodes=4, t_o=5, slips=(0.0, 0.2), out=out, workers=1,
                                       progress=False)


def test_runs_are_paired_with_the_figure4_sweep(small):
    _, summary = small
    sweep = multitask_experiment(runs=2, episodes=4, rhos=(), t_os=(5,), ms=(), slip=0.2, workers=1,
                                 progress=False)
    ours = {e["label"]: e["reward"] for e in summary["mazes"][1]["settings"]}
    theirs = {e["label"]: e["reward"] for e in sweep["settings"]}
    assert ours["none"] == theirs["none"] and ours["predefined"] == theirs["predefined"]
    assert ours["LGP"] == theirs["lgp t_o=5"]


def test_door_skills_only_is_a_different_agent(small):
    out, summary = small
    rows = (out / "skill_kinds_runs.csv").read_text(encoding="utf-8").splitlines()[1:]
    assert len(rows) == 2 * 2 * len(SETTINGS)
    for maze in summary["mazes"]:
        shares = {e["label"]: e["gain_share"] for e in maze["settings"]}
        assert shares["none"] == 0.0 and shares["predefined"] == 1.0
    saved = json.loads((out / "skill_kinds.json").read_text(encoding="utf-8"))
    assert saved["parameters"]["settings"][2] == {"label": "predefined, door skills only",
                                                  "strategy": "predefined", "params": {"terminal_skills": False}}
    assert (out / "skill_kinds.png").stat().st_size > 0


@pytest.mark.parametrize("kwargs, match", [({"runs": 0}, "runs"), ({"t_o": 1.5}, "t_o"),
                                           ({"slips": (1.5,)}, "slips"), ({"slips": ()}, "slips")])
def test_bad_options(kwargs, match):
    with pytest.raises(ValueError, match=match):
        skill_kinds_experiment(**kwargs)
