"""Docs that run: every ``bash``/``sh``/``python`` code block of README.md and docs/**/*.md is executed, the
configuration reference is regenerated and compared, and ``mkdocs build --strict`` must pass.

A block runs in a fresh temporary folder that holds links to the checkout's top-level entries (so
``outputs/`` and ``multirun/`` land there), with ``.venv/bin`` first on ``PATH`` and a private basis cache.
An HTML comment on the line before the fence annotates a block (words combine):

    <!-- docs-test: slow -->                 marked slow (the fast subset skips it; CI runs it)
    <!-- docs-test: realdata -->             needs ELASTIC_BENCH_DATA (skipped without it, a failure in CI)
    <!-- docs-test: append OVERRIDES -->     each elastic-bench command line gets OVERRIDES (reduced sizes)
    <!-- docs-test: needs-previous -->       runs after the block before it, in the same folder, as one test
    <!-- docs-test: expect-error -->         each line must exit non-zero; a comment '# SomeError: ...' must
                                             appear in its output as 'elastic-bench: SomeError:'
    <!-- docs-test: figures -->              each 'elastic-bench-figure NAME' names an experiment whose quick
                                             variant CI's regression suite runs (a full figure takes hours)
    <!-- docs-test: first-run -->            the install command runs as written in a fresh copy of the
                                             checkout; '.venv/bin/python -m pytest' must be what .ci/run runs
    <!-- docs-test: skip REASON -->          not run; REASON says what runs it instead
"""

from __future__ import annotations

import importlib.util
import os
import re
import shutil
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
VENV_BIN = Path(sys.executable).parent
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
RUN = {"bash", "sh", "shell", "python"}
FENCE = re.compile(r"^```(\w*)\s*$")
NOTE = re.compile(r"^<!--\s*docs-test:\s*(.*?)\s*-->\s*$")
BLOCK_TIMEOUT = 1500


def in_ci() -> bool:
    return bool(os.environ.get("CI"))


@dataclass
class Block:
    page: str
    line: int
    parts: list = field(default_factory=list)  # (language, code)
    words: list = field(default_factory=list)
    append: str = ""
    skip: str = ""

    @property
    def id(self) -> str:
        return f"{self.page}:{self.line}"


def blocks_of(path: Path) -> list[Block]:
    lines = path.read_text().splitlines()
    rel = path.relative_to(ROOT).as_posix()
    out, i, note = [], 0, None
    while i < len(lines):
        m_note, m_fence = NOTE.match(lines[i]), FENCE.match(lines[i])
        if m_note:
            note = m_note.group(1)
        elif m_fence:
            lang, start = m_fence.group(1), i + 1
            i += 1
            while i < len(lines) and not lines[i].startswith("```"):
                i += 1
            code = "\n".join(lines[start:i]) + "\n"
            if lang in RUN:
                block = Block(rel, start, [(lang, code)])
                text = note or ""
                if text.startswith("skip"):
                    block.skip = text[4:].strip() or "no reason given"
                elif "append" in text.split():
                    head, _, tail = text.partition("append")
                    block.words, block.append = head.split(), tail.strip()
                else:
                    block.words = text.split()
                if "needs-previous" in block.words and out:
                    out[-1].parts.append((lang, code))
                else:
                    out.append(block)
            note = None
        elif lines[i].strip():
            note = None
        i += 1
    return out


BLOCKS = [b for page in PAGES for b in blocks_of(page)]


def _params():
    for b in BLOCKS:
        marks = []
        if "slow" in b.words or "first-run" in b.words:
            marks.append(pytest.mark.slow)
        if "realdata" in b.words:
            marks.append(pytest.mark.realdata)
        yield pytest.param(b, id=b.id, marks=marks)


def workdir(tmp_path: Path) -> Path:
    """A folder that looks like the checkout (links) but keeps what commands write."""
    for entry in ROOT.iterdir():
        if entry.name not in {"outputs", "multirun", ".git", "site", ".pytest_cache"}:
            (tmp_path / entry.name).symlink_to(entry)
    return tmp_path


def environment(tmp_path: Path) -> dict:
    env = dict(os.environ)
    env["PATH"] = f"{VENV_BIN}{os.pathsep}{env.get('PATH', '')}"
    env["MPLBACKEND"] = "Agg"
    env["DOCS_REPO"] = str(ROOT)
    env.setdefault("ELASTIC_BENCH_CACHE", str(tmp_path / "cache"))
    env.pop("HYDRA_FULL_ERROR", None)
    return env


