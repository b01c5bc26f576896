// The revised contact state graph as SVG: a layered layout by degrees of freedom (most
// constrained on top, like the paper's Fig. 2), crossings reduced by barycentre sweeps.

const SVG_NS = 'http://www.w3.org/2000/svg';

const COLORS = {
  feasible: '#2f8f46',
  reachable: '#0b63c5',
  infeasible: '#c62828',
  unchecked: '#9aa0a6',
};

// The plan's states and arcs (docs/viewer.md, "The plan view").
export const PLAN_COLOR = '#8e3fbf';

function el(name, attrs = {}, parent = null) {
  const e = document.createElementNS(SVG_NS, name);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, String(v));
  if (parent) parent.appendChild(e);
  return e;
}

// Layers: one per distinct DOF value, ascending; nodes without a DOF form a last layer.
// Returns {layers: [[node ids]], layerDof: [dof | null]}.
export function layoutLayers(nodes, arcs) {
  const dofs = [...new Set(nodes.filter((n) => n.dof !== null && n.dof !== undefined)
    .map((n) => n.dof))].sort((a, b) => a - b);
  const layerOf = new Map();
  const layers = dofs.map(() => []);
  const layerDof = [...dofs];
  let unknown = null;
  for (const n of nodes) {
    if (n.dof === null || n.dof === undefined) {
      if (unknown === null) { unknown = layers.length; layers.push([]); layerDof.push(null); }
      layers[unknown].push(n.id);
      layerOf.set(n.id, unknown);
    } else {
      const l = dofs.indexOf(n.dof);
      layers[l].push(n.id);
      layerOf.set(n.id, l);
    }
  }
  for (const layer of layers) layer.sort((a, b) => a - b);
  const neighbours = new Map(nodes.map((n) => [n.id, []]));
  for (const a of arcs) {
    if (neighbours.has(a.from) && neighbours.has(a.to)) {
      neighbours.get(a.from).push(a.to);
      neighbours.get(a.to).push(a.from);
    }
  }
  // Barycentre sweeps, down then up: each node moves to the mean position of its neighbours
  // in the adjacent layer already placed.
  const position = new Map();
  const renumber = () => layers.forEach((layer) => layer.forEach((id, i) => position.set(id, i)));
  renumber();
  for (let sweep = 0; sweep < 6; ++sweep) {
    const down = sweep % 2 === 0;
    const order = down ? layers.map((_, i) => i).slice(1) : layers.map((_, i) => i).reverse().slice(1);
    for (const l of order) {
      const ref = down ? l - 1 : l + 1;
      const key = new Map();
      for (const id of layers[l]) {
        const adj = neighbours.get(id).filter((m) => layerOf.get(m) === ref);
        key.set(id, adj.length ? adj.reduce((s, m) => s + position.get(m), 0) / adj.length
                               : position.get(id));
      }
      layers[l].sort((a, b) => key.get(a) - key.get(b) || a - b);
      renumber();
    }
  }
  return { layers, layerDof };
}

function nodeStyle(n) {
  if (!n.feasible) return { fill: '#fdecec', stroke: COLORS.infeasible, dash: '5 3', text: '#7f1d1d' };
  if (n.reachable) return { fill: COLORS.reachable, stroke: '#084a93', dash: '', text: '#ffffff' };
  return { fill: '#e8f5ec', stroke: COLORS.feasible, dash: '', text: '#14532d' };
}

function arcStyle(a) {
  if (a.status === 'feasible') {
    return a.reachable ? { stroke: COLORS.reachable, width: 3.5, dash: '' }
                       : { stroke: COLORS.feasible, width: 1.8, dash: '' };
  }
  if (a.status === 'infeasible') return { stroke: COLORS.infeasible, width: 1.6, dash: '7 4' };
  return { stroke: COLORS.unchecked, width: 1.4, dash: '2 4' };
}

