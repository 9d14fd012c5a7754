"""The cost curve: ``python -m elastic_bench.bench cost_curve [--levels 0 1 2 3] [--k 50] [--timeout 900]
[--memory-gb 20] [--out results/cost_curve]``.

A FAUST 5k pair (``tr_reg_000`` -> ``tr_reg_001``; 4999 and 5000 vertices, remeshed separately) refined by
``level`` steps of Loop subdivision (about 5k, 20k, 80k, 320k vertices), both shapes alike; subdivision keeps the
original vertices first, in order, so the dataset's 5000 ground-truth points (``corres/*.vts``) stay valid; unit
area like the datasets. Meshes of equal vertex count without ``.vts`` files get the identity as ground truth.
At every size, each stage runs in a fresh child process under a wall-time limit (``--timeout``) and an
address-space limit (``--memory-gb``, ``RLIMIT_AS``); its peak memory is that child's maximum resident set
(``wait4``'s ``ru_maxrss``, the interpreter and the stage's inputs included; ``own GB`` subtracts the resident
size just before the timed work). ``seconds`` is the timed work's wall time, ``cpu_s`` its CPU time (all its
threads; on a shared machine the figure that load does not inflate), ``child_cpu_s`` the whole child's CPU time
(also for a stage stopped at a limit). Stages (source shape unless said):

- ``assembly``: the thin-shell Hessian (paper Eq. 7-9), :func:`elastic_bench.bases.shell.shell_hessian`;
- ``elastic``: the projected elastic basis, ``k`` functions (assembly and eigensolve);
- ``lb``: the Laplace-Beltrami basis, ``k`` functions; the target's is computed after the timed source's and
  stored for ``zoomout`` (the peak covers both, of equal size);
- ``zoomout``: generalized ZoomOut (Algorithm 1) in the LB bases from ``k_min`` to ``k`` step 1, started from
  the ground truth (extended to every vertex by :meth:`GroundTruth.vertex_map`) with every image moved to a
  neighbour;
- ``zoomout_sampled``: the same schedule on 1000 farthest-point samples per shape and one full-resolution search
  at the end (``refiner=zoomout_sampled``, :mod:`elastic_bench.methods.refine.sampled`), the fast alternative;
- ``evaluation``: the Kim et al. errors of that start map at the first ``--points`` ground-truth points with the
  default judge of ``conf/`` (``eval.geodesics``); each point is wrong, so every point costs a distance row.

A stage that hits a limit is recorded as ``timeout`` / ``out of memory`` with the limit. Prints the table and the
growth exponents (least-squares slope of log seconds and log GB against log vertices over the sizes that
finished), and writes ``cost_curve.csv``, ``exponents.csv`` and ``cost_curve.png`` to ``--out``. Rows already
in ``--out``'s CSV are kept (the run resumes); ``--redo`` measures them again.
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import signal
import subprocess
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import pandas as pd
import trimesh

from elastic_bench.core.ground_truth import GroundTruth
from elastic_bench.core.io import write_atomically
from elastic_bench.core.mesh import Mesh, load_mesh
from elastic_bench.core.paths import cache_root, data_root
from elastic_bench.core.io import PlainHelpFormatter

STAGES = ("assembly", "elastic", "lb", "zoomout", "zoomout_sampled", "evaluation")
NEEDS = {"zoomout": "lb", "zoomout_sampled": "lb"}  # a stage that reads another's stored output
FAUST = ("faust_5k/vtx_5k/tr_reg_000.off", "faust_5k/vtx_5k/tr_reg_001.off")
OUT_OF_MEMORY = 3  # the child's exit status after a MemoryError
GB = 2**30
COLUMNS = ["level", "vertices", "stage", "seconds", "cpu_s", "child_cpu_s", "peak_gb", "own_gb", "status", "limit",
           "factor", "load"]
MEASURES = ("seconds", "cpu_s", "peak_gb", "own_gb")  # fitted against vertices


@dataclass(frozen=True)
class Settings:
    """What every stage of one run shares."""

    work: str  # folder of the subdivided meshes and stored bases
    k: int = 50
    k_min: int = 30
    points: int = 5000
    timeout: float = 900.0
    memory_gb: float = 20.0
    factor: str | None = None  # $ELASTIC_BENCH_FACTOR for the children (None: inherited)


# ------------------------------------------------------------------------------------------ meshes
def subdivided(base: Mesh, level: int, name: str) -> Mesh:
    """``base`` after ``level`` Loop subdivisions, scaled to unit area (the original vertices keep their ids)."""
    vertices, faces = base.vertices, base.faces
    if level:
        vertices, faces = trimesh.remesh.subdivide_loop(vertices, faces, iterations=level)
    return Mesh(vertices, faces, name).validate().normalized()


def ground_truth_points(sources: tuple[Path, Path], n_vertices: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """The pair's ground truth: BCICP's ``corres/<name>.vts`` beside both meshes (1-based), else the identity
    (same vertex count needed). Subdivision keeps it: the original vertices keep their ids."""
    vts = [Path(p).parent / "corres" / f"{Path(p).stem}.vts" for p in sources]
    if all(v.is_file() for v in vts):
        return tuple(np.loadtxt(v, dtype=np.int64) - 1 for v in vts)
    if n_vertices[0] != n_vertices[1]:
        raise ValueError(f"{sources[0]} and {sources[1]} differ in vertex count and have no corres/*.vts ground truth")
    return np.arange(n_vertices[0]), np.arange(n_vertices[0])


def prepare_meshes(sources: tuple[Path, Path], levels: list[int], work: Path) -> dict[int, int]:
    """Write ``level<L>_{source,target}.npz`` and ``ground_truth.npz`` (kept from an earlier run) and return
    each level's vertex count."""
    bases = [load_mesh(p, normalize=False) for p in sources]
    gt = work / "ground_truth.npz"
    if not gt.exists():
        points = ground_truth_points(sources, tuple(m.n_vertices for m in bases))
        write_atomically(gt, lambda fh: np.savez(fh, source=points[0], target=points[1]))
    counts = {}
    for level in levels:
        paths = [work / f"level{level}_{side}.npz" for side in ("source", "target")]
        if not all(p.exists() for p in paths):
            for base, path, source in zip(bases, paths, sources):
                mesh = subdivided(base, level, f"{Path(source).stem} (Loop x{level})")
                write_atomically(path, lambda fh, m=mesh: np.savez(fh, vertices=m.vertices, faces=m.faces, name=m.name))
        counts[level] = _read_mesh(paths[0]).n_vertices
    return counts


