// The revised contact state graph on a canvas: a layered layout by degrees of freedom (most
// constrained on top, like the paper's Fig. 2; crossings reduced by barycentre sweeps), drawn
// with the 2-D canvas API and zoomed and panned with d3-zoom (wheel, drag, a "fit"). Thousands
// of states draw in a few milliseconds: only what is in view, one path per style.

import { select as d3select } from 'd3-selection';
import { zoom as d3zoom, zoomIdentity } from 'd3-zoom';

const COLORS = {
  feasible: '#2f8f46',
  reachable: '#0b63c5',
  infeasible: '#c62828',
  unchecked: '#9aa0a6',
};
const SELECTED = '#f2a900';

// The plan's states and arcs (docs/viewer.md, "The plan view").
export const PLAN_COLOR = '#8e3fbf';

// The drawing's sizes, in graph units (1 unit = 1 px at zoom 1).
const COL_W = 96;        // between the centres of two nodes in a row
const SUBROW_H = 60;     // between the rows a wide layer wraps into
const LAYER_GAP = 70;    // added between two DOF layers
const NODE_W = 64;
const NODE_H = 30;
const FONT_PX = 12;      // a node's label at zoom 1
// Labels drawn smaller than this on screen are not drawn at all (too small to read).
export const MIN_LABEL_PX = 8;

const known = (v) => v !== null && v !== undefined;

// Layers: one per distinct DOF value, ascending; nodes without a DOF form a last layer. The
// order within each layer comes from barycentre sweeps (each node moves to the mean position of
// its neighbours in the layer just placed), the best of the sweeps by crossings between
// adjacent layers. Returns {layers: [[node ids]], layerDof: [dof | null], crossings,
// crossingsById} (crossingsById: the same count for the layers in id order).
export function layoutLayers(nodes, arcs, sweeps = 8) {
  const dofs = [...new Set(nodes.filter((n) => known(n.dof)).map((n) => n.dof))].sort((a, b) => a - b);
  const layerOfDof = new Map(dofs.map((d, i) => [d, i]));
  const layerDof = [...dofs];
  if (nodes.some((n) => !known(n.dof))) layerDof.push(null);
  const numLayers = layerDof.length;
  // Nodes by index (0 .. N-1) in typed arrays: a 3,000-state graph sorts in milliseconds.
  const N = nodes.length;
  const index = new Map(nodes.map((n, i) => [n.id, i]));
  const layerOf = new Int32Array(N);
  const layers = layerDof.map(() => []);
  nodes.forEach((n, i) => {
    layerOf[i] = known(n.dof) ? layerOfDof.get(n.dof) : numLayers - 1;
    layers[layerOf[i]].push(i);
  });
  for (const layer of layers) layer.sort((a, b) => nodes[a].id - nodes[b].id);
  // Neighbours in the layer above and below, and the arcs between adjacent layers per upper
  // layer (as [upper, lower] index pairs).
  const up = nodes.map(() => []);
  const down = nodes.map(() => []);
  const adjacent = layerDof.map(() => []);
  for (const a of arcs) {
    const f = index.get(a.from);
    const t = index.get(a.to);
    if (f === undefined || t === undefined || Math.abs(layerOf[f] - layerOf[t]) !== 1) continue;
    const [u, w] = layerOf[f] < layerOf[t] ? [f, t] : [t, f];
    down[u].push(w);
    up[w].push(u);
    adjacent[layerOf[u]].push(u, w);
  }
  const position = new Float64Array(N);
  const place = (layer) => layer.forEach((i, k) => { position[i] = k; });
  layers.forEach(place);
  const crossings = () => countCrossings(adjacent, position);
  const crossingsById = crossings();
  let best = crossingsById;
  let bestLayers = layers.map((l) => [...l]);
  const key = new Float64Array(N);
  for (let sweep = 0; sweep < sweeps && best > 0; ++sweep) {
    const goingDown = sweep % 2 === 0;
    const order = layers.map((_, i) => i);
    if (!goingDown) order.reverse();
    for (const l of order.slice(1)) {
      for (const i of layers[l]) {
        const adj = goingDown ? up[i] : down[i];
        let sum = 0;
        for (const m of adj) sum += position[m];
        key[i] = adj.length ? sum / adj.length : position[i];
      }
      layers[l].sort((a, b) => key[a] - key[b] || position[a] - position[b]);
      place(layers[l]);
    }
    const c = crossings();
    if (c < best) { best = c; bestLayers = layers.map((layer) => [...layer]); }
  }
  return { layers: bestLayers.map((l) => l.map((i) => nodes[i].id)), layerDof, crossings: best, crossingsById };
}

