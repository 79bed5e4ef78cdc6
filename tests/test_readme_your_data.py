"""The README's "Your data" examples run as written and print what the README says."""
import os
import re
import shlex
import sys

import numpy as np
import pytest

from cli_helpers import run_cli

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def examples():
    """(command, what the user should see) for every bash block of the section."""
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as f:
        text = f.read()
    section = text.split("## Your data", 1)[1].split("\n## ", 1)[0]
    found = re.findall(r"```bash\n(.*?)```\n\nYou should see `([^`]+)`", section, flags=re.S)
    return [(cmd.strip(), expect) for cmd, expect in found]


def python_blocks():
    """(code, what it should print or None) for every python block of the section."""
    with open(os.path.join(ROOT, "README.md"), encoding="utf-8") as f:
        text = f.read()
    section = text.split("## Your data", 1)[1].split("\n## ", 1)[0]
    found = re.findall(r"```python\n(.*?)```\n\n(You should see `([^`]+)`)?", section, flags=re.S)
    return [(code, expect or None) for code, _, expect in found]


def test_every_example_states_what_to_see():
    cmds = [c for c, _ in examples()]
    assert len(cmds) == 7
    assert all(c.startswith("ogahc-nx analyse ") for c in cmds)
    blocks = python_blocks()
    assert len(blocks) == 2 and "model.replay_buffer" in blocks[0][0]
    # a block that prints nothing writes the file of the command after it
    assert all(expect or re.search(r"np\.savez\(\"(\w+\.npz)\"", code) for code, expect in blocks)


def run_python(code, monkeypatch):
    """Run a README block as a script; Stable-Baselines3 by a stand-in if it is missing."""
    try:
        import stable_baselines3  # noqa: F401
    except ImportError:
        from sb3_stand_in import stand_in_module

        monkeypatch.setitem(sys.modules, "stable_baselines3", stand_in_module())
    exec(compile(code, "README.md", "exec"), {"__name__": "__main__"})


@pytest.mark.parametrize("code, expect", [b for b in python_blocks() if b[1]],
                         ids=lambda x: x.split("\n")[1][:24] if "\n" in str(x) else str(x)[:12])
def test_python_example(code, expect, tmp_path, monkeypatch, capsys):
    pytest.importorskip("gymnasium")
    monkeypatch.chdir(tmp_path)
    run_python(code, monkeypatch)
    assert expect in capsys.readouterr().out


def write_input_file(name, monkeypatch):
    """Run the python block of the section that writes ``name`` (in the current directory)."""
    writers = [code for code, _ in python_blocks() if f'"{name}"' in code]
    assert writers, f"no python block of the README writes {name}"
    run_python(writers[0], monkeypatch)


def stand_in_pointmaze(dataset_id):
    """A small data set with PointMaze's dict observations, created locally (nothing downloaded)."""
    gym = pytest.importorskip("gymnasium")
    minari = pytest.importorskip("minari")
    from minari.data_collector import EpisodeBuffer

    import ogahc_nx.envs.gym_envs  # noqa: F401  (registers ogahc_nx/ContinuousRooms-v0)

    class DictObservation(gym.ObservationWrapper):
        def __init__(self, env):
            super().__init__(env)
            box = env.observation_space
            self.observation_space = gym.spaces.Dict(
                {"observation": gym.spaces.Box(0, 1, (4,)), "achieved_goal": box, "desired_goal": box})

        def observation(self, obs):
            return {"observation": np.r_[obs, 0.0, 0.0].astype(np.float32),
                    "achieved_goal": obs, "desired_goal": np.array([0.9, 0.9])}

    env = DictObservation(gym.make("ogahc_nx/ContinuousRooms-v0"))
    env.action_space.seed(0)
    buffers = []
    for episode in range(2):
        obs, _ = env.reset(seed=episode)
        observations = {k: [v] for k, v in obs.items()}
        actions, n = [], 4000
        for t in range(n):
            if t % 10 == 0:  # a random direction, held for 10 moves
                a = env.action_space.sample()
            obs, *_ = env.step(a)
            for k, v in obs.items():
                observations[k].append(v)
            actions.append(a)
        buffers.append(EpisodeBuffer(id=episode, observations=observations, actions=actions,
                                     rewards=[0.0] * n, terminations=[False] * n,
                                     truncations=[False] * (n - 1) + [True], infos={}))
    minari.create_dataset_from_buffers(dataset_id, buffers, env=env, algorithm_name="random",
                                       author="ogahc_nx tests", data_format="arrow")


@pytest.mark.filterwarnings("ignore::UserWarning")
@pytest.mark.parametrize("command, expect", examples(),
                         ids=[c.split()[3].split(":")[-1][:24] for c, _ in examples()])
def test_example(command, expect, tmp_path, monkeypatch, capsys):
    pytest.importorskip("gymnasium")
    argv = shlex.split(command)[1:]
    monkeypatch.chdir(tmp_path)
    if "minigrid:" in command:
        pytest.importorskip("minigrid")
    if "--minari" in argv:
        monkeypatch.setenv("MINARI_DATASETS_PATH", str(tmp_path / "minari"))
        stand_in_pointmaze(argv[argv.index("--minari") + 1])
    if "--env" not in argv and "--minari" not in argv:  # a log file the README writes first
        write_input_file(argv[1], monkeypatch)
    code, stdout, err = run_cli(argv, capsys)
    assert code == 0, err
    assert expect in stdout
    out = argv[argv.index("--out") + 1]
    assert os.path.exists(os.path.join(out, "clusters.png"))
