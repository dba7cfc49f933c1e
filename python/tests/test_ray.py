"""The Ray Data example (examples/python/ray_views.py) on a local Ray instance with two workers:
16 views, each equal to the single-process render byte for byte.  Skipped, saying so, where Ray
is not installed."""

import importlib.util
import sys
from pathlib import Path

import numpy as np
import pytest

import fiatlux

ray = pytest.importorskip("ray", reason="Ray is not installed (pip install 'ray[data]')")

REPO = Path(__file__).resolve().parents[2]


def load_example():
    path = REPO / "examples" / "python" / "ray_views.py"
    spec = importlib.util.spec_from_file_location("ray_views", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules["ray_views"] = module
    spec.loader.exec_module(module)
    # Run as a script its classes live in __main__ and travel to the workers by value; imported
    # here they would be pickled by module name, which the workers cannot import.
    ray.cloudpickle.register_pickle_by_value(module)
    return module


def test_ray_views_equal_the_single_process_render():
    example = load_example()
    scene_path = REPO / "scenes" / "pyramid.obj"
    views, w, h = 16, 96, 72
    # Logical CPUs: one per worker and one for Ray Data's read task.
    ray.init(num_cpus=3, include_dashboard=False, log_to_driver=False)
    try:
        rendered = example.render_views(str(scene_path), views, w, h, workers=2)
    finally:
        ray.shutdown()
    assert [k for k, _, _ in rendered] == list(range(views))
    scene = fiatlux.Scene.load(scene_path, aspect=w / h)
    r = fiatlux.Renderer(w, h)
    for (k, rgba, depth), one in zip(rendered, r.render_views(scene, fiatlux.orbit(scene, views), ("color", "depth"))):
        assert np.array_equal(rgba, one.rgba), f"view {k}: colour"
        assert depth.tobytes() == one.depth.tobytes(), f"view {k}: depth"
