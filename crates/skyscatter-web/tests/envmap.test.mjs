// The cube map of `skyscatter envmap` loaded as a three.js user loads it (the README's loader on
// KTX2Loader's parser: r187's KTX2Loader itself turns an uncompressed cube into a 2-D texture), with
// the rotation the README gives: a camera looking north must see the east on its right. The
// sun stands low in the east, so the brighter half of the picture says which way the map turned;
// without the rotation the same picture shows the west on the right, and the test says so too,
// so it cannot pass with the faces mislabelled in either direction.

import { test, before, after } from 'node:test';
import assert from 'node:assert/strict';
import { execFileSync } from 'node:child_process';
import { createServer } from 'node:http';
import { mkdtempSync, readFileSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { fileURLToPath } from 'node:url';
import path from 'node:path';
import { launch } from './browser.mjs';

const here = path.dirname(fileURLToPath(import.meta.url));
const root = path.resolve(here, '../../..');
const three = path.join(here, 'node_modules/three');
const W = 64, H = 32;

let dir, server, url, browser;

// Loopback only: the page, three.js' own modules, and the cube map.
function serve(files) {
  return new Promise((resolve) => {
    const s = createServer((req, res) => {
      const p = decodeURIComponent(new URL(req.url, 'http://x').pathname);
      let file = files[p];
      if (!file && p.startsWith('/three/')) {
        const f = path.normalize(path.join(three, p.slice('/three/'.length)));
        if (f.startsWith(three + path.sep)) file = f;
      }
      try {
        const body = readFileSync(file);
        const type = file.endsWith('.js') ? 'text/javascript' : file.endsWith('.html') ? 'text/html' : 'application/octet-stream';
        res.writeHead(200, { 'content-type': type });
        res.end(body);
      } catch {
        res.writeHead(404);
        res.end();
      }
    });
    s.listen(0, '127.0.0.1', () => resolve(s));
  });
}

const PAGE = `<!doctype html><html><body><canvas id="c" width="${W}" height="${H}"></canvas>
<script type="importmap">{"imports": {"three": "/three/build/three.module.js", "three/addons/": "/three/examples/jsm/"}}</script>
<script type="module">
import * as THREE from 'three';
import { read } from 'three/addons/libs/ktx-parse.module.js';
// The README's loader, verbatim: KTX2Loader's own parser, the faces' mip chains as a cube texture.
async function loadCubeKTX2(url) {
  const ktx = read(new Uint8Array(await (await fetch(url)).arrayBuffer()));
  const faces = [0, 1, 2, 3, 4, 5].map((face) => ({
    width: ktx.pixelWidth,
    height: ktx.pixelHeight,
    mipmaps: ktx.levels.map(({ levelData }, m) => {
      const size = Math.max(1, ktx.pixelWidth >> m), bytes = levelData.byteLength / 6;
      const data = new Uint16Array(levelData.buffer, levelData.byteOffset + face * bytes, bytes / 2);
      return { data, width: size, height: size };
    }),
  }));
  const texture = new THREE.CompressedCubeTexture(faces, THREE.RGBAFormat, THREE.HalfFloatType);
  texture.minFilter = ktx.levels.length > 1 ? THREE.LinearMipmapLinearFilter : THREE.LinearFilter;
  texture.generateMipmaps = false;
  texture.colorSpace = THREE.LinearSRGBColorSpace;
  texture.needsUpdate = true;
  return texture;
}
const renderer = new THREE.WebGLRenderer({ canvas: document.getElementById('c'), preserveDrawingBuffer: true });
renderer.outputColorSpace = THREE.LinearSRGBColorSpace;
const texture = await loadCubeKTX2('/sky.ktx2');
// A camera at the origin looking north (−z), east (+x) on its right, 10° above the horizon.
const camera = new THREE.PerspectiveCamera(90, ${W} / ${H}, 0.1, 10);
camera.lookAt(0, Math.tan(10 * Math.PI / 180), -1);
window.halves = (rotationY, scale) => {
  const scene = new THREE.Scene();
  scene.background = texture;
  scene.backgroundRotation.y = rotationY;
  scene.backgroundIntensity = scale;
  renderer.render(scene, camera);
  const gl = renderer.getContext();
  const px = new Uint8Array(${W} * ${H} * 4);
  gl.readPixels(0, 0, ${W}, ${H}, gl.RGBA, gl.UNSIGNED_BYTE, px);
  let left = 0, right = 0;
  for (let y = 0; y < ${H}; y++) for (let x = 0; x < ${W}; x++) {
    const k = (y * ${W} + x) * 4, v = px[k] + px[k + 1] + px[k + 2];
    if (x < ${W} / 2) left += v; else right += v;
  }
  return { left, right, isCube: texture.isCubeTexture === true, mips: texture.image[0].mipmaps.length };
};
window.ready = true;
</script></body></html>`;

before(async () => {
  dir = mkdtempSync(path.join(tmpdir(), 'skyscatter-envmap-'));
  const bin = process.env.SKYSCATTER || path.join(root, 'target/release/skyscatter');
  const ktx2 = path.join(dir, 'sky.ktx2');
  // Sun 5° up in the east (azimuth 90°): its aureole makes the east the bright side.
  execFileSync(bin, ['envmap', '-o', ktx2, '--size', '32', '--samples', '64', '--spectral', '6',
    '--sun-elevation', '5', '--sun-azimuth', '90', '--quiet']);
  const page = path.join(dir, 'index.html');
  (await import('node:fs')).writeFileSync(page, PAGE);
  server = await serve({ '/': page, '/sky.ktx2': ktx2 });
  url = `http://127.0.0.1:${server.address().port}/`;
  browser = await launch();
});

after(async () => {
  await browser?.close();
  server?.close();
  if (dir) rmSync(dir, { recursive: true, force: true });
});

test('three.js loads the cube map and, turned by π about y, keeps the east on the right of north', async () => {
  const page = await browser.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));
  await page.goto(url);
  await page.waitForFunction(() => window.ready === true || undefined, null, { timeout: 120_000 }).catch(() => {});
  assert.deepEqual(errors, [], 'page errors');
  // Texels are cd/m² (thousands by day): scale them into the 8-bit canvas.
  const scale = 1 / 20000;
  const turned = await page.evaluate((s) => window.halves(Math.PI, s), scale);
  assert.equal(turned.isCube, true, `a cube texture: ${JSON.stringify(turned)}`);
  assert.equal(turned.mips, 6, 'the full mip chain of a 32² face');
  assert.ok(turned.left + turned.right > 0, 'a black picture');
  assert.ok(turned.right > 1.2 * turned.left, `east (right) ${turned.right} not brighter than west (left) ${turned.left}`);
  const unturned = await page.evaluate((s) => window.halves(0, s), scale);
  assert.ok(unturned.left > 1.2 * unturned.right, `without the rotation the east should be on the left: ${JSON.stringify(unturned)}`);
});