def with_overrides(code: str, extra: str) -> str:
    """Add ``extra`` to every elastic-bench command line (before a trailing comment)."""
    if not extra:
        return code
    out = []
    for line in code.splitlines():
        if re.match(r"^\s*(PYTHONPATH=\S+\s+)?elastic-bench\s", line) and not line.rstrip().endswith("\\"):
            command, hash_, comment = line.partition("  #")
            line = f"{command.rstrip()} {extra}" + (f"  #{comment}" if hash_ else "")
        out.append(line)
    return "\n".join(out) + "\n"


def run(command, cwd: Path, env: dict, timeout: int = BLOCK_TIMEOUT) -> subprocess.CompletedProcess:
    return subprocess.run(command, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)


def commands(code: str) -> list[str]:
    """One command per logical line (continuations joined), comments and blanks dropped."""
    joined = code.replace("\\\n", " ")
    return [line for line in joined.splitlines() if line.strip() and not line.lstrip().startswith("#")]


_FIRST_RUNS: dict[str, subprocess.CompletedProcess] = {}


def first_run(command: str, tmp_path: Path, env: dict) -> subprocess.CompletedProcess:
    """The install command as written, in a fresh copy of the checkout's files (once per session)."""
    if command not in _FIRST_RUNS:
        listed = run(["git", "ls-files", "-co", "--exclude-standard"], ROOT, env).stdout.split("\n")
        copy = tmp_path / "fresh"
        for name in filter(None, listed):
            src = ROOT / name
            if src.is_file() or src.is_symlink():
                dst = copy / name
                dst.parent.mkdir(parents=True, exist_ok=True)
                if src.is_symlink():
                    dst.symlink_to(os.readlink(src))
                else:
                    shutil.copy2(src, dst)
        fresh_env = {k: v for k, v in env.items() if k not in ("VIRTUAL_ENV", "PYTHONPATH")}
        fresh_env["PATH"] = os.pathsep.join(p for p in env["PATH"].split(os.pathsep) if Path(p) != VENV_BIN)
        _FIRST_RUNS[command] = run(["bash", "-euo", "pipefail", "-c", command], copy, fresh_env, timeout=1800)
    return _FIRST_RUNS[command]


@pytest.mark.parametrize("block", list(_params()))
def test_code_block_runs(block: Block, tmp_path, request):
    if block.skip:
        pytest.skip(f"{block.id}: {block.skip}")
    if "realdata" in block.words:
        request.getfixturevalue("shared_data")
    (tmp_path / "work").mkdir()
    cwd, env = workdir(tmp_path / "work"), environment(tmp_path)
    for lang, code in block.parts:
        code = with_overrides(code, block.append)
        if "first-run" in block.words:
            ci = (ROOT / ".ci" / "run").read_text()
            for line in commands(code):
                if line.strip() == ".venv/bin/python -m pytest":
                    assert line.strip() in ci, ".ci/run must run the README's test command as written"
                    continue
                done = first_run(line, tmp_path, env)
                assert done.returncode == 0, f"{block.id}: {line}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
                assert "results:" in done.stdout and "mean_error" in done.stdout, done.stdout[-2000:]
        elif "figures" in block.words:
            suite = yaml.safe_load((ROOT / "results" / "regression" / "suite.yaml").read_text())["runs"]
            checked = {m["experiment"] for m in suite.values() if isinstance(m, dict)}
            names = re.findall(r"elastic-bench-figure\s+(\w+)", code)
            assert names
            for name in names:
                assert (ROOT / "experiments" / f"{name}.yaml").is_file(), name
                assert name in checked, f"{name}: its quick variant is not in the regression suite; run it here"
        elif "expect-error" in block.words:
            for line in commands(code):
                done = run(["bash", "-c", line], cwd, env, timeout=600)
                assert done.returncode != 0, f"{block.id}: {line} should fail"
                wanted = re.search(r"#\s*(\w+Error):", line)
                if wanted:
                    assert f"elastic-bench: {wanted.group(1)}:" in done.stderr, done.stderr[-2000:]
        elif lang == "python":
            script = tmp_path / "block.py"
            script.write_text(code)
            done = run([sys.executable, str(script)], cwd, env)
            assert done.returncode == 0, f"{block.id}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"
        else:
            done = run(["bash", "-euo", "pipefail", "-c", code], cwd, env)
            assert done.returncode == 0, f"{block.id}\n{code}\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}"