def _read_mesh(path: Path) -> Mesh:
    with np.load(path) as data:
        return Mesh(data["vertices"], data["faces"], str(data["name"]))


# ------------------------------------------------------------------------------------------ the child
def _stage_work(stage: str, settings: Settings, level: int):
    """Load the stage's inputs (untimed); return the timed work (no arguments) and an untimed follow-up of its
    result (or None)."""
    from elastic_bench.bases.cache import BasisCache
    from elastic_bench.bases.elastic import ElasticBasis
    from elastic_bench.bases.laplace import LaplaceBeltramiBasis
    from elastic_bench.core.correspondence import Correspondence, PairInputs

    work = Path(settings.work)
    source, target = (_read_mesh(work / f"level{level}_{side}.npz") for side in ("source", "target"))
    with np.load(work / "ground_truth.npz") as points:
        gt = GroundTruth(points["source"][: settings.points], points["target"][: settings.points], "ground truth")
    lb, cache = LaplaceBeltramiBasis(k=settings.k), BasisCache(work / "bases")
    if stage == "assembly":
        from elastic_bench.bases.shell import shell_hessian

        return lambda: shell_hessian(source.vertices, source.faces, ElasticBasis().bending_weight), None
    if stage == "elastic":
        return lambda: ElasticBasis(k=settings.k).compute(source), None
    if stage == "lb":
        from elastic_bench.bench.bases import _Precomputed

        def store(basis):  # untimed: the source's basis and the target's, for the zoomout stage
            cache.get(_Precomputed(lb, basis), source)
            cache.get(lb, target)

        return lambda: lb.compute(source), store
    start = _neighbour_map(gt.vertex_map(source), target)
    if stage == "zoomout":
        from elastic_bench.methods.refine import ZoomOut

        b1, b2 = (cache.get(lb, m) for m in (source, target))
        refiner = ZoomOut(k_min=settings.k_min, k_max=settings.k)
        return lambda: refiner(Correspondence(start), b1, b2), None
    if stage == "zoomout_sampled":
        from elastic_bench.methods.refine.sampled import SampledZoomOut

        b1, b2 = (cache.get(lb, m) for m in (source, target))
        refiner, pair = SampledZoomOut(k_min=settings.k_min, k_max=settings.k), PairInputs("pair", source, target)
        return lambda: refiner(Correspondence(start), b1, b2, pair), None
    if stage == "evaluation":
        from elastic_bench.app.config import build, compose_run
        from elastic_bench.evaluation.evaluate import point_errors

        judge = build(compose_run([]), "eval.geodesics")
        return lambda: point_errors(start, target, gt, judge), None
    raise ValueError(f"unknown stage {stage!r}; choose from {STAGES}")


