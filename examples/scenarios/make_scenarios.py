"""Writes the shipped scenarios (walk, drop, forage, rocks, wall) from millipede.scenes,
with rounded coordinates and only the parameters that differ from the defaults.

    PYTHONPATH=python python examples/scenarios/make_scenarios.py
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

import millipede as mp
from millipede import scenes, spec

HERE = Path(__file__).resolve().parent


def minimal(s: dict) -> dict:
    """Drops the parameters equal to their defaults and the ``format`` key."""
    s = dict(s)
    s.pop("format", None)
    wd = mp.WorldParams().to_dict()
    s["world"] = {k: v for k, v in s["world"].items() if v != wd[k]}
    md = mp.MillipedeParams().to_dict()
    out = []
    for c in s["millipedes"]:
        c = dict(c)
        c["params"] = {k: v for k, v in c["params"].items() if v != md[k]}
        if not c["params"]:
            del c["params"]
        out.append(c)
    s["millipedes"] = out
    if not s["obstacles"]:
        del s["obstacles"]
    if not s["food"]:
        del s["food"]
    return s


def rounded(x, digits: int = 4):
    if isinstance(x, float):
        return round(x, digits)
    if isinstance(x, list):
        return [rounded(v, digits) for v in x]
    if isinstance(x, dict):
        return {k: rounded(v, digits) for k, v in x.items()}
    return x


def write(name: str, s: dict, seconds: float, description: str) -> None:
    s = dict(s)
    s["run"] = {"seconds": seconds, "description": description}
    path = HERE / f"{name}.toml"
    header = f"# {description}\n# Made by make_scenarios.py; `millipede run {name}` runs it.\n\n"
    path.write_text(header + spec.dumps_toml(s))
    mp.load_scenario(path)  # it loads
    print("wrote", path)


def main() -> None:
    walk = mp.World(mp.WorldParams(seed=0))
    walk.add_millipede(random_legs=True, brain=False)
    write(
        "walk",
        minimal(walk.to_spec()),
        20.0,
        "walk: one millipede from a random leg start, brain off, walking straight on; "
        "its legs find the metachronal wave on their own",
    )

    drop = scenes.drop_on_ground()
    s = minimal(drop.to_spec())
    s["millipedes"][0].pop("velocities", None)  # at rest
    write("drop", s, 1.5, "drop: the body alone (no legs), released 5 cm up, tail first, bent in an S")

    f = minimal(scenes.forage(seed=1).to_spec())  # field 1: five of eight food found in 150 s
    write(
        "forage",
        rounded(f),
        300.0,
        "forage: a millipede with a brain among 30 boxes, spheres and cylinders in a 1.2 m square, with 8 food sources",
    )

    rng = np.random.default_rng(0)
    rocks = mp.World(mp.WorldParams(seed=0))
    s = minimal(rocks.to_spec())
    s["obstacles"] = []
    while len(s["obstacles"]) < 30:
        x, y = rng.uniform(-0.6, 0.6, 2)
        if np.hypot(x, y) < 0.25:
            continue
        size = rng.uniform(0.015, 0.04)
        s["obstacles"].append(
            {
                "kind": "rock",
                "center": [round(x, 4), round(y, 4), round(0.3 * size, 4)],
                "size": round(1.2 * size, 4),
                "seed": len(s["obstacles"]),
            }
        )
    s["food"] = [{"position": [round(v, 4) for v in rng.uniform(-0.6, 0.6, 2)], "amount": 1.0} for _ in range(8)]
    s["millipedes"] = [{"position": [0.0, 0.0], "heading": 0.0, "random_legs": True, "brain": True}]
    write(
        "rocks",
        s,
        300.0,
        "rocks: a millipede with a brain among 30 random rock meshes "
        "(80 triangles each) in a 1.2 m square, with 8 food sources",
    )

    write(
        "wall",
        minimal(scenes.wall(seed=0).to_spec()),
        60.0,
        "wall: a 16 cm wall across the path 9 cm ahead, one food source 20 cm behind it",
    )


if __name__ == "__main__":
    main()
