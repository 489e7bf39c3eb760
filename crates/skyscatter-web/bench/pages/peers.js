// The two WebGL peers of the benchmark, one per page load: `?peer=sky` is three.js's `Sky`,
// `?peer=takram` is @takram/three-atmosphere's `SkyMaterial`. Query: frames, warmup, width,
// height. The result lands in `window.__peerBench` (or `window.__peerError`), the same shape as
// the viewer's `window.__skyscatterBench`.
//
// Each timed frame is one render followed by a 1-pixel readPixels from the canvas: readPixels
// cannot return before every command that draws into that framebuffer has run, so the interval
// covers the whole frame's GPU work, as the viewer's submit-to-onSubmittedWorkDone does. The
// camera, sun and textures never change between frames.

import * as THREE from 'three';
import { Sky } from 'three/examples/jsm/objects/Sky.js';
import { SkyMaterial, PrecomputedTexturesLoader } from '@takram/three-atmosphere';
import { Ellipsoid, Geodetic } from '@takram/three-geospatial';
import { EffectComposer, RenderPass, EffectPass, ToneMappingEffect, ToneMappingMode } from 'postprocessing';

const params = new URLSearchParams(location.search);
const peer = params.get('peer');
const FRAMES = Math.max(1, parseInt(params.get('frames'), 10) || 10);
const WARMUP = Math.max(0, parseInt(params.get('warmup') ?? '2', 10) || 0);
const WIDTH = parseInt(params.get('width'), 10) || 1280;
const HEIGHT = parseInt(params.get('height'), 10) || 720;

// One view for both peers, close to the viewer's: the sun 60° up in the south, the camera
// looking south 20° above the horizon with a 60° vertical field of view.
const SUN_EL = 60, SUN_AZ = 180, VIEW_EL = 20, VIEW_AZ = 180, FOV = 60;
const rad = (d) => (d * Math.PI) / 180;

function median(xs) {
  const s = [...xs].sort((a, b) => a - b);
  const m = s.length >> 1;
  return s.length % 2 ? s[m] : 0.5 * (s[m - 1] + s[m]);
}

function makeRenderer() {
  const canvas = document.createElement('canvas');
  document.body.append(canvas);
  // No antialiasing (the viewer has none); the default drawing buffer is RGBA8.
  const renderer = new THREE.WebGLRenderer({ canvas, antialias: false, powerPreference: 'high-performance' });
  renderer.setPixelRatio(1);
  renderer.setSize(WIDTH, HEIGHT);
  return renderer;
}

function rendererInfo(gl) {
  const ext = gl.getExtension('WEBGL_debug_renderer_info');
  const vendor = gl.getParameter(ext ? ext.UNMASKED_VENDOR_WEBGL : gl.VENDOR);
  const name = gl.getParameter(ext ? ext.UNMASKED_RENDERER_WEBGL : gl.RENDERER);
  return `${vendor} ${name} (${gl.getParameter(gl.VERSION)})`;
}

// A unit direction from elevation and azimuth (degrees; azimuth from north towards east) in a
// frame given by its east, north and up vectors.
function direction(el, az, east, north, up) {
  const e = rad(el), a = rad(az);
  return new THREE.Vector3()
    .addScaledVector(east, Math.cos(e) * Math.sin(a))
    .addScaledVector(north, Math.cos(e) * Math.cos(a))
    .addScaledVector(up, Math.sin(e));
}

// three.js Sky (Preetham): a large back-faced box around the camera, tone mapped in its own
// fragment shader by the renderer's tone mapping, as in three.js's webgl_shaders_sky example.
// Its procedural clouds (added in r18x) are turned off: the other two draw clear skies.
async function setupSky(renderer) {
  renderer.toneMapping = THREE.ACESFilmicToneMapping;
  renderer.toneMappingExposure = 0.5;
  const scene = new THREE.Scene();
  const camera = new THREE.PerspectiveCamera(FOV, WIDTH / HEIGHT, 100, 2_000_000);
  const sky = new Sky();
  sky.scale.setScalar(450_000);
  scene.add(sky);
  const u = sky.material.uniforms;
  // Sky's own defaults (turbidity 2, rayleigh 1, mie 0.005, g 0.8): the older example's
  // turbidity 10 and rayleigh 3 were tuned for a sun at the horizon and wash out to white at 60°.
  if (u.cloudCoverage) u.cloudCoverage.value = 0;
  // three.js is y-up: east +x, north -z.
  const east = new THREE.Vector3(1, 0, 0), north = new THREE.Vector3(0, 0, -1), up = new THREE.Vector3(0, 1, 0);
  u.sunPosition.value.copy(direction(SUN_EL, SUN_AZ, east, north, up));
  camera.lookAt(direction(VIEW_EL, VIEW_AZ, east, north, up));
  return {
    render: () => renderer.render(scene, camera),
    config: { turbidity: u.turbidity.value, rayleigh: u.rayleigh.value, mieCoefficient: u.mieCoefficient.value, mieDirectionalG: u.mieDirectionalG.value, cloudCoverage: u.cloudCoverage?.value ?? null, toneMapping: 'ACESFilmic', exposure: renderer.toneMappingExposure },
  };
}

