"""Reference check of elastic_bench.learned (issue 35), run OUTSIDE the package as a test oracle: the same
FAUST 5k meshes and the same shared weights through (a) the authors' released DiffusionNet
(github nmwsharp/diffusion-net, its src/ extracted from a snapshot; nothing of it is imported by the
package) with their own operators, HKS and normalization, and (b) ours. It prints and writes the features'
max abs / relative difference per shape, and, for pairs, the agreement of the vertex maps that each set
of features gives through the same functional-map solve (ours, k = 30, w_lap = 1e-3, LB basis), plus the
authors' own fmap layer and vertex map (their knn on C) against ours, and the geodesic error of each.

    python tests/oracles/diffusionnet_reference.py --authors /tmp/dnet/src --out results/learned_start/reference_check.txt

Needs torch, robust_laplacian, potpourri3d, scikit-learn (for the authors' code) and the shared data.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from pathlib import Path

import numpy as np

DATA = Path(os.environ.get("ELASTIC_BENCH_DATA", Path(__file__).resolve().parents[2].parent / "shared" / "data"))
WEIGHTS = DATA.parent / "models" / "diffusionnet"
SAMPLE = 10  # geodesic errors at every 10th of the 5000 ground-truth points (500 per pair)


def authors_features(src: str, verts: np.ndarray, faces: np.ndarray, state: dict, kind: str):
    sys.path.insert(0, src)
    import torch
    import diffusion_net

    v = torch.tensor(np.ascontiguousarray(verts)).float()
    f = torch.tensor(np.ascontiguousarray(faces))
    v = diffusion_net.geometry.normalize_positions(v, faces=f, scale_method="area")
    frames, mass, L, evals, evecs, gradX, gradY = diffusion_net.geometry.compute_operators(v, f, k_eig=128)
    hks = diffusion_net.geometry.compute_hks_autoscale(evals, evecs, 16)
    c_in = {"xyz": 3, "hks": 16}[kind]
    net = diffusion_net.layers.DiffusionNet(C_in=c_in, C_out=128, C_width=128, N_block=4, dropout=True)
    net.load_state_dict({k.removeprefix("feature_extractor."): t for k, t in state.items()})
    net.eval()
    with torch.no_grad():
        out = net(v if kind == "xyz" else hks, mass, L=L, evals=evals, evecs=evecs, gradX=gradX, gradY=gradY, faces=f)
    return out.numpy().astype(np.float64), (evals.numpy(), evecs.numpy(), mass.numpy())


def authors_fmap_map(feat1, feat2, ops1, ops2, n_fmap=30, lam=1e-3):
    """Their fmap layer (compute_correspondence of experiments/functional_correspondence/fmaps_model.py,
    reimplemented here in numpy: row-wise regularized least squares) and their vertex map: for each vertex of
    shape 2 the nearest row of evecs1 @ C^T among evecs2, i.e. a map 2 -> 1."""
    from scipy.spatial import cKDTree

    (ev1, phi1, m1), (ev2, phi2, m2) = ops1, ops2
    a = phi1[:, :n_fmap].T @ (m1[:, None] * feat1)
    b = phi2[:, :n_fmap].T @ (m2[:, None] * feat2)
    d = (ev1[None, :n_fmap] - ev2[:n_fmap, None]) ** 2
    c = np.stack([np.linalg.solve(a @ a.T + lam * np.diag(d[i]), a @ b[i]) for i in range(n_fmap)])
    emb1 = phi1[:, :n_fmap] @ c.T
    return cKDTree(emb1).query(phi2[:, :n_fmap])[1]   # vertex of shape 2 -> vertex of shape 1


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--authors", required=True, help="the authors' src/ folder (contains diffusion_net/)")
    ap.add_argument("--shapes", default="tr_reg_080,tr_reg_081,tr_reg_085,tr_reg_090,tr_reg_099")
    ap.add_argument("--weights", default="faust_hks,faust_xyz")
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)

    import torch

    torch.set_num_threads(1)
    from elastic_bench.bases.cache import BasisCache
    from elastic_bench.bases.laplace import LaplaceBeltramiBasis
    from elastic_bench.core.correspondence import PairInputs
    from elastic_bench.core.mesh import load_mesh
    from elastic_bench.evaluation.geodesics import HeatGeodesics
    from elastic_bench.methods.init.learned_features import LearnedFeatureInit, learned_features, load_checked

    shapes = args.shapes.split(",")
    root = DATA / "faust_5k" / "vtx_5k"
    meshes = {s: load_mesh(root / f"{s}.off") for s in shapes}
    raw = {s: load_mesh(root / f"{s}.off", normalize=False) for s in shapes}
    vts = {s: np.loadtxt(root / "corres" / f"{s}.vts", dtype=int) - 1 for s in shapes}
    cache = BasisCache(enabled=False)
    lb = LaplaceBeltramiBasis(k=200)
    lines, record = [], {"shapes": shapes, "features": [], "pairs": []}

    def say(text):
        print(text, flush=True)
        lines.append(text)

    judge = HeatGeodesics()  # the project's judge (heat_idt, t_coef = 1), on unit-area meshes
    for wname in args.weights.split(","):
        path = WEIGHTS / f"{wname}.pth"
        state = torch.load(path, map_location="cpu", weights_only=True)
        weights, kind = load_checked(str(path), "auto")
        ours, theirs, ops = {}, {}, {}
        say(f"== {wname} ({kind}) ==")
        for s in shapes:
            t0 = time.perf_counter()
            theirs[s], ops[s] = authors_features(args.authors, raw[s].vertices, raw[s].faces, state, kind)
            t1 = time.perf_counter()
            ours[s] = learned_features(meshes[s], weights, kind, 128, cache)
            t2 = time.perf_counter()
            diff = np.abs(ours[s] - theirs[s])
            rel = np.linalg.norm(ours[s] - theirs[s]) / np.linalg.norm(theirs[s])
            row = {"weights": wname, "shape": s, "max_abs": float(diff.max()), "max_abs_feature": float(np.abs(theirs[s]).max()),
                   "relative_frobenius": float(rel), "seconds_authors": t1 - t0, "seconds_ours": t2 - t1}
            record["features"].append(row)
            say(f"{s}: max |ours - theirs| = {diff.max():.3e} (features up to {np.abs(theirs[s]).max():.3g}), "
                f"relative Frobenius {rel:.3e}; seconds: authors {t1 - t0:.1f} (operators included), ours {t2 - t1:.1f}")
        for a, b in zip(shapes[:-1], shapes[1:]):
            lb_a, lb_b = cache.get(lb, meshes[a]), cache.get(lb, meshes[b])
            init = LearnedFeatureInit(weights=str(path))
            maps = {}
            for label, feats in (("ours", ours), ("theirs", theirs)):
                from elastic_bench.core import fmap as fm
                from elastic_bench.methods.init.learned_features import commutative_fmap
                from elastic_bench.methods.init.common import correspondence_from_fmap
                ca, cb = fm.pseudo_inverse(lb_a, 30) @ feats[a], fm.pseudo_inverse(lb_b, 30) @ feats[b]
                fmap = commutative_fmap(ca, cb, lb_a.eigenvalues[:30], lb_b.eigenvalues[:30], 1e-3)
                maps[label] = correspondence_from_fmap(fmap, lb_a, lb_b, True, "x", time.perf_counter()).p2p
            maps["initializer"] = init(PairInputs(f"{a}__{b}", meshes[a], meshes[b]), lb_a, lb_b).p2p
            # the authors' own fmap layer and knn map (2 -> 1) on their operators and features
            theirs_ba = authors_fmap_map(theirs[a], theirs[b], ops[a], ops[b])
            rows = np.arange(0, len(vts[a]), SAMPLE)  # every SAMPLE-th ground-truth point
            d_b, d_a = judge.distances(meshes[b], vts[b][rows]), judge.distances(meshes[a], vts[a][rows])

            def err(p2p_ab):
                return float(np.mean(d_b[np.arange(rows.size), p2p_ab[vts[a][rows]]]))

            def err_ba(p2p_ba):
                return float(np.mean(d_a[np.arange(rows.size), p2p_ba[vts[b][rows]]]))

            agree = float(np.mean(maps["ours"] == maps["theirs"]))
            row = {"weights": wname, "pair": f"{a}__{b}", "same_vertex_ours_vs_theirs_features": agree,
                   "same_vertex_initializer_vs_ours": float(np.mean(maps["initializer"] == maps["ours"])),
                   "mean_error_ours": err(maps["ours"]), "mean_error_theirs_features": err(maps["theirs"]),
                   "mean_error_authors_pipeline_b_to_a": err_ba(theirs_ba)}
            record["pairs"].append(row)
            say(f"{a} -> {b}: same target vertex (our features vs theirs, same fmap solve) {100 * agree:.2f}%; "
                f"mean geodesic error (unit area): ours {row['mean_error_ours']:.4f}, their features {row['mean_error_theirs_features']:.4f}, "
                f"their whole pipeline (fmap layer + knn, {b} -> {a}) {row['mean_error_authors_pipeline_b_to_a']:.4f}")
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text("\n".join(lines) + "\n")
        Path(args.out).with_suffix(".json").write_text(json.dumps(record, indent=1) + "\n")


if __name__ == "__main__":
    main()
