"""``method=lab``: landmark-preserving matching in the landmark-adapted basis (Panine, Kirgo and
Ovsjanikov, CGF 2022, Sec. 5), as an initializer stage that reads only the pair's landmarks.

1. Both shapes get their landmark-adapted basis (:mod:`elastic_bench.methods.lab.basis`; parameters from the
   stage's basis ``bases.lab``), disks cut around corresponding landmarks.
2. **Boundary correspondence** (the authors' "normal derivatives" guess): each ring is parametrized by
   arc length; of ``n_shifts`` rotations, the one whose normal derivatives of the other landmarks'
   harmonics agree best in both directions wins (Sec. 5.3). It gives the Steklov block of the
   functional map, and the first vertex maps (interior to interior, ring i to ring i).
3. **ZoomOut variant** (Sec. 5.4): from the Steklov block plus ``k_start`` interior functions to all
   ``k_interior`` in steps of ``k_step``. The functional map is block-diagonal, as a conformal map's is
   (Sec. 5.1): per landmark its Steklov block from the ring values (the W-inner product of harmonic
   functions is a ring integral, sigma u^T B g), and the interior block from W-inner products. Vertex
   maps come from the nearest neighbours of the sum of the orthonormality, properness and bijectivity
   embeddings (the authors' "fast" variant, weights 1), both directions every step.
4. **Disks put back**: each landmark maps onto its partner exactly; a disk vertex keeps its geodesic
   radius and its angle about the landmark, turned by the mean rotation the map gives the ring, and
   goes to the nearest target disk or ring vertex.
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from elastic_bench.core import progress
from elastic_bench.methods.lab.basis import KIND, LandmarkAdaptedBasis, LandmarkBasis
from elastic_bench.core.basis import Basis
from elastic_bench.core.correspondence import Correspondence, PairInputs
from elastic_bench.methods.init import pair_landmarks
from elastic_bench.core.knn import nearest_neighbors
from elastic_bench.core.mesh import Mesh


class LabError(ValueError):
    """A LAB stage that cannot run as configured."""


def arc_parameter(mesh: Mesh, ring: np.ndarray) -> np.ndarray:
    """Normalized arc length in [0, 1) of each vertex along its ring loop."""
    x = mesh.vertices[ring]
    edges = np.linalg.norm(np.roll(x, -1, axis=0) - x, axis=1)
    return np.concatenate([[0.0], np.cumsum(edges)[:-1]]) / edges.sum()


def _circular_nearest(queries: np.ndarray, points: np.ndarray) -> np.ndarray:
    gap = np.abs(queries[:, None] - points[None, :])
    return np.argmin(np.minimum(gap, 1.0 - gap), axis=1)


def match_ring(t_src, t_tgt, flux_src, flux_tgt, mass_src, mass_tgt, n_shifts: int) -> tuple[np.ndarray, np.ndarray]:
    """(tgt -> src, src -> tgt) ring vertex maps of the rotation (of ``n_shifts``) whose normal-derivative
    profiles agree best both ways (mass-weighted squared differences)."""
    best, maps = np.inf, None
    for s in range(n_shifts):
        shifted = (t_src + s / n_shifts) % 1.0
        to_src = _circular_nearest(t_tgt, shifted)
        to_tgt = _circular_nearest(shifted, t_tgt)
        energy = (mass_tgt @ ((flux_tgt - flux_src[to_src]) ** 2).sum(axis=1)
                  + mass_src @ ((flux_src - flux_tgt[to_tgt]) ** 2).sum(axis=1))
        if maps is None or energy < best:
            best, maps = energy, (to_src, to_tgt)
    return maps


def functional_map(src: LandmarkBasis, tgt: LandmarkBasis, to_src: np.ndarray, k_interior: int) -> np.ndarray:
    """C (src coefficients -> tgt coefficients) of the pullback by ``to_src`` (tgt vertex -> src vertex),
    block-diagonal: per landmark sigma^(1/2) U^T B Phi_src[map] on its ring, then Phi^T W Phi_src[map]."""
    ns = src.n_steklov
    k = ns + k_interior
    c = np.zeros((k, k))
    for i, ring in enumerate(tgt.cut.rings):
        block = tgt.steklov_slice(i)
        weights = np.sqrt(tgt.steklov_values[i])[:, None] * tgt.ring_modes[i].T * tgt.ring_mass[i]
        c[block, block] = weights @ src.functions[to_src[ring], block]
    if k_interior:
        pulled = src.functions[to_src, ns:k]
        c[ns:, ns:] = tgt.functions[:, ns:k].T @ (tgt.stiffness @ pulled)
    return c


def embeddings(phi_a: np.ndarray, phi_b: np.ndarray, c_ab: np.ndarray, c_ba: np.ndarray):
    """(points on a, queries on b) whose nearest neighbours give the b -> a vertex map: the sum of the
    orthonormality (Phi_a C_ab^T ~ Phi_b), properness (Phi_a ~ Phi_b C_ab) and bijectivity
    (Phi_a C_ba ~ Phi_b) terms, the authors' "fast" form with unit weights."""
    eye = np.eye(c_ab.shape[0])
    return phi_a @ (c_ab.T + eye + c_ba), phi_b @ (2 * eye + c_ab)


