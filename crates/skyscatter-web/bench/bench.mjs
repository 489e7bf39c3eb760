#!/usr/bin/env node
// Milliseconds per frame of the skyscatter web viewer against two WebGL skies, in one headless
// chromium (the same flags for all): three.js's `Sky` and @takram/three-atmosphere's
// `SkyMaterial`, the viewer twice: a static view, and with the sun rising 0.1° per frame
// (`viewer_sun`, `?sunstep=0.1`: every frame rebuilds the tables that depend on the sun). Prints
// the medians and the ratios to Sky and takram, and writes them as JSON (--out FILE).
//
//   node crates/skyscatter-web/bench/bench.mjs [--frames 10] [--warmup 2] [--width 1280]
//     [--height 720] [--rounds 1] [--out FILE] [--only viewer,viewer_sun,sky,takram]
//     [--viewer-query QUERY] [--timeout-min 60] [--shots DIR]
//
// A software rasteriser shares the machine's cores with whatever else runs there, and a shared
// machine's load comes and goes over minutes: one page measured a minute after another can be
// half again slower for nothing it did. `--rounds R` measures every page R times, the pages in
// turn within each round, and reports each page's median over the rounds and each ratio's median
// over the rounds' own ratios (pages measured minutes apart, not tens of minutes).
//
// The viewer times its own frames (`?bench=N`: submit to onSubmittedWorkDone, after its own
// warm-up); the WebGL pages (pages/peers.js) time render + a 1-pixel readPixels. Every page must
// show a picture that is neither black nor flat, or the run fails.

import http from 'node:http';
import { createReadStream, existsSync, statSync, mkdirSync, writeFileSync } from 'node:fs';
import { inflateSync } from 'node:zlib';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

const here = path.dirname(fileURLToPath(import.meta.url));
// The sun-moving case's step per frame. units: degrees of elevation.
const SUNSTEP = 0.1;

const USAGE = `usage: bench.mjs [--frames N] [--warmup K] [--width W] [--height H] [--rounds R] [--out FILE]
                [--only viewer,viewer_sun,sky,takram] [--viewer-query QUERY] [--timeout-min M] [--shots DIR]`;

function parseArgs(argv) {
  const o = {
    frames: 10, warmup: 2, width: 1280, height: 720, rounds: 1, out: null, only: ['sky', 'takram', 'viewer', 'viewer_sun'],
    viewerQuery: null,
    timeoutMin: 60, shots: null,
  };
  const ints = {
    '--frames': 'frames', '--warmup': 'warmup', '--width': 'width', '--height': 'height', '--rounds': 'rounds',
    '--timeout-min': 'timeoutMin',
  };
  for (let i = 0; i < argv.length; i++) {
    const a = argv[i];
    const [flag, inline] = a.includes('=') ? [a.slice(0, a.indexOf('=')), a.slice(a.indexOf('=') + 1)] : [a, null];
    const value = () => {
      const v = inline ?? argv[++i];
      if (v === undefined) throw new Error(`${flag} needs a value\n${USAGE}`);
      return v;
    };
    if (flag in ints) {
      const v = Number(value());
      if (!(flag === "--timeout-min" ? v > 0 : Number.isInteger(v) && v >= (flag === "--warmup" ? 0 : 1))) throw new Error(`${flag}: not a valid count\n${USAGE}`);
      o[ints[flag]] = v;
    } else if (flag === '--out') o.out = value();
    else if (flag === '--shots') o.shots = value();
    else if (flag === '--viewer-query') o.viewerQuery = value().replace(/^\?/, '');
    else if (flag === '--only') {
      o.only = value().split(',').filter(Boolean);
      const bad = o.only.filter((p) => !['viewer', 'viewer_sun', 'sky', 'takram'].includes(p));
      if (bad.length || !o.only.length) throw new Error(`--only: unknown peer ${bad.join(',')}\n${USAGE}`);
    } else if (flag === '-h' || flag === '--help') {
      console.log(USAGE);
      process.exit(0);
    } else throw new Error(`unknown argument ${a}\n${USAGE}`);
  }
  // The viewer's view matched to the WebGL pages': sun 60° up in the south, looking south 20°
  // up, 60° vertical field of view. The viewer's `fov` is horizontal, three.js's vertical.
  if (o.viewerQuery === null) {
    const hfov = (2 * Math.atan(Math.tan(Math.PI / 6) * o.width / o.height) * 180) / Math.PI;
    o.viewerQuery = `preset=earth&sun_el=60&sun_az=180&view_el=20&view_az=180&fov=${hfov.toFixed(2)}`;
  }
  return o;
}

