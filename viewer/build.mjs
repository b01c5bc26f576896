// Builds the viewer's page assets into OUTDIR (default dist/): viewer.js, the page's code and
// three.js bundled into one classic script (a file:// page cannot import modules from other
// files), and template.html, the page with the markers the C++ writer fills
// (<!--CFVERIFY_DATA--> and <!--CFVERIFY_SCRIPT-->). Needs `npm ci` first; no network.
//   node build.mjs [OUTDIR] [--page DATA.json]   (--page: also writes OUTDIR/viewer.html)
import { build } from 'esbuild';
import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { dirname, join, resolve } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const args = process.argv.slice(2);
const pageAt = args.indexOf('--page');
const pageData = pageAt >= 0 ? args.splice(pageAt, 2)[1] : null;
const outDir = resolve(args[0] || join(here, 'dist'));
mkdirSync(outDir, { recursive: true });

const result = await build({
  entryPoints: [join(here, 'src/main.js')],
  bundle: true,
  format: 'iife',
  minify: true,
  target: 'es2020',
  charset: 'ascii',
  legalComments: 'inline',
  write: false,
  logLevel: 'warning',
});
let script = result.outputFiles[0].text;
// The script is inlined in a <script> element: nothing in it may close or comment it out.
const bad = /<\/script|<!--/i.exec(script);
if (bad) {
  throw new Error(`viewer bundle contains '${bad[0]}' at ${bad.index}: it cannot be inlined`);
}
const template = readFileSync(join(here, 'src/template.html'), 'utf8');
for (const marker of ['<!--CFVERIFY_DATA-->', '<!--CFVERIFY_SCRIPT-->']) {
  if (template.split(marker).length !== 2) throw new Error(`template.html: ${marker} must occur once`);
}
writeFileSync(join(outDir, 'viewer.js'), script);
writeFileSync(join(outDir, 'template.html'), template);
if (pageData) {
  const json = readFileSync(pageData, 'utf8').replace(/</g, '\\u003c');
  const page = template.replace('<!--CFVERIFY_DATA-->',
    () => `<script type="application/json" id="cfverify-data">${json}</script>`)
    .replace('<!--CFVERIFY_SCRIPT-->', () => `<script>${script}</script>`);
  writeFileSync(join(outDir, 'viewer.html'), page);
}
console.log(`viewer: ${outDir}/viewer.js (${script.length} bytes), template.html`);
