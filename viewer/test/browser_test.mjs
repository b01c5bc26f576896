// The viewer's browser test: writes a real viewer.html (the page generator, test data), opens
// it from file:// in headless Chromium through chromedriver (WebDriver, Node's standard library
// only), clicks a node and an arc at their positions, and checks by screenshot that the 3-D
// scene and the graph rendered and that the page logged no error; then opens the page of a
// hand-made assembly plan (plan_viewer.html) and plays it with the Plan panel.
//   node browser_test.mjs --page-generator EXE --out DIR [--keep-screenshots]
// Exit codes: 0 passed, 1 failed, 77 skipped (chromium or chromedriver not installed).
// Environment: CHROMIUM, CHROMEDRIVER override the executables.

import { spawn, spawnSync } from 'node:child_process';
import { existsSync, mkdirSync, mkdtempSync, readFileSync, rmSync, statSync, writeFileSync } from 'node:fs';
import http from 'node:http';
import net from 'node:net';
import { tmpdir } from 'node:os';
import { delimiter, join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';
import { inflateSync } from 'node:zlib';

const SKIP = 77;

function arg(name) {
  const i = process.argv.indexOf(name);
  return i >= 0 ? process.argv[i + 1] : undefined;
}

function which(names) {
  for (const name of names) {
    if (!name) continue;
    if (name.includes('/')) { if (existsSync(name)) return name; continue; }
    for (const dir of (process.env.PATH || '').split(delimiter)) {
      const p = join(dir, name);
      if (existsSync(p)) return p;
    }
  }
  return null;
}

function fail(message) {
  console.error(`browser_test: FAILED: ${message}`);
  throw new Error(message);
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

function freePort() {
  return new Promise((res, rej) => {
    const s = net.createServer();
    s.listen(0, '127.0.0.1', () => { const { port } = s.address(); s.close(() => res(port)); });
    s.on('error', rej);
  });
}

// One WebDriver request; resolves to the response's `value`.
function request(port, method, path, body) {
  return new Promise((res, rej) => {
    const data = body === undefined ? undefined : JSON.stringify(body);
    const req = http.request({ host: '127.0.0.1', port, method, path,
      headers: data ? { 'Content-Type': 'application/json', 'Content-Length': Buffer.byteLength(data) } : {} },
    (response) => {
      const chunks = [];
      response.on('data', (c) => chunks.push(c));
      response.on('end', () => {
        let parsed;
        try { parsed = JSON.parse(Buffer.concat(chunks).toString('utf8')); } catch (e) {
          rej(new Error(`${method} ${path}: not JSON (${response.statusCode})`)); return;
        }
        if (response.statusCode >= 400 || (parsed.value && parsed.value.error)) {
          rej(new Error(`${method} ${path}: ${JSON.stringify(parsed.value).slice(0, 400)}`));
        } else {
          res(parsed.value);
        }
      });
    });
    req.on('error', rej);
    req.setTimeout(60000, () => req.destroy(new Error(`${method} ${path}: timed out`)));
    if (data) req.write(data);
    req.end();
  });
}

// ---- PNG decoding (8-bit RGB or RGBA, not interlaced: what Chromium's screenshots are) ----

export function decodePng(buffer) {
  const signature = Buffer.from([137, 80, 78, 71, 13, 10, 26, 10]);
  if (!buffer.subarray(0, 8).equals(signature)) throw new Error('not a PNG');
  let offset = 8;
  let width = 0, height = 0, colorType = 0, bitDepth = 0, interlace = 0;
  const idat = [];
  while (offset < buffer.length) {
    const length = buffer.readUInt32BE(offset);
    const type = buffer.toString('ascii', offset + 4, offset + 8);
    const data = buffer.subarray(offset + 8, offset + 8 + length);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0); height = data.readUInt32BE(4);
      bitDepth = data[8]; colorType = data[9]; interlace = data[12];
    } else if (type === 'IDAT') {
      idat.push(data);
    } else if (type === 'IEND') {
      break;
    }
    offset += 12 + length;
  }
  if (bitDepth !== 8 || (colorType !== 2 && colorType !== 6) || interlace !== 0) {
    throw new Error(`unsupported PNG: depth ${bitDepth}, colour type ${colorType}, interlace ${interlace}`);
  }
  const channels = colorType === 6 ? 4 : 3;
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * channels;
  const out = Buffer.alloc(width * height * 4);
  const prev = Buffer.alloc(stride);
  const cur = Buffer.alloc(stride);
  for (let y = 0; y < height; ++y) {
    const base = y * (stride + 1);
    const filter = raw[base];
    for (let x = 0; x < stride; ++x) {
      const v = raw[base + 1 + x];
      const a = x >= channels ? cur[x - channels] : 0;
      const b = prev[x];
      const c = x >= channels ? prev[x - channels] : 0;
      let r;
      switch (filter) {
        case 0: r = v; break;
        case 1: r = v + a; break;
        case 2: r = v + b; break;
        case 3: r = v + ((a + b) >> 1); break;
        case 4: {
          const p = a + b - c;
          const pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
          r = v + (pa <= pb && pa <= pc ? a : pb <= pc ? b : c);
          break;
        }
        default: throw new Error(`bad PNG filter ${filter}`);
      }
      cur[x] = r & 255;
    }
    for (let x = 0; x < width; ++x) {
      out[(y * width + x) * 4] = cur[x * channels];
      out[(y * width + x) * 4 + 1] = cur[x * channels + 1];
      out[(y * width + x) * 4 + 2] = cur[x * channels + 2];
      out[(y * width + x) * 4 + 3] = channels === 4 ? cur[x * channels + 3] : 255;
    }
    cur.copy(prev);
  }
  return { width, height, pixels: out };
}