def _nearest(queries, points, query_ids, point_ids) -> np.ndarray:
    return point_ids[nearest_neighbors(queries[query_ids], points[point_ids])]


def _tangent_polar(mesh: Mesh, landmark: int, vertices: np.ndarray, ring_start: int, radii: np.ndarray):
    """Angle (about the landmark's normal, from its first ring vertex) and geodesic radius of ``vertices``."""
    normal = mesh.vertex_normals[landmark]
    def planar(v):
        d = mesh.vertices[v] - mesh.vertices[landmark]
        return d - np.outer(d @ normal, normal)
    e1 = planar(np.array([ring_start]))[0]
    e1 /= np.linalg.norm(e1)
    e2 = np.cross(normal, e1)
    d = planar(vertices)
    return np.arctan2(d @ e2, d @ e1), radii[vertices]


def put_back_disks(source: Mesh, target: Mesh, src: LandmarkBasis, tgt: LandmarkBasis, p2p: np.ndarray,
                   ring_map: list[np.ndarray]) -> np.ndarray:
    """Fill the source disks of ``p2p`` (src -> tgt): landmarks exactly, other disk vertices by their
    radius and turned angle (``ring_map[i]``: src ring i vertex -> tgt ring i vertex)."""
    p2p = p2p.copy()
    for i, (disk_s, ring_s) in enumerate(zip(src.cut.disks, src.cut.rings)):
        disk_t, ring_t = tgt.cut.disks[i], tgt.cut.rings[i]
        ls, lt = int(disk_s[0]), int(disk_t[0])
        ang_s, rad_s = _tangent_polar(source, ls, np.concatenate([ring_s, disk_s[1:]]), ring_s[0], src.cut.distances[i])
        cand_t = np.concatenate([ring_t, disk_t[1:]])
        ang_t, rad_t = _tangent_polar(target, lt, cand_t, ring_t[0], tgt.cut.distances[i])
        where_t = dict(zip(cand_t.tolist(), range(cand_t.size)))
        turned = ang_t[[where_t[int(v)] for v in ring_map[i]]] - ang_s[: ring_s.size]
        alpha = np.angle(np.exp(1j * turned).mean())
        q = rad_s[ring_s.size:] * np.exp(1j * (ang_s[ring_s.size:] + alpha))
        pts = rad_t * np.exp(1j * ang_t)
        if disk_s.size > 1:
            nearest = nearest_neighbors(np.c_[q.real, q.imag], np.c_[pts.real, pts.imag])
            p2p[disk_s[1:]] = cand_t[nearest]
        p2p[ls] = lt
    return p2p


