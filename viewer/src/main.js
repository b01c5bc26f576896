// cfverify viewer: reads the data document inlined in the page (format cfverify.viewer/1,
// docs/viewer.md) and shows the revised contact state graph beside a 3-D view of the robot.

import { cfText, dofText, drawGraph, drawLegend } from './graph.js';
import { interpolatePoses, Scene } from './scene.js';
import { Table } from './table.js';

const FORMAT = 'cfverify.viewer/1';

const api = { ready: false, errors: [], selection: null, frame: -1, configuration: -1, plan: null, timing: {} };
window.cfverifyViewer = api;
window.addEventListener('error', (ev) => api.errors.push(String(ev.message || ev)));
window.addEventListener('unhandledrejection', (ev) => api.errors.push(String(ev.reason)));

function $(id) { return document.getElementById(id); }

function readData() {
  const tag = $('cfverify-data');
  if (!tag) throw new Error('viewer: the page has no data (script#cfverify-data)');
  const data = JSON.parse(tag.textContent);
  if (data.format !== FORMAT) {
    throw new Error(`viewer: data format is ${JSON.stringify(data.format)}, expected ${FORMAT}`);
  }
  return data;
}

function fmtVec(v, digits = 3) { return `(${v.map((x) => x.toFixed(digits)).join(', ')})`; }

// Where a configuration of a state comes from, as a short text.
function originText(c) {
  switch (c.origin) {
    case 'own': return 'own';
    case 'sample': return c.sample !== undefined ? `sample ${c.sample}` : 'sample';
    case 'lifted':
      return c.source !== undefined && c.source >= 0 ? `lifted (orientation of node ${c.source})` : 'lifted';
    case 'arc': return c.arc ? `end of arc ${c.arc.from} -> ${c.arc.to}` : 'end of an arc';
    default: return String(c.origin);
  }
}

function configText(state, k, id) {
  const c = state && state.configurations ? state.configurations[k] : undefined;
  return c ? `configuration ${k} of node ${id} (${originText(c)}, ${c.reached ? 'reached' : 'not reached'})`
           : `configuration ${k} of node ${id}`;
}

