"""Normal-transfer pictures (paper Figs. 5, 6 and 9), rendered headless with a small numpy rasterizer.

The source S1 is coloured by the target's vertex normals pulled back through the vertex map:
``color[j] = (n2[p2p[j]] + 1) / 2`` (normal directions as RGB), so a good map paints the source
like the target. Rendering is an orthographic projection with a z-buffer, colours and normals
interpolated over each triangle (Gouraud colours, per-pixel two-sided Lambert lighting) and
supersampling for antialiasing; everything is vectorized over triangles and pixels.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.textpath import TextPath

from elastic_bench.core.io import write_atomically
from elastic_bench.core.mesh import Mesh
from elastic_bench.core.validation import vertex_map

LIGHT_DIRECTION = np.array([-0.35, 0.45, 1.0]) / np.linalg.norm([-0.35, 0.45, 1.0])  # camera frame
_CANDIDATE_BUDGET = 1 << 20  # pixel-triangle candidates tested at once (bounds memory)


# ---------------------------------------------------------------------------- colours
def normal_colors(normals) -> np.ndarray:
    """(n, 3) colours in [0, 1] from (n, 3) normals: ``(n / |n| + 1) / 2``."""
    normals = np.asarray(normals, dtype=float)
    if normals.ndim != 2 or normals.shape[1] != 3:
        raise ValueError(f"normals must be an (n, 3) array, got shape {normals.shape}")
    if not np.isfinite(normals).all():
        raise ValueError("normals contain NaN or infinite values")
    lengths = np.linalg.norm(normals, axis=1, keepdims=True)
    unit = normals / np.where(lengths > 0, lengths, 1.0)
    return np.clip((unit + 1.0) / 2.0, 0.0, 1.0)


def transfer_colors(target: Mesh, p2p, n_source: int | None = None) -> np.ndarray:
    """Source colours: the target's normal colours pulled back through ``p2p`` (S1 -> S2), a vertex map
    or a precise map ``(faces, barycentric)`` (the normal interpolated inside the triangle)."""
    if isinstance(p2p, tuple):
        faces, barycentric = p2p
        normals = np.einsum("nc,ncd->nd", barycentric, target.vertex_normals[target.faces[faces]])
        return normal_colors(normals / np.maximum(np.linalg.norm(normals, axis=1, keepdims=True), 1e-12))
    p2p = vertex_map(p2p, target.n_vertices, n_source, "p2p")
    return normal_colors(target.vertex_normals)[p2p]


# ---------------------------------------------------------------------------- camera
def up_rotation(up: str = "z") -> np.ndarray:
    """Rotation taking the world axis ``up`` (``"x"``, ``"-y"``, ...) to +z.

    The cyclically next axis (y-up: z, z-up: x, x-up: y; negated for a negative ``up``) goes to +x,
    the direction an (elev, azim) = (0, 0) camera looks from; so a y-up mesh facing +z (FAUST,
    the caricatures) is seen from the front.
    """
    text = str(up).strip().lower()
    sign = -1.0 if text.startswith("-") else 1.0
    axis = text.lstrip("+-")
    if axis not in ("x", "y", "z"):
        raise ValueError(f"up must be one of x, y, z, -x, -y, -z; got {up!r}")
    i = "xyz".index(axis)
    u, f = np.zeros(3), np.zeros(3)
    u[i], f[(i + 1) % 3] = sign, sign
    return np.stack([f, np.cross(u, f), u])


def view_rotation(view=(0.0, 0.0), up: str = "z") -> np.ndarray:
    """World -> camera rotation; camera rows: screen right, screen up, towards the viewer.

    ``view`` is ``(elev, azim)`` in degrees (as matplotlib's: the camera sits at elevation ``elev``
    above the horizontal plane, at azimuth ``azim`` from the +x axis, after :func:`up_rotation`),
    or a (3, 3) rotation used as it is (``up`` is then ignored).
    """
    array = np.asarray(view, dtype=float)
    if array.shape == (3, 3):
        if not np.allclose(array @ array.T, np.eye(3), atol=1e-6) or np.linalg.det(array) < 0:
            raise ValueError("view: a (3, 3) view must be a rotation (orthonormal, determinant +1)")
        return array
    if array.shape != (2,) or not np.isfinite(array).all():
        raise ValueError(f"view must be (elev, azim) in degrees or a (3, 3) rotation, got {view!r}")
    elev, azim = np.radians(array)
    toward_viewer = np.array([np.cos(elev) * np.cos(azim), np.cos(elev) * np.sin(azim), np.sin(elev)])
    right = np.array([-np.sin(azim), np.cos(azim), 0.0])
    camera = np.stack([right, np.cross(toward_viewer, right), toward_viewer])
    return camera @ up_rotation(up)


def _fit_to_image(points: np.ndarray, width: int, height: int, margin: float) -> np.ndarray:
    """Scale and centre 2-d camera points into pixel coordinates (x right, y down), keeping aspect."""
    lo, hi = points.min(0), points.max(0)
    extent = np.maximum(hi - lo, 1e-12)
    scale = min(width * (1 - 2 * margin) / extent[0], height * (1 - 2 * margin) / extent[1])
    centre = (lo + hi) / 2
    return np.stack([width / 2 + (points[:, 0] - centre[0]) * scale, height / 2 - (points[:, 1] - centre[1]) * scale], 1)


def projected_aspect(mesh: Mesh, view=(0.0, 0.0), up: str = "z") -> float:
    """Width / height of the mesh's bounding box on screen."""
    points = mesh.vertices @ view_rotation(view, up)[:2].T
    extent = np.maximum(np.ptp(points, axis=0), 1e-12)
    return float(extent[0] / extent[1])