// Statistics of a rectangle (device pixels): the share of pixels that differ from its most
// common colour, and counts of pixels of given hues.
function analyse(image, rect) {
  const x0 = Math.max(0, Math.round(rect.x)), y0 = Math.max(0, Math.round(rect.y));
  const x1 = Math.min(image.width, Math.round(rect.x + rect.width));
  const y1 = Math.min(image.height, Math.round(rect.y + rect.height));
  const histogram = new Map();
  for (let y = y0; y < y1; ++y) {
    for (let x = x0; x < x1; ++x) {
      const i = (y * image.width + x) * 4;
      const key = (image.pixels[i] << 16) | (image.pixels[i + 1] << 8) | image.pixels[i + 2];
      histogram.set(key, (histogram.get(key) || 0) + 1);
    }
  }
  let background = 0, most = -1;
  for (const [k, n] of histogram) if (n > most) { most = n; background = k; }
  const br = background >> 16, bg = (background >> 8) & 255, bb = background & 255;
  let differing = 0, orange = 0, blue = 0, red = 0;
  for (let y = y0; y < y1; ++y) {
    for (let x = x0; x < x1; ++x) {
      const i = (y * image.width + x) * 4;
      const r = image.pixels[i], g = image.pixels[i + 1], b = image.pixels[i + 2];
      if (Math.abs(r - br) + Math.abs(g - bg) + Math.abs(b - bb) > 30) ++differing;
      if (r > g + 25 && g > b + 15 && r > 120) ++orange;  // the robot's links
      if (b > r + 50 && b > g + 15) ++blue;               // A; reachable nodes and arcs
      if (r > g + 80 && r > b + 80) ++red;                // infeasible; contacts
    }
  }
  const area = Math.max(1, (x1 - x0) * (y1 - y0));
  return { area, distinct: histogram.size, differing: differing / area, orange, blue, red };
}

function changedShare(a, b, rect) {
  const x0 = Math.round(rect.x), y0 = Math.round(rect.y);
  const x1 = Math.min(a.width, Math.round(rect.x + rect.width));
  const y1 = Math.min(a.height, Math.round(rect.y + rect.height));
  let changed = 0;
  for (let y = y0; y < y1; ++y) {
    for (let x = x0; x < x1; ++x) {
      const i = (y * a.width + x) * 4;
      if (Math.abs(a.pixels[i] - b.pixels[i]) + Math.abs(a.pixels[i + 1] - b.pixels[i + 1]) +
          Math.abs(a.pixels[i + 2] - b.pixels[i + 2]) > 30) ++changed;
    }
  }
  return changed / Math.max(1, (x1 - x0) * (y1 - y0));
}

// The data document inlined in a page, and a page with another document in its place.
const DATA_OPEN = '<script type="application/json" id="cfverify-data">';
function pageData(html) {
  const a = html.indexOf(DATA_OPEN) + DATA_OPEN.length;
  return JSON.parse(html.slice(a, html.indexOf('</script>', a)));
}
function withData(html, data) {
  const a = html.indexOf(DATA_OPEN) + DATA_OPEN.length;
  const json = JSON.stringify(data).replace(/</g, '\\u003c');
  return html.slice(0, a) + json + html.slice(html.indexOf('</script>', a));
}

// Pixels of a rectangle (device px) that look like a label's glyphs on a node: near white on
// a reachable (blue) node, near the dark label colours on the light ones.
function glyphPixels(image, rect) {
  let n = 0;
  for (let y = Math.round(rect.y); y < Math.round(rect.y + rect.height); ++y) {
    for (let x = Math.round(rect.x); x < Math.round(rect.x + rect.width); ++x) {
      const i = (y * image.width + x) * 4;
      const r = image.pixels[i], g = image.pixels[i + 1], b = image.pixels[i + 2];
      if (r > 200 && g > 200 && b > 200) ++n;
    }
  }
  return n;
}

let generated = null;  // the viewer.html of a generated graph (--generated-page)

