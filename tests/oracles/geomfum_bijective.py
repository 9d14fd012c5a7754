"""Oracle: our adjoint bijective ZoomOut against geomfum's ``AdjointBijectiveZoomOut`` (the method's
reference implementation, run outside the package) in the LB basis, on TOSCA non-isometric pairs from their
published WKSini_direct start. geomfum needs PyTorch, so the two sides run in two environments:

    .venv/bin/python tests/oracles/geomfum_bijective.py prepare OUT.npz        # our bases, start, our maps
    ORACLE_ENV/bin/python tests/oracles/geomfum_bijective.py reference OUT.npz  # geomfum on the same arrays

(ORACLE_ENV: a venv with ``pip install torch==2.13.0 geomfum==1.0.0``). ``reference`` prints, per pair, the
share of source vertices on which the two final vertex maps agree."""

from __future__ import annotations

import sys

import numpy as np

EVERY = 26  # the pairs at positions 0, 26, 52 of test_pairs.txt
K_MIN, K_MAX = 20, 60


def prepare(out: str) -> None:
    from elastic_bench.bases.laplace import LaplaceBeltramiBasis
    from elastic_bench.core.correspondence import Correspondence
    from elastic_bench.core.paths import data_root
    from elastic_bench.datasets.bcicp import BCICPDataset
    from elastic_bench.methods.refine.bijective import BijectiveZoomOut

    dataset = BCICPDataset(data_root() / "tosca_noniso_dev", maps="WKSini_direct")
    arrays = {}
    names = dataset.pair_names()[::EVERY]
    for i, name in enumerate(names):
        pair = dataset.load_pair(name)
        lb = LaplaceBeltramiBasis(k=K_MAX)
        b1, b2 = lb.compute(pair.source), lb.compute(pair.target)
        ours = BijectiveZoomOut(k_min=K_MIN, k_max=K_MAX, weighted=False, backend="kdtree")(
            Correspondence(pair.initial_map), b1, b2).p2p
        arrays.update({f"phi1_{i}": b1.functions[:, 0], f"phi2_{i}": b2.functions[:, 0],
                       f"start_{i}": pair.initial_map, f"ours_{i}": ours, f"name_{i}": np.array(name)})
    np.savez(out, **arrays)


class _Basis:
    """The three members geomfum's converters read of an eigenbasis."""

    def __init__(self, full, k):
        self.full_vecs, self.vecs, self.full_spectrum_size = full, full[:, :k], full.shape[1]

    def truncate(self, k):
        return _Basis(self.full_vecs, k)


def reference(path: str) -> None:
    from geomfum.refine import AdjointBijectiveZoomOut

    data = np.load(path)
    for i in range(sum(1 for key in data.files if key.startswith("name_"))):
        phi1, phi2, start = data[f"phi1_{i}"], data[f"phi2_{i}"], data[f"start_{i}"]
        # geomfum's shape a is our source, b our target; its fmap (k_b x k_a) solves Phi_b[p2p] C = Phi_a
        fmap = np.linalg.lstsq(phi2[start, :K_MIN], phi1[:, :K_MIN], rcond=None)[0]
        refiner = AdjointBijectiveZoomOut(nit=K_MAX - K_MIN, step=1)
        fmap = np.asarray(refiner(fmap, _Basis(phi1, K_MIN), _Basis(phi2, K_MIN)))
        final = np.asarray(refiner.p2p_from_fm_converter(fmap, _Basis(phi1, K_MAX), _Basis(phi2, K_MAX)))
        agree = float(np.mean(final == data[f"ours_{i}"]))
        print(f"{data[f'name_{i}']}: k {K_MIN} -> {K_MAX}, vertex maps agree on {agree:.2%} of "
              f"{len(final)} source vertices")


if __name__ == "__main__":
    {"prepare": prepare, "reference": reference}[sys.argv[1]](sys.argv[2])