// Crossings between arcs joining adjacent layers, with the nodes at `position`: per pair of
// layers (adjacent[l]: flat [upper, lower] index pairs), the inversions of the lower ends when
// the arcs are sorted by their upper ends (a Fenwick tree, O(E log V)).
export function countCrossings(adjacent, position) {
  let total = 0;
  for (const flat of adjacent) {
    const m = flat.length / 2;
    if (m < 2) continue;
    let width = 1;
    for (let j = 1; j < flat.length; j += 2) width = Math.max(width, position[flat[j]] + 1);
    // One number per arc, ordered by upper end then lower end.
    const keys = new Float64Array(m);
    for (let j = 0; j < m; ++j) keys[j] = position[flat[2 * j]] * width + position[flat[2 * j + 1]];
    keys.sort();
    const tree = new Int32Array(width + 1);
    for (let j = 0; j < m; ++j) {
      const w = keys[j] % width;
      let notAbove = 0;  // earlier arcs whose lower end is at or left of w
      for (let i = w + 1; i > 0; i -= i & -i) notAbove += tree[i];
      total += j - notAbove;
      for (let i = w + 1; i <= width; i += i & -i) tree[i] += 1;
    }
  }
  return total;
}

// Positions: each layer a band of rows, wrapped at `perRow` nodes, the bands stacked with the
// most constrained on top. perRow is chosen so that the drawing is about `aspect` times as wide
// as it is high. Returns {pos: Map id -> {x, y}, bands: [{dof, top, bottom}], width}.
export function placeLayers(layers, layerDof, aspect = 1.3) {
  const widest = Math.max(1, ...layers.map((l) => l.length));
  const heightFor = (perRow) => layers.reduce((h, l) => h + Math.max(1, Math.ceil(l.length / perRow)) * SUBROW_H, 0) +
    Math.max(0, layers.length - 1) * LAYER_GAP;
  let perRow = widest;
  for (let k = Math.min(widest, 8); k <= widest; ++k) {
    if ((k * COL_W) / heightFor(k) >= aspect) { perRow = k; break; }
  }
  const pos = new Map();
  const bands = [];
  let y = 0;
  layers.forEach((layer, l) => {
    const rows = Math.max(1, Math.ceil(layer.length / perRow));
    layer.forEach((id, i) => {
      const row = Math.floor(i / perRow);
      const inRow = row < rows - 1 ? perRow : layer.length - row * perRow;
      const col = i % perRow;
      pos.set(id, { x: ((perRow - inRow) * COL_W) / 2 + col * COL_W, y: y + row * SUBROW_H });
    });
    bands.push({ dof: layerDof[l], top: y - SUBROW_H / 2, bottom: y + (rows - 1) * SUBROW_H + SUBROW_H / 2 });
    y += rows * SUBROW_H + LAYER_GAP;
  });
  return { pos, bands, width: perRow * COL_W };
}

function nodeClass(n) { return !n.feasible ? 'infeasible' : n.reachable ? 'reachable' : 'feasible'; }

function arcClass(a) {
  if (a.status === 'feasible') return a.reachable ? 'reachable' : 'feasible';
  return a.status === 'infeasible' ? 'infeasible' : 'unchecked';
}

function nodeLabel(n, graph, badge = '') {
  const base = graph.start === n.id ? `${n.id} (start)` : String(n.id);
  return badge ? `${base}\n${badge}` : base;
}

