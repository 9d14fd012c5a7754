"""The HTML report in a real browser: Debian's chromium driven by playwright (software WebGL).

On the synthetic default run (written by the run's own hook) and on a real-data quick run of Fig. 7
(FAUST, one pair): the index loads offline without console errors, its curves have one trace per method,
a legend click hides a method's trace, the per-pair table sorts, and a pair page's 3D viewers draw and
rotate together.
``ELASTIC_BENCH_SCREENSHOT_DIR=results`` also saves the README's screenshots there."""

import io
import os
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from PIL import Image

from elastic_bench.app.config import quick_overrides
from elastic_bench.publish.html.build import write_html_report
from elastic_bench.publish.html.pages import pair_page
from elastic_bench.publish.report import main as report_main
from elastic_bench.app.store import RunStore

pytestmark = pytest.mark.slow
CHROMIUM_ARGS = ["--use-gl=angle", "--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--no-sandbox"]
PAGE_TIMEOUT_MS = 240_000  # software WebGL on a busy 2-core machine


def run_app(*args, cwd):
    proc = subprocess.run([sys.executable, "-m", "elastic_bench.app.runner", *args], cwd=cwd, capture_output=True, text=True,
                          timeout=900, env={**os.environ, "MPLBACKEND": "Agg"})
    assert proc.returncode == 0, proc.stderr[-3000:]
    return proc


@pytest.fixture(scope="module")
def browser():
    executable = shutil.which("chromium") or shutil.which("chromium-browser")
    if executable is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is missing (.ci/run installs Debian's chromium)")
        pytest.skip("chromium not installed (apt-get install chromium)")
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=executable, args=CHROMIUM_ARGS)
        yield browser
        browser.close()


class Visit:
    """A page opened from ``file://``, with its console errors and every request it made."""

    def __init__(self, browser, path: Path):
        self.page = browser.new_page(viewport={"width": 1400, "height": 1000})
        self.errors, self.requests = [], []
        self.page.on("console", lambda m: self.errors.append(m.text) if m.type == "error" else None)
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        self.page.on("request", lambda r: self.requests.append(r.url))
        self.page.route("**/*", lambda route: route.continue_() if route.request.url.startswith("file://") else route.abort())
        self.page.goto(path.resolve().as_uri(), timeout=PAGE_TIMEOUT_MS)
        self.page.wait_for_function("document.body.dataset.ready", timeout=PAGE_TIMEOUT_MS)
        assert self.page.evaluate("document.body.dataset.ready") == "yes", self.errors

    def assert_offline_and_clean(self, report: Path):
        assert not self.errors, self.errors
        outside = [u for u in self.requests if not u.startswith(report.resolve().as_uri() + "/")]
        assert not outside, f"requests outside the report folder: {outside}"


@pytest.fixture(scope="module")
def synthetic_run(tmp_path_factory):
    root = tmp_path_factory.mktemp("synthetic")
    run_app(f"hydra.run.dir={root / 'out'}", cwd=root)  # the default run; its hook writes the report
    return root / "out"


@pytest.fixture(scope="module")
def faust_run(tmp_path_factory, shared_data):
    root = tmp_path_factory.mktemp("faust")
    overrides = [o for o in quick_overrides("fig7_faust") if not o.startswith("pairs=")] + ["pairs=1"]
    run_app("experiments=fig7_faust", *overrides, f"hydra.run.dir={root / 'out'}", cwd=root)
    return root / "out"


@pytest.fixture(scope="module", params=["synthetic", "faust"])
def run_dir(request):
    return request.getfixturevalue(f"{request.param}_run")


@pytest.fixture(scope="module")
def index(browser, run_dir):
    visit = Visit(browser, run_dir / "report" / "index.html")
    yield visit
    visit.page.close()


def methods_of(run: Path) -> list[str]:
    return sorted(pd.read_csv(run / "results.csv")["method"].unique())


def test_index_loads_offline_without_console_errors(index, run_dir):
    index.assert_offline_and_clean(run_dir / "report")
    assert any(u.endswith("/plotly.min.js") for u in index.requests)