const log = (msg) => process.stderr.write(`bench: ${msg}\n`);

// A loopback server for the WebGL pages: the page, the bundle, and takram's precomputed tables
// straight from the npm package.
const MIME = { '.html': 'text/html', '.js': 'text/javascript', '.map': 'application/json', '.bin': 'application/octet-stream', '.exr': 'image/x-exr' };
const ROUTES = [
  ['/dist/', path.join(here, 'dist')],
  ['/takram-assets/', path.join(here, 'node_modules/@takram/three-atmosphere/assets')],
  ['/', path.join(here, 'pages')],
];
function startStatic() {
  const server = http.createServer((req, res) => {
    const url = new URL(req.url, 'http://localhost');
    let file = null;
    for (const [prefix, dir] of ROUTES) {
      if (!url.pathname.startsWith(prefix)) continue;
      const rel = decodeURIComponent(url.pathname.slice(prefix.length)) || 'index.html';
      const p = path.resolve(dir, rel);
      if (p.startsWith(dir + path.sep) && existsSync(p) && statSync(p).isFile()) file = p;
      break;
    }
    if (!file) {
      res.writeHead(404).end('not found');
      return;
    }
    res.writeHead(200, { 'content-type': MIME[path.extname(file)] || 'application/octet-stream', 'cache-control': 'no-store' });
    createReadStream(file).pipe(res);
  });
  return new Promise((resolve) => {
    server.listen(0, '127.0.0.1', () => resolve({ url: `http://127.0.0.1:${server.address().port}/`, stop: () => server.close() }));
  });
}

// Decode a chromium screenshot (8-bit RGB or RGBA PNG, not interlaced) to luminance statistics,
// without a PNG library.
function pngStats(buf) {
  if (buf.readUInt32BE(0) !== 0x89504e47) throw new Error('screenshot is not a PNG');
  let off = 8, width = 0, height = 0, depth = 0, ctype = 0, interlace = 0;
  const idat = [];
  while (off < buf.length) {
    const len = buf.readUInt32BE(off);
    const type = buf.toString('ascii', off + 4, off + 8);
    const data = buf.subarray(off + 8, off + 8 + len);
    if (type === 'IHDR') {
      width = data.readUInt32BE(0); height = data.readUInt32BE(4);
      depth = data[8]; ctype = data[9]; interlace = data[12];
    } else if (type === 'IDAT') idat.push(data);
    else if (type === 'IEND') break;
    off += 12 + len;
  }
  const bpp = { 2: 3, 6: 4 }[ctype];
  if (depth !== 8 || !bpp || interlace) throw new Error(`screenshot PNG format not handled (depth ${depth}, colour type ${ctype})`);
  const raw = inflateSync(Buffer.concat(idat));
  const stride = width * bpp;
  const img = Buffer.alloc(stride * height);
  for (let y = 0; y < height; y++) {
    const f = raw[y * (stride + 1)];
    const src = raw.subarray(y * (stride + 1) + 1, (y + 1) * (stride + 1));
    const row = img.subarray(y * stride, (y + 1) * stride);
    const up = y ? img.subarray((y - 1) * stride, y * stride) : Buffer.alloc(stride);
    for (let x = 0; x < stride; x++) {
      const a = x >= bpp ? row[x - bpp] : 0, b = up[x], c = x >= bpp ? up[x - bpp] : 0;
      let v = src[x];
      if (f === 1) v += a;
      else if (f === 2) v += b;
      else if (f === 3) v += (a + b) >> 1;
      else if (f === 4) {
        const p = a + b - c, pa = Math.abs(p - a), pb = Math.abs(p - b), pc = Math.abs(p - c);
        v += pa <= pb && pa <= pc ? a : pb <= pc ? b : c;
      }
      row[x] = v & 255;
    }
  }
  let sum = 0, sum2 = 0, lit = 0;
  const n = width * height;
  for (let i = 0; i < img.length; i += bpp) {
    const l = (img[i] + img[i + 1] + img[i + 2]) / 3;
    sum += l; sum2 += l * l;
    if (l > 4) lit++;
  }
  const mean = sum / n;
  return { width, height, mean, spread: Math.sqrt(Math.max(0, sum2 / n - mean * mean)), litFraction: lit / n };
}

