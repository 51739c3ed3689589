// The aspect graph viewer: the view sphere drawn on a canvas, coloured by region, with the event
// curves; a picked direction shows its region, that region's aspect and its neighbours.
"use strict";
(function () {
  const data = JSON.parse(document.getElementById("graph-data").textContent);
  const canvas = document.getElementById("sphere");
  const ctx = canvas.getContext("2d");
  const size = canvas.width, cx = size / 2, cy = size / 2, fullRadius = size / 2 - 6;
  let radius = fullRadius;                     // grows as the wheel zooms in on the facing direction
  const LIGHT = normalise([-0.4, 0.6, 0.7]);

  // -- the region of a direction: the grid of region ids, run-length coded by rows ------------
  const grid = decodeGrid(data.grid);
  function decodeGrid(g) {
    const ids = new Uint16Array(g.width * g.height);
    let k = 0;
    for (let n = 0; n < g.runs.length; n += 2) {
      ids.fill(g.runs[n], k, k + g.runs[n + 1]);
      k += g.runs[n + 1];
    }
    return { width: g.width, height: g.height, ids: ids };
  }
  function regionAt(p) {
    const lon = Math.atan2(p[1], p[0]), lat = Math.asin(Math.max(-1, Math.min(1, p[2])));
    const j = Math.min(grid.width - 1, Math.floor((lon + Math.PI) / (2 * Math.PI) * grid.width));
    const i = Math.min(grid.height - 1, Math.floor((Math.PI / 2 - lat) / Math.PI * grid.height));
    return grid.ids[i * grid.width + j];
  }

  // -- the camera: rows of R are the screen's right, up and towards-the-viewer axes -------------
  let R = frameAbout(normalise(data.start_view));
  function frameAbout(w) {
    let up = Math.abs(w[2]) < 1 - 1e-6 ? [0, 0, 1] : [0, 1, 0];
    up = normalise(sub(up, scale(w, dot(up, w))));
    return [cross(up, w), up, w];
  }
  function toCamera(p) { return [dot(R[0], p), dot(R[1], p), dot(R[2], p)]; }
  function toWorld(c) {
    return [0, 1, 2].map(k => R[0][k] * c[0] + R[1][k] * c[1] + R[2][k] * c[2]);
  }
  function turn(angle, axis) {                 // rotate the sphere about a camera axis
    const c = Math.cos(angle), s = Math.sin(angle);
    const [a, b] = axis === "x" ? [1, 2] : [0, 2];
    const ra = R[a], rb = R[b];
    R[a] = normalise(add(scale(ra, c), scale(rb, -s)));
    R[b] = normalise(add(scale(ra, s), scale(rb, c)));
    R[0] = normalise(cross(R[1], R[2]));
    R[1] = cross(R[2], R[0]);
  }

  // -- drawing -------------------------------------------------------------------------------
  const colours = data.regions.map(r => hexToRgb(r.colour));
  let picked = null;
  function draw() {
    const image = ctx.createImageData(size, size);
    for (let y = 0; y < size; y++) {
      for (let x = 0; x < size; x++) {
        const u = (x + 0.5 - cx) / radius, v = (cy - y - 0.5) / radius, rr = u * u + v * v;
        if (rr > 1) continue;
        const z = Math.sqrt(1 - rr);
        const rgb = colours[regionAt(toWorld([u, v, z]))];
        const shade = 0.7 + 0.3 * Math.max(0, u * LIGHT[0] + v * LIGHT[1] + z * LIGHT[2]);
        const o = 4 * (y * size + x);
        image.data[o] = rgb[0] * shade; image.data[o + 1] = rgb[1] * shade; image.data[o + 2] = rgb[2] * shade;
        image.data[o + 3] = 255;
      }
    }
    ctx.putImageData(image, 0, 0);
    for (const b of data.boundaries) {
      ctx.strokeStyle = data.event_colours[b.event] || "#000";
      ctx.lineWidth = b.event === "lip" || b.event === "beak_to_beak" ? 3 : 1.8;
      ctx.beginPath();
      let drawing = false;
      for (const p of b.points) {
        const c = toCamera(p);
        if (c[2] < 0) { drawing = false; continue; }
        const [sx, sy] = [cx + radius * c[0], cy - radius * c[1]];
        if (drawing) ctx.lineTo(sx, sy); else ctx.moveTo(sx, sy);
        drawing = true;
      }
      ctx.stroke();
    }
    ctx.strokeStyle = "#666"; ctx.lineWidth = 1;
    ctx.beginPath(); ctx.arc(cx, cy, radius, 0, 2 * Math.PI); ctx.stroke();
    if (picked) {
      const s = screenPoint(picked);
      if (s) {
        ctx.strokeStyle = "#000"; ctx.lineWidth = 2;
        ctx.beginPath(); ctx.arc(s.x, s.y, 6, 0, 2 * Math.PI); ctx.stroke();
      }
    }
  }
  function screenPoint(p) {                    // canvas pixel of a direction, null on the far side
    const c = toCamera(normalise(p));
    return c[2] < 0 ? null : { x: cx + radius * c[0], y: cy - radius * c[1] };
  }
  function directionAt(x, y) {                 // the direction under a canvas pixel, null off the sphere
    const u = (x - cx) / radius, v = (cy - y) / radius, rr = u * u + v * v;
    return rr > 1 ? null : toWorld([u, v, Math.sqrt(1 - rr)]);
  }

  // -- the information panel -----------------------------------------------------------------
  function show(p) {
    picked = normalise(p);
    const r = data.regions[regionAt(picked)];
    text("region-id", r.id);
    const dir = document.getElementById("view-dir");
    dir.textContent = "(" + picked.map(c => c.toFixed(3)).join(", ") + ")";
    dir.dataset.view = JSON.stringify(picked);
    text("aspect-index", r.aspect_index);
    text("region-area", r.area.toFixed(4));
    text("aspect-cusps", r.aspect.cusps);
    text("aspect-tjunctions", r.aspect.t_junctions);
    text("aspect-components", r.aspect.image.components);
    text("aspect-holes", r.aspect.image.holes);
    drawAspect(r);
    const list = document.getElementById("neighbours");
    list.replaceChildren();
    for (const n of r.neighbours) {
      const item = document.createElement("li"), link = document.createElement("a");
      link.textContent = "region " + n.region;
      link.dataset.region = n.region;
      link.addEventListener("click", () => { lookAt(data.regions[n.region].sample_view); show(data.regions[n.region].sample_view); });
      const swatch = document.createElement("span");
      swatch.className = "swatch"; swatch.style.background = data.regions[n.region].colour;
      item.append(swatch, " ", link, " across " + n.events.map(e => e.replace(/_/g, "-")).join(", "));
      list.append(item);
    }
    draw();
  }
  function drawAspect(r) {
    const svg = document.getElementById("aspect-drawing"), ns = "http://www.w3.org/2000/svg";
    svg.replaceChildren();
    const image = document.createElementNS(ns, "image");
    image.setAttribute("href", r.picture); image.setAttribute("width", 1); image.setAttribute("height", 1);
    svg.append(image);
    for (const arc of r.drawing.arcs) {
      const line = document.createElementNS(ns, "polyline");
      line.setAttribute("points", arc.map(q => q.join(",")).join(" "));
      line.setAttribute("fill", "none"); line.setAttribute("stroke", "black"); line.setAttribute("stroke-width", 0.005);
      svg.append(line);
    }
    for (const [x, y] of r.drawing.cusps) {
      const mark = document.createElementNS(ns, "circle");
      mark.setAttribute("cx", x); mark.setAttribute("cy", y); mark.setAttribute("r", 0.012);
      mark.setAttribute("fill", "#d62728"); mark.setAttribute("class", "cusp");
      svg.append(mark);
    }
    for (const [x, y] of r.drawing.junctions) {
      const box = document.createElementNS(ns, "rect");
      box.setAttribute("x", x - 0.011); box.setAttribute("y", y - 0.011);
      box.setAttribute("width", 0.022); box.setAttribute("height", 0.022);
      box.setAttribute("fill", "#1f77b4"); box.setAttribute("class", "junction");
      svg.append(box);
    }
  }
  function lookAt(p) { R = frameAbout(normalise(p)); draw(); }
  function text(id, value) { document.getElementById(id).textContent = String(value); }

  // -- interaction: drag turns the sphere (the facing direction is shown), a click picks ------
  let drag = null;
  canvas.addEventListener("pointerdown", e => { drag = { x: e.offsetX, y: e.offsetY, moved: 0 }; canvas.setPointerCapture(e.pointerId); });
  canvas.addEventListener("pointermove", e => {
    if (!drag) return;
    const dx = e.offsetX - drag.x, dy = e.offsetY - drag.y;
    drag.moved += Math.abs(dx) + Math.abs(dy);
    drag.x = e.offsetX; drag.y = e.offsetY;
    if (drag.moved > 3) {
      turn(-dx / radius, "y"); turn(dy / radius, "x");
      show(R[2]);
    }
  });
  canvas.addEventListener("wheel", e => {
    e.preventDefault();
    zoom(radius / fullRadius * Math.exp(-e.deltaY / 500));
  }, { passive: false });
  function zoom(factor) { radius = fullRadius * Math.max(1, Math.min(200, factor)); draw(); }
  canvas.addEventListener("pointerup", e => {
    if (drag && drag.moved <= 3) {
      const p = directionAt(e.offsetX, e.offsetY);
      if (p) show(p);
    }
    drag = null;
  });

  // -- start ---------------------------------------------------------------------------------
  text("surface-name", data.surface);
  text("n-regions", data.regions.length);
  text("n-aspects", data.n_aspects);
  text("n-edges", data.n_edges);
  text("opacity", data.opaque ? "opaque" : "transparent");
  if (data.completeness) text("completeness", "; " + data.completeness);
  const legend = document.getElementById("event-legend");
  for (const [kind, colour] of Object.entries(data.event_colours)) {
    if (!data.boundaries.some(b => b.event === kind)) continue;
    const item = document.createElement("span"), bar = document.createElement("i");
    bar.style.background = colour;
    item.append(bar, kind.replace(/_/g, "-"));
    legend.append(item);
  }
  show(data.start_view);
  window.viewer = { lookAt: lookAt, show: show, screenPoint: screenPoint, zoom: zoom,
                    regionAt: p => regionAt(normalise(p)), data: data };

  // -- small vector helpers ------------------------------------------------------------------
  function dot(a, b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
  function add(a, b) { return [a[0] + b[0], a[1] + b[1], a[2] + b[2]]; }
  function sub(a, b) { return [a[0] - b[0], a[1] - b[1], a[2] - b[2]]; }
  function scale(a, s) { return [a[0] * s, a[1] * s, a[2] * s]; }
  function cross(a, b) { return [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]; }
  function normalise(a) { const n = Math.hypot(a[0], a[1], a[2]); return [a[0] / n, a[1] / n, a[2] / n]; }
  function hexToRgb(h) { return [1, 3, 5].map(k => parseInt(h.slice(k, k + 2), 16)); }
})();