def test_curves_have_one_drawn_trace_per_method(index, run_dir):
    for plot in ("cumulative", "pair_median"):
        names = index.page.evaluate(f"document.querySelector('.plot.{plot}').data.map(t => t.name)")
        assert sorted(names) == methods_of(run_dir)
        drawn = index.page.locator(f".plot.{plot} .scatterlayer .trace path.js-line")
        assert drawn.count() == len(names)
        assert all(len(drawn.nth(i).get_attribute("d") or "") > 20 for i in range(drawn.count()))


def test_a_legend_click_hides_the_methods_trace_and_a_second_shows_it(index, run_dir):
    plot = ".plot.cumulative"
    n = len(methods_of(run_dir))
    first = index.page.evaluate(f"document.querySelector('{plot}').data[0].name")
    index.page.locator(f"{plot} .legend .traces").first.click()
    index.page.wait_for_function(f"document.querySelector('{plot}').querySelectorAll('.scatterlayer .trace').length === {n - 1}")
    assert index.page.evaluate(f"document.querySelector('{plot}')._fullData[0].visible") == "legendonly"
    shown = index.page.evaluate(f"document.querySelector('{plot}')._fullData.filter(t => t.visible === true).map(t => t.name)")
    assert first not in shown and len(shown) == n - 1
    index.page.locator(f"{plot} .legend .traces").first.click()
    index.page.wait_for_function(f"document.querySelector('{plot}').querySelectorAll('.scatterlayer .trace').length === {n}")


def column(index, position: int) -> list[str]:
    return index.page.evaluate(
        f"Array.from(document.querySelectorAll('.pairs tbody tr')).map(r => r.children[{position}].textContent)")


def test_the_pair_table_starts_worst_first_and_sorts_by_a_clicked_column(index, run_dir):
    results = pd.read_csv(run_dir / "results.csv")
    worst = results.groupby("pair")["mean_error"].mean().sort_values(ascending=False)
    assert column(index, 0) == list(worst.index)
    headers = index.page.locator(".pairs thead th")
    assert headers.count() >= 2 + 2 * results["method"].nunique()  # pair, mean over methods, mean and median per method
    headers.nth(0).click()  # by pair name, ascending
    assert column(index, 0) == sorted(worst.index)
    headers.nth(2).click()  # the first method's mean error: worst first; again: best first
    values = [float(v) for v in column(index, 2)]
    assert values == sorted(values, reverse=True)
    assert index.page.evaluate("document.querySelector('.pairs table').dataset.sortDir") == "desc"
    headers.nth(2).click()
    values = [float(v) for v in column(index, 2)]
    assert values == sorted(values)
    assert index.page.evaluate("document.querySelector('.pairs table').dataset.sortDir") == "asc"


def not_blank(png: bytes) -> tuple[float, int]:
    """Share of pixels that are not the white background, and the number of distinct colours."""
    image = np.asarray(Image.open(io.BytesIO(png)).convert("RGB")).reshape(-1, 3)
    return float((image.min(1) < 235).mean()), len(np.unique(image, axis=0))


def test_a_pair_page_draws_its_3d_viewers(browser, index, run_dir, request):
    link = index.page.locator(".pairs tbody a").first.get_attribute("href")
    report = run_dir / "report"
    visit = Visit(browser, report / link)
    try:
        visit.assert_offline_and_clean(report)
        methods = methods_of(run_dir)
        assert visit.page.locator(".viewers.transfer .viewer").count() == 2 + len(methods)  # target, ground truth, methods
        assert visit.page.locator(".viewers.errors .viewer").count() == len(methods)
        assert visit.page.locator(".viewer canvas").count() >= 2 + 2 * len(methods)
        for viewer in (visit.page.locator(".viewers.transfer .scene").nth(1), visit.page.locator(".viewers.errors .scene").first):
            drawn, colours = not_blank(viewer.screenshot())
            assert drawn > 0.05 and colours > 50, (drawn, colours)
        # The viewers rotate together: a camera set on one reaches all.
        visit.page.evaluate("Plotly.relayout(document.querySelector('.scene'), {'scene.camera': {eye: {x: 0.1, y: 2.0, z: 0.3}}})")
        visit.page.wait_for_function("Array.from(document.querySelectorAll('.scene')).every(d => "
                                     "Math.abs(d._fullLayout.scene.camera.eye.y - 2.0) < 1e-6)", timeout=60_000)
        visit.page.evaluate("Plotly.relayout(document.querySelector('.scene'), {'scene.camera': "
                            "{eye: {x: 2.3, y: 0, z: 0.3}, up: {x: 0, y: 0, z: 1}}})")
        shots = os.environ.get("ELASTIC_BENCH_SCREENSHOT_DIR")
        if shots and request.node.callspec.id.endswith("faust"):
            Path(shots).mkdir(parents=True, exist_ok=True)
            visit.page.screenshot(path=str(Path(shots) / "report_pair_screenshot.png"))
            index.page.evaluate("window.scrollTo(0, 0)")
            index.page.screenshot(path=str(Path(shots) / "report_screenshot.png"))
    finally:
        visit.page.close()


