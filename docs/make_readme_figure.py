"""Draw the README picture: OGAHC on a random walk through the four-room maze.

    python docs/make_readme_figure.py   # writes docs/figures/maze_partition.png
"""
import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np
import ogahc_nx as ox
from ogahc_nx.envs import FourRoomMaze

maze = FourRoomMaze()
rng = np.random.default_rng(0)
s = maze.special_states[0]
T = []
for _ in range(20000):
    a = int(rng.integers(4))
    t = maze.successor(s, a)
    T.append((s, a, t))
    s = t
G = ox.transition_graph(T)
P = ox.OGAHC(rho=1, actions=range(4), every=None).update(T)
B = ox.betweenness_bottlenecks(G, radius=3)[:8]
fig, ax = plt.subplots(figsize=(5.5, 5.5))
ox.draw.draw_partition(G, P, coords="rowcol", ax=ax, betweenness=B,
                       title=f"OGAHC on a four-room maze: {len(P)} clusters")
fig.savefig("docs/figures/maze_partition.png", dpi=110, bbox_inches="tight")
print(len(P), [len(p) for p in P], ox.accordance(P, maze.ground_truth))