const labelWidth = (label) => Math.max(NODE_W, 7.2 * Math.max(...label.split('\n').map((s) => s.length)) + 14);

// How each kind of node and arc is drawn (graph units; arcs at least half a pixel wide).
const NODE_STYLE = {
  reachable: { fill: COLORS.reachable, stroke: '#084a93', width: 2.5, dash: [], text: '#ffffff' },
  feasible: { fill: '#e8f5ec', stroke: COLORS.feasible, width: 1.5, dash: [], text: '#14532d' },
  infeasible: { fill: '#fdecec', stroke: COLORS.infeasible, width: 1.5, dash: [5, 3], text: '#7f1d1d' },
};
const ARC_STYLE = {
  reachable: { stroke: COLORS.reachable, width: 3.5, dash: [] },
  feasible: { stroke: COLORS.feasible, width: 1.8, dash: [] },
  infeasible: { stroke: COLORS.infeasible, width: 1.6, dash: [7, 4] },
  unchecked: { stroke: COLORS.unchecked, width: 1.4, dash: [2, 4] },
};

// Where an arc leaves and enters the boxes of its ends.
function arcEnds(p, q) {
  const dx = q.x - p.x;
  const dy = q.y - p.y;
  const tx = Math.abs(dx) > 1e-9 ? (p.w / 2 + 2) / Math.abs(dx) : Infinity;
  const ty = Math.abs(dy) > 1e-9 ? (NODE_H / 2 + 2) / Math.abs(dy) : Infinity;
  const t0 = Math.min(tx, ty, 0.45);
  const tq = Math.min(Math.abs(dx) > 1e-9 ? (q.w / 2 + 2) / Math.abs(dx) : Infinity, ty, 0.45);
  return { x1: p.x + dx * t0, y1: p.y + dy * t0, x2: q.x - dx * tq, y2: q.y - dy * tq };
}

