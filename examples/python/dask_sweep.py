"""A sweep on a dask cluster: the grid's rows are finished on the workers and put together
here, giving the same rows as the local sweep. Point ``Client`` at an existing scheduler
(``Client("tcp://host:8786")``) to run a sweep too large for one machine.

    python examples/python/dask_sweep.py
"""

from __future__ import annotations

from pathlib import Path

from dask.distributed import Client, LocalCluster

import soller

ROOT = Path(__file__).resolve().parents[2]


def main() -> None:
    design = soller.Design.load(ROOT / "examples" / "prototype.json")
    vary = ["pitch=1 mm:3 mm:9", "wall=0.3 mm:0.9 mm:7"]
    with LocalCluster(n_workers=2, threads_per_worker=1, dashboard_address=None) as cluster:
        with Client(cluster) as client:
            rows = design.explore(vary=vary, client=client)
    local = design.explore(vary=vary)
    assert rows.exploration == local.exploration, "distributed rows differ from the local sweep"
    front = [r for r in rows if r["pareto"]]
    print(f"{len(rows)} points, {len(front)} on the Pareto front of L against blur:")
    for r in front:
        print(
            f"  w = {r['pitch_mm']:.3f} mm, g = {r['wall_mm']:.3f} mm, H = {r['height_mm']:.3f} mm:"
            f" L = {r['light_gathering']:.5f}, blur = {r['blur'][0]['diameter_mm']:.2f} mm"
        )


if __name__ == "__main__":
    main()