// @takram/three-atmosphere (Bruneton's precomputed scattering) as its README's vanilla three.js
// example uses it: SkyMaterial on a plane covering clip space, rendered into a half-float buffer
// by postprocessing's EffectComposer, then tone mapped (AgX) to the canvas. The precomputed
// tables are the ones the npm package ships in assets/, served from this machine.
async function setupTakram(renderer) {
  const loader = new PrecomputedTexturesLoader({ format: 'binary' }).setType(renderer);
  const textures = await new Promise((resolve, reject) => {
    loader.load('/takram-assets/', resolve, undefined, (e) => reject(new Error(`precomputed textures: ${e?.message ?? e}`)));
  });
  const ellipsoid = Ellipsoid.WGS84;
  // Tokyo, 10 m above the ellipsoid: takram's frame is ECEF in metres.
  const position = new Geodetic(rad(139.7), rad(35.7), 10).toECEF();
  const east = new THREE.Vector3(), north = new THREE.Vector3(), up = new THREE.Vector3();
  ellipsoid.getEastNorthUpVectors(position, east, north, up);

  const material = new SkyMaterial();
  Object.assign(material, textures);
  material.sunDirection.copy(direction(SUN_EL, SUN_AZ, east, north, up));
  // No moon in the other two.
  material.moon = false;
  const sky = new THREE.Mesh(new THREE.PlaneGeometry(2, 2), material);
  sky.frustumCulled = false;
  sky.position.copy(position);
  const scene = new THREE.Scene();
  scene.add(sky);

  const camera = new THREE.PerspectiveCamera(FOV, WIDTH / HEIGHT, 1, 1e7);
  camera.position.copy(position);
  camera.up.copy(up);
  camera.lookAt(position.clone().add(direction(VIEW_EL, VIEW_AZ, east, north, up)));
  camera.updateMatrixWorld();

  const composer = new EffectComposer(renderer, { frameBufferType: THREE.HalfFloatType });
  composer.setSize(WIDTH, HEIGHT);
  composer.addPass(new RenderPass(scene, camera));
  composer.addPass(new EffectPass(camera, new ToneMappingEffect({ mode: ToneMappingMode.AGX })));
  return {
    render: () => {
      composer.render();
      // The composer's last pass drew to the canvas; read back from it, not an offscreen target.
      renderer.setRenderTarget(null);
    },
    config: { textures: 'package assets/*.bin', textureType: loader.type === THREE.FloatType ? 'float' : 'half', pipeline: 'EffectComposer(HalfFloat): RenderPass(SkyMaterial) + ToneMappingEffect(AGX)' },
  };
}

// Mean and spread of luminance over the whole canvas, and how many pixels are non-black: the
// proof that a sky was drawn at all.
function pictureStats(gl) {
  const px = new Uint8Array(WIDTH * HEIGHT * 4);
  gl.readPixels(0, 0, WIDTH, HEIGHT, gl.RGBA, gl.UNSIGNED_BYTE, px);
  let sum = 0, sum2 = 0, lit = 0;
  const n = WIDTH * HEIGHT;
  for (let i = 0; i < px.length; i += 4) {
    const l = (px[i] + px[i + 1] + px[i + 2]) / 3;
    sum += l; sum2 += l * l;
    if (l > 4) lit++;
  }
  const mean = sum / n;
  return { mean, spread: Math.sqrt(Math.max(0, sum2 / n - mean * mean)), litFraction: lit / n };
}

async function main() {
  const renderer = makeRenderer();
  const gl = renderer.getContext();
  const setup = { sky: setupSky, takram: setupTakram }[peer];
  if (!setup) throw new Error(`unknown peer ${peer}`);
  const { render, config } = await setup(renderer);
  const one = new Uint8Array(4);
  const frame = () => {
    const t0 = performance.now();
    render();
    gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, one);
    return performance.now() - t0;
  };
  // The first frame compiles the shaders and uploads the tables: it is a warm-up frame.
  // Between frames the page yields (outside the timing), so that the harness can read the
  // progress while a slow software rasteriser works through the frames.
  const pause = () => new Promise((r) => setTimeout(r, 0));
  const warm = [];
  for (let i = 0; i < WARMUP; i++) {
    warm.push(frame());
    window.__peerProgress = `warm-up ${i + 1}/${WARMUP}`;
    await pause();
  }
  const times = [];
  for (let i = 0; i < FRAMES; i++) {
    times.push(frame());
    window.__peerProgress = `frame ${i + 1}/${FRAMES}`;
    await pause();
  }
  render();
  const stats = pictureStats(gl);
  const err = gl.getError();
  if (err !== gl.NO_ERROR) throw new Error(`WebGL error 0x${err.toString(16)}`);
  window.__peerBench = {
    ms_per_frame_median: median(times), frames: FRAMES, warmup: WARMUP, times_ms: times, warmup_ms: warm,
    width: gl.drawingBufferWidth, height: gl.drawingBufferHeight,
    adapter: rendererInfo(gl), renderer: `three.js r${THREE.REVISION} WebGL${renderer.capabilities.isWebGL2 ? 2 : 1}`,
    picture: stats, config,
  };
}

main().catch((e) => {
  console.error(e);
  window.__peerError = String(e?.stack ?? e);
});