// Draws the graph into `container`. handlers: {onNode(id), onArc(index), onHover(text | null,
// event)}. Returns the view: select, fit, focus, filters, plan marks and what tests read.
export function drawGraph(container, graph, handlers) {
  const t0 = performance.now();
  const nodeById = new Map(graph.nodes.map((n) => [n.id, n]));
  const layout = layoutLayers(graph.nodes, graph.arcs);
  const { pos, bands, width } = placeLayers(layout.layers, layout.layerDof);
  const tLayout = performance.now();

  // What is drawn: one record per state and per arc, with its flags (classes).
  const nodes = graph.nodes.map((n) => {
    const label = nodeLabel(n, graph);
    return { id: n.id, n, ...pos.get(n.id), w: labelWidth(label), label, kind: nodeClass(n),
      start: graph.start === n.id, hidden: false, flags: new Set() };
  });
  const rec = new Map(nodes.map((r) => [r.id, r]));
  const arcs = [];
  graph.arcs.forEach((a, index) => {
    const p = rec.get(a.from);
    const q = rec.get(a.to);
    if (p && q) arcs.push({ index, a, p, q, kind: arcClass(a), hidden: false, flags: new Set(), ...arcEnds(p, q) });
  });
  const arcRec = new Map(arcs.map((r) => [r.index, r]));
  const incident = new Map(nodes.map((r) => [r.id, []]));
  for (const r of arcs) { incident.get(r.p.id).push(r); if (r.q !== r.p) incident.get(r.q.id).push(r); }
  const bandShown = bands.map(() => true);

  const canvas = document.createElement('canvas');
  canvas.className = 'graph-canvas';
  container.appendChild(canvas);
  const ctx = canvas.getContext('2d');
  // The layers' names, in a strip over the drawing's left edge at a fixed size.
  const strip = document.createElement('div');
  strip.className = 'dof-labels';
  container.appendChild(strip);
  const bandLabels = bands.map((b) => {
    const d = document.createElement('div');
    d.className = 'dof-label';
    d.textContent = known(b.dof) ? `DOF ${b.dof}` : 'DOF ?';
    strip.appendChild(d);
    return d;
  });

  let t = zoomIdentity;  // graph units -> CSS px of the canvas
  let hovered = null;    // the state under the pointer
  let plan = null;       // {states, goal} once markPlan has run
  let frame = 0;
  const timing = { layout: tLayout - t0, firstFrame: null, frames: 0,
    crossings: layout.crossings, crossingsById: layout.crossingsById };

  const size = () => ({ w: container.clientWidth, h: container.clientHeight });
  const redraw = () => { if (!frame) frame = requestAnimationFrame(draw); };

  function draw() {
    frame = 0;
    const { w, h } = size();
    const dpr = window.devicePixelRatio || 1;
    if (canvas.width !== Math.round(w * dpr) || canvas.height !== Math.round(h * dpr)) {
      canvas.width = Math.round(w * dpr);
      canvas.height = Math.round(h * dpr);
      canvas.style.width = `${w}px`;
      canvas.style.height = `${h}px`;
    }
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, canvas.width, canvas.height);
    ctx.setTransform(dpr * t.k, 0, 0, dpr * t.k, dpr * t.x, dpr * t.y);
    const k = t.k;
    // Dashes only where they show (2 px on screen at least): a dashed path costs much more.
    const dashes = (d) => (d.length && d[0] * k >= 2 ? d : []);
    // The view in graph units, with a margin.
    const m = 40;
    const vx0 = -t.x / k - m;
    const vy0 = -t.y / k - m;
    const vx1 = (w - t.x) / k + m;
    const vy1 = (h - t.y) / k + m;

    bands.forEach((b, l) => {
      if (!bandShown[l]) return;
      ctx.fillStyle = l % 2 ? '#ffffff' : '#f4f6f9';
      ctx.fillRect(-COL_W / 2 - 20, b.top, width + 40, b.bottom - b.top);
    });

    // Arcs: one path per style; the plan's band, the hover halo and the selection on top.
    const inView = (r) => Math.max(r.x1, r.x2) >= vx0 && Math.min(r.x1, r.x2) <= vx1 &&
      Math.max(r.y1, r.y2) >= vy0 && Math.min(r.y1, r.y2) <= vy1;
    const shownArcs = arcs.filter((r) => !r.hidden && !r.p.hidden && !r.q.hidden && inView(r));
    const strokeArcs = (list, stroke, lineWidth, dash, arrows) => {
      if (!list.length) return;
      ctx.beginPath();
      for (const r of list) { ctx.moveTo(r.x1, r.y1); ctx.lineTo(r.x2, r.y2); }
      ctx.strokeStyle = stroke;
      ctx.lineWidth = Math.max(lineWidth, 0.5 / k);
      ctx.setLineDash(dashes(dash));
      ctx.stroke();
      ctx.setLineDash([]);
      if (!arrows || k < 0.15) return;
      ctx.beginPath();
      const s = 7;
      for (const r of list) {
        const dx = r.x2 - r.x1;
        const dy = r.y2 - r.y1;
        const len = Math.hypot(dx, dy) || 1;
        const ux = dx / len;
        const uy = dy / len;
        ctx.moveTo(r.x2, r.y2);
        ctx.lineTo(r.x2 - s * ux + 0.5 * s * uy, r.y2 - s * uy - 0.5 * s * ux);
        ctx.lineTo(r.x2 - s * ux - 0.5 * s * uy, r.y2 - s * uy + 0.5 * s * ux);
        ctx.closePath();
      }
      ctx.fillStyle = stroke;
      ctx.fill();
    };
    ctx.lineCap = 'round';
    strokeArcs(shownArcs.filter((r) => r.flags.has('plan-arc')), 'rgba(142, 63, 191, 0.35)', 9, [], false);
    ctx.lineCap = 'butt';
    for (const [kind, st] of Object.entries(ARC_STYLE)) {
      strokeArcs(shownArcs.filter((r) => r.kind === kind && !r.flags.has('sel')), st.stroke, st.width, st.dash, true);
    }
    const hl = shownArcs.filter((r) => r.flags.has('hl'));
    strokeArcs(hl, 'rgba(242, 169, 0, 0.55)', 7, [], false);
    for (const [kind, st] of Object.entries(ARC_STYLE)) {
      strokeArcs(hl.filter((r) => r.kind === kind && !r.flags.has('sel')), st.stroke, st.width, st.dash, true);
    }
    strokeArcs(shownArcs.filter((r) => r.flags.has('sel')), SELECTED, 3.5, [], true);

    // States: boxes per kind, then rings (start, plan, hover, selection), then labels.
    const shownNodes = nodes.filter((r) => !r.hidden && r.x + r.w / 2 >= vx0 && r.x - r.w / 2 <= vx1 &&
      r.y + NODE_H >= vy0 && r.y - NODE_H <= vy1);
    const boxes = (list, grow) => {
      ctx.beginPath();
      for (const r of list) {
        ctx.roundRect(r.x - r.w / 2 - grow, r.y - NODE_H / 2 - grow, r.w + 2 * grow, NODE_H + 2 * grow, 6 + grow);
      }
    };
    const hovering = shownNodes.filter((r) => r.flags.has('hl'));
    if (hovering.length) { boxes(hovering, 5); ctx.fillStyle = 'rgba(242, 169, 0, 0.55)'; ctx.fill(); }
    for (const [kind, st] of Object.entries(NODE_STYLE)) {
      const list = shownNodes.filter((r) => r.kind === kind);
      if (!list.length) continue;
      boxes(list, 0);
      ctx.fillStyle = st.fill;
      ctx.fill();
      ctx.strokeStyle = st.stroke;
      ctx.lineWidth = Math.max(st.width, 0.5 / k);
      ctx.setLineDash(dashes(st.dash));
      ctx.stroke();
      ctx.setLineDash([]);
      const starts = list.filter((r) => r.start);
      if (starts.length) { boxes(starts, 4); ctx.lineWidth = 1.5; ctx.stroke(); }
    }
    const ring = (list, grow, lineWidth, stroke, dash) => {
      if (!list.length) return;
      boxes(list, grow);
      ctx.strokeStyle = stroke;
      ctx.lineWidth = lineWidth;
      ctx.setLineDash(dashes(dash));
      ctx.stroke();
      ctx.setLineDash([]);
    };
    ring(shownNodes.filter((r) => r.flags.has('plan-state') && !r.flags.has('plan-goal') && !r.flags.has('plan-current')),
      8, 3, PLAN_COLOR, [6, 3]);
    ring(shownNodes.filter((r) => r.flags.has('plan-goal') && !r.flags.has('plan-current')), 8, 3, PLAN_COLOR, []);
    ring(shownNodes.filter((r) => r.flags.has('plan-current')), 8, 5, PLAN_COLOR, []);
    ring(shownNodes.filter((r) => r.flags.has('sel')), 0, 4, SELECTED, []);

    // Labels only where they are large enough to read.
    if (FONT_PX * k >= MIN_LABEL_PX) {
      ctx.textAlign = 'center';
      ctx.textBaseline = 'middle';
      for (const r of shownNodes) {
        const lines = r.label.split('\n');
        ctx.font = `${r.start ? 700 : 500} ${FONT_PX}px system-ui, sans-serif`;
        ctx.fillStyle = NODE_STYLE[r.kind].text;
        lines.forEach((line, i) => ctx.fillText(line, r.x, r.y + (i - (lines.length - 1) / 2) * (FONT_PX + 1)));
      }
    }

    bands.forEach((b, l) => {
      const y = ((b.top + b.bottom) / 2) * k + t.y;
      const on = bandShown[l] && y > -10 && y < h + 10;
      bandLabels[l].style.display = on ? 'block' : 'none';
      bandLabels[l].style.top = `${Math.round(y - 8)}px`;
    });
    timing.frames += 1;
    if (timing.firstFrame === null) timing.firstFrame = performance.now();
  }

  const zoom = d3zoom().scaleExtent([0.01, 6]).on('zoom', (ev) => { t = ev.transform; redraw(); });
  const sel = d3select(canvas);
  sel.call(zoom).on('dblclick.zoom', null);
  const setTransform = (next) => sel.call(zoom.transform, next);

  // What is under a client point: a state (its box), else the nearest arc within a few pixels.
  const toGraph = (ev) => {
    const r = canvas.getBoundingClientRect();
    return { x: (ev.clientX - r.left - t.x) / t.k, y: (ev.clientY - r.top - t.y) / t.k };
  };
  const nodeAt = (p) => {
    for (let i = nodes.length - 1; i >= 0; --i) {
      const r = nodes[i];
      if (!r.hidden && Math.abs(p.x - r.x) <= r.w / 2 && Math.abs(p.y - r.y) <= NODE_H / 2) return r;
    }
    return null;
  };
  const arcAt = (p) => {
    let best = null;
    let bestD = Math.max(5 / t.k, 3);
    for (const r of arcs) {
      if (r.hidden || r.p.hidden || r.q.hidden) continue;
      const dx = r.x2 - r.x1;
      const dy = r.y2 - r.y1;
      const s = Math.max(0, Math.min(1, ((p.x - r.x1) * dx + (p.y - r.y1) * dy) / (dx * dx + dy * dy || 1)));
      const d = Math.hypot(p.x - r.x1 - s * dx, p.y - r.y1 - s * dy);
      if (d < bestD) { bestD = d; best = r; }
    }
    return best;
  };
  const setHovered = (r) => {
    if (r === hovered) return;
    if (hovered) { hovered.flags.delete('hl'); for (const e of incident.get(hovered.id)) e.flags.delete('hl'); }
    hovered = r;
    if (r) { r.flags.add('hl'); for (const e of incident.get(r.id)) e.flags.add('hl'); }
    redraw();
  };
  canvas.addEventListener('click', (ev) => {
    const p = toGraph(ev);
    const r = nodeAt(p);
    const e = r ? null : arcAt(p);
    if (r) handlers.onNode(r.id);
    else if (e) handlers.onArc(e.index);
    // When the click came and when it was answered (ms since the page's navigation).
    if (r || e) timing.lastClick = { event: ev.timeStamp, answered: performance.now() };
  });
  canvas.addEventListener('mousemove', (ev) => {
    if (ev.buttons) return;  // panning
    const p = toGraph(ev);
    const r = nodeAt(p);
    setHovered(r);
    if (r) { handlers.onHover(nodeTooltip(r.n, graph, plan), ev); canvas.style.cursor = 'pointer'; return; }
    const e = arcAt(p);
    canvas.style.cursor = e ? 'pointer' : 'grab';
    handlers.onHover(e ? arcTooltip(e.a, nodeById) : null, ev);
  });
  canvas.addEventListener('mouseleave', () => { setHovered(null); handlers.onHover(null); });

  // Shows every state shown (1.5 times natural size at most).
  const fit = () => {
    const shown = nodes.filter((r) => !r.hidden);
    const { w, h } = size();
    if (!shown.length || !w || !h) return;
    const x0 = Math.min(...shown.map((r) => r.x - r.w / 2)) - 10;
    const x1 = Math.max(...shown.map((r) => r.x + r.w / 2)) + 10;
    const y0 = Math.min(...shown.map((r) => r.y - NODE_H / 2)) - 14;
    const y1 = Math.max(...shown.map((r) => r.y + NODE_H / 2)) + 14;
    const pad = 16;
    const k = Math.min(1.5, (w - 2 * pad - 50) / (x1 - x0), (h - 2 * pad) / (y1 - y0));
    setTransform(zoomIdentity.translate((w + 50) / 2 - (k * (x0 + x1)) / 2, h / 2 - (k * (y0 + y1)) / 2).scale(k));
  };
  // Centres the view on a graph point, zooming in to at least `minZoom`.
  const centreOn = (x, y, minZoom) => {
    const { w, h } = size();
    const k = Math.max(t.k, minZoom);
    setTransform(zoomIdentity.translate(w / 2 - k * x, h / 2 - k * y).scale(k));
  };
  new ResizeObserver(() => redraw()).observe(container);
  fit();
  draw();

  const clientOf = (x, y) => {
    const r = canvas.getBoundingClientRect();
    return { x: r.left + t.x + x * t.k, y: r.top + t.y + y * t.k };
  };
  const toggle = (r, flag, on) => { if (on) r.flags.add(flag); else r.flags.delete(flag); };

  return {
    timing,
    fit,
    // Centres the view on a state (zoom: at least `minZoom`, so that its label is readable).
    focus(id, minZoom = 1.2) { const r = rec.get(id); if (r) centreOn(r.x, r.y, minZoom); },
    focusArc(index, minZoom = 0.8) {
      const r = arcRec.get(index);
      if (r) centreOn((r.x1 + r.x2) / 2, (r.y1 + r.y2) / 2, minZoom);
    },
    // Shows only the states `keep(node)` accepts, and the arcs between them that `keepArc(arc)`
    // accepts; a layer without a state shown is hidden too. Returns the number of states shown.
    filter(keep, keepArc = () => true) {
      let shown = 0;
      for (const r of nodes) { r.hidden = !keep(r.n); shown += r.hidden ? 0 : 1; }
      for (const r of arcs) r.hidden = !keepArc(r.a);
      bands.forEach((b, l) => { bandShown[l] = nodes.some((r) => !r.hidden && r.y >= b.top && r.y <= b.bottom); });
      redraw();
      return shown;
    },
    // The plan's states (ids, in the order passed), its goal and the arcs whose witnesses it
    // runs ([{from, to}]): a ring around each state with its place(s) in the order as a second
    // label line, "(goal)", a broad band under each arc.
    markPlan(planStates, goal, planArcs) {
      plan = { states: planStates, goal };
      const order = new Map();
      planStates.forEach((id, i) => order.set(id, [...(order.get(id) || []), i + 1]));
      for (const r of nodes) {
        if (!order.has(r.id) && r.id !== goal) continue;
        r.flags.add('plan-state');
        if (r.id === goal) r.flags.add('plan-goal');
        let label = nodeLabel(r.n, graph, order.has(r.id) ? `#${order.get(r.id).join(',')}` : '');
        if (r.id === goal && graph.start !== r.id) label = label.replace(String(r.id), `${r.id} (goal)`);
        r.label = label;
        r.w = labelWidth(label);
      }
      for (const r of arcs) {
        if (planArcs.some((b) => (b.from === r.a.from && b.to === r.a.to) || (b.from === r.a.to && b.to === r.a.from))) {
          r.flags.add('plan-arc');
        }
        Object.assign(r, arcEnds(r.p, r.q));
      }
      redraw();
    },
    // The state the plan is in now (null: none).
    setPlanCurrent(id) {
      for (const r of nodes) toggle(r, 'plan-current', r.id === id);
      redraw();
    },
    select(kind, key) {
      for (const r of nodes) toggle(r, 'sel', kind === 'node' && r.id === key);
      for (const r of arcs) toggle(r, 'sel', kind === 'arc' && r.index === key);
      redraw();
    },
    // What the tests read: the states shown (or those with a flag), the arcs shown, the zoom,
    // labels and client coordinates.
    shownStates: (flag = '') => nodes.filter((r) => !r.hidden && (!flag || r.flags.has(flag))).map((r) => r.id),
    shownArcs: (flag = '') => arcs.filter((r) => !r.hidden && !r.p.hidden && !r.q.hidden && (!flag || r.flags.has(flag)))
      .map((r) => r.index),
    hasFlag: (id, flag) => !!rec.get(id) && rec.get(id).flags.has(flag),
    label: (id) => (rec.get(id) ? rec.get(id).label : null),
    zoom: () => t.k,
    // The size a state's label is drawn at on screen (px) and whether it is drawn at all.
    labelPx: () => ({ px: FONT_PX * t.k, drawn: FONT_PX * t.k >= MIN_LABEL_PX }),
    nodeBox(id) {
      const r = rec.get(id);
      const a = clientOf(r.x - r.w / 2, r.y - NODE_H / 2);
      return { x: a.x, y: a.y, width: r.w * t.k, height: NODE_H * t.k };
    },
    arcPoint(index) {
      const r = arcRec.get(index);
      return clientOf((r.x1 + r.x2) / 2, (r.y1 + r.y2) / 2);
    },
  };
}