// A real generated graph (hundreds of states): it renders; "fit" shows it whole; a zoom onto a
// state makes its label readable; hovering highlights its arcs; the search finds a state by its
// CF text; each filter changes what is shown; the table sorts and selects.
async function generatedPage(file, t) {
  const { run, check } = t;
  const data = pageData(readFileSync(file, 'utf8'));
  const nodes = data.graph.nodes;
  const arcs = data.graph.arcs;
  const count = (pred) => nodes.filter(pred).length;
  await t.open(file);
  const areas = await t.rects();
  const drawn = await run('return window.cfverifyViewer.graph.shownStates().length;');
  const timing = await run('return window.cfverifyViewer.timing;');
  console.log(`generated graph: ${nodes.length} states, ${arcs.length} arcs; page timing ${JSON.stringify(timing)}`);
  check(nodes.length >= 300 && drawn === nodes.length, `the generated graph's ${nodes.length} states are drawn (${drawn})`);
  check(timing.crossings < timing.crossingsById,
    `the layout has fewer crossings than the states in id order (${timing.crossings} against ${timing.crossingsById})`);
  const stats = analyse(await t.screenshot('generated.png'), areas.graph);
  check(stats.differing > 0.02 && stats.blue > 200 && stats.red > 200,
    `the graph area shows reachable (blue) and infeasible (red) states and arcs (${stats.blue} blue, ${stats.red} red)`);

  // Fit: every state inside the drawing.
  await t.click('#fit');
  const fitted = await run(`const g = window.cfverifyViewer.graph; const r = document.getElementById('graph').getBoundingClientRect();
    const boxes = g.shownStates().map((id) => g.nodeBox(id));
    return {zoom: g.zoom(), label: g.labelPx(), inside: boxes.filter((b) => b.x >= r.left - 1 && b.y >= r.top - 1 &&
      b.x + b.width <= r.right + 1 && b.y + b.height <= r.bottom + 1).length, n: boxes.length};`);
  check(fitted.inside === fitted.n, `after "fit" every state is inside the drawing (${fitted.inside} of ${fitted.n}, zoom ${fitted.zoom.toFixed(3)})`);

  // A reachable state other than the start (white label on blue): its label area at the fitted
  // zoom, then after wheel zooms at it.
  // The reachable state with the longest label but the start's.
  const reachable = nodes.filter((n) => n.reachable && n.id !== data.graph.start);
  const target = (reachable.length ? reachable : nodes.filter((n) => n.reachable)).reduce((a, b) => (b.id > a.id ? b : a)).id;
  const inner = (b) => ({ x: b.x + 4, y: b.y + 4, width: b.width - 8, height: b.height - 8 });
  const before = glyphPixels(await t.screenshot('fit.png'), inner(await t.nodeBox(target)));
  let zoom = fitted.zoom;
  for (let i = 0; i < 40 && zoom < 1.2; ++i) {
    await t.wheelAt(t.centre(await t.nodeBox(target)), -120);
    await sleep(60);
    zoom = await run('return window.cfverifyViewer.graph.zoom();');
  }
  await t.moveTo({ x: 2, y: 2 });
  await sleep(300);
  const box = await t.nodeBox(target);
  const label = await run('return window.cfverifyViewer.graph.labelPx();');
  const after = glyphPixels(await t.screenshot('zoomed.png'), inner(box));
  console.log(`label of state ${target}: ${before} glyph pixels at zoom ${fitted.zoom.toFixed(3)} (${fitted.label.px.toFixed(1)} px), ` +
    `${after} at zoom ${zoom.toFixed(2)} (${label.px.toFixed(1)} px), box ${JSON.stringify(box)}`);
  check(zoom > fitted.zoom * 2 && label.drawn && label.px >= 12, `the wheel zooms in (zoom ${zoom.toFixed(2)}, labels ${label.px.toFixed(1)} px)`);
  check(box.width >= 60 && after >= 25 && after > 3 * before + 10,
    `state ${target}'s label is drawn and readable once zoomed (${after} glyph pixels, ${before} at the fitted zoom)`);

  // Hover: the state's arcs get highlighted.
  await t.moveTo(t.centre(box));
  await sleep(200);
  const hovered = await run("return window.cfverifyViewer.graph.shownArcs('hl').sort((a, b) => a - b);");
  const incident = arcs.map((a, i) => (a.from === target || a.to === target ? i : -1)).filter((i) => i >= 0);
  check(incident.length > 0 && JSON.stringify(hovered) === JSON.stringify(incident),
    `hovering state ${target} highlights its ${incident.length} arcs (${hovered.length})`);
  await t.moveTo({ x: 2, y: 2 });

  // Search by CF text: a state whose CF no other state has.
  const cfCount = new Map();
  for (const n of nodes) cfCount.set(n.cf, (cfCount.get(n.cf) || 0) + 1);
  const wanted = nodes.find((n) => n.cf && n.cf !== '{}' && cfCount.get(n.cf) === 1 && n.id !== target);
  await t.click('#fit');
  await t.typeInto('#search', `${wanted.cf}\uE007`);
  await sleep(200);
  const found = await run(`const v = window.cfverifyViewer; const g = v.graph; const r = document.getElementById('graph').getBoundingClientRect();
    const b = g.nodeBox(arguments[0]); return {selection: v.selection, sel: g.hasFlag(arguments[0], 'sel'),
    info: document.getElementById('info').textContent, row: (document.querySelector('.table-box[data-table="states"] .table-row.selected') || {}).dataset,
    inView: b.x >= r.left && b.x + b.width <= r.right && b.y >= r.top && b.y + b.height <= r.bottom, zoom: g.zoom(),
    result: document.getElementById('search-result').textContent};`, [wanted.id]);
  check(found.selection && found.selection.kind === 'node' && found.selection.id === wanted.id && found.sel &&
    found.info.includes(wanted.cf) && found.row && found.row.key === `n${wanted.id}` && found.inView,
    `searching "${wanted.cf}" selects state ${wanted.id}, centres it and marks its table row (${JSON.stringify(found.selection)}, ${found.result})`);

  // Filters: what the graph and the table show.
  const shownNow = () => run(`const v = window.cfverifyViewer; return {states: v.graph.shownStates().sort((a, b) => a - b),
    arcs: v.graph.shownArcs().length, rows: v.tableRows('states'), arcRows: v.tableRows('arcs'),
    text: document.getElementById('shown').textContent};`);
  const select = async (id, value) => { await t.click(`#${id} option[value="${value}"]`); await sleep(150); };
  const ids = (pred) => nodes.filter(pred).map((n) => n.id).sort((a, b) => a - b);
  const reasons = new Map();
  for (const n of nodes) if (!n.feasible) reasons.set(n.reason, (reasons.get(n.reason) || 0) + 1);
  const [topReason] = [...reasons.entries()].sort((a, b) => b[1] - a[1])[0];
  const layers = new Map();
  for (const n of nodes) layers.set(n.dof, (layers.get(n.dof) || 0) + 1);
  const [someDof] = [...layers.entries()].filter(([d]) => d !== null).sort((a, b) => b[1] - a[1])[1] || [...layers.entries()][0];
  const cases = [
    ['filter-status', 'reachable', 'only reachable', (n) => n.reachable],
    ['filter-status', 'infeasible', 'only infeasible', (n) => !n.feasible],
    ['filter-status', `reason:${topReason}`, `only infeasible for ${topReason}`, (n) => !n.feasible && n.reason === topReason],
    ['filter-status', 'all', 'all states', () => true],
    ['filter-dof', String(someDof), `only DOF ${someDof}`, (n) => n.dof === someDof],
  ];
  let last = await shownNow();
  for (const [id, value, what, pred] of cases) {
    await select(id, value);
    const now = await shownNow();
    const want = ids(pred);
    check(JSON.stringify(now.states) === JSON.stringify(want) && now.rows === want.length &&
      JSON.stringify(now.states) !== JSON.stringify(last.states) && want.length > 0,
      `filter "${what}" shows ${want.length} states in the graph and the table (${now.states.length}, ${now.rows} rows; ${now.text})`);
    last = now;
  }
  await select('filter-dof', 'all');
  await select('filter-arcs', 'none');
  const noArcs = await shownNow();
  check(noArcs.arcs === 0 && noArcs.arcRows === 0 && noArcs.states.length === nodes.length, `filter "no arcs" hides every arc (${noArcs.text})`);
  await select('filter-arcs', 'infeasible');
  const infeasibleArcs = await shownNow();
  const wantArcs = arcs.filter((a) => a.status === 'infeasible').length;
  check(infeasibleArcs.arcs === wantArcs && infeasibleArcs.arcRows === wantArcs && wantArcs > 0,
    `filter "infeasible arcs" shows ${wantArcs} arcs (${infeasibleArcs.arcs})`);
  await select('filter-arcs', 'all');

  // The table: sort by id, descending on a second click; a click on a row selects the state
  // in the graph and shows it in the 3-D view.
  await t.click('.table-box[data-table="states"] .table-col[data-col="id"]');
  await t.click('.table-box[data-table="states"] .table-col[data-col="id"]');
  const firstRow = await run(`return document.querySelector('.table-box[data-table="states"] .table-row').dataset.key;`);
  const maxId = Math.max(...nodes.map((n) => n.id));
  check(firstRow === `n${maxId}`, `a second click on "id" sorts the states by id, descending (first row ${firstRow})`);
  await t.click('.table-box[data-table="states"] .table-col[data-col="status"]');
  const statusRows = await run(`return [...document.querySelectorAll('.table-box[data-table="states"] .table-row')]
    .slice(0, 3).map((r) => r.dataset.key);`);
  const rowId = Number(statusRows[1].slice(1));
  await t.click(`.table-box[data-table="states"] .table-row[data-key="n${rowId}"]`);
  await sleep(150);
  const picked = await run(`const v = window.cfverifyViewer; return {selection: v.selection, A: v.bodyPose('A'),
    sel: v.graph.hasFlag(arguments[0], 'sel')};`, [rowId]);
  const stateA = data.states[String(rowId)].bodies.A;
  check(picked.selection.id === rowId && picked.sel && picked.A.every((x, i) => Math.abs(x - stateA[i]) < 1e-6),
    `a click on state ${rowId}'s row selects it in the graph and poses A there`);
  await t.click('#table-tabs button[data-tab="arcs"]');
  // Sorted by status, the feasible arcs not reached come first: the first row with a motion.
  await t.click('.table-box[data-table="arcs"] .table-col[data-col="status"]');
  const arcKeys = await run(`return [...document.querySelectorAll('.table-box[data-table="arcs"] .table-row')]
    .map((r) => r.dataset.key);`);
  const arcRow = arcKeys.map((k) => Number(k.slice(1))).find((i) => arcs[i].motion !== null && arcs[i].motion !== undefined);
  check(arcRow !== undefined, `the arcs table sorted by status shows an arc with a motion first (${arcKeys.slice(0, 3)})`);
  if (arcRow !== undefined) {
    await t.click(`.table-box[data-table="arcs"] .table-row[data-key="a${arcRow}"]`);
    await sleep(150);
    const arcSel = await run("return {selection: window.cfverifyViewer.selection, slider: !document.getElementById('slider').disabled};");
    check(arcSel.selection.kind === 'arc' && arcSel.selection.index === arcRow && arcSel.slider,
      `a click on arc ${arcs[arcRow].from} -> ${arcs[arcRow].to}'s row selects it and loads its motion`);
    await run('window.cfverifyViewer.stop();');
  }
  // A state selected while the arcs are shown: back on the states, its row is in view (the
  // rows are sorted by status, the reachable ones last, below the rows in view).
  await run('window.cfverifyViewer.selectNode(arguments[0]);', [target]);
  await t.click('#table-tabs button[data-tab="states"]');
  const backRow = await run(`return (document.querySelector('.table-box[data-table="states"] .table-row.selected') || {}).dataset;`);
  check(backRow && backRow.key === `n${target}`,
    `state ${target}, selected while the arcs table was shown, has its row in view on the states tab`);

  // The picture for the README and the docs: the whole graph beside the reachable state (but
  // the start) with the most configurations, drawn as ghosts of A.
  const configurations = (n) => ((data.states[String(n.id)] || {}).configurations || []).length;
  const shown = reachable.reduce((a, b) => (configurations(b) > configurations(a) ? b : a), reachable[0]);
  await run("document.getElementById('search').value = ''; document.getElementById('search-result').textContent = '';");
  await t.click('#fit');
  if (shown) await run('window.cfverifyViewer.selectNode(arguments[0]);', [shown.id]);
  await t.click('#view-parts');
  await t.moveTo({ x: 2, y: 2 });
  await sleep(300);
  await t.screenshot('viewer-generated.png');
}