// A sky: not black, not one flat colour.
function checkPicture(stats) {
  if (stats.mean < 8 || stats.litFraction < 0.2) return `the picture is black (mean ${stats.mean.toFixed(1)}/255, ${(100 * stats.litFraction).toFixed(0)}% lit)`;
  if (stats.spread < 2) return `the picture is flat (luminance spread ${stats.spread.toFixed(2)}/255)`;
  return null;
}

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));

// Poll the page (not waitForFunction's rAF polling, which would run inside the timed frames)
// until it reports a result or an error, printing progress now and then.
async function waitFor(page, name, { result, error, progress }, timeoutMs, errors) {
  const t0 = Date.now();
  let lastNote = t0, lastProgress = null;
  for (;;) {
    if (errors.page.length) throw new Error(`page error: ${errors.page[0]}`);
    const s = await page.evaluate(([r, e, p]) => ({ result: window[r], error: window[e], progress: p ? window[p] : undefined }), [result, error, progress]);
    if (s.error !== undefined) throw new Error(`page reports: ${String(s.error).split('\n')[0]}`);
    if (s.result !== undefined) return s.result;
    const now = Date.now();
    if (now - t0 > timeoutMs) throw new Error(`timed out after ${((now - t0) / 60000).toFixed(1)} min`);
    if ((s.progress !== undefined && s.progress !== lastProgress) || now - lastNote > 60_000) {
      log(`  ${name}: ${s.progress ?? 'running'} (${((now - t0) / 1000).toFixed(0)} s)`);
      lastNote = now;
      lastProgress = s.progress;
    }
    await sleep(1000);
  }
}

