"""N views of a scene rendered across a Ray cluster with Ray Data: each worker holds one
fiatlux.Renderer (pipelines built and the scene uploaded once per worker) and renders the views
of its batches; the driver writes each view's colour (PNG) and depth (.npy).

    python examples/python/ray_views.py scenes/pyramid.obj --views 16 --out views/
    python examples/python/ray_views.py model.glb --views 256 --workers 8 --address auto

Without --address a local Ray instance is started with a logical CPU per worker and one more for
Ray Data's own read task (with no CPU left for it the dataset never starts).  On a real cluster,
start Ray there (`ray start --head` on one machine, `ray start --address HEAD:6379` on the
others), install fiatlux (`pip install ./python`) on every node, make the scene file readable at
the same path on every node, and pass `--address auto` when running this script on a node of the
cluster.
"""

from __future__ import annotations

import argparse
from pathlib import Path

import numpy as np
import ray

import fiatlux


class ViewRenderer:
    """One per worker: the scene, its orbit's cameras and a renderer, made once."""

    def __init__(self, scene_path: str, views: int, width: int, height: int):
        self.scene = fiatlux.Scene.load(scene_path, aspect=width / height)
        self.cameras = fiatlux.orbit(self.scene, views)
        self.renderer = fiatlux.Renderer(width, height)

    def __call__(self, batch: dict) -> dict:
        rgba, depth = [], []
        for k in batch["id"]:
            out = self.renderer.render(self.scene, camera=self.cameras[int(k)], outputs=("color", "depth"))
            rgba.append(out.rgba)
            depth.append(out.depth)
        return {"view": batch["id"], "rgba": np.stack(rgba), "depth": np.stack(depth)}


def render_views(scene_path: str, views: int, width: int, height: int, workers: int) -> list:
    """Every view of the orbit as (view, rgba, depth), in view order, rendered by `workers` Ray
    actors."""
    ds = ray.data.range(views).map_batches(
        ViewRenderer,
        fn_constructor_args=(str(scene_path), views, width, height),
        batch_size=1,
        concurrency=workers,
        num_cpus=1,
    )
    rows = sorted(ds.iter_rows(), key=lambda r: int(r["view"]))
    return [(int(r["view"]), r["rgba"], r["depth"]) for r in rows]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("scene", help="an OBJ, glTF or scene file")
    p.add_argument("--views", type=int, default=16)
    p.add_argument("--width", type=int, default=640)
    p.add_argument("--height", type=int, default=480)
    p.add_argument("--workers", type=int, default=2)
    p.add_argument("--address", default=None, help="a running Ray cluster (auto: find it)")
    p.add_argument("--out", type=Path, default=Path("views"))
    a = p.parse_args()
    if a.address:
        ray.init(address=a.address)
    else:
        # One logical CPU per worker and one for Ray Data's reading of the view numbers.
        ray.init(num_cpus=a.workers + 1, include_dashboard=False)
    a.out.mkdir(parents=True, exist_ok=True)
    for k, rgba, depth in render_views(a.scene, a.views, a.width, a.height, a.workers):
        (a.out / f"view_{k:04}.png").write_bytes(fiatlux.Result(rgba=rgba)._repr_png_())
        np.save(a.out / f"view_{k:04}_depth.npy", depth)
    print(f"wrote {a.views} views to {a.out}")


if __name__ == "__main__":
    main()
