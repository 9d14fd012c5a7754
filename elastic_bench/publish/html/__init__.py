"""The interactive offline HTML report of runs and sweeps (``report/index.html``).

One self-contained folder: ``index.html`` (curves, summary and per-pair tables, run metadata),
``pairs/<dataset>/<pair>.html`` (3D viewers of each method's normal transfer and per-point errors),
``meshes/`` (decimated meshes, one file per distinct mesh, shared by the pairs), and the JavaScript
beside them: plotly's offline bundle copied from the ``plotly`` package, and ``report.js``. Nothing is
fetched from a network; data files are ``<script>`` files, so pages open from ``file://`` too.
Written by :func:`elastic_bench.publish.html.build.write_html_report`, at the end of every run and sweep by the
Hydra callback :class:`elastic_bench.publish.html.callback.HtmlReport`, and by ``elastic-bench-report``."""