export function cfText(cf) { return !cf || cf === '{}' ? '(no contact)' : cf; }

export function dofText(dof) { return known(dof) ? String(dof) : '?'; }

export function nodeTooltip(n, graph, plan = null) {
  const lines = [`node ${n.id}${graph.start === n.id ? ' (start)' : ''}`,
    `CF: ${cfText(n.cf)}`, `DOF: ${dofText(n.dof)}`,
    `feasible: ${n.feasible ? 'yes' : 'no'}${n.reachable ? ', reachable' : ''}`];
  if (n.reason) lines.push(`reason: ${n.reason}`);
  if (n.message) lines.push(n.message);
  if (plan) {
    const places = plan.states.map((id, i) => (id === n.id ? i + 1 : 0)).filter((i) => i > 0);
    if (places.length) lines.push(`the plan passes it (${places.join(', ')} of ${plan.states.length})`);
    if (plan.goal === n.id) lines.push('the plan\'s goal');
  }
  return lines.join('\n');
}

export function arcTooltip(a, nodeById) {
  const from = nodeById.get(a.from);
  const to = nodeById.get(a.to);
  const lines = [`arc ${a.from} -> ${a.to}: ${a.status}${a.reachable ? ', reachable' : ''}`,
    `from CF: ${from ? cfText(from.cf) : '?'}`,
    `to CF: ${to ? cfText(to.cf) : '?'}`];
  if (a.reason) lines.push(`reason: ${a.reason}`);
  if (a.message) lines.push(a.message);
  lines.push(known(a.motion) ? 'click to play its witness motion' : 'no witness motion');
  return lines.join('\n');
}