def test_every_block_is_found_and_annotated_sensibly():
    assert len(BLOCKS) > 20
    known = {"slow", "realdata", "needs-previous", "expect-error", "figures", "first-run"}
    for b in BLOCKS:
        assert set(b.words) <= known, f"{b.id}: unknown docs-test words {set(b.words) - known}"
    skipped = [b for b in BLOCKS if b.skip]
    assert len(skipped) <= 6, [b.id for b in skipped]  # the few that cannot run here say why


def test_readme_is_short_and_keeps_its_two_commands():
    text = (ROOT / "README.md").read_text()
    assert len(text.splitlines()) <= 250
    first = text[: text.index("## A ten-line tour")]
    assert 'python3 -m venv .venv && .venv/bin/pip install -e ".[test]" && .venv/bin/elastic-bench' in first
    assert ".venv/bin/python -m pytest" in first
    assert not re.search(r"\bissue \d+", text, re.I), "no issue numbers in the README"


def test_readme_figure_table_names_real_experiments_and_publications():
    text = (ROOT / "README.md").read_text()
    rows = re.findall(r"`elastic-bench-figure (\w+)` \| \[results/(\w+)\]\(results/(\w+)/README\.md\)", text)
    assert len(rows) >= 12
    for name, shown, linked in rows:
        assert (ROOT / "experiments" / f"{name}.yaml").is_file(), name
        assert shown == linked == name and (ROOT / "results" / name / "README.md").is_file(), name


def test_local_links_resolve():
    """Every relative link of README.md and docs/ points at a file that exists (mkdocs checks the site too)."""
    broken = []
    for page in PAGES:
        for target in re.findall(r"\]\(([^)\s#]+)(?:#[^)]*)?\)", page.read_text()):
            if "://" in target or target.startswith("mailto:"):
                continue
            if not (page.parent / target).exists():
                broken.append(f"{page.relative_to(ROOT)}: {target}")
    assert not broken, broken


def test_configuration_reference_is_generated_from_conf():
    spec = importlib.util.spec_from_file_location("config_reference", ROOT / "docs" / "tools" / "config_reference.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    assert module.PAGE.read_text() == module.render(), "run: python docs/tools/config_reference.py"
    text = module.PAGE.read_text()
    for group, *_ in module.GROUPS:
        for path in (ROOT / "conf" / group).glob("*.yaml"):
            assert f"### `{path.stem}`" in text, f"{group}/{path.stem} missing from the reference"


def test_troubleshooting_covers_every_user_error():
    from elastic_bench.app.runner import USER_ERRORS

    text = (ROOT / "docs" / "troubleshooting.md").read_text()
    classes = set(USER_ERRORS)
    for cls in list(classes):
        classes |= {sub for sub in cls.__subclasses__() if sub.__module__.startswith("elastic_bench")}
    missing = [c.__name__ for c in classes if f"## {c.__name__}" not in text]
    assert not missing, f"docs/troubleshooting.md has no section for {missing}"


def _mkdocs() -> Path | None:
    exe = VENV_BIN / "mkdocs"
    if exe.is_file() and importlib.util.find_spec("mkdocstrings") and importlib.util.find_spec("material"):
        return exe
    message = 'MkDocs with the docs extra is not installed (pip install -e ".[docs]")'
    if in_ci():
        pytest.fail(message)
    pytest.skip(message)


@pytest.mark.slow
def test_mkdocs_build_is_strict_clean(tmp_path):
    exe = _mkdocs()
    done = run([str(exe), "build", "--strict", "--site-dir", str(tmp_path / "site")], ROOT, environment(tmp_path), timeout=900)
    assert done.returncode == 0, done.stderr[-5000:]
    site = tmp_path / "site"
    for page in ("getting-started", "configuration-reference", "methods/elastic", "datasets", "judge", "reproduction",
                 "scale-out", "benchmarks", "extending", "troubleshooting", "api"):
        assert (site / page / "index.html").is_file(), page
    api = (site / "api" / "index.html").read_text()
    assert "BasisBuilder" in api and "conforms" in api  # mkdocstrings rendered the contract
    assert (site / "results" / "fig5_caricature" / "index.html").is_file()  # the publications are in the site
