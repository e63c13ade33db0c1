"""Carry a full glass between three shelf positions on every robot of a gesto service, each
movement starting where the last one ended: the trajectory chain a real caller runs.

    .venv/bin/python examples/shelves.py --url http://localhost:8000 --out shelves.png

For each robot: read where its hand is at the spec's start configuration (``GET
/v1/robots/{name}``), put three shelves around it, and plan shelf 1 -> 2 -> 3 -> 1 as careful
movements (mode legible) with the orientation held (the glass stays upright), each request's
``start`` the last point of the previous trajectory. Prints each leg (duration, predicted
tracking and legibility) and draws the planned hand paths in 3D, one panel per robot.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import httpx
import numpy as np

# Shelf positions relative to the hand at the start configuration [m]: left-low, centre-high,
# right-middle, within each arm's reach with the hand upright.
SHELVES = {
    "baxter": ((0.0, -0.12, -0.05), (0.08, 0.10, 0.10), (-0.06, 0.25, 0.0)),
    "icub": ((0.0, -0.05, -0.03), (-0.03, 0.06, 0.06), (0.02, 0.12, 0.0)),
}


def chain(client: httpx.Client, robot: str, seed: int) -> list[dict]:
    info = client.get(f"/v1/robots/{robot}").raise_for_status().json()
    hand = np.asarray(info["hand_start"]["position"])
    shelves = [(hand + np.asarray(offset)).tolist() for offset in SHELVES[robot]]
    # Go to the first shelf, then round the three.
    start = {j["name"]: j["start"] for j in info["joints"]}
    legs = []
    for i, target in enumerate([shelves[0], shelves[1], shelves[2], shelves[0]]):
        response = client.post("/v1/trajectories", json={
            "robot": robot, "start": start, "target": target, "style": "careful",
            "seed": seed + i, "repetitions": 3, "orientation": "hold", "mode": "legible"})
        if response.status_code != 200:
            raise SystemExit(f"{robot}, leg {i}: {response.json()['detail']}")
        body = response.json()
        trajectory = body["trajectory"]
        last = dict(zip(trajectory["joint_names"], trajectory["positions"][-1], strict=True))
        first = dict(zip(trajectory["joint_names"], trajectory["positions"][0], strict=True))
        assert all(abs(first[j] - start[j]) <= 1e-9 for j in start), "did not start at start"
        legs.append({"robot": robot, "leg": i, "target": target, "body": body})
        start = last
    return legs


def report(legs: list[dict]) -> None:
    for leg in legs:
        body = leg["body"]
        median = body["validation"]["median"]
        print(f"{leg['robot']:>7} leg {leg['leg']}: {body['path']['length']:.3f} m in "
              f"{body['trajectory']['time'][-1]:.2f} s, Pearson {median['pearson']:.3f}, "
              f"path deviation {1000 * median['path_deviation']:.1f} mm, P(careful) executed "
              f"{body['legibility']['executed']['classifier']:.2f} / "
              f"{body['legibility']['executed']['style_judge']:.2f}")


def draw(legs: list[dict], out: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    robots = sorted({leg["robot"] for leg in legs})
    fig = plt.figure(figsize=(6 * len(robots), 5))
    for k, robot in enumerate(robots):
        ax = fig.add_subplot(1, len(robots), k + 1, projection="3d")
        for leg in (x for x in legs if x["robot"] == robot):
            hand = np.asarray(leg["body"]["path"]["hand"])
            ax.plot(*hand.T, label=f"leg {leg['leg']}")
            ax.scatter(*np.asarray(leg["target"]), marker="s", s=40, color="black")
        ax.set_title(f"{robot}: the glass round three shelves")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_zlabel("z [m]")
        ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(out, dpi=110)
    plt.close(fig)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--url", default="http://localhost:8000")
    parser.add_argument("--api-key", default=None)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("shelves.png"))
    args = parser.parse_args()
    headers = {"Authorization": f"Bearer {args.api_key}"} if args.api_key else {}
    with httpx.Client(base_url=args.url, headers=headers, timeout=120.0) as client:
        names = [r["name"] for r in client.get("/v1/robots").raise_for_status().json()["robots"]]
        legs = [leg for name in names if name in SHELVES for leg in chain(client, name,
                                                                           args.seed)]
    report(legs)
    draw(legs, args.out)
    print(f"figure: {args.out}")


if __name__ == "__main__":
    main()