# ---------------------------------------------------------------------------- rasterizer
def rasterize(points: np.ndarray, depth: np.ndarray, faces: np.ndarray, shape: tuple[int, int]):
    """Z-buffered coverage of triangles; the nearest triangle (largest ``depth``) wins each pixel.

    ``points``: (n, 2) pixel coordinates (x = column, y = row; pixel (r, c) has centre (c + .5, r + .5)),
    ``depth``: (n,), ``faces``: (f, 3). Returns ``face_id`` (h, w) with -1 where nothing is drawn and
    ``barycentric`` (h, w, 3) weights of the winning triangle's corners at the pixel centre.
    Candidates (pixels of each triangle's bounding box) are tested in chunks, vectorized.
    """
    height, width = shape
    corners, z = points[faces], depth[faces]  # (f, 3, 2), (f, 3)
    e1, e2 = corners[:, 1] - corners[:, 0], corners[:, 2] - corners[:, 0]
    area2 = e1[:, 0] * e2[:, 1] - e2[:, 0] * e1[:, 1]
    col_lo = np.clip(np.ceil(corners[..., 0].min(1) - 0.5), 0, width).astype(np.int64)
    col_hi = np.clip(np.floor(corners[..., 0].max(1) - 0.5), -1, width - 1).astype(np.int64)
    row_lo = np.clip(np.ceil(corners[..., 1].min(1) - 0.5), 0, height).astype(np.int64)
    row_hi = np.clip(np.floor(corners[..., 1].max(1) - 0.5), -1, height - 1).astype(np.int64)
    cols, rows = np.maximum(col_hi - col_lo + 1, 0), np.maximum(row_hi - row_lo + 1, 0)
    counts = np.where(np.abs(area2) > 1e-12, cols * rows, 0)

    # Barycentric weights w1, w2 (of corners 1, 2) and depth are affine in the pixel centre (x, y):
    # each row of ``planes`` holds (a, b, d) of one of them, value a x + b y + d.
    x0, y0 = corners[:, 0, 0], corners[:, 0, 1]
    area2 = np.where(counts > 0, area2, 1.0)
    a1, b1, a2, b2 = e2[:, 1] / area2, -e2[:, 0] / area2, -e1[:, 1] / area2, e1[:, 0] / area2
    dz1, dz2 = z[:, 1] - z[:, 0], z[:, 2] - z[:, 0]
    az, bz = a1 * dz1 + a2 * dz2, b1 * dz1 + b2 * dz2
    weight_planes = np.stack([a1, b1, -a1 * x0 - b1 * y0, a2, b2, -a2 * x0 - b2 * y0])
    depth_plane = np.stack([az, bz, z[:, 0] - az * x0 - bz * y0])

    zbuffer = np.full(height * width, -np.inf)
    face_id = np.full(height * width, -1, dtype=np.int64)
    weights = np.zeros((height * width, 2))
    drawn = np.flatnonzero(counts)
    bounds = np.searchsorted(np.cumsum(counts[drawn]), np.arange(_CANDIDATE_BUDGET, counts.sum(), _CANDIDATE_BUDGET))
    for chunk in np.split(drawn, np.unique(bounds)):
        if chunk.size == 0:
            continue
        n = counts[chunk]
        tri = np.repeat(chunk, n)
        local = np.arange(n.sum()) - np.repeat(np.cumsum(n) - n, n)
        c = col_lo[tri] + local % cols[tri]
        r = row_lo[tri] + local // cols[tri]
        x, y = c + 0.5, r + 0.5
        p = weight_planes[:, tri]
        w1 = p[0] * x + p[1] * y + p[2]
        w2 = p[3] * x + p[4] * y + p[5]
        inside = np.flatnonzero((w1 >= -1e-9) & (w2 >= -1e-9) & (w1 + w2 <= 1 + 1e-9))
        tri, x, y, pixel = tri[inside], x[inside], y[inside], (r * width + c)[inside]
        w12 = np.stack([w1[inside], w2[inside]], 1)
        q = depth_plane[:, tri]
        zs = q[0] * x + q[1] * y + q[2]
        before = zbuffer[pixel]
        np.maximum.at(zbuffer, pixel, zs)
        nearest = np.flatnonzero((zs == zbuffer[pixel]) & (zs > before))  # ties with earlier chunks keep those
        first = np.full(height * width, nearest.size)
        np.minimum.at(first, pixel[nearest], np.arange(nearest.size))  # ties within the chunk: lowest face id
        won = nearest[first[pixel[nearest]] == np.arange(nearest.size)]
        face_id[pixel[won]] = tri[won]
        weights[pixel[won]] = w12[won]
    barycentric = np.concatenate([1 - weights.sum(1, keepdims=True), weights], 1)
    barycentric[face_id < 0] = 0.0
    return face_id.reshape(height, width), barycentric.reshape(height, width, 3)