export function drawLegend(div, withPlan = false) {
  const item = (svgInner, label) => {
    const span = document.createElement('span');
    span.innerHTML = `<svg width="34" height="14">${svgInner}</svg> ${label}`;
    div.appendChild(span);
  };
  item(`<rect x="2" y="1" width="30" height="12" rx="3" fill="${COLORS.reachable}"/>`, 'reachable node');
  item(`<rect x="2" y="1" width="30" height="12" rx="3" fill="#e8f5ec" stroke="${COLORS.feasible}"/>`, 'feasible, not reached');
  item(`<rect x="2" y="1" width="30" height="12" rx="3" fill="#fdecec" stroke="${COLORS.infeasible}" stroke-dasharray="5 3"/>`, 'infeasible node');
  item(`<line x1="2" y1="7" x2="32" y2="7" stroke="${COLORS.reachable}" stroke-width="3.5"/>`, 'reachable arc');
  item(`<line x1="2" y1="7" x2="32" y2="7" stroke="${COLORS.feasible}" stroke-width="1.8"/>`, 'feasible arc');
  item(`<line x1="2" y1="7" x2="32" y2="7" stroke="${COLORS.infeasible}" stroke-width="1.6" stroke-dasharray="7 4"/>`, 'infeasible arc');
  item(`<line x1="2" y1="7" x2="32" y2="7" stroke="${COLORS.unchecked}" stroke-width="1.4" stroke-dasharray="2 4"/>`, 'unchecked arc');
  if (withPlan) {
    item(`<rect x="2" y="1" width="30" height="12" rx="4" fill="none" stroke="${PLAN_COLOR}" stroke-width="2" stroke-dasharray="6 3"/>`, 'state the plan passes (#: its place)');
    item(`<rect x="2" y="1" width="30" height="12" rx="4" fill="none" stroke="${PLAN_COLOR}" stroke-width="2"/>`, 'the plan\'s goal');
    item(`<line x1="2" y1="7" x2="32" y2="7" stroke="${PLAN_COLOR}" stroke-opacity="0.35" stroke-width="8"/>`, 'arc the plan runs');
  }
}
