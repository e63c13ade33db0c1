"""Many trajectory requests against a gesto service, written one JSON line per result.

    .venv/bin/python examples/batch.py --url http://localhost:8000 --count 200

Every combination of robot, plane and style is planned with increasing seeds, sent in
batches of ``--batch`` items (``POST /v1/trajectories/batch``) by ``--concurrency`` clients,
with a progress bar. A failed item is written with its problem detail, not dropped; the
summary at the end counts both. The lines go to ``--out``, by default
``gesto-batch/results.jsonl`` in the system's temporary folder (``$TMPDIR``, else ``/tmp``),
outside the repository, so a run from a checkout leaves no untracked file in it.
"""

from __future__ import annotations

import argparse
import asyncio
import itertools
import json
import tempfile
from pathlib import Path

import httpx
from tqdm import tqdm

from gesto.styles import STYLES

ROBOTS = ("baxter", "icub")
PLANES = ("frontal", "sagittal", "oblique")
# Outside the repository: a run from a checkout leaves nothing untracked in it.
DEFAULT_OUT = Path(tempfile.gettempdir()) / "gesto-batch" / "results.jsonl"


def requests(count: int, repetitions: int) -> list[dict]:
    combos = itertools.cycle(itertools.product(PLANES, STYLES, ROBOTS))
    return [{"robot": r, "plane": p, "style": s, "seed": i, "repetitions": repetitions}
            for i, (p, s, r) in zip(range(count), combos, strict=False)]


async def main_async(args) -> None:
    items = requests(args.count, args.repetitions)
    chunks = [items[i:i + args.batch] for i in range(0, len(items), args.batch)]
    headers = {"Authorization": f"Bearer {args.api_key}"} if args.api_key else {}
    results: list[dict | None] = [None] * len(items)
    queue: asyncio.Queue = asyncio.Queue()
    for index, chunk in enumerate(chunks):
        queue.put_nowait((index * args.batch, chunk))
    bar = tqdm(total=len(items), unit="traj")

    async def worker():
        async with httpx.AsyncClient(base_url=args.url, timeout=600, headers=headers) as client:
            while not queue.empty():
                start, chunk = queue.get_nowait()
                try:
                    response = await client.post("/v1/trajectories/batch",
                                                 json={"items": chunk})
                    response.raise_for_status()
                    answers = response.json()["results"]
                except httpx.HTTPError as error:
                    answers = [{"ok": False, "problem": {"detail": str(error)}}] * len(chunk)
                for offset, (request, answer) in enumerate(zip(chunk, answers, strict=True)):
                    results[start + offset] = {"request": request, **answer}
                bar.update(len(chunk))

    await asyncio.gather(*(worker() for _ in range(args.concurrency)))
    bar.close()
    path = Path(args.out)
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w") as out:
        for row in results:
            if row.get("ok"):
                result = row["result"]
                summary = {"robot": result["robot"], "plane": result["plane"],
                           "seed": result["seed"], "distortion": result["distortion"],
                           "validation": (result["validation"] or {}).get("median"),
                           "warnings": result["warnings"]}
                row = {"request": row["request"], "ok": True,
                       "result": result if args.full else summary}
            out.write(json.dumps(row) + "\n")
    failed = sum(not r["ok"] for r in results)
    print(f"{len(results) - failed} planned, {failed} failed; written to {args.out}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--url", default="http://localhost:8000")
    parser.add_argument("--count", type=int, default=60)
    parser.add_argument("--batch", type=int, default=10, help="items per batch request")
    parser.add_argument("--concurrency", type=int, default=2)
    parser.add_argument("--repetitions", type=int, default=1)
    parser.add_argument("--api-key", default=None)
    parser.add_argument("--full", action="store_true",
                        help="write whole responses (trajectories too), not summaries")
    parser.add_argument("--out", default=str(DEFAULT_OUT),
                        help="JSON lines file (default: %(default)s)")
    asyncio.run(main_async(parser.parse_args()))


if __name__ == "__main__":
    main()