def render_mesh(
    mesh: Mesh,
    vertex_colors,
    view=(0.0, 0.0),
    up: str = "z",
    size: tuple[int, int] = (400, 400),
    background=(1.0, 1.0, 1.0),
    lighting: float = 0.5,
    shading: str = "smooth",
    antialias: int = 2,
    margin: float = 0.03,
) -> np.ndarray:
    """Render ``mesh`` with per-vertex colours to an (h, w, 3) uint8 image, orthographic, fitted to the frame.

    ``view``, ``up``: see :func:`view_rotation`. ``size``: (width, height) in pixels. ``lighting`` in
    [0, 1]: intensity ``1 - lighting + lighting * |n . l|`` (0 shows the colours unchanged).
    ``shading``: ``"smooth"`` (interpolated vertex normals) or ``"flat"`` (face normals).
    ``antialias``: supersampling factor per axis.
    """
    colors = np.asarray(vertex_colors, dtype=float)
    if colors.shape != (mesh.n_vertices, 3):
        raise ValueError(f"{mesh.name}: vertex_colors must have shape ({mesh.n_vertices}, 3), got {colors.shape}")
    if not np.isfinite(colors).all() or colors.min() < 0 or colors.max() > 1:
        raise ValueError(f"{mesh.name}: vertex_colors must be finite RGB values in [0, 1]")
    width, height = (int(s) for s in size)
    if width < 1 or height < 1 or int(antialias) < 1:
        raise ValueError(f"size must be positive (width, height) and antialias >= 1, got {size} and {antialias}")
    if not 0 <= lighting <= 1:
        raise ValueError(f"lighting must lie in [0, 1], got {lighting}")
    if shading not in ("smooth", "flat"):
        raise ValueError(f"shading must be 'smooth' or 'flat', got {shading!r}")
    background = np.broadcast_to(np.asarray(background, dtype=float), (3,))

    aa = int(antialias)
    rotation = view_rotation(view, up)
    camera = mesh.vertices @ rotation.T
    pixels = _fit_to_image(camera[:, :2], width * aa, height * aa, margin)
    face_id, weights = rasterize(pixels, camera[:, 2], mesh.faces, (height * aa, width * aa))

    image = np.empty(face_id.shape + (3,))
    image[:] = background
    hit = face_id >= 0
    faces, w = mesh.faces[face_id[hit]], weights[hit]
    color = np.einsum("pk,pkc->pc", w, colors[faces])
    if lighting > 0:
        if shading == "smooth":
            normal = np.einsum("pk,pkc->pc", w, mesh.vertex_normals[faces] @ rotation.T)
            normal /= np.maximum(np.linalg.norm(normal, axis=1, keepdims=True), 1e-12)
        else:
            normal = mesh.face_normals[face_id[hit]] @ rotation.T
        color *= (1 - lighting + lighting * np.abs(normal @ LIGHT_DIRECTION))[:, None]
    image[hit] = color
    image = image.reshape(height, aa, width, aa, 3).mean(axis=(1, 3))
    return np.round(np.clip(image, 0, 1) * 255).astype(np.uint8)