async function main() {
  const opt = parseArgs(process.argv.slice(2));
  const timeoutMs = opt.timeoutMin * 60_000;

  let browserMod;
  try {
    browserMod = await import('../tests/browser.mjs');
  } catch (e) {
    throw new Error(`cannot load ../tests/browser.mjs (${e.message}): run npm ci --prefix crates/skyscatter-web/tests`);
  }
  const { launch, startServer, WEBGPU_ARGS } = browserMod;

  const needWebgl = opt.only.some((p) => !p.startsWith('viewer'));
  if (needWebgl) {
    const { bundle } = await import('./bundle.mjs');
    await bundle();
  }

  const servers = [];
  let browser;
  const results = {};
  // Per round, each page's median frame time. units: ms.
  const rounds = [];
  const failures = [];
  const consoleErrors = {};
  try {
    const peersServer = needWebgl ? await startStatic() : null;
    if (peersServer) servers.push(peersServer);
    const viewerServer = opt.only.some((p) => p.startsWith('viewer')) ? await startServer() : null;
    if (viewerServer) servers.push(viewerServer);
    browser = await launch(WEBGPU_ARGS);
    log(`chromium ${browser.version()}, ${opt.width}×${opt.height}, ${opt.frames} frames, ${opt.rounds} round(s)`);

    const peers = {
      sky: {
        label: 'three.js Sky',
        url: () => `${peersServer.url}?peer=sky&frames=${opt.frames}&warmup=${opt.warmup}&width=${opt.width}&height=${opt.height}`,
        keys: { result: '__peerBench', error: '__peerError', progress: '__peerProgress' },
      },
      takram: {
        label: '@takram/three-atmosphere SkyMaterial',
        url: () => `${peersServer.url}?peer=takram&frames=${opt.frames}&warmup=${opt.warmup}&width=${opt.width}&height=${opt.height}`,
        keys: { result: '__peerBench', error: '__peerError', progress: '__peerProgress' },
      },
      viewer: {
        label: 'skyscatter web viewer',
        url: () => `${viewerServer.url}?bench=${opt.frames}${opt.viewerQuery ? `&${opt.viewerQuery}` : ''}`,
        keys: { result: '__skyscatterBench', error: '__skyscatterUnsupported' },
      },
      viewer_sun: {
        label: 'skyscatter web viewer, sun rising 0.1° per frame',
        url: () => `${viewerServer.url}?bench=${opt.frames}&sunstep=${SUNSTEP}${opt.viewerQuery ? `&${opt.viewerQuery}` : ''}`,
        keys: { result: '__skyscatterBench', error: '__skyscatterUnsupported' },
      },
    };

    for (let round = 0; round < opt.rounds; round++) for (const name of opt.only) {
      const peer = peers[name];
      // Console errors of every round of the page in one list (any of them fails the run).
      const errors = { page: [], console: (consoleErrors[name] ??= []) };
      const t0 = Date.now();
      log(`${name}: start (${peer.label})${opt.rounds > 1 ? `, round ${round + 1} of ${opt.rounds}` : ''}`);
      // One page at a time, so that no other page competes for the rasteriser.
      const page = await browser.newPage({ viewport: { width: opt.width, height: opt.height }, deviceScaleFactor: 1 });
      page.setDefaultTimeout(timeoutMs);
      page.on('console', (m) => { if (m.type() === 'error') errors.console.push(m.text()); });
      page.on('pageerror', (e) => errors.page.push(String(e)));
      try {
        await page.goto(peer.url(), { timeout: timeoutMs });
        const r = await waitFor(page, name, peer.keys, timeoutMs, errors);
        if (errors.page.length) throw new Error(`page error: ${errors.page[0]}`);
        if (!(r.ms_per_frame_median > 0)) throw new Error(`no frame time in ${JSON.stringify(r)}`);
        if (r.width !== opt.width || r.height !== opt.height) throw new Error(`drew ${r.width}×${r.height}, not ${opt.width}×${opt.height}`);
        // Only the canvas counts: the viewer's control panel and frame-time label would pass for
        // a picture on their own, so everything else on the page is hidden first.
        await page.evaluate(() => {
          for (const el of document.body.children) if (el.tagName !== 'CANVAS') el.style.visibility = 'hidden';
        });
        const png = await page.locator('canvas').first().screenshot({ type: 'png', timeout: timeoutMs });
        if (opt.shots) {
          mkdirSync(opt.shots, { recursive: true });
          writeFileSync(path.join(opt.shots, `${name}.png`), png);
        }
        const shot = pngStats(png);
        const bad = checkPicture(shot);
        if (bad) throw new Error(bad);
        if (errors.console.length) throw new Error(`console error: ${errors.console[0]}`);
        (rounds[round] ??= {})[name] = r.ms_per_frame_median;
        results[name] = { ...r, screenshot: shot, wall_s: (Date.now() - t0) / 1000 };
        if (name === 'viewer') results[name].url_query = `bench=${opt.frames}&${opt.viewerQuery}`;
        if (name === 'viewer_sun') results[name].url_query = `bench=${opt.frames}&sunstep=${SUNSTEP}&${opt.viewerQuery}`;
        log(`${name}: done, ${r.ms_per_frame_median.toFixed(2)} ms/frame median of ${r.frames} (${((Date.now() - t0) / 1000).toFixed(0)} s)`);
      } catch (e) {
        failures.push(`${name}: ${e.message}`);
        log(`${name}: FAILED: ${e.message}`);
      } finally {
        await page.close().catch(() => {});
      }
    }
  } finally {
    await browser?.close().catch(() => {});
    for (const s of servers) s.stop();
  }

  const median = (v) => {
    const s = v.filter((x) => x > 0).sort((a, b) => a - b);
    if (!s.length) return null;
    const mid = s.length >> 1;
    return s.length % 2 ? s[mid] : 0.5 * (s[mid - 1] + s[mid]);
  };
  // Over the rounds: a page's medians, and the rounds' own ratios (each from pages measured in turn).
  const roundRatio = (r, a, b) => (r[a] && r[b] ? r[a] / r[b] : null);
  const ms = (n) => median(rounds.map((r) => r[n]));
  const ratio = (a, b) => median(rounds.map((r) => roundRatio(r, a, b)));
  for (const name of Object.keys(results)) results[name].rounds_ms = rounds.map((r) => r[name] ?? null);
  const report = {
    width: opt.width, height: opt.height, frames: opt.frames, warmup: opt.warmup, rounds: opt.rounds,
    // The viewer's warm-up count is its own (a constant in viewer.js), not --warmup.
    ms_per_frame_median: {
      viewer: ms('viewer') ?? null, viewer_sun: ms('viewer_sun') ?? null, sky: ms('sky') ?? null, takram: ms('takram') ?? null,
    },
    ratios: {
      viewer_over_sky: ratio('viewer', 'sky'), viewer_over_takram: ratio('viewer', 'takram'),
      viewer_sun_over_sky: ratio('viewer_sun', 'sky'),
    },
    goal: { viewer_over_sky_max: 1.0, viewer_over_takram_max: 0.5, viewer_sun_over_sky_max: 1.5 },
    peers: results,
    console_errors: consoleErrors,
    failures,
    date: new Date().toISOString(),
  };

  const fmt = (v) => (v == null ? '—' : `${v.toFixed(2)} ms`);
  const verdict = (r, max) => (r == null ? '' : r <= max ? `  (goal ≤ ${max.toFixed(1)}×: met)` : `  (goal ≤ ${max.toFixed(1)}×: not met)`);
  const over = opt.rounds > 1 ? `, medians of ${opt.rounds} rounds` : '';
  console.log(`ms per frame, median, ${opt.width}×${opt.height}, ${opt.frames} frames${over}:`);
  console.log(`  viewer  ${fmt(ms('viewer'))}${results.viewer ? `  [${results.viewer.adapter}; ${results.viewer.renderer}]` : ''}`);
  console.log(`  viewer, sun moving  ${fmt(ms('viewer_sun'))}`);
  console.log(`  sky     ${fmt(ms('sky'))}${results.sky ? `  [${results.sky.adapter}]` : ''}`);
  console.log(`  takram  ${fmt(ms('takram'))}${results.takram ? `  [${results.takram.adapter}]` : ''}`);
  const rs = report.ratios;
  if (rs.viewer_over_sky != null) console.log(`viewer/Sky    = ${rs.viewer_over_sky.toFixed(3)}×${verdict(rs.viewer_over_sky, 1.0)}`);
  if (rs.viewer_over_takram != null) console.log(`viewer/takram = ${rs.viewer_over_takram.toFixed(3)}×${verdict(rs.viewer_over_takram, 0.5)}`);
  if (rs.viewer_sun_over_sky != null) console.log(`viewer, sun moving/Sky = ${rs.viewer_sun_over_sky.toFixed(3)}×${verdict(rs.viewer_sun_over_sky, 1.5)}`);
  if (opt.rounds > 1) {
    const x = (r, a, b) => (roundRatio(r, a, b) == null ? '—' : `${roundRatio(r, a, b).toFixed(3)}×`);
    rounds.forEach((r, i) => console.log(`  round ${i + 1}: viewer/Sky ${x(r, 'viewer', 'sky')}, viewer/takram ${x(r, 'viewer', 'takram')}, sun moving/Sky ${x(r, 'viewer_sun', 'sky')}`));
  }

  if (opt.out) {
    mkdirSync(path.dirname(path.resolve(opt.out)), { recursive: true });
    writeFileSync(opt.out, `${JSON.stringify(report, null, 2)}\n`);
    log(`wrote ${opt.out}`);
  }
  if (failures.length) {
    for (const f of failures) console.error(`bench: error: ${f}`);
    process.exit(1);
  }
}

main().catch((e) => {
  console.error(`bench: error: ${e.message}`);
  process.exit(1);
});
