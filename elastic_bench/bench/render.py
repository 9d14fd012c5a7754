"""Time the normal-transfer rasterizer: ``python -m elastic_bench.bench render [--mesh PATH] [--up y]``.

Prints wall time per image for an icosphere of ~10k vertices (or a given mesh) at several sizes
and supersampling factors, best of ``--repeat`` runs.
"""

from __future__ import annotations

import argparse
import time

import trimesh

from elastic_bench.core.mesh import Mesh, load_mesh
from elastic_bench.viz.render import normal_colors, render_mesh
from elastic_bench.core.io import PlainHelpFormatter


def _best_time(fn, repeat: int) -> float:
    times = []
    for _ in range(repeat):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return min(times)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.bench render", description=__doc__)
    parser.add_argument("--mesh", help="mesh file (default: icosphere with 10242 vertices)")
    parser.add_argument("--up", default="z", help="up axis of the mesh (x, y, z, -x, ...)")
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args(argv)

    if args.mesh:
        mesh = load_mesh(args.mesh)
    else:
        sphere = trimesh.creation.icosphere(subdivisions=5)
        mesh = Mesh(sphere.vertices, sphere.faces, "icosphere5")
    colors = normal_colors(mesh.vertex_normals)
    print(f"{mesh.name}: {mesh.n_vertices} vertices, {mesh.n_faces} faces")
    print(f"{'size':>9} {'antialias':>9} {'seconds':>8}")
    for size in (200, 400, 800):
        for antialias in (1, 2):
            seconds = _best_time(lambda: render_mesh(mesh, colors, up=args.up, size=(size, size), antialias=antialias), args.repeat)
            print(f"{size:>4}x{size:<4} {antialias:>9} {seconds:>8.3f}")
    return 0