# ---------------------------------------------------------------------------- comparison figure
def _view_list(views) -> list:
    """One view ((elev, azim) or a rotation) or a sequence of them, as a list."""
    try:
        shape = np.shape(views)
    except ValueError:  # ragged: angles and matrices mixed
        return list(views)
    return [views] if shape in ((2,), (3, 3)) else list(views)


def render_comparison(
    target: Mesh,
    source: Mesh,
    maps: dict,
    path,
    views=((0.0, 0.0),),
    up: str = "z",
    height: int = 400,
    lighting: float = 0.5,
    title: str | None = None,
) -> Path:
    """One PNG: per view (row), the target coloured by its own normals, then the source coloured
    through each method's map (``maps``: label -> p2p, S1 -> S2, or (faces, barycentric) for a precise
    map), side by side and labelled.

    Panel width follows the meshes' on-screen aspect ratio (less whitespace for tall shapes).
    """
    path = Path(path)
    if path.suffix.lower() != ".png":
        raise ValueError(f"{path}: render_comparison writes PNG; use a .png path")
    if not maps:
        raise ValueError("render_comparison: no maps given")
    views = _view_list(views)
    colors = {label: transfer_colors(target, p2p, source.n_vertices) for label, p2p in maps.items()}
    target_colors = normal_colors(target.vertex_normals)
    columns = [(f"{Path(target.name).stem} (target)", target, target_colors)]
    columns += [(str(label), source, c) for label, c in colors.items()]

    label_px, pad = 30 if title is None else 56, 6
    widths = []
    for view in views:
        aspect = max(projected_aspect(m, view, up) for m in (target, source))
        widths.append(int(round(height * float(np.clip(aspect, 0.4, 2.5)))))
    dpi, fontsize = 100, 12
    label_w = max(TextPath((0, 0), label, size=fontsize).get_extents().width for label, _, _ in columns) * dpi / 72
    panel_w = max(max(widths), int(np.ceil(label_w)) + 8)
    fig_w, fig_h = len(columns) * (panel_w + pad) + pad, label_px + len(views) * (height + pad)
    fig = Figure(figsize=(fig_w / dpi, fig_h / dpi), dpi=dpi, facecolor="white")
    for row, view in enumerate(views):
        for col, (label, mesh, c) in enumerate(columns):
            image = render_mesh(mesh, c, view=view, up=up, size=(panel_w, height), lighting=lighting)
            left, bottom = pad + col * (panel_w + pad), fig_h - label_px - (row + 1) * (height + pad) + pad
            ax = fig.add_axes((left / fig_w, bottom / fig_h, panel_w / fig_w, height / fig_h))
            ax.imshow(image, interpolation="none")
            ax.set_axis_off()
            if row == 0:
                ax.text(0.5, 1.0, label, transform=ax.transAxes, ha="center", va="bottom", fontsize=fontsize)
    if title:
        fig.suptitle(title, y=1 - 4 / fig_h, va="top", fontsize=13)
    write_atomically(path, lambda fh: fig.savefig(fh, format="png", dpi=dpi, metadata={"Software": None}))
    return path