def _neighbour_map(p2p: np.ndarray, target: Mesh) -> np.ndarray:
    """``p2p`` with every image moved to one of its neighbours: wrong by one edge at every ground-truth point,
    so the evaluation computes a distance row at each of them (its most expensive case)."""
    adjacency = target.adjacency
    return adjacency.indices[adjacency.indptr[p2p]].astype(np.int64)


def run_child(spec_json: str) -> int:
    """Entry point of a stage's child process: time the stage and write ``{"seconds", "cpu_s", "start_bytes"}``."""
    from elastic_bench.bench.bases import _status_kib

    spec = json.loads(spec_json)
    settings = Settings(**spec["settings"])
    try:
        timed, follow_up = _stage_work(spec["stage"], settings, spec["level"])
        start_bytes = (_status_kib("VmRSS") or 0) * 1024
        t0, c0 = time.perf_counter(), time.process_time()
        result = timed()
        seconds, cpu = time.perf_counter() - t0, time.process_time() - c0
        if follow_up:
            follow_up(result)
    except MemoryError:
        print(f"out of memory in {spec['stage']}", file=sys.stderr)
        return OUT_OF_MEMORY
    Path(spec["result"]).write_text(json.dumps({"seconds": seconds, "cpu_s": cpu, "start_bytes": start_bytes}))
    return 0


# ------------------------------------------------------------------------------------------ the parent
def _limit_memory(limit_bytes: int):
    def apply():
        resource.setrlimit(resource.RLIMIT_AS, (limit_bytes, limit_bytes))

    return apply