// Draws the graph into `svg`. handlers: {onNode(id), onArc(index), onHover(text | null, event)}.
export function drawGraph(svg, graph, handlers) {
  while (svg.firstChild) svg.removeChild(svg.firstChild);
  const { layers, layerDof } = layoutLayers(graph.nodes, graph.arcs);
  const nodeById = new Map(graph.nodes.map((n) => [n.id, n]));
  const colW = 96;
  const rowH = 110;
  const nodeW = 64;
  const nodeH = 30;
  const left = 64;
  const top = 36;
  const widest = Math.max(1, ...layers.map((l) => l.length));
  const width = left + widest * colW + 16;
  const height = top + Math.max(1, layers.length) * rowH - rowH / 2 + nodeH;
  svg.setAttribute('viewBox', `0 0 ${width} ${height}`);
  svg.setAttribute('preserveAspectRatio', 'xMidYMin meet');
  // Natural size, shrunk to the pane's width for wide graphs (taller ones scroll), never
  // enlarged beyond 1.25.
  const fit = () => {
    const wrap = svg.parentElement;
    const scale = Math.min(1.25, Math.max(0.3, (wrap.clientWidth - 4) / width));
    svg.style.width = `${Math.floor(width * scale)}px`;
    svg.style.height = `${Math.floor(height * scale)}px`;
  };
  fit();
  new ResizeObserver(fit).observe(svg.parentElement);

  const defs = el('defs', {}, svg);
  for (const [name, color] of Object.entries(COLORS)) {
    const m = el('marker', { id: `arrow-${name}`, viewBox: '0 0 10 10', refX: 9, refY: 5,
      markerWidth: 7, markerHeight: 7, orient: 'auto-start-reverse', markerUnits: 'userSpaceOnUse' }, defs);
    el('path', { d: 'M0,0 L10,5 L0,10 z', fill: color }, m);
  }
  const selMarker = el('marker', { id: 'arrow-selected', viewBox: '0 0 10 10', refX: 9, refY: 5,
    markerWidth: 7, markerHeight: 7, orient: 'auto-start-reverse', markerUnits: 'userSpaceOnUse' }, defs);
  el('path', { d: 'M0,0 L10,5 L0,10 z', fill: '#f2a900' }, selMarker);

  const pos = new Map();
  layers.forEach((layer, l) => {
    const offset = left + ((widest - layer.length) * colW) / 2 + colW / 2;
    layer.forEach((id, i) => pos.set(id, { x: offset + i * colW, y: top + l * rowH }));
    const label = layerDof[l] === null ? 'DOF ?' : `DOF ${layerDof[l]}`;
    el('text', { x: 8, y: top + l * rowH + 4, class: 'layer-label' }, svg).textContent = label;
  });

  const arcGroup = el('g', { id: 'arcs' }, svg);
  const nodeGroup = el('g', { id: 'nodes' }, svg);
  const arcElements = [];
  graph.arcs.forEach((a, index) => {
    const p = pos.get(a.from);
    const q = pos.get(a.to);
    if (!p || !q) return;
    // From the border of one box to the border of the other.
    const dx = q.x - p.x;
    const dy = q.y - p.y;
    const tx = Math.abs(dx) > 1e-9 ? (nodeW / 2 + 2) / Math.abs(dx) : Infinity;
    const ty = Math.abs(dy) > 1e-9 ? (nodeH / 2 + 2) / Math.abs(dy) : Infinity;
    const t0 = Math.min(tx, ty, 0.45);
    const x1 = p.x + dx * t0;
    const y1 = p.y + dy * t0;
    const x2 = q.x - dx * t0;
    const y2 = q.y - dy * t0;
    const style = arcStyle(a);
    const g = el('g', { class: 'arc', 'data-arc': index, 'data-from': a.from, 'data-to': a.to,
      'data-status': a.status }, arcGroup);
    const markerName = a.status === 'feasible' ? (a.reachable ? 'reachable' : 'feasible') : a.status;
    const line = el('line', { x1, y1, x2, y2, class: 'arc-line', stroke: style.stroke,
      'stroke-width': style.width, 'stroke-dasharray': style.dash,
      'marker-end': `url(#arrow-${markerName})` }, g);
    el('line', { x1, y1, x2, y2, class: 'arc-hit' }, g);
    g.addEventListener('click', () => handlers.onArc(index));
    g.addEventListener('mousemove', (ev) => handlers.onHover(arcTooltip(a, nodeById), ev));
    g.addEventListener('mouseleave', () => handlers.onHover(null));
    arcElements[index] = { g, line, markerName };
  });

  const nodeElements = new Map();
  let plan = null;  // {states, goal} once markPlan has run
  for (const n of graph.nodes) {
    const p = pos.get(n.id);
    const style = nodeStyle(n);
    const g = el('g', { class: 'node', 'data-node': n.id,
      transform: `translate(${p.x - nodeW / 2},${p.y - nodeH / 2})` }, nodeGroup);
    if (graph.start === n.id) {
      el('rect', { x: -4, y: -4, width: nodeW + 8, height: nodeH + 8, rx: 9, fill: 'none',
        stroke: style.stroke, 'stroke-width': 1.5 }, g);
    }
    el('rect', { width: nodeW, height: nodeH, rx: 6, fill: style.fill, stroke: style.stroke,
      'stroke-width': n.reachable ? 2.5 : 1.5, 'stroke-dasharray': style.dash }, g);
    const t = el('text', { x: nodeW / 2, y: nodeH / 2 + 4, 'text-anchor': 'middle',
      fill: style.text, 'font-weight': graph.start === n.id ? 700 : 500 }, g);
    t.textContent = graph.start === n.id ? `${n.id} (start)` : String(n.id);
    g.addEventListener('click', () => handlers.onNode(n.id));
    g.addEventListener('mousemove', (ev) => handlers.onHover(nodeTooltip(n, graph, plan), ev));
    g.addEventListener('mouseleave', () => handlers.onHover(null));
    nodeElements.set(n.id, { g, text: t });
  }

  return {
    // The plan's states (ids, in the order passed), its goal and the arcs whose witnesses it
    // runs ([{from, to}]): a ring around each state with its place(s) in the order, "(goal)",
    // a broad band under each arc.
    markPlan(states, goal, arcs) {
      plan = { states, goal };
      const order = new Map();
      states.forEach((id, i) => order.set(id, [...(order.get(id) || []), i + 1]));
      for (const [id, { g, text }] of nodeElements) {
        if (!order.has(id) && id !== goal) continue;
        g.classList.add('plan-state');
        g.insertBefore(el('rect', { x: -8, y: -8, width: nodeW + 16, height: nodeH + 16, rx: 12,
          fill: 'none', stroke: PLAN_COLOR, 'stroke-width': 3, class: 'plan-ring',
          'stroke-dasharray': id === goal ? '' : '6 3' }), g.firstChild);
        if (id === goal) {
          g.classList.add('plan-goal');
          if (graph.start !== id) text.textContent = `${id} (goal)`;
        }
        if (order.has(id)) {
          const badge = el('g', { class: 'plan-badge', transform: `translate(${nodeW + 4},-6)` }, g);
          const label = order.get(id).join(',');
          el('rect', { x: -9, y: -8, width: Math.max(18, 7 * label.length + 8), height: 16, rx: 8,
            fill: PLAN_COLOR }, badge);
          el('text', { x: -9 + Math.max(18, 7 * label.length + 8) / 2, y: 4, 'text-anchor': 'middle',
            fill: '#ffffff', 'font-size': 11, 'font-weight': 700 }, badge).textContent = label;
        }
      }
      for (const a of arcElements) {
        if (!a) continue;
        const from = Number(a.g.dataset.from);
        const to = Number(a.g.dataset.to);
        if (!arcs.some((b) => (b.from === from && b.to === to) || (b.from === to && b.to === from))) continue;
        a.g.classList.add('plan-arc');
        const band = a.line.cloneNode(false);
        for (const k of ['class', 'marker-end', 'stroke-dasharray']) band.removeAttribute(k);
        band.setAttribute('class', 'plan-band');
        band.setAttribute('stroke', PLAN_COLOR);
        band.setAttribute('stroke-width', 9);
        band.setAttribute('stroke-opacity', 0.35);
        band.setAttribute('stroke-linecap', 'round');
        a.g.insertBefore(band, a.g.firstChild);
      }
    },
    // The state the plan is in now (null: none).
    setPlanCurrent(id) {
      for (const [key, { g }] of nodeElements) g.classList.toggle('plan-current', key === id);
    },
    select(kind, key) {
      for (const { g } of nodeElements.values()) g.classList.remove('selected');
      for (const a of arcElements) {
        if (!a) continue;
        a.g.classList.remove('selected');
        a.line.setAttribute('marker-end', `url(#arrow-${a.markerName})`);
      }
      if (kind === 'node' && nodeElements.has(key)) nodeElements.get(key).g.classList.add('selected');
      if (kind === 'arc' && arcElements[key]) {
        arcElements[key].g.classList.add('selected');
        arcElements[key].line.setAttribute('marker-end', 'url(#arrow-selected)');
      }
    },
  };
}

export function cfText(cf) { return !cf || cf === '{}' ? '(no contact)' : cf; }

function dofText(dof) { return dof === null || dof === undefined ? '?' : String(dof); }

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
  lines.push(a.motion === null || a.motion === undefined ? 'no witness motion' : 'click to play its witness motion');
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
    item(`<rect x="2" y="1" width="30" height="12" rx="4" fill="none" stroke="${PLAN_COLOR}" stroke-width="2" stroke-dasharray="6 3"/>`, 'state the plan passes (badge: its place)');
    item(`<rect x="2" y="1" width="30" height="12" rx="4" fill="none" stroke="${PLAN_COLOR}" stroke-width="2"/>`, 'the plan\'s goal');
    item(`<line x1="2" y1="7" x2="32" y2="7" stroke="${PLAN_COLOR}" stroke-opacity="0.35" stroke-width="8"/>`, 'arc the plan runs');
  }
}
