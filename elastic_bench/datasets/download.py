"""Where each public dataset comes from, and a checksummed download where a stable file location exists.

Every loader takes a ``root``: point it at any local copy (or set ``$ELASTIC_BENCH_DATA`` to a folder
holding the datasets under the names below). :func:`fetch` downloads a set with a per-file
registry (``registry/<name>.txt``: path and sha256, taken from the copies the project's tests use)
from a fixed commit of its public repository into the user cache, so the loaders can read it from
there; :func:`dataset_root` prefers a local copy and fetches only when there is none.
:func:`verify` checks a local copy against the same checksums. Sets whose licences require a
registration or forbid redistribution are documented here but must be obtained by hand.

Command line: ``python -m elastic_bench.datasets.download [NAME ...] [--dest DIR]``.
"""

from __future__ import annotations

import argparse
import hashlib
import shutil
import sys
from dataclasses import dataclass
from pathlib import Path
from urllib.parse import unquote, urlparse
from urllib.request import url2pathname

from elastic_bench.datasets.base import DatasetError
from elastic_bench.core.paths import DATA_ENV, cache_root, data_root
from elastic_bench.core.io import PlainHelpFormatter

REGISTRY_DIR = Path(__file__).with_name("registry")


@dataclass(frozen=True)
class PublicDataset:
    """A public dataset: its origin and licence, the loader that reads it, and, where the files have
    a stable location, the base URL that registry paths are appended to."""

    name: str
    origin: str
    license: str
    loader: str
    base_url: str | None = None
    instructions: str = ""
    registry_file: Path | None = None  # default: registry/<name>.txt beside this module

    def registry(self) -> dict[str, str]:
        """Relative path -> sha256 of every file (empty if the set cannot be downloaded)."""
        path = self.registry_file or REGISTRY_DIR / f"{self.name}.txt"
        if self.base_url is None or not path.is_file():
            return {}
        entries = {}
        for line in path.read_text().splitlines():
            if line.strip() and not line.startswith("#"):
                rel, digest = line.split()
                entries[rel] = digest
        return entries


_BCICP = "https://raw.githubusercontent.com/llorz/SGA18_orientation_BCICP_dataset"
_ELASTIC = "https://raw.githubusercontent.com/flrneha/ElasticBasisForSpectralMatching"

SOURCES: dict[str, PublicDataset] = {
    d.name: d
    for d in (
        PublicDataset(
            "faust_5k",
            "FAUST (Bogo et al. 2014) remeshed to ~5k vertices by Ren et al. 2018 (BCICP dataset, "
            "GitHub llorz/SGA18_orientation_BCICP_dataset, Dataset/FAUST)",
            "FAUST: MPI academic licence (faust.is.tue.mpg.de); cite the BCICP paper and the LRVD remeshing",
            "BCICPDataset(root=<root>/faust_5k)",
            f"{_BCICP}/28bd96639e185ae78b970b0a74b0145a1f5cbbfd/Dataset/FAUST",
        ),
        PublicDataset(
            "tosca_iso_5k",
            "TOSCA (Bronstein et al. 2008) remeshed to ~5k vertices by Ren et al. 2018 (BCICP dataset, "
            "Dataset/TOSCA_Isometric); Dataset/TOSCA_nonIsometric has the same layout",
            "TOSCA: academic use with citation (tosca.cs.technion.ac.il)",
            "BCICPDataset(root=<root>/tosca_iso_5k, within_class=True)",
            f"{_BCICP}/382e0b3f5bf0eb61e36b1a01657fd044f696360d/Dataset/TOSCA_Isometric",
        ),
        PublicDataset(
            "caricature",
            "homer and head caricature pairs and their dense ground truth from the paper's code release "
            "(GitHub flrneha/ElasticBasisForSpectralMatching, data/)",
            "MIT (the release's LICENSE); cite Hartwig et al. 2023",
            "CaricatureDataset(root=<root>/caricature)",
            f"{_ELASTIC}/e5fa7e7bb7dc992d81a2e4b7cf7e59c8ab9775e6/data",
        ),
        PublicDataset(
            "cat_lion",
            "meshes, lion2cat and landmarks from pyFM's examples (GitHub RobinMagnet/pyFM); markers from "
            "Sumner and Popovic 2004 deformation-transfer data; lion_cat_initMap.txt from the paper's "
            "code release (GitHub flrneha/ElasticBasisForSpectralMatching, data/)",
            "deformation-transfer data: cite Sumner and Popovic 2004",
            "CatLionDataset(root=<root>/cat_lion)",
            instructions="collect the files named in elastic_bench/datasets/cat_lion.py from those sources "
            "into one folder (lion-00.off, cat-00.off, lion2cat, landmarks.txt, *_markers.txt, lion_cat_initMap.txt)",
        ),
        PublicDataset(
            "scape",
            "SCAPE (Anguelov et al. 2005) as distributed with the Kim, Lipman and Funkhouser 2011 "
            "correspondence benchmark (www.cs.princeton.edu/~vk/CorrsCode)",
            "academic use; re-distribution prohibited",
            "SCAPEDataset(root=<root>/scape)",
            instructions="download the benchmark from its project page and copy SCAPE's Meshes/ and Corrs/ "
            "into <root>/scape",
        ),
        PublicDataset(
            "shrec07",
            "SHREC'07 watertight models with the Kim et al. 2011 benchmark's feature correspondences",
            "academic use; re-distribution prohibited",
            "SHREC07Dataset(root=<root>/shrec07_plane_bird)",
            instructions="download the benchmark from its project page; the watertight set's Meshes/ and "
            "Corrs/ go to <root>/shrec07_plane_bird (the folder conf/dataset/shrec07.yaml reads; all classes "
            "may be there, classes= selects them)",
        ),
        PublicDataset(
            "shrec20",
            "SHREC'20 track 'shape correspondence with non-isometric deformations' (Dyke, Lai, Rosin et al. "
            "2020), low-resolution models and their ground truth (robertodyke.com/shrec2020)",
            "models CC BY-NC / CC BY-NC-SA and AIM@SHAPE terms (the archive's ACKNOWLEDGEMENTS.txt)",
            "SHREC20Dataset(root=<root>/shrec20_lores)",
            instructions="download the low-resolution models, their ground truth (gts/*.mat) and the test-sets/ "
            "lists from the track page into <root>/shrec20_lores (models/, gts/, test-sets/)",
        ),
        PublicDataset(
            "faust_registrations",
            "FAUST training registrations tr_reg_*.ply (Bogo et al. 2014, faust.is.tue.mpg.de)",
            "MPI academic licence; registration required",
            "FaustRegistrationsDataset(root=<root>/faust_registrations)",
            instructions="register and download FAUST, convert the chosen training/registrations/tr_reg_*.ply "
            "to .off (vertex order kept) into <root>/faust_registrations",
        ),
    )
}