def run_stage(stage: str, level: int, settings: Settings) -> dict:
    """Run one stage in a child under the limits; a row of the table (without level/vertices)."""
    work = Path(settings.work)
    result = work / f"level{level}_{stage}.json"
    result.unlink(missing_ok=True)
    spec = json.dumps({"stage": stage, "level": level, "settings": settings.__dict__, "result": str(result)})
    code = "import sys; from elastic_bench.bench.cost_curve import run_child; sys.exit(run_child(sys.argv[1]))"
    env = dict(os.environ)
    if settings.factor:
        env["ELASTIC_BENCH_FACTOR"] = settings.factor
    log = work / f"level{level}_{stage}.log"
    with open(log, "w") as err:
        child = subprocess.Popen([sys.executable, "-c", code, spec], stdout=err, stderr=err, env=env,
                                 preexec_fn=_limit_memory(int(settings.memory_gb * GB)))
    deadline, timed_out = time.monotonic() + settings.timeout, False
    while True:
        pid, status, usage = os.wait4(child.pid, os.WNOHANG)
        if pid:
            break
        if time.monotonic() > deadline:
            os.kill(child.pid, signal.SIGKILL)
            _, status, usage = os.wait4(child.pid, 0)
            timed_out = True
            break
        time.sleep(0.05)
    child.returncode = os.waitstatus_to_exitcode(status)  # reaped here, not by Popen
    peak = usage.ru_maxrss * 1024 / GB  # KiB on Linux
    row = {"stage": stage, "seconds": np.nan, "cpu_s": np.nan, "child_cpu_s": usage.ru_utime + usage.ru_stime,
           "peak_gb": peak, "own_gb": np.nan, "limit": "",
           "factor": settings.factor or os.environ.get("ELASTIC_BENCH_FACTOR") or "superlu"}
    if timed_out:
        return {**row, "status": "timeout", "limit": f"{settings.timeout:g} s"}
    if child.returncode == OUT_OF_MEMORY or _memory_failure(log):
        return {**row, "status": "out of memory", "limit": f"{settings.memory_gb:g} GB"}
    if child.returncode != 0:
        lines = log.read_text(errors="replace").strip().splitlines() or [f"exit status {child.returncode}"]
        return {**row, "status": f"failed: {lines[-1][:120]}"}
    found = json.loads(result.read_text())
    return {**row, "seconds": found["seconds"], "cpu_s": found["cpu_s"], "own_gb": peak - found["start_bytes"] / GB,
            "status": "ok"}


def _memory_failure(log: Path) -> bool:
    """Allocation failures that surface as another error under RLIMIT_AS (C libraries' own messages)."""
    text = log.read_text(errors="replace").lower()
    return any(s in text for s in ("memoryerror", "out of memory", "cannot allocate memory", "std::bad_alloc"))


# ------------------------------------------------------------------------------------------ results
def growth_exponents(table: pd.DataFrame) -> pd.DataFrame:
    """Per stage, the least-squares slope of the log of each of :data:`MEASURES` against log vertices over the
    sizes that finished (NaN with fewer than two)."""
    rows = []
    for stage in [s for s in STAGES if s in set(table["stage"])]:
        done = table[(table["stage"] == stage) & (table["status"] == "ok")]
        row = {"stage": stage, "sizes": len(done)}
        for column in MEASURES:
            ok = done[done[column] > 0]
            row[f"{column}_exponent"] = (np.polyfit(np.log(ok["vertices"]), np.log(ok[column]), 1)[0]
                                         if len(ok) >= 2 else np.nan)
        rows.append(row)
    return pd.DataFrame(rows)


def at_memory(table: pd.DataFrame, exponents: pd.DataFrame, gigabytes: float) -> pd.Series:
    """Per stage, the vertex count at which the peak reaches ``gigabytes``: the stage's own memory grown along
    its fitted exponent from its largest finished size, plus that row's fixed part (interpreter and libraries,
    peak - own); extrapolated, NaN without an exponent."""
    found = {}
    for row in exponents.itertuples():
        done = table[(table["stage"] == row.stage) & (table["status"] == "ok")]
        if len(done) and np.isfinite(row.own_gb_exponent) and row.own_gb_exponent > 0:
            last = done.loc[done["vertices"].idxmax()]
            own = gigabytes - (last["peak_gb"] - last["own_gb"])
            found[row.stage] = last["vertices"] * (own / last["own_gb"]) ** (1 / row.own_gb_exponent)
    return pd.Series(found, dtype=float).reindex(exponents["stage"])