// About 3,000 states: copies of the generated graph side by side (ids shifted, each copy's
// states and arcs as the original's, the motions shared). From the request for the page to a
// state selected by a click: under 3 s.
async function largePage(file, out, t) {
  const { run, check } = t;
  const html = readFileSync(file, 'utf8');
  const data = pageData(html);
  const nodes = data.graph.nodes;
  const copies = Math.ceil(3000 / nodes.length);
  const shift = 1 + Math.max(...nodes.map((n) => n.id));
  const big = { ...data, graph: { nodes: [], arcs: [], start: data.graph.start }, states: {} };
  for (let c = 0; c < copies; ++c) {
    const d = c * shift;
    for (const n of nodes) big.graph.nodes.push({ ...n, id: n.id + d });
    for (const a of data.graph.arcs) big.graph.arcs.push({ ...a, from: a.from + d, to: a.to + d });
    for (const [k, st] of Object.entries(data.states)) big.states[String(Number(k) + d)] = st;
  }
  const file3000 = join(out, 'viewer3000.html');
  writeFileSync(file3000, withData(html, big));
  const bytes = statSync(file3000).size;
  const target = big.graph.nodes[big.graph.nodes.length - 1].id;
  // From a blank page, so that the time counts this page only.
  await t.request('POST', t.s('/url'), { url: 'about:blank' });
  const t0 = Date.now();
  await t.request('POST', t.s('/url'), { url: pathToFileURL(file3000).href });
  const tLoaded = Date.now();
  for (let i = 0; i < 500; ++i) {
    const st = await run(`const v = window.cfverifyViewer; return {errors: v ? v.errors : ['no viewer object'],
      drawn: !!(v && v.ready && v.timing.firstFrame !== null)};`);
    if (st.errors.length) fail(`the 3,000-state page reported errors: ${st.errors.join('; ')}`);
    if (st.drawn) break;
    await sleep(20);
  }
  const tDrawn = Date.now();
  await t.clickNode(target);
  let selected = null;
  for (let i = 0; i < 100; ++i) {
    selected = await run('return window.cfverifyViewer.selection;');
    if (selected && selected.id === target) break;
    await sleep(20);
  }
  const t1 = Date.now();
  const timing = await run(`const e = performance.getEntriesByType('navigation')[0];
    return {...window.cfverifyViewer.timing, origin: performance.timeOrigin, domInteractive: e.domInteractive,
      loaded: e.loadEventEnd};`);
  const round = (x) => Math.round(x);
  console.log(`3,000-state page: navigation started ${round(timing.origin - t0)} ms after the request, the load ` +
    `returned at ${tLoaded - t0} ms`);
  console.log(`3,000-state page: ${big.graph.nodes.length} states, ${big.graph.arcs.length} arcs, ${(bytes / 1e6).toFixed(1)} MB; ` +
    `drawn ${tDrawn - t0} ms, a click selected a state at ${t1 - t0} ms after the request; in the page: ` +
    `parse ${round(timing.parse)} ms, layout ${round(timing.layout)} ms, graph ${round(timing.graph)} ms, ` +
    `ready at ${round(timing.ready)} ms, DOM interactive at ${round(timing.domInteractive)} ms, loaded at ` +
    `${round(timing.loaded)} ms, drawn and free for input at ${round(timing.interactive)} ms (since navigation)`);
  // The page's own clock, from the navigation's start (the file read included): drawn and free
  // for input within 3 s, a click on a state answered within 0.3 s. The WebDriver round trips
  // (the wall times above) add to it but are no part of the page.
  const click = timing.lastClick || { event: NaN, answered: NaN };
  console.log(`3,000-state page: the click came at ${round(click.event)} ms and was answered at ${round(click.answered)} ms`);
  check(big.graph.nodes.length >= 3000 && timing.interactive < 3000,
    `the ${big.graph.nodes.length}-state page is drawn and free for input ${round(timing.interactive)} ms after its navigation started (< 3000 ms)`);
  check(selected && selected.id === target && click.answered - click.event < 300,
    `a click on state ${target} selects it in ${round(click.answered - click.event)} ms (< 300 ms)`);
  const z0 = await run('return window.cfverifyViewer.graph.zoom();');
  await t.wheelAt(t.centre(await t.nodeBox(target)), -240);
  await sleep(100);
  const z1 = await run('return window.cfverifyViewer.graph.zoom();');
  check(z1 > z0, `the 3,000-state graph zooms with the wheel (${z0.toFixed(3)} -> ${z1.toFixed(3)})`);
}

