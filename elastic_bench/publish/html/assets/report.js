/* elastic-bench report: curves, sortable tables and synchronized 3D viewers, drawn with plotly.
   Every name from the data is set with textContent, never as markup. */
var EB = (function () {
  "use strict";
  var meshes = {};
  var pending = [];

  function el(tag, text, cls) {
    var node = document.createElement(tag);
    if (text !== undefined && text !== null) node.textContent = text;
    if (cls) node.className = cls;
    return node;
  }

  function fmt(v) {
    if (v === null || v === undefined) return "";
    if (typeof v !== "number") return String(v);
    if (Number.isInteger(v)) return String(v);
    return Math.abs(v) >= 100 ? v.toFixed(1) : v.toPrecision(4);
  }

  function compare(a, b) {  // numbers numerically, text alphabetically, empty cells last
    var na = a === null || a === undefined, nb = b === null || b === undefined;
    if (na || nb) return na === nb ? 0 : (na ? 1 : -1);
    if (typeof a === "number" && typeof b === "number") return a - b;
    return String(a).localeCompare(String(b));
  }

  /* A table of rows (objects) by columns [{key, title, link}]; clicking a header sorts by it (again: reversed). */
  function table(container, columns, rows, sortKey, descending) {
    var tableNode = el("table", null, "data"), head = el("thead"), body = el("tbody"), tr = el("tr");
    columns.forEach(function (col) {
      var th = el("th", col.title);
      th.dataset.key = col.key;
      th.addEventListener("click", function () {
        var again = tableNode.dataset.sortKey === col.key;
        sort(col.key, again ? tableNode.dataset.sortDir !== "desc" : typeof rows[0][col.key] === "number");
      });
      tr.appendChild(th);
    });
    head.appendChild(tr);
    tableNode.appendChild(head);
    tableNode.appendChild(body);
    function draw() {
      body.textContent = "";
      rows.forEach(function (row) {
        var r = el("tr");
        columns.forEach(function (col) {
          var td = el("td"), value = row[col.key];
          if (col.link && row[col.link]) {
            var a = el("a", fmt(value));
            a.href = row[col.link];
            td.appendChild(a);
          } else {
            td.textContent = fmt(value);
          }
          if (typeof value === "number") td.className = "num";
          r.appendChild(td);
        });
        body.appendChild(r);
      });
    }
    function sort(key, desc) {
      rows.sort(function (a, b) { var c = compare(a[key], b[key]); return desc ? -c : c; });
      tableNode.dataset.sortKey = key;
      tableNode.dataset.sortDir = desc ? "desc" : "asc";
      Array.prototype.forEach.call(head.querySelectorAll("th"), function (th) {
        th.classList.toggle("sorted", th.dataset.key === key);
        th.classList.toggle("desc", th.dataset.key === key && desc);
      });
      draw();
    }
    sort(sortKey, descending);
    container.appendChild(tableNode);
  }

  function plotCurves(div, traces, xlabel, ylabel) {
    var data = traces.map(function (t) {
      return {type: "scatter", mode: "lines", name: t.name, x: t.x, y: t.y, line: {color: t.line.color, dash: t.line.dash, width: 2},
              hovertemplate: "%{fullData.name}<br>" + xlabel + " %{x:.4f}: %{y:.1%}<extra></extra>"};
    });
    var layout = {xaxis: {title: {text: xlabel}}, yaxis: {title: {text: ylabel}, tickformat: ".0%", range: [0, 1.02]},
                  margin: {l: 60, r: 10, t: 10, b: 50}, hovermode: "closest",
                  // few curves: the legend inside, lower right (as in the PNGs); many: beside the plot
                  legend: traces.length <= 6 ? {x: 0.98, xanchor: "right", y: 0.02, yanchor: "bottom", bgcolor: "rgba(255,255,255,0.85)"} : {}};
    pending.push(Plotly.newPlot(div, data, layout, {displaylogo: false, responsive: true}));
  }

  function indexPage(sections) {
    var nodes = document.querySelectorAll("section.dataset");
    sections.forEach(function (section, i) {
      var node = nodes[i];
      plotCurves(node.querySelector(".plot.cumulative"), section.curves.cumulative, "geodesic error", "% correspondences");
      plotCurves(node.querySelector(".plot.pair_median"), section.curves.pair_median, "median geodesic error", "% pairs");
      var summary = section.summary;
      var summaryColumns = Object.keys(summary[0] || {}).map(function (k) { return {key: k, title: k}; });
      table(node.querySelector(".summary"), summaryColumns, summary, "mean_error", false);
      var pairs = section.pairs;
      var columns = [{key: "pair", title: "pair", link: "link"}, {key: "mean_over_methods", title: "mean error, mean over methods"}]
        .concat(pairs.columns.map(function (c) { return {key: c.key, title: c.score + " · " + c.label}; }));
      table(node.querySelector(".pairs"), columns, pairs.rows, "mean_over_methods", true);
    });
    finish();
  }

  function decode(b64, Type) {
    var bin = atob(b64), bytes = new Uint8Array(bin.length);
    for (var i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
    return new Type(bytes.buffer);
  }

  function mesh(key, payload) {
    meshes[key] = {vertices: decode(payload.vertices, Float32Array),
                   faces: decode(payload.faces, payload.face_bytes === 2 ? Uint16Array : Uint32Array)};
  }

  function meshTrace(m) {
    var n = m.vertices.length / 3, f = m.faces.length / 3;
    var t = {type: "mesh3d", x: new Array(n), y: new Array(n), z: new Array(n), i: new Array(f), j: new Array(f), k: new Array(f),
             flatshading: false, hoverinfo: "skip", lighting: {ambient: 0.6, diffuse: 0.5, specular: 0.05}};
    for (var v = 0; v < n; v++) { t.x[v] = m.vertices[3 * v]; t.y[v] = m.vertices[3 * v + 1]; t.z[v] = m.vertices[3 * v + 2]; }
    for (var q = 0; q < f; q++) { t.i[q] = m.faces[3 * q]; t.j[q] = m.faces[3 * q + 1]; t.k[q] = m.faces[3 * q + 2]; }
    return t;
  }

  function rgb(bytes) {
    var out = new Array(bytes.length / 3);
    for (var v = 0; v < out.length; v++) out[v] = "rgb(" + bytes[3 * v] + "," + bytes[3 * v + 1] + "," + bytes[3 * v + 2] + ")";
    return out;
  }

  var viewers = [], syncing = false;
  var camera = {eye: {x: 2.3, y: 0, z: 0.3}, up: {x: 0, y: 0, z: 1}, center: {x: 0, y: 0, z: 0}};

  function syncFrom(div) {
    return function (event) {
      var cam = event["scene.camera"];
      if (syncing || !cam) return;
      syncing = true;
      var updates = viewers.filter(function (o) { return o !== div; })
        .map(function (o) { return Plotly.relayout(o, {"scene.camera": cam}); });
      Promise.all(updates).then(function () { syncing = false; }, function () { syncing = false; });
    };
  }

  function viewer(container, title, trace) {
    var box = el("div", null, "viewer"), div = el("div", null, "scene");
    box.appendChild(el("div", title, "caption"));
    box.appendChild(div);
    container.appendChild(box);
    var axis = {visible: false};
    var layout = {scene: {aspectmode: "data", xaxis: axis, yaxis: axis, zaxis: axis, camera: camera},
                  margin: {l: 0, r: 0, t: 0, b: 0}, width: 250, height: 320, showlegend: false};
    var done = Plotly.newPlot(div, [trace], layout, {displaylogo: false, displayModeBar: false});
    pending.push(done.then(function () {
      div.on("plotly_relayout", syncFrom(div));
      div.on("plotly_relayouting", syncFrom(div));
    }));
    viewers.push(div);
  }

  function pairPage(data) {
    var source = meshes[data.source_mesh], target = meshes[data.target_mesh];
    var transfer = document.querySelector(".viewers.transfer"), errors = document.querySelector(".viewers.errors");
    function score(label) {
      var s = data.scores[label] || {};
      return s.mean_error === undefined || s.mean_error === null ? "" : " (mean error " + fmt(s.mean_error) + ")";
    }
    var panels = [["target (its own normals)", target, "target"], ["source: ground truth pulled back", source, "ground truth"]]
      .concat(data.methods.map(function (m) { return ["source: " + m + score(m), source, m]; }));
    panels.forEach(function (p) {
      var trace = meshTrace(p[1]);
      trace.vertexcolor = rgb(decode(data.colors[p[2]], Uint8Array));
      viewer(transfer, p[0], trace);
    });
    data.methods.forEach(function (m, index) {
      var trace = meshTrace(source);
      trace.intensity = Array.from(decode(data.errors[m], Uint16Array), function (q) { return q * data.error_scale; });
      trace.colorscale = "Viridis";
      trace.cmin = 0;
      trace.cmax = data.error_max;
      trace.showscale = index === data.methods.length - 1;
      trace.colorbar = {thickness: 10, len: 0.6};
      viewer(errors, m + score(m), trace);
    });
    finish();
  }

  function finish() {
    Promise.all(pending).then(function () { document.body.dataset.ready = "yes"; },
                              function (err) { document.body.dataset.ready = "failed"; console.error(err); });
  }

  return {indexPage: indexPage, pairPage: pairPage, mesh: mesh};
})();