def plot(table: pd.DataFrame, path: Path) -> Path:
    """Log-log seconds (wall and CPU) and peak GB against vertices, one colour per stage; limits hit are crosses."""
    from matplotlib.figure import Figure

    from elastic_bench.viz.plots import save_figure

    fig = Figure(figsize=(10, 4), layout="constrained")
    axes = fig.subplots(1, 2)
    for stage in [s for s in STAGES if s in set(table["stage"])]:
        rows = table[table["stage"] == stage].sort_values("vertices")
        ok = rows[rows["status"] == "ok"]
        line = axes[0].loglog(ok["vertices"], ok["seconds"], "o-", label=stage)[0]
        axes[0].loglog(ok["vertices"], ok["cpu_s"], ".:", color=line.get_color())
        axes[1].loglog(ok["vertices"], ok["peak_gb"], "o-", color=line.get_color(), label=stage)
        for _, failed in rows[rows["status"] != "ok"].iterrows():
            if failed["status"] == "timeout":
                axes[0].loglog(failed["vertices"], float(failed["limit"].split()[0]), "x", color=line.get_color(), ms=9)
            if failed["peak_gb"] > 0:
                axes[1].loglog(failed["vertices"], failed["peak_gb"], "x", color=line.get_color(), ms=9)
    axes[0].set(xlabel="vertices", ylabel="seconds", title="wall (solid), CPU (dotted); x: hit the time limit")
    axes[1].set(xlabel="vertices", ylabel="peak resident GB (child process)", title="memory (x: at a limit)")
    for ax in axes:
        ax.grid(True, which="both", alpha=0.3)
    axes[0].legend()
    return save_figure(fig, path)


def _write_csv(frame: pd.DataFrame, path: Path) -> None:
    write_atomically(path, lambda fh: fh.write(frame.to_csv(index=False, float_format="%.4g").encode()))


def _print(table: pd.DataFrame, exponents: pd.DataFrame) -> None:
    """The table, then the exponents and the extrapolated size at the asked memory."""
    print(f"{'level':>5} {'vertices':>9} {'stage':>15} {'seconds':>9} {'cpu s':>9} {'peak GB':>8} {'own GB':>7}  status")
    for row in table.itertuples():
        limit = f" ({row.limit})" if isinstance(row.limit, str) and row.limit else ""
        print(f"{row.level:>5} {row.vertices:>9} {row.stage:>15} {row.seconds:>9.2f} {row.cpu_s:>9.2f} {row.peak_gb:>8.2f} "
              f"{row.own_gb:>7.2f}  {row.status}{limit}", flush=True)
    print("growth exponents (slope of log y against log vertices over the sizes that finished); vertices_at_*gb: "
          "where the peak reaches that memory, extrapolated along the own memory's exponent:")
    print(exponents.to_string(index=False, float_format=lambda v: f"{v:.2f}"))