def relabelled_copy(run: Path, out: Path, old: str, new: str) -> Path:
    """A copy of ``run`` whose method ``old`` is called ``new`` (in its tables and its store)."""
    shutil.copytree(run, out, ignore=shutil.ignore_patterns("report"))
    for name in ("results.csv", "curves.csv"):
        frame = pd.read_csv(out / name)
        frame.loc[frame["method"] == old, "method"] = new
        frame.to_csv(out / name, index=False)
    store = RunStore(out)
    for row in RunStore(run).rows():
        if row["method"] == old:
            store.save(new, row["pair"], {**row, "method": new}, RunStore(run).load(old, row["pair"]))
    return out


def test_html_special_characters_in_method_names_are_shown_as_text(browser, synthetic_run, tmp_path):
    name = "<b>x</b>"
    run = relabelled_copy(synthetic_run, tmp_path / "run", "lb", name)
    index = write_html_report([run], run / "report")
    assert name not in index.read_text() and name not in next((run / "report" / "pairs").rglob("*.html")).read_text()
    visit = Visit(browser, index)
    try:
        visit.assert_offline_and_clean(run / "report")
        assert visit.page.locator("b").count() == 0
        assert name in visit.page.locator(".summary").inner_text()
        assert name in visit.page.evaluate("document.querySelector('.plot.cumulative').data.map(t => t.name)")
    finally:
        visit.page.close()


def test_pair_titles_are_escaped():
    page = pair_page("d: <i>p</i>", {"mesh_files": ["a.js"], "pair": "</script><i>"}, 10, 20)
    assert "<i>" not in page and "</script><i>" not in page


def test_a_folder_without_results_gets_a_one_line_error(tmp_path, capsys):
    (tmp_path / "empty").mkdir()
    assert report_main([str(tmp_path / "empty")]) == 2
    err = capsys.readouterr().err.strip()
    assert err.count("\n") == 0 and "no run folders (with results.csv)" in err
    with pytest.raises(FileNotFoundError, match="no results in"):
        write_html_report([tmp_path / "empty"], tmp_path / "report")


def test_a_report_over_two_datasets_groups_them(synthetic_run, faust_run, tmp_path):
    assert report_main([str(synthetic_run), str(faust_run), "--out", str(tmp_path / "both")]) == 0
    text = (tmp_path / "both" / "index.html").read_text()
    assert text.count('<section class="dataset"') == 2
    for run in (synthetic_run, faust_run):
        dataset = pd.read_csv(run / "results.csv")["dataset"].iloc[0]
        assert f"<h2>{dataset}</h2>" in text
        assert (tmp_path / "both" / "pairs" / dataset).is_dir()


def test_report_html_false_skips_the_report(tmp_path):
    out = tmp_path / "out"
    run_app("dataset.n_pairs=1", "dataset.source_vertices=300", "dataset.target_vertices=400", "method=lb",
            "refiner.k_max=20", "bases.lb.k=20", "report.html=false", f"hydra.run.dir={out}", cwd=tmp_path)
    assert (out / "results.csv").is_file() and (out / "provenance.json").is_file() and not (out / "report").exists()