def _source(name: str, sources: dict[str, PublicDataset]) -> PublicDataset:
    if name not in sources:
        raise DatasetError(f"unknown public dataset {name!r}; known: {', '.join(sorted(sources))}")
    return sources[name]


def _copy_or_http(url: str, output_file, pooch_obj) -> None:
    """pooch downloader that also reads ``file://`` URLs (local mirrors, offline tests)."""
    import pooch

    parsed = urlparse(url)
    if parsed.scheme == "file":
        with open(url2pathname(unquote(parsed.path)), "rb") as src:
            if isinstance(output_file, (str, Path)):
                with open(output_file, "wb") as dst:
                    shutil.copyfileobj(src, dst)
            else:
                shutil.copyfileobj(src, output_file)
        return
    pooch.HTTPDownloader()(url, output_file, pooch_obj)


def fetch(name: str, dest=None, sources: dict[str, PublicDataset] = SOURCES, progressbar: bool = False) -> Path:
    """Download a public dataset (every file checked against its sha256) into ``dest/name``
    (default: ``$ELASTIC_BENCH_CACHE/data``) and return that folder; files already there and
    intact are not downloaded again."""
    import pooch

    source = _source(name, sources)
    registry = source.registry()
    if not registry:
        raise DatasetError(
            f"{name} has no stable public file location to download from ({source.license}). "
            f"Get it by hand: {source.instructions or source.origin}. Then point the loader's root at it."
        )
    root = Path(dest) if dest is not None else cache_root() / "data"
    root = root / name
    for rel, digest in registry.items():
        target = root / rel
        try:
            pooch.retrieve(
                url=f"{source.base_url}/{rel}",
                known_hash=f"sha256:{digest}",
                fname=target.name,
                path=target.parent,
                downloader=_copy_or_http,
                progressbar=progressbar,
            )
        except ValueError as exc:  # pooch's checksum mismatch
            raise DatasetError(f"{name}: {rel} does not match its checksum: {exc}") from exc
        except Exception as exc:
            raise DatasetError(
                f"{name}: could not download {source.base_url}/{rel} ({type(exc).__name__}: {exc}); "
                f"download by hand or point the loader's root at a local copy"
            ) from exc
    return root


def dataset_root(name: str, local=None, sources: dict[str, PublicDataset] = SOURCES) -> Path:
    """A folder holding ``name``: ``local`` if given, else ``$ELASTIC_BENCH_DATA/name`` if it exists,
    else a fetched copy in the user cache."""
    if local is not None:
        path = Path(local).expanduser()
        if not path.is_dir():
            raise DatasetError(f"local copy {path} of {name} does not exist")
        return path
    candidate = data_root() / name
    if candidate.is_dir():
        return candidate
    try:
        return fetch(name, sources=sources)
    except DatasetError as exc:
        raise DatasetError(f"{exc} (looked for a local copy at {candidate}, set by {DATA_ENV})") from exc


def verify(name: str, root, sources: dict[str, PublicDataset] = SOURCES) -> list[str]:
    """Problems of a local copy against the registry: missing files and checksum mismatches."""
    root = Path(root)
    problems = []
    for rel, digest in _source(name, sources).registry().items():
        path = root / rel
        if not path.is_file():
            problems.append(f"{path}: missing")
        elif hashlib.sha256(path.read_bytes()).hexdigest() != digest:
            problems.append(f"{path}: checksum differs from the public file")
    return problems


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(formatter_class=PlainHelpFormatter, description=__doc__.split("\n\n")[0])
    parser.add_argument("names", nargs="*", help=f"datasets to fetch; known: {', '.join(SOURCES)}")
    parser.add_argument("--dest", help="folder to download into (default: the user cache)")
    args = parser.parse_args(argv)
    if not args.names:
        for source in SOURCES.values():
            how = "downloadable" if source.registry() else "by hand"
            print(f"{source.name} ({how}): {source.origin}\n    licence: {source.license}\n    loader: {source.loader}")
        return 0
    for name in args.names:
        print(fetch(name, args.dest, progressbar=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