# ------------------------------------------------------------------------------------------ main
def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, prog="python -m elastic_bench.bench cost_curve", description=__doc__.split("\n\n")[0])
    parser.add_argument("--levels", nargs="+", type=int, default=[0, 1, 2, 3],
                        help="Loop subdivision steps (FAUST 5k: 0 1 2 3 = about 5k 20k 80k 320k vertices)")
    parser.add_argument("--stages", nargs="+", choices=STAGES, default=list(STAGES))
    parser.add_argument("--meshes", nargs=2, type=Path, default=None, metavar=("SOURCE", "TARGET"),
                        help="the pair to subdivide, same connectivity (default: FAUST 5k tr_reg_000, tr_reg_001)")
    parser.add_argument("--k", type=int, default=50, help="basis functions (elastic and LB) and ZoomOut's k_max")
    parser.add_argument("--k-min", type=int, default=30, help="ZoomOut's first size (step 1 up to --k)")
    parser.add_argument("--points", type=int, default=5000, help="ground-truth points evaluated")
    parser.add_argument("--timeout", type=float, default=900.0, help="wall seconds per stage")
    parser.add_argument("--memory-gb", type=float, default=20.0, help="address-space limit per stage (RLIMIT_AS)")
    parser.add_argument("--factor", choices=("superlu", "cholmod"), default=None,
                        help="sparse factorization of the children (default: $ELASTIC_BENCH_FACTOR or superlu)")
    parser.add_argument("--out", type=Path, default=Path("results/cost_curve"), help="folder of the CSVs and PNG")
    parser.add_argument("--work", type=Path, default=None,
                        help="meshes and stored bases (default: $ELASTIC_BENCH_CACHE/cost_curve)")
    parser.add_argument("--redo", action="store_true", help="measure again the rows already in --out's CSV")
    parser.add_argument("--ram-gb", type=float, default=24.0,
                        help="memory of the machine asked about: prints where each stage's peak reaches it")
    args = parser.parse_args(argv)
    if any(level < 0 for level in args.levels) or not 1 <= args.k_min <= args.k or args.points < 1:
        parser.error("need levels >= 0, 1 <= --k-min <= --k and --points >= 1")
    if args.timeout <= 0 or args.memory_gb <= 0:
        parser.error("--timeout and --memory-gb must be positive")
    sources = tuple(args.meshes) if args.meshes else tuple(data_root() / p for p in FAUST)
    for path in sources:
        if not Path(path).is_file():
            parser.error(f"mesh not found: {path}")
    work = args.work or cache_root() / "cost_curve"
    work.mkdir(parents=True, exist_ok=True)
    settings = Settings(str(work), args.k, args.k_min, args.points, args.timeout, args.memory_gb, args.factor)
    csv = args.out / "cost_curve.csv"
    table = pd.read_csv(csv, keep_default_na=False, na_values=[""]) if csv.exists() and not args.redo else pd.DataFrame(columns=COLUMNS)
    print(f"cost curve: {sources[0].name} -> {sources[1].name}, Loop levels {args.levels}, k={args.k}, "
          f"ZoomOut {args.k_min}->{args.k} step 1, {args.points} points; limits {args.timeout:g} s, "
          f"{args.memory_gb:g} GB per stage; {os.cpu_count()} CPUs, load average {os.getloadavg()[0]:.2f}", flush=True)
    counts = prepare_meshes(sources, sorted(set(args.levels)), work)
    for level in sorted(set(args.levels)):
        for stage in args.stages:
            done = table[(table["level"] == level) & (table["stage"] == stage)]
            if len(done):
                continue
            needed = NEEDS.get(stage)
            prior = table[(table["level"] == level) & (table["stage"] == needed)] if needed else None
            if needed and not (prior["status"] == "ok").any():
                row = {"stage": stage, "seconds": np.nan, "cpu_s": np.nan, "child_cpu_s": np.nan, "peak_gb": np.nan, "own_gb": np.nan,
                       "status": f"skipped ({needed} did not finish)", "limit": "", "factor": ""}
            else:
                row = run_stage(stage, level, settings)
            row.update(level=level, vertices=counts[level], load=round(os.getloadavg()[0], 2))
            table = pd.concat([table.astype(object), pd.DataFrame([row])[COLUMNS]], ignore_index=True)
            _write_csv(table, csv)
            print(f"  level {level} ({counts[level]} vertices) {stage}: {row['status']} "
                  f"{row['seconds']:.2f} s, peak {row['peak_gb']:.2f} GB", flush=True)
    table = table.astype({"level": int, "vertices": int, **dict.fromkeys([*MEASURES, "child_cpu_s"], float)})
    table["limit"] = table["limit"].astype(object).where(table["limit"].notna(), "")
    table = table.sort_values(["level", "stage"], key=lambda c: c.map(STAGES.index) if c.name == "stage" else c)
    exponents = growth_exponents(table)
    exponents[f"vertices_at_{args.ram_gb:g}gb"] = at_memory(table, exponents, args.ram_gb).to_numpy()
    _write_csv(table, csv)
    _write_csv(exponents, args.out / "exponents.csv")
    plot(table, args.out / "cost_curve.png")
    _print(table, exponents)
    print(f"wrote {csv}, {args.out / 'exponents.csv'}, {args.out / 'cost_curve.png'}; "
          f"load average after: {os.getloadavg()[0]:.2f}")
    return 0