function main() {
  const tStart = performance.now();
  const data = readData();
  api.timing.start = tStart;
  api.timing.parse = performance.now() - tStart;
  const graph = data.graph;
  const nodeById = new Map(graph.nodes.map((n) => [n.id, n]));
  document.title = data.title ? `${data.title} - cfverify` : 'cfverify viewer';
  $('title').textContent = data.title || 'cfverify';
  const feasibleNodes = graph.nodes.filter((n) => n.feasible).length;
  const reachableNodes = graph.nodes.filter((n) => n.reachable).length;
  const feasibleArcs = graph.arcs.filter((a) => a.status === 'feasible').length;
  $('summary').textContent = `${graph.nodes.length} nodes (${feasibleNodes} feasible, ` +
    `${reachableNodes} reachable), ${graph.arcs.length} arcs (${feasibleArcs} feasible)` +
    (graph.start === null || graph.start === undefined ? ', no start' : `, start ${graph.start}`) +
    (data.robot ? ` - robot ${data.robot.name}` : '');
  // The assembly plan, when the document has one (docs/viewer.md, "The plan view").
  const plan = data.plan && data.plan.frames && data.plan.frames.length ? data.plan : null;
  if (plan) {
    $('summary').textContent += ` - plan: ${plan.segments.length} segments, ${plan.duration.toFixed(2)} s, ` +
      `states ${(plan.states || []).join(' -> ')}`;
  }

  const tooltip = $('tooltip');
  const onHover = (text, ev) => {
    if (!text) { tooltip.style.display = 'none'; return; }
    tooltip.textContent = text;
    tooltip.style.display = 'block';
    const x = Math.min(ev.clientX + 14, window.innerWidth - tooltip.offsetWidth - 6);
    const y = Math.min(ev.clientY + 14, window.innerHeight - tooltip.offsetHeight - 6);
    tooltip.style.left = `${Math.max(0, x)}px`;
    tooltip.style.top = `${Math.max(0, y)}px`;
  };

  let scene = null;
  try {
    const tScene = performance.now();
    scene = new Scene($('scene'), data);
    api.timing.scene = performance.now() - tScene;
  } catch (e) {
    const box = $('scene-error');
    box.style.display = 'flex';
    box.textContent = `The 3-D view could not start: ${e.message}`;
    throw e;
  }

  const info = $('info');
  const configs = $('configs');
  const slider = $('slider');
  const play = $('play');
  const bar = $('motion-bar');
  const label = $('frame-label');
  let motion = null;
  let playing = false;
  let playStart = 0;
  let playFrom = 0;

  const stopPlaying = () => { playing = false; play.textContent = 'Play'; };
  const setMotionEnabled = (on) => {
    slider.disabled = !on;
    play.disabled = !on;
    bar.classList.toggle('disabled', !on);
  };

  // The state's configurations as a list to click (hidden when there are none).
  function showConfigurations(id, selected) {
    const state = data.states[String(id)];
    const list = (state && state.configurations) || [];
    configs.replaceChildren();
    configs.style.display = list.length ? 'block' : 'none';
    showGhosts(list, selected);
    if (!list.length) return;
    const reached = list.filter((c) => c.reached).length;
    const title = document.createElement('div');
    title.className = 'configs-title';
    title.textContent = `configurations of node ${id}: ${list.length} (${reached} reached)`;
    configs.appendChild(title);
    list.forEach((c, k) => {
      const row = document.createElement('button');
      row.type = 'button';
      row.className = `config${c.reached ? ' reached' : ''}${k === selected ? ' selected' : ''}`;
      row.dataset.config = String(k);
      const mark = document.createElement('span');
      mark.className = 'mark';
      row.append(mark, `${k}: ${originText(c)} - ${c.reached ? 'reached' : 'not reached'}`);
      row.title = c.q ? `q = ${fmtVec(c.q)}` : '';
      row.addEventListener('click', () => selectConfiguration(k));
      configs.appendChild(row);
    });
  }

  // A ghost of A at each configuration but the one shown (click one to show it).
  function showGhosts(list, selected) {
    scene.setGhosts(list.map((c, k) => ({ k, pose: c.bodies && c.bodies.A, reached: c.reached }))
      .filter((g) => g.k !== selected && g.pose));
  }

  // Shows the state `id` at configuration k (-1: the state's own pose, as for a plain click on
  // the node, which is configuration 0 when the state lists configurations).
  function showState(id, k = -1) {
    const n = nodeById.get(id);
    const state = data.states[String(id)];
    const list = (state && state.configurations) || [];
    const lines = [`node ${id}${graph.start === id ? ' (start)' : ''}: ${n.feasible ? 'feasible' : 'infeasible'}` +
      `${n.reachable ? ', reachable' : ''}`, `CF: ${cfText(n.cf)}`,
      `DOF: ${n.dof === null || n.dof === undefined ? '?' : n.dof}`];
    if (n.reason) lines.push(`reason: ${n.reason}`);
    if (n.message) lines.push(n.message);
    const shown = k >= 0 ? list[k] : state;
    if (k >= 0) {
      const c = list[k];
      lines.push(`configuration ${k} of ${list.length}: ${originText(c)}, ${c.reached ? 'reached' : 'not reached'}`);
    } else if (list.length) {
      lines.push(`${list.length} configurations (${list.filter((c) => c.reached).length} reached): click one in the list`);
    }
    if (shown) {
      if (shown.q) lines.push(`q = ${fmtVec(shown.q)}`);
      else lines.push('no joint vector: A is shown alone at its configuration');
      scene.setPoses(shown.bodies, !shown.q);
      scene.setContacts(shown.contacts);
      lines.push(`${(shown.contacts || []).length} elementary contacts (red: points, arrows: normals B -> A)`);
    } else {
      lines.push('no configuration to show');
      scene.setContacts([]);
    }
    info.textContent = lines.join('\n');
    scene.render();
  }

  function selectConfiguration(k) {
    const sel = api.selection;
    if (!sel || sel.kind !== 'node') throw new Error('viewer: select a node before a configuration');
    const state = data.states[String(sel.id)];
    const list = (state && state.configurations) || [];
    if (!Number.isInteger(k) || k < 0 || k >= list.length) {
      throw new Error(`viewer: node ${sel.id} has no configuration ${k}`);
    }
    api.configuration = k;
    for (const row of configs.querySelectorAll('.config')) {
      row.classList.toggle('selected', Number(row.dataset.config) === k);
    }
    showGhosts(list, k);
    showState(sel.id, k);
  }

  function setFrame(k) {
    if (!motion) return;
    const frames = motion.frames;
    k = Math.max(0, Math.min(frames.length - 1, k));
    const f = frames[k];
    scene.setPoses(f.bodies, false);
    scene.setContacts(f.contacts);
    slider.value = String(k);
    api.frame = k;
    const step = f.step === undefined ? k : f.step;
    label.textContent = `frame ${k + 1}/${frames.length} (step ${step}), phase ${f.phase}: ${cfText(f.cf)}`;
    scene.render();
  }

  // focus: also centre the graph on it (a click in the table or a search).
  function selectNode(id, focus = false) {
    if (!nodeById.has(id)) throw new Error(`viewer: no node ${id}`);
    stopPlaying();
    planPause();
    motion = null;
    setMotionEnabled(false);
    label.textContent = 'click a feasible arc to play its motion';
    api.selection = { kind: 'node', id };
    api.frame = -1;
    const state = data.states[String(id)];
    api.configuration = state && state.configurations && state.configurations.length ? 0 : -1;
    graphView.select('node', id);
    if (focus) graphView.focus(id);
    tableSelect('states', `n${id}`);
    showConfigurations(id, api.configuration);
    showState(id, api.configuration);
  }

  function selectArc(index, focus = false) {
    const a = graph.arcs[index];
    if (!a) throw new Error(`viewer: no arc ${index}`);
    stopPlaying();
    planPause();
    api.selection = { kind: 'arc', index };
    api.configuration = -1;
    configs.replaceChildren();
    configs.style.display = 'none';
    scene.setGhosts([]);
    graphView.select('arc', index);
    if (focus) graphView.focusArc(index);
    tableSelect('arcs', `a${index}`);
    const lines = [`arc ${a.from} -> ${a.to}: ${a.status}${a.reachable ? ', reachable' : ''}`];
    if (a.reason) lines.push(`reason: ${a.reason}`);
    if (a.message) lines.push(a.message);
    const known = (k) => k !== null && k !== undefined;
    if (known(a.start_configuration)) {
      lines.push(`starts at ${configText(data.states[String(a.from)], a.start_configuration, a.from)}`);
    }
    if (known(a.end_configuration)) {
      lines.push(`ends at ${configText(data.states[String(a.to)], a.end_configuration, a.to)}`);
    }
    if (a.motion === null || a.motion === undefined || !data.motions[a.motion]) {
      motion = null;
      setMotionEnabled(false);
      lines.push('no witness motion');
      label.textContent = 'this arc has no witness motion';
      info.textContent = lines.join('\n');
      if (data.states[String(a.from)]) showStateQuiet(a.from);
      return;
    }
    motion = data.motions[a.motion];
    lines.push(`witness motion: ${motion.frames.length} frames` +
      (motion.num_steps && motion.num_steps !== motion.frames.length ? ` of ${motion.num_steps} steps` : ''));
    info.textContent = lines.join('\n');
    slider.max = String(motion.frames.length - 1);
    setMotionEnabled(true);
    setFrame(0);
    startPlaying();
  }

  function showStateQuiet(id) {
    const state = data.states[String(id)];
    scene.setPoses(state.bodies, !state.q);
    scene.setContacts(state.contacts);
    scene.render();
  }

  function startPlaying() {
    if (!motion) return;
    if (Number(slider.value) >= motion.frames.length - 1) setFrame(0);
    playing = true;
    play.textContent = 'Pause';
    playStart = performance.now();
    playFrom = Number(slider.value);
    requestAnimationFrame(tick);
  }

  function tick(now) {
    if (!playing || !motion) return;
    // The whole motion in about 5 s, whatever its number of frames.
    const fps = Math.max(motion.frames.length / 5, 10);
    const k = playFrom + Math.floor(((now - playStart) / 1000) * fps);
    setFrame(k);
    if (k >= motion.frames.length - 1) { stopPlaying(); return; }
    requestAnimationFrame(tick);
  }

  // ---- The plan: played with its real time stamps ----
  const planPlay = $('plan-play');
  const planSlider = $('plan-slider');
  const planTimeLabel = $('plan-time');
  const planSegmentText = $('plan-segment');
  const planChips = [];
  const planDuration = plan ? plan.duration : 0;
  let planPlaying = false;
  let planRun = 0;  // the current playback; a tick of an earlier one stops
  let planSpeed = 1;
  let planWallStart = 0;
  let planFrom = 0;
  let planT = 0;

  // The last frame at or before t.
  function planFrameAt(t) {
    const frames = plan.frames;
    let lo = 0;
    let hi = frames.length - 1;
    if (t >= frames[hi].t) return hi;
    while (hi - lo > 1) {
      const mid = (lo + hi) >> 1;
      if (frames[mid].t <= t) lo = mid; else hi = mid;
    }
    return lo;
  }

  function segmentText(i) {
    const seg = plan.segments[i];
    const arc = seg.arc ? ` (arc ${seg.arc.from} -> ${seg.arc.to}${seg.source === 'arc_reversed' ? ', backwards' : ''})` : '';
    const state = seg.node === null || seg.node === undefined ? '' : `, state ${seg.node}`;
    return `segment #${i} of ${plan.segments.length}: ${seg.kind}, ${seg.source}${arc}${state}, ` +
      `${seg.t_start.toFixed(3)} to ${seg.t_end.toFixed(3)} s\nCF: ${cfText(seg.cf)} - ${seg.why}`;
  }

  // Shows the plan at time t (s): the poses between the frames around t, the contacts of the
  // nearer one, the segment run at t.
  function setPlanTime(t) {
    const frames = plan.frames;
    t = Math.max(0, Math.min(planDuration, Number.isFinite(t) ? t : 0));
    planT = t;
    const k = planFrameAt(t);
    const a = frames[k];
    const b = frames[Math.min(k + 1, frames.length - 1)];
    const span = b.t - a.t;
    const s = span > 0 ? Math.min(1, Math.max(0, (t - a.t) / span)) : 0;
    const near = s <= 0.5 ? k : Math.min(k + 1, frames.length - 1);
    scene.setPoses(interpolatePoses(a.bodies, b.bodies, s), false);
    const contacts = frames[near].contacts || [];
    scene.setContacts(contacts);
    const i = a.segment;
    const seg = plan.segments[i];
    planSlider.value = String(t);
    planTimeLabel.textContent = `${t.toFixed(3)} / ${planDuration.toFixed(3)} s`;
    planSegmentText.textContent = segmentText(i);
    planChips.forEach((c, j) => c.classList.toggle('current', j === i));
    graphView.setPlanCurrent(seg.node ?? null);
    const lines = [`plan at ${t.toFixed(3)} s of ${planDuration.toFixed(3)} s: frame ${near + 1}/${frames.length}` +
      ` (row ${frames[near].row} of ${plan.num_rows})`, segmentText(i)];
    if (a.q && b.q) lines.push(`q = ${fmtVec(a.q.map((x, j) => x + s * (b.q[j] - x)))}`);
    lines.push(seg.kind === 'compliant'
      ? `${contacts.length} elementary contacts (red: points, arrows: normals B -> A)`
      : 'free motion: no contacts drawn');
    info.textContent = lines.join('\n');
    api.plan = { t, frame: k, segment: i, kind: seg.kind, contacts: contacts.length, playing: planPlaying,
      speed: planSpeed };
    scene.render();
  }

  // The plan takes the 3-D view: no node, arc or configuration selected.
  function showPlan() {
    stopPlaying();
    motion = null;
    setMotionEnabled(false);
    label.textContent = 'click a feasible arc to play its motion';
    api.selection = { kind: 'plan' };
    api.frame = -1;
    api.configuration = -1;
    configs.replaceChildren();
    configs.style.display = 'none';
    scene.setGhosts([]);
    graphView.select(null);
  }

  function planPause() {
    if (!plan) return;
    planPlaying = false;
    ++planRun;
    planPlay.textContent = 'Play';
    if (api.plan) api.plan.playing = false;
  }

  function planStart() {
    showPlan();
    if (planT >= planDuration) planT = 0;  // from the start again
    planPlaying = true;
    const run = ++planRun;
    planPlay.textContent = 'Pause';
    planWallStart = performance.now();
    planFrom = planT;
    setPlanTime(planT);
    const tick = (now) => {
      if (!planPlaying || run !== planRun) return;
      const t = planFrom + (Math.max(0, now - planWallStart) / 1000) * planSpeed;
      setPlanTime(t);
      if (t >= planDuration) { planPause(); return; }
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }

  function setPlanSpeed(speed) {
    if (planPlaying) { planFrom = planT; planWallStart = performance.now(); }
    planSpeed = speed;
    for (const b of document.querySelectorAll('#plan-speed button')) {
      b.classList.toggle('selected', Number(b.dataset.speed) === speed);
    }
    if (api.plan) api.plan.speed = speed;
  }

  // To the frame after (dir > 0) or before the time shown.
  function planStep(dir) {
    planPause();
    showPlan();
    const k = planFrameAt(planT);
    const j = dir > 0 ? k + 1 : (planT > plan.frames[k].t ? k : k - 1);
    setPlanTime(plan.frames[Math.max(0, Math.min(plan.frames.length - 1, j))].t);
  }

  // To the start of segment i.
  function planSegment(i) {
    const seg = plan.segments[i];
    if (!seg) throw new Error(`viewer: the plan has no segment ${i}`);
    planPause();
    showPlan();
    setPlanTime(plan.frames[seg.first_frame].t);
  }

  $('view-all').addEventListener('click', () => scene.view('all'));
  $('view-parts').addEventListener('click', () => scene.view('parts'));
  play.addEventListener('click', () => (playing ? stopPlaying() : startPlaying()));
  slider.addEventListener('input', () => { stopPlaying(); setFrame(Number(slider.value)); });

  const tGraph = performance.now();
  const graphView = drawGraph($('graph'), graph, { onNode: (id) => selectNode(id), onArc: (i) => selectArc(i), onHover });
  api.timing.graph = performance.now() - tGraph;
  api.timing = Object.assign(graphView.timing, api.timing);
  drawLegend($('legend'), plan !== null);
  $('fit').addEventListener('click', () => graphView.fit());

  // A click (not a drag) on a ghost of A shows that configuration.
  let down = null;
  $('scene').addEventListener('pointerdown', (ev) => { down = { x: ev.clientX, y: ev.clientY }; });
  $('scene').addEventListener('pointerup', (ev) => {
    if (!down || Math.hypot(ev.clientX - down.x, ev.clientY - down.y) > 4) return;
    const k = scene.pickGhost(ev.clientX, ev.clientY);
    if (k >= 0 && api.selection && api.selection.kind === 'node') selectConfiguration(k);
  });

  // ---- The table of states and arcs, the filters and the search ----
  const statusOf = (n) => (!n.feasible ? 'infeasible' : n.reachable ? 'reachable' : 'feasible');
  const stateColumns = [
    { key: 'id', title: 'id', width: '52px', value: (n) => n.id, text: (n) => String(n.id) },
    { key: 'dof', title: 'DOF', width: '34px', value: (n) => n.dof ?? 99, text: (n) => dofText(n.dof) },
    { key: 'status', title: 'status', width: '70px', value: statusOf, text: statusOf },
    { key: 'reason', title: 'reason', width: '98px', value: (n) => n.reason || '', text: (n) => n.reason || '' },
    { key: 'configs', title: 'conf.', width: '38px',
      value: (n) => ((data.states[String(n.id)] || {}).configurations || []).length,
      text: (n) => String(((data.states[String(n.id)] || {}).configurations || []).length) },
    { key: 'cf', title: 'CF', width: 'minmax(120px, 2fr)', value: (n) => n.cf, text: (n) => cfText(n.cf) },
    { key: 'message', title: 'message', width: 'minmax(80px, 1fr)', value: (n) => n.message || '',
      text: (n) => n.message || '' },
  ];
  const arcStatus = (a) => (a.status === 'feasible' && a.reachable ? 'reachable' : a.status);
  const arcColumns = [
    { key: 'from', title: 'from', width: '52px', value: (r) => r.a.from, text: (r) => String(r.a.from) },
    { key: 'to', title: 'to', width: '52px', value: (r) => r.a.to, text: (r) => String(r.a.to) },
    { key: 'status', title: 'status', width: '70px', value: (r) => arcStatus(r.a), text: (r) => arcStatus(r.a) },
    { key: 'reason', title: 'reason', width: '110px', value: (r) => r.a.reason || '', text: (r) => r.a.reason || '' },
    { key: 'message', title: 'message', width: 'minmax(120px, 1fr)', value: (r) => r.a.message || '',
      text: (r) => r.a.message || '' },
  ];
  // One table per tab, in its own box; the other tab's box is hidden.
  const box = (name) => {
    const d = document.createElement('div');
    d.className = 'table-box';
    d.dataset.table = name;
    $('table').appendChild(d);
    return d;
  };
  const tables = {
    states: new Table(box('states'), stateColumns,
      { rowKey: (n) => `n${n.id}`, onClick: (n) => selectNode(n.id, true) }),
    arcs: new Table(box('arcs'), arcColumns,
      { rowKey: (r) => `a${r.index}`, onClick: (r) => selectArc(r.index, true) }),
  };
  let tab = 'states';
  const showTab = (name) => {
    tab = name;
    for (const d of document.querySelectorAll('#table .table-box')) {
      d.style.display = d.dataset.table === name ? 'flex' : 'none';
    }
    for (const b of document.querySelectorAll('#table-tabs button')) b.classList.toggle('current', b.dataset.tab === name);
    updateCount();
    // A hidden table cannot scroll: its selected row (chosen while hidden) comes into view now.
    tables[name].select(tables[name].selectedKey);
  };
  for (const b of document.querySelectorAll('#table-tabs button')) b.addEventListener('click', () => showTab(b.dataset.tab));
  const updateCount = () => {
    $('table-count').textContent = `${tables[tab].rows.length} ${tab} shown`;
  };
  function tableSelect(name, key) {
    tables.states.select(name === 'states' ? key : null);
    tables.arcs.select(name === 'arcs' ? key : null);
  }

  // Filters: the states' status (infeasible ones by reason), a DOF layer, the arcs' status.
  const options = (select, items) => {
    select.replaceChildren(...items.map(([value, text]) => {
      const o = document.createElement('option');
      o.value = value;
      o.textContent = text;
      return o;
    }));
  };
  const count = (pred) => graph.nodes.filter(pred).length;
  const reasons = [...new Set(graph.nodes.filter((n) => !n.feasible).map((n) => n.reason || '(none)'))].sort();
  options($('filter-status'), [['all', `all states (${graph.nodes.length})`],
    ['reachable', `reachable (${count((n) => n.reachable)})`],
    ['feasible', `feasible, not reached (${count((n) => n.feasible && !n.reachable)})`],
    ['infeasible', `infeasible (${count((n) => !n.feasible)})`],
    ...reasons.map((r) => [`reason:${r}`, `  infeasible: ${r} (${count((n) => !n.feasible && (n.reason || '(none)') === r)})`])]);
  const dofs = [...new Set(graph.nodes.map((n) => dofText(n.dof)))].sort();
  options($('filter-dof'), [['all', 'all DOF layers'],
    ...dofs.map((d) => [d, `DOF ${d} (${count((n) => dofText(n.dof) === d)})`])]);
  options($('filter-arcs'), [['all', 'all arcs'], ['feasible', 'feasible arcs'], ['reachable', 'reachable arcs'],
    ['infeasible', 'infeasible arcs'], ['unchecked', 'unchecked arcs'], ['none', 'no arcs']]);
  const keepers = () => {
    const status = $('filter-status').value;
    const dof = $('filter-dof').value;
    const arcs = $('filter-arcs').value;
    const keepStatus = status === 'all' ? () => true
      : status === 'reachable' ? (n) => n.reachable
        : status === 'feasible' ? (n) => n.feasible && !n.reachable
          : status === 'infeasible' ? (n) => !n.feasible
            : (n) => !n.feasible && (n.reason || '(none)') === status.slice('reason:'.length);
    const keep = (n) => keepStatus(n) && (dof === 'all' || dofText(n.dof) === dof);
    const keepArc = arcs === 'all' ? () => true : arcs === 'none' ? () => false
      : arcs === 'reachable' ? (a) => a.status === 'feasible' && a.reachable : (a) => a.status === arcs;
    return { keep, keepArc };
  };
  function applyFilters() {
    const { keep, keepArc } = keepers();
    const shown = graphView.filter(keep, keepArc);
    const shownIds = new Set(graph.nodes.filter(keep).map((n) => n.id));
    const arcRows = graph.arcs.map((a, index) => ({ a, index }))
      .filter((r) => keepArc(r.a) && shownIds.has(r.a.from) && shownIds.has(r.a.to));
    tables.states.setRows(graph.nodes.filter(keep));
    tables.arcs.setRows(arcRows);
    $('shown').textContent = `${shown} of ${graph.nodes.length} states, ${arcRows.length} of ${graph.arcs.length} arcs shown`;
    updateCount();
    graphView.fit();
    const sel = api.selection;
    if (sel && sel.kind === 'node') tableSelect('states', `n${sel.id}`);
    if (sel && sel.kind === 'arc') tableSelect('arcs', `a${sel.index}`);
  }
  for (const id of ['filter-status', 'filter-dof', 'filter-arcs']) $(id).addEventListener('change', applyFilters);

  // Search: a state by its id, or by its CF text (case and spaces ignored; an exact CF first).
  // Enter goes to the next match. A match hidden by the filters shows every state again.
  let matches = [];
  let matchAt = -1;
  const squash = (t) => t.toLowerCase().replace(/\s+/g, '');
  const findStates = (query) => {
    const q = squash(query);
    if (!q) return [];
    if (/^\d+$/.test(q) && nodeById.has(Number(q))) return [Number(q)];
    const exact = graph.nodes.filter((n) => squash(n.cf || '{}') === q).map((n) => n.id);
    const partial = graph.nodes.filter((n) => squash(n.cf || '{}').includes(q) && !exact.includes(n.id)).map((n) => n.id);
    return [...exact, ...partial];
  };
  const search = (query, next) => {
    if (!next || !matches.length) { matches = findStates(query); matchAt = -1; }
    if (!matches.length) { $('search-result').textContent = query.trim() ? 'no match' : ''; return null; }
    matchAt = (matchAt + 1) % matches.length;
    const id = matches[matchAt];
    if (!keepers().keep(nodeById.get(id))) {
      for (const f of ['filter-status', 'filter-dof']) $(f).value = 'all';
      applyFilters();
    }
    selectNode(id, true);
    $('search-result').textContent = `${matchAt + 1} of ${matches.length}`;
    return id;
  };
  $('search').addEventListener('keydown', (ev) => { if (ev.key === 'Enter') search($('search').value, true); });
  $('search').addEventListener('input', () => {
    matches = findStates($('search').value);
    matchAt = -1;
    $('search-result').textContent = !$('search').value.trim() ? ''
      : matches.length ? `${matches.length} match${matches.length > 1 ? 'es' : ''} (Enter)` : 'no match';
  });

  const tTables = performance.now();
  showTab('states');
  applyFilters();
  api.timing.tables = performance.now() - tTables;

  if (plan) {
    $('plan-panel').classList.add('shown');
    planSlider.max = String(planDuration);
    plan.segments.forEach((seg, i) => {
      const chip = document.createElement('button');
      chip.type = 'button';
      chip.className = `segment ${seg.kind}`;
      chip.dataset.segment = String(i);
      chip.textContent = `#${i} ${seg.kind}`;
      chip.title = `${segmentText(i)}\n(click: go to its start)`;
      chip.addEventListener('click', () => planSegment(i));
      $('plan-segments').appendChild(chip);
      planChips.push(chip);
    });
    graphView.markPlan(plan.states || [], plan.goal ?? null,
      plan.segments.filter((seg) => seg.arc).map((seg) => seg.arc));
    planPlay.addEventListener('click', () => (planPlaying ? planPause() : planStart()));
    planSlider.addEventListener('input', () => { planPause(); showPlan(); setPlanTime(Number(planSlider.value)); });
    $('plan-prev').addEventListener('click', () => planStep(-1));
    $('plan-next').addEventListener('click', () => planStep(1));
    for (const b of document.querySelectorAll('#plan-speed button')) {
      b.addEventListener('click', () => setPlanSpeed(Number(b.dataset.speed)));
    }
    Object.assign(api, { planPlay: planStart, planPause, planTime: (t) => { planPause(); showPlan(); setPlanTime(t); },
      planSegment, planSpeed: setPlanSpeed });
  }

  Object.assign(api, { selectNode, selectArc, selectConfiguration, setFrame, stop: stopPlaying,
    view: (w) => scene.view(w), bodyPose: (name) => scene.bodyPose(name),
    bodyMatrix: (name) => scene.bodyMatrix(name), contactCount: () => scene.contactCount(),
    ghostCount: () => scene.ghostCount(), ghostPoint: (k) => scene.ghostPoint(k), graph: graphView,
    search: (q) => search(q, false), tableRows: (name) => tables[name].rows.length });
  if (plan) {
    // A plan's page opens on the plan at its start: the robot at home.
    showPlan();
    setPlanTime(0);
  } else {
    const first = graph.start ?? graph.nodes.find((n) => data.states[String(n.id)])?.id;
    const tSelect = performance.now();
    if (first !== undefined && first !== null) selectNode(first);
    api.timing.select = performance.now() - tSelect;
  }
  scene.view('all');
  api.timing.ready = performance.now();
  // Interactive: the first frame drawn and the page free to take input.
  requestAnimationFrame(() => setTimeout(() => { api.timing.interactive = performance.now(); }, 0));
  api.ready = true;
  document.body.dataset.ready = '1';
}

try {
  main();
} catch (e) {
  api.errors.push(String(e && e.message ? e.message : e));
  console.error(e);
}