async function main() {
  const generator = arg('--page-generator');
  generated = arg('--generated-page') ? resolve(arg('--generated-page')) : null;
  if (generated && !existsSync(generated)) { console.error(`browser_test: no ${generated}`); return 2; }
  const out = resolve(arg('--out') || join(tmpdir(), 'cfverify-viewer-browser-test'));
  if (!generator) { console.error('usage: browser_test.mjs --page-generator EXE --out DIR'); return 2; }
  const chromium = which([process.env.CHROMIUM, 'chromium', 'chromium-browser']);
  const chromedriver = which([process.env.CHROMEDRIVER, 'chromedriver']);
  if (!chromium || !chromedriver) {
    console.log(`browser_test: SKIPPED: ${!chromium ? 'chromium' : 'chromedriver'} not installed ` +
      '(Debian packages chromium and chromium-driver; scripts/install-deps.sh installs them)');
    return SKIP;
  }
  rmSync(out, { recursive: true, force: true });
  mkdirSync(out, { recursive: true });
  const gen = spawnSync(generator, [out], { encoding: 'utf8' });
  if (gen.status !== 0) fail(`page generator: ${gen.stderr || gen.error}`);
  const page = join(out, 'viewer.html');
  if (!existsSync(page)) fail(`the generator wrote no ${page}`);
  const planPage = join(out, 'plan_viewer.html');
  if (!existsSync(planPage)) fail(`the generator wrote no ${planPage}`);

  const port = await freePort();
  const driver = spawn(chromedriver, [`--port=${port}`], { stdio: ['ignore', 'pipe', 'pipe'] });
  let driverLog = '';
  driver.stdout.on('data', (d) => { driverLog += d; });
  driver.stderr.on('data', (d) => { driverLog += d; });
  const profile = mkdtempSync(join(tmpdir(), 'cfverify-chromium-'));
  let session = null;
  try {
    for (let i = 0; ; ++i) {
      try { const s = await request(port, 'GET', '/status'); if (s.ready) break; } catch (e) { /* starting */ }
      if (i > 100) fail(`chromedriver did not start: ${driverLog}`);
      await sleep(100);
    }
    const caps = {
      capabilities: { alwaysMatch: {
        browserName: 'chrome',
        'goog:chromeOptions': {
          binary: chromium,
          args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-background-networking',
            '--disable-component-update', '--no-first-run', `--user-data-dir=${profile}`,
            '--window-size=1400,900', '--hide-scrollbars', '--force-device-scale-factor=1'],
        },
        'goog:loggingPrefs': { browser: 'ALL' },
      } },
    };
    session = (await request(port, 'POST', '/session', caps)).sessionId;
    const s = (path) => `/session/${session}${path}`;
    const run = (script, args = []) => request(port, 'POST', s('/execute/sync'), { script, args });
    const find = async (css) => {
      const e = await request(port, 'POST', s('/element'), { using: 'css selector', value: css });
      return Object.values(e)[0];
    };
    const click = async (css) => request(port, 'POST', s(`/element/${await find(css)}/click`), {});
    // Real pointer input at viewport coordinates (CSS px): the graph is a canvas.
    const pointer = (actions) => request(port, 'POST', s('/actions'), { actions: [{ type: 'pointer', id: 'mouse',
      parameters: { pointerType: 'mouse' }, actions }] });
    const moveTo = (p) => pointer([{ type: 'pointerMove', duration: 0, x: Math.round(p.x), y: Math.round(p.y),
      origin: 'viewport' }]);
    const clickAt = (p) => pointer([{ type: 'pointerMove', duration: 0, x: Math.round(p.x), y: Math.round(p.y),
      origin: 'viewport' }, { type: 'pointerDown', button: 0 }, { type: 'pointerUp', button: 0 }]);
    const wheelAt = (p, deltaY) => request(port, 'POST', s('/actions'), { actions: [{ type: 'wheel', id: 'wheel',
      actions: [{ type: 'scroll', x: Math.round(p.x), y: Math.round(p.y), deltaX: 0, deltaY, duration: 0,
        origin: 'viewport' }] }] });
    const nodeBox = (id) => run('return window.cfverifyViewer.graph.nodeBox(arguments[0]);', [id]);
    const centre = (b) => ({ x: b.x + b.width / 2, y: b.y + b.height / 2 });
    const clickNode = async (id) => clickAt(centre(await nodeBox(id)));
    const clickArc = async (index) => clickAt(await run('return window.cfverifyViewer.graph.arcPoint(arguments[0]);', [index]));
    const typeInto = async (css, text) => request(port, 'POST', s(`/element/${await find(css)}/value`), { text });
    const screenshot = async (name) => {
      const png = Buffer.from(await request(port, 'GET', s('/screenshot')), 'base64');
      writeFileSync(join(out, name), png);
      return decodePng(png);
    };
    const rects = () => run(`const r = (id) => { const b = document.getElementById(id).getBoundingClientRect();
        const d = window.devicePixelRatio || 1; return {x: b.x * d, y: b.y * d, width: b.width * d, height: b.height * d}; };
      return {graph: r('graph'), scene: r('scene')};`);
    // What the 3-D view draws, without the boxes over it (the canvas keeps its drawing buffer).
    const canvasImage = async () => decodePng(Buffer.from((await run(
      "return document.getElementById('scene').toDataURL('image/png');")).split(',')[1], 'base64'));
    // The rows name each configuration's origin and whether it was reached (test_scene.h).
    const rowsAsExpected = (rows) => /^0: own - reached$/.test(rows[0].text) &&
      /^1: sample 2 - not reached$/.test(rows[1].text) &&
      /^2: end of arc 0 -> 1 - reached$/.test(rows[2].text);
    const logs = [];
    const readLog = async () => {
      const entries = await request(port, 'POST', s('/se/log'), { type: 'browser' });
      logs.push(...entries);
    };

    const open = async (file) => {
      await request(port, 'POST', s('/url'), { url: pathToFileURL(file).href });
      for (let i = 0; ; ++i) {
        const state = await run(`const v = window.cfverifyViewer;
          return {ready: document.body.dataset.ready === '1', errors: v ? v.errors : ['no viewer object']};`);
        if (state.errors.length) fail(`the page reported errors: ${state.errors.join('; ')}`);
        if (state.ready) break;
        if (i > 200) fail('the page did not become ready within 20 s');
        await sleep(100);
      }
    };
    await open(page);
    const areas = await rects();
    const checks = [];
    const check = (ok, what) => { checks.push({ ok, what }); console.log(`${ok ? 'ok  ' : 'FAIL'} ${what}`); };

    // 1. A node: the robot in that state.
    await clickNode(1);
    const afterNode = await run('return window.cfverifyViewer.selection;');
    check(afterNode && afterNode.kind === 'node' && afterNode.id === 1, `click on node 1 selected it (${JSON.stringify(afterNode)})`);
    await sleep(300);
    const nodeShot = await screenshot('node.png');
    const graphStats = analyse(nodeShot, areas.graph);
    const sceneStats = analyse(nodeShot, areas.scene);
    console.log(`graph area: ${JSON.stringify(graphStats)}`);
    console.log(`scene area: ${JSON.stringify(sceneStats)}`);
    check(graphStats.differing > 0.01 && graphStats.distinct > 20, 'the graph area is not blank');
    check(graphStats.blue > 500 && graphStats.red > 50, 'the graph shows reachable (blue) and infeasible (red) elements');
    check(sceneStats.differing > 0.05 && sceneStats.distinct > 200, 'the scene area is not blank');
    check(sceneStats.orange > 2000, 'the scene shows the robot (its orange links)');
    check(sceneStats.blue > 100, 'the scene shows A (blue)');
    check(sceneStats.red > 20, 'the scene shows contact points and normals (red)');

    // 1b. The node's configurations: a list with origins and reached flags; a click on one
    // poses the robot and A there (what the canvas shows changes, not only the text).
    const list = await run(`return [...document.querySelectorAll('#configs .config')].map((e) =>
      ({k: e.dataset.config, text: e.textContent, visible: e.offsetParent !== null}));`);
    console.log(`configurations of node 1: ${JSON.stringify(list.map((r) => r.text))}`);
    check(list.length === 3 && list.every((r) => r.visible) && rowsAsExpected(list),
      'node 1 lists its 3 configurations with origin and reached flag');
    const canvasBefore = await canvasImage();
    const poseBefore = await run("return window.cfverifyViewer.bodyPose('A');");
    await click('[data-config="2"]');
    await sleep(200);
    const afterConfig = await run(`const v = window.cfverifyViewer;
      const d = JSON.parse(document.getElementById('cfverify-data').textContent);
      return {selection: v.selection, configuration: v.configuration, pose: v.bodyPose('A'),
              link: v.bodyPose('link_2'), expected: d.states['1'].configurations[2].bodies,
              info: document.getElementById('info').textContent,
              selected: [...document.querySelectorAll('#configs .config.selected')].map((e) => e.dataset.config)};`);
    check(afterConfig.configuration === 2 && afterConfig.selection.id === 1 &&
      afterConfig.selected.length === 1 && afterConfig.selected[0] === '2',
      `click on configuration 2 selected it (${JSON.stringify({ c: afterConfig.configuration, s: afterConfig.selected })})`);
    const near = (p, q) => Array.isArray(p) && Array.isArray(q) && p.length === 7 && q.length === 7 &&
      p.every((x, i) => Math.abs(x - q[i]) < 1e-6);
    check(near(afterConfig.pose, afterConfig.expected.A) && near(afterConfig.link, afterConfig.expected.link_2),
      `A and link_2 are drawn at configuration 2's poses (A at ${JSON.stringify(afterConfig.pose)})`);
    const shift = Math.hypot(...[0, 1, 2].map((i) => afterConfig.pose[i] - poseBefore[i]));
    check(shift > 0.03, `A moved ${(100 * shift).toFixed(1)} cm from configuration 0 to 2`);
    check(/configuration 2 of 3/.test(afterConfig.info) && /end of arc 0 -> 1/.test(afterConfig.info),
      'the info box names configuration 2 and where it comes from');
    const canvasAfter = await canvasImage();
    const configMoved = changedShare(canvasBefore, canvasAfter,
      { x: 0, y: 0, width: canvasAfter.width, height: canvasAfter.height });
    check(configMoved > 0.002, `the 3-D view changed with the configuration (${(100 * configMoved).toFixed(2)} % of the canvas)`);
    await screenshot('configuration.png');
    await click('[data-config="0"]');
    const back = await run("return window.cfverifyViewer.bodyPose('A');");
    check(near(back, poseBefore), 'configuration 0 puts A back at the state\'s pose');
    // The other configurations as ghosts of A in the 3-D view: a click on one shows it.
    const ghosts = await run('return window.cfverifyViewer.ghostCount();');
    check(ghosts === 2, `the 3-D view draws a ghost of A at each other configuration (${ghosts} of 2)`);
    await clickAt(await run('return window.cfverifyViewer.ghostPoint(2);'));
    await sleep(100);
    const byGhost = await run(`const v = window.cfverifyViewer; return {configuration: v.configuration, pose: v.bodyPose('A'),
      ghosts: v.ghostCount(), selected: [...document.querySelectorAll('#configs .config.selected')].map((e) => e.dataset.config)};`);
    check(byGhost.configuration === 2 && near(byGhost.pose, afterConfig.expected.A) && byGhost.selected[0] === '2' &&
      byGhost.ghosts === 2, `a click on the ghost of configuration 2 shows it (configuration ${byGhost.configuration})`);

    // An infeasible node: A alone at its configuration, the robot as a ghost.
    await clickNode(3);
    const ghost = await run(`return {selection: window.cfverifyViewer.selection,
      info: document.getElementById('info').textContent,
      configs: getComputedStyle(document.getElementById('configs')).display};`);
    check(ghost.selection.id === 3 && /infeasible/.test(ghost.info) && /no joint vector/.test(ghost.info),
      'the infeasible node shows its reason and A alone');
    check(ghost.configs === 'none', 'the infeasible node lists no configurations');

    // 2. A feasible arc: its witness motion plays with the slider.
    await clickArc(0);
    const afterArc = await run(`const v = window.cfverifyViewer;
      return {selection: v.selection, slider: !document.getElementById('slider').disabled,
              max: Number(document.getElementById('slider').max),
              info: document.getElementById('info').textContent};`);
    check(afterArc.selection && afterArc.selection.kind === 'arc' && afterArc.selection.index === 0 &&
      afterArc.slider && afterArc.max > 10, `click on arc 0 -> 1 loaded its motion (${JSON.stringify(afterArc.selection)}, ${afterArc.max})`);
    check(/starts at configuration 0 of node 0 \(own/.test(afterArc.info) &&
      /ends at configuration 2 of node 1 \(end of arc 0 -> 1, reached\)/.test(afterArc.info),
      `the arc names the configurations it joins (${afterArc.info.split('\n').filter((l) => /configuration/.test(l)).join('; ')})`);
    const nodeCanvas = canvasBefore;
    let frame = 0;
    for (let i = 0; i < 300 && frame < afterArc.max; ++i) {
      await sleep(100);
      frame = await run('return window.cfverifyViewer.frame;');
    }
    check(frame === afterArc.max, `the motion played to its last frame (${frame} of ${afterArc.max})`);
    const arcShot = await screenshot('arc.png');
    const arcScene = analyse(arcShot, areas.scene);
    check(arcScene.orange > 2000 && arcScene.differing > 0.05, 'the scene still renders at the end of the motion');
    const arcCanvas = await canvasImage();
    const moved = changedShare(nodeCanvas, arcCanvas, { x: 0, y: 0, width: arcCanvas.width, height: arcCanvas.height });
    check(moved > 0.002, `the robot moved between the node and the motion's end (${(100 * moved).toFixed(2)} % of the canvas changed)`);

    // 3. The infeasible arc and the slider.
    await clickArc(1);
    const infeasible = await run(`return {selection: window.cfverifyViewer.selection,
      slider: document.getElementById('slider').disabled, info: document.getElementById('info').textContent};`);
    check(infeasible.selection.index === 1 && infeasible.slider && /infeasible/.test(infeasible.info),
      'the infeasible arc shows its reason and no motion');
    // The picture for the docs: the first arc's motion at its first frame (four contacts),
    // the pointer moved off the graph so that no tooltip covers it.
    await clickArc(0);
    await run('window.cfverifyViewer.stop(); window.cfverifyViewer.setFrame(0);');
    await request(port, 'POST', s('/actions'), { actions: [{ type: 'pointer', id: 'mouse',
      parameters: { pointerType: 'mouse' },
      actions: [{ type: 'pointerMove', duration: 0, x: 2, y: 2, origin: 'viewport' }] }] });
    await sleep(200);
    await screenshot('viewer.png');
    // The close-up of A and B, where the contacts are (the paper's Figs. 4 and 8).
    await click('#view-parts');
    await sleep(200);
    const closeUp = analyse(await screenshot('viewer-contacts.png'), areas.scene);
    check(closeUp.blue > 20000 && closeUp.red > 1000,
      `the close-up shows A (${closeUp.blue} blue pixels) and its contacts (${closeUp.red} red)`);

    const noPlan = await run(`return {display: getComputedStyle(document.getElementById('plan-panel')).display,
      plan: window.cfverifyViewer.plan};`);
    check(noPlan.display === 'none' && noPlan.plan === null, 'the page without a plan shows no Plan panel');
    const pageErrors = await run('return window.cfverifyViewer.errors;');
    check(pageErrors.length === 0, `the page caught no error (${pageErrors.join('; ')})`);

    // 4. The plan's page (viewer_test_page.cc: five segments over 8 s, the states 0 and 1, the
    // goal 1): the Plan panel plays it in real time.
    await open(planPage);
    const planState = () => run('return window.cfverifyViewer.plan;');
    const segmentLabel = () => run("return document.getElementById('plan-segment').textContent;");
    const panel = await run(`const p = document.getElementById('plan-panel');
      const d = JSON.parse(document.getElementById('cfverify-data').textContent).plan;
      const g = window.cfverifyViewer.graph;
      return {display: getComputedStyle(p).display, visible: p.offsetParent !== null, data: {states: d.states,
        goal: d.goal, duration: d.duration, segments: d.segments.length},
        chips: [...document.querySelectorAll('#plan-segments .segment')].map((e) => e.textContent),
        passed: g.shownStates('plan-state'), goals: g.shownStates('plan-goal'),
        goalText: g.label(1),
        arcs: g.shownArcs('plan-arc'),
        max: Number(document.getElementById('plan-slider').max), plan: window.cfverifyViewer.plan,
        text: document.getElementById('plan-segment').textContent,
        selection: window.cfverifyViewer.selection};`);
    console.log(`plan panel: ${JSON.stringify({ chips: panel.chips, passed: panel.passed, arcs: panel.arcs })}`);
    check(panel.display !== 'none' && panel.visible && panel.data.segments === 5 && panel.chips.length === 5 &&
      panel.chips[2] === '#2 compliant', 'the plan page shows the Plan panel with its 5 segments');
    check(JSON.stringify(panel.passed) === '[0,1]' && JSON.stringify(panel.goals) === '[1]' &&
      /\(goal\)/.test(panel.goalText) && JSON.stringify(panel.data.states) === '[0,1]' && panel.data.goal === 1,
      `the graph marks the states the plan passes and its goal (${panel.passed}; goal ${panel.goals})`);
    check(JSON.stringify(panel.arcs) === '[0]', 'the graph marks the arc the plan runs (0 -> 1)');
    check(Math.abs(panel.max - panel.data.duration) < 1e-9 && Math.abs(panel.data.duration - 8) < 1e-9,
      `the time slider spans the plan's 8 s (max ${panel.max})`);
    check(panel.selection.kind === 'plan' && panel.plan.t === 0 && panel.plan.segment === 0 &&
      panel.plan.contacts === 0 && /^segment #0 of 5: free, approach/.test(panel.text),
      `the plan opens at its start, in its free approach (${panel.text.split('\n')[0]})`);

    // Play: the time runs with the clock and the robot moves.
    const matrixBefore = await run("return window.cfverifyViewer.bodyMatrix('link_2');");
    const canvasPlanStart = await canvasImage();
    const wall0 = Date.now();
    await click('#plan-play');
    await sleep(1200);
    const playing = await run(`const v = window.cfverifyViewer; return {plan: v.plan,
      matrix: v.bodyMatrix('link_2'), button: document.getElementById('plan-play').textContent};`);
    const wall1 = Date.now();
    check(playing.plan.playing && playing.button === 'Pause' && playing.plan.t > 0.5 &&
      playing.plan.t <= (wall1 - wall0) / 1000 + 0.05,
      `Play runs the plan in real time (${playing.plan.t.toFixed(3)} s of plan in ${wall1 - wall0} ms)`);
    const matrixMoved = Math.max(...matrixBefore.map((x, i) => Math.abs(x - playing.matrix[i])));
    check(matrixMoved > 1e-3, `link_2's world matrix changed while playing (by up to ${matrixMoved.toFixed(4)})`);
    const playedShare = changedShare(canvasPlanStart, await canvasImage(),
      { x: 0, y: 0, width: canvasPlanStart.width, height: canvasPlanStart.height });
    check(playedShare > 0.002, `the 3-D view changed while playing (${(100 * playedShare).toFixed(2)} % of the canvas)`);
    await click('#plan-play');
    const paused = await planState();
    await sleep(300);
    const stillPaused = await planState();
    check(!paused.playing && stillPaused.t === paused.t,
      `Pause stops the time (${paused.t.toFixed(3)} s, segment ${paused.segment})`);

    // The slider, clicked in its middle (4 s), from the free approach (segment 0's button): the
    // compliant segment that slides A on B, with its four contacts drawn.
    await click('[data-segment="0"]');
    const freeText = await segmentLabel();
    const atZero = await planState();
    check(atZero.t === 0 && atZero.segment === 0 && /^segment #0 of 5: free/.test(freeText),
      'segment 0\'s button goes back to the start');
    await click('#plan-slider');
    await sleep(200);
    const slid = await planState();
    const compliantText = await segmentLabel();
    const drawn = await run('return window.cfverifyViewer.contactCount();');
    console.log(`slider: ${JSON.stringify(slid)}; ${compliantText.split('\n')[0]}`);
    check(Math.abs(slid.t - 4) < 0.3 && slid.segment === 2 && slid.kind === 'compliant',
      `clicking the slider's middle goes to ${slid.t.toFixed(3)} s, compliant segment ${slid.segment}`);
    check(compliantText !== freeText && /^segment #2 of 5: compliant, join, state 0/.test(compliantText) &&
      /keeps \{face-face/.test(compliantText), 'the segment text names the compliant segment, its source, CF and why');
    check(slid.contacts === 4 && drawn === 4, `the compliant segment's contacts are drawn (${slid.contacts} in the data, ${drawn} drawn)`);
    const planShot = analyse(await canvasImage(), { x: 0, y: 0, width: 1e6, height: 1e6 });
    check(planShot.red > 20 && planShot.orange > 2000, `the 3-D view shows the robot and the contacts (${planShot.red} red pixels)`);
    await screenshot('plan.png');

    // A segment's button goes to its start; a free segment draws no contacts.
    await click('[data-segment="4"]');
    const atFour = await planState();
    await click('#plan-next');
    await click('#plan-next');
    const inFour = await planState();
    check(atFour.segment === 4 && Math.abs(atFour.t - 7) < 1e-6 && inFour.segment === 4 && inFour.kind === 'free' &&
      inFour.contacts === 0 && inFour.t > atFour.t,
      `segment 4's button and the frame steps show the free segment without contacts (${inFour.t.toFixed(3)} s)`);

    // 5x: five plan seconds a second.
    await click('[data-segment="0"]');
    await click('[data-speed="5"]');
    const fast0 = Date.now();
    await click('#plan-play');
    await sleep(600);
    const fast = await planState();
    const fast1 = Date.now();
    if (fast.playing) await click('#plan-play');
    check(fast.speed === 5 && fast.t > 2.5 * 0.6 && fast.t <= 5 * (fast1 - fast0) / 1000 + 0.1,
      `at 5x the plan runs faster (${fast.t.toFixed(3)} s of plan in ${fast1 - fast0} ms)`);
    await click('[data-speed="1"]');

    // The graph still works: a node, then the plan again.
    await clickNode(1);
    const nodeOnPlan = await run(`return {selection: window.cfverifyViewer.selection, plan: window.cfverifyViewer.plan,
      info: document.getElementById('info').textContent};`);
    check(nodeOnPlan.selection.kind === 'node' && nodeOnPlan.selection.id === 1 && !nodeOnPlan.plan.playing &&
      /^node 1/.test(nodeOnPlan.info), 'a node click on the plan page shows the node');
    await click('#plan-play');
    const backToPlan = await run('return window.cfverifyViewer.selection;');
    await click('#plan-play');
    check(backToPlan.kind === 'plan', 'Play shows the plan again');
    const planErrors = await run('return window.cfverifyViewer.errors;');
    check(planErrors.length === 0, `the plan page caught no error (${planErrors.join('; ')})`);

    if (generated) {
      await generatedPage(generated, { run, open, check, click, clickAt, clickNode, moveTo, wheelAt, nodeBox, centre,
        typeInto, screenshot, canvasImage, rects });
      await largePage(generated, out, { run, check, clickNode, wheelAt, nodeBox, centre, s,
        request: (method, path, body) => request(port, method, path, body) });
    }

    await readLog();
    const errors = logs.filter((e) => e.level === 'SEVERE');
    for (const e of logs) console.log(`browser log ${e.level}: ${e.message}`);
    check(errors.length === 0, `the browser logged no error on either page (${errors.length} SEVERE entries)`);

    const failed = checks.filter((c) => !c.ok);
    console.log(`${checks.length - failed.length} passed, ${failed.length} failed`);
    console.log(`screenshots: ${out}/node.png, configuration.png, arc.png, viewer.png, viewer-contacts.png, plan.png`);
    return failed.length ? 1 : 0;
  } finally {
    if (session) await request(port, 'DELETE', `/session/${session}`).catch(() => {});
    driver.kill('SIGTERM');
    rmSync(profile, { recursive: true, force: true });
  }
}

main().then((code) => process.exit(code), (e) => {
  console.error(`browser_test: ${e.stack || e}`);
  process.exit(1);
});