@dataclass(frozen=True)
class LandmarkAdaptedMatching:
    """The LAB method as one stage. Its basis (``bases.lab``, a ``LandmarkAdaptedBasis``) carries the
    disk radius and the numbers of functions; the stage builds both shapes' bases from the pair's
    landmarks. ``k_start``/``k_step``: the ZoomOut schedule over the interior functions (authors: 20, 5);
    ``n_shifts``: rotations tried per ring (authors: 200)."""

    k_start: int = 20
    k_step: int = 5
    n_shifts: int = 200
    needs = ("landmarks",)

    def __post_init__(self):
        if self.k_start < 0 or self.k_step < 1 or self.n_shifts < 1:
            raise LabError(f"LAB: need k_start >= 0, k_step >= 1, n_shifts >= 1, got {self.k_start}, {self.k_step}, {self.n_shifts}")

    def builder(self, basis: Basis) -> LandmarkAdaptedBasis:
        if basis.kind != KIND:
            raise LabError(f"LAB runs in its own basis (bases.NAME: lab), got a {basis.kind} basis")
        params = {k: v for k, v in basis.params.items() if k != "kind"}
        return LandmarkAdaptedBasis(**params)

    def schedule(self, k_interior: int) -> list[int]:
        sizes = list(range(min(self.k_start, k_interior), k_interior + 1, self.k_step))
        return sizes if sizes[-1] == k_interior else sizes + [k_interior]

    def __call__(self, pair: PairInputs, basis1: Basis, basis2: Basis) -> Correspondence:
        landmarks = pair_landmarks(pair, "LAB")
        builder = self.builder(basis1)
        t0 = time.perf_counter()
        progress.report("LAB bases")
        src, tgt = builder.build_pair(pair.source, pair.target, landmarks)
        history = [{"step": "lab_bases", "seconds": time.perf_counter() - t0, "radii": src.cut.radius.tolist()}]
        p2p, steps = self.match(pair, src, tgt)
        return Correspondence(p2p, None, None, history + steps)

    def match(self, pair: PairInputs, src: LandmarkBasis, tgt: LandmarkBasis) -> tuple[np.ndarray, list[dict]]:
        """The source -> target vertex map from both shapes' landmark-adapted bases, and the history."""
        history, t0 = [], time.perf_counter()
        to_src, to_tgt = self.initial_maps(pair, src, tgt)
        history.append({"step": "lab_boundary", "seconds": time.perf_counter() - t0})
        t0 = time.perf_counter()
        dom_s, dom_t = src.cut.domain, tgt.cut.domain
        ns = src.n_steklov
        for k in self.schedule(src.k_interior):
            progress.report(f"LAB ZoomOut k={k}/{src.k_interior}")
            c_st, c_ts = functional_map(src, tgt, to_src, k), functional_map(tgt, src, to_tgt, k)
            pts_s, q_t = embeddings(src.functions[:, : ns + k], tgt.functions[:, : ns + k], c_st, c_ts)
            pts_t, q_s = embeddings(tgt.functions[:, : ns + k], src.functions[:, : ns + k], c_ts, c_st)
            to_src[dom_t] = _nearest(q_t, pts_s, dom_t, dom_s)
            to_tgt[dom_s] = _nearest(q_s, pts_t, dom_s, dom_t)
            history.append({"step": "lab_zoomout", "k": ns + k, "seconds": time.perf_counter() - t0})
        ring_map = [_nearest(q_s, pts_t, rs, rt) for rs, rt in zip(src.cut.rings, tgt.cut.rings)]
        t0 = time.perf_counter()
        p2p = put_back_disks(pair.source, pair.target, src, tgt, to_tgt, ring_map)
        history.append({"step": "lab_put_back", "seconds": time.perf_counter() - t0, "final": True})
        return p2p, history

    def initial_maps(self, pair: PairInputs, src: LandmarkBasis, tgt: LandmarkBasis) -> tuple[np.ndarray, np.ndarray]:
        """Both vertex maps from the ring correspondence alone: the Steklov block, then interior to
        interior and ring i to ring i nearest neighbours (disk vertices point at the partner landmark)."""
        n_s, n_t = pair.source.n_vertices, pair.target.n_vertices
        ring_to_src, ring_to_tgt = [], []
        others = np.arange(len(src.cut.rings))
        for i, (rs, rt) in enumerate(zip(src.cut.rings, tgt.cut.rings)):
            keep = others != i
            a, b = match_ring(arc_parameter(pair.source, rs), arc_parameter(pair.target, rt),
                              src.landmark_flux[i][:, keep], tgt.landmark_flux[i][:, keep],
                              src.ring_mass[i], tgt.ring_mass[i], self.n_shifts)
            ring_to_src.append(rs[a])
            ring_to_tgt.append(rt[b])
        to_src, to_tgt = self._disk_defaults(src, tgt, n_t), self._disk_defaults(tgt, src, n_s)
        for rs, rt, a, b in zip(src.cut.rings, tgt.cut.rings, ring_to_src, ring_to_tgt):
            to_src[rt], to_tgt[rs] = a, b
        c_st, c_ts = functional_map(src, tgt, to_src, 0), functional_map(tgt, src, to_tgt, 0)
        ns = src.n_steklov
        pts_s, q_t = embeddings(src.functions[:, :ns], tgt.functions[:, :ns], c_st, c_ts)
        pts_t, q_s = embeddings(tgt.functions[:, :ns], src.functions[:, :ns], c_ts, c_st)
        to_src[tgt.cut.interior] = _nearest(q_t, pts_s, tgt.cut.interior, src.cut.interior)
        to_tgt[src.cut.interior] = _nearest(q_s, pts_t, src.cut.interior, tgt.cut.interior)
        for rs, rt in zip(src.cut.rings, tgt.cut.rings):
            to_src[rt] = _nearest(q_t, pts_s, rt, rs)
            to_tgt[rs] = _nearest(q_s, pts_t, rs, rt)
        return to_src, to_tgt

    @staticmethod
    def _disk_defaults(a: LandmarkBasis, b: LandmarkBasis, n: int) -> np.ndarray:
        """A map from b's vertices to a's with every disk vertex of b at a's partner landmark (a
        placeholder: disk vertices carry no basis values and are put back at the end)."""
        out = np.full(n, int(a.cut.landmarks[0]))
        for disk_b, disk_a in zip(b.cut.disks, a.cut.disks):
            out[disk_b] = disk_a[0]
        return out
