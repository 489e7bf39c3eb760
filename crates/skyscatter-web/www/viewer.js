// The page: controls, URL state, animation and the benchmark protocol. Everything that knows the
// model (which controls a preset has, what they change, the renderer) is in the wasm module.
//
// State: { preset, ...only the controls moved away from the preset's values }. It is the URL's
// query (`?preset=mars&sun_el=4.5`), so a copied link restores the same picture.
//
// For tests and benchmarks the page sets `window.__skyscatterReady = true` after its first
// frame, and with `?bench=N` renders N timed frames after a warm-up and sets
// `window.__skyscatterBench = { ms_per_frame_median, frames, width, height, adapter, renderer,
// sunstep }`. `&sunstep=D` raises the sun by D degrees before each frame (azimuth fixed), so
// every timed frame includes the tables that depend on the sun; 0 without it.

import init, * as wasm from './pkg/skyscatter_web.js';

const $ = (id) => document.getElementById(id);
const canvas = $('sky');
const params = new URLSearchParams(location.search);
const benchFrames = params.has('bench') ? Math.max(1, parseInt(params.get('bench'), 10) || 100) : 0;
const BENCH_WARMUP = 3;
const sunstep = params.has('sunstep') ? Number(params.get('sunstep')) : 0;
// Keys of the URL that are not part of the picture.
const PAGE_KEYS = new Set(['bench', 'sunstep']);

let viewer = null;
let adapterName = '';
let controls = [];       // this preset's controls (from wasm.controls)
let state = {};          // { preset, ...moved controls }
let shownState = '';     // the state the last finished frame drew (JSON)
let pending = true;      // a frame must be drawn
let inFlight = false;
let frames = 0;
let playing = false;
let lastTime = 0;
let playHour = 0;
let paused = false;    // tests draw their own frames (window.skyscatter.pause)

function unsupported(reason) {
  $('panel').hidden = true;
  $('unsupported-reason').textContent = reason;
  $('unsupported').hidden = false;
  window.__skyscatterUnsupported = reason;
}

function stateJson() {
  return JSON.stringify(state);
}

function controlByKey(key) {
  return controls.find((c) => c.key === key);
}

// Slider position in [0, 1000] <-> value, logarithmic where the control says so.
function toPosition(c, v) {
  const t = c.log ? Math.log(v / c.min) / Math.log(c.max / c.min) : (v - c.min) / (c.max - c.min);
  return Math.round(1000 * Math.min(1, Math.max(0, t)));
}
function fromPosition(c, p) {
  const t = p / 1000;
  return c.log ? c.min * Math.pow(c.max / c.min, t) : c.min + t * (c.max - c.min);
}
// Four significant digits: enough for a slider, short in a URL.
function round(v) {
  return Number.parseFloat(Number(v).toPrecision(4));
}

function valueOf(key) {
  return key in state ? state[key] : controlByKey(key)?.value;
}

function setControl(key, value) {
  const c = controlByKey(key);
  if (!c || !c.enabled) return;
  if (c.kind === 'range') value = round(value);
  if (value === c.value) delete state[key]; else state[key] = value;
  showControl(c);
  changed();
}

function changed() {
  pending = true;
  const query = new URLSearchParams();
  for (const [k, v] of Object.entries(state)) query.set(k, String(v));
  history.replaceState(null, '', `${location.pathname}?${query}`);
}

function showControl(c) {
  const v = valueOf(c.key);
  const row = document.querySelector(`[data-key="${c.key}"]`);
  if (!row) return;
  if (c.kind === 'range') {
    row.querySelector('input[type=range]').value = toPosition(c, v);
    row.querySelector('input[type=number]').value = round(v);
  } else if (c.kind === 'date-time') {
    row.querySelector('input').value = v ? utcMinutes(v) : '';
  } else {
    const input = row.querySelector('input, select');
    // A link may carry a choice the list does not offer (any number of wavelengths): show it.
    if (input.tagName === 'SELECT' && ![...input.options].some((o) => o.value === String(v))) {
      input.append(new Option(String(v), String(v)));
    }
    input.value = v;
  }
}

function buildPanel() {
  const info = JSON.parse(wasm.controls(state.preset));
  controls = info.controls;
  $('description').textContent = info.description;
  const form = $('controls');
  form.replaceChildren();
  for (const group of info.groups) {
    const fieldset = document.createElement('fieldset');
    form.append(fieldset);
    const legend = document.createElement('legend');
    legend.textContent = group;
    fieldset.append(legend);
    for (const c of controls.filter((c) => c.group === group)) {
      const row = document.createElement('label');
      row.className = 'row' + (c.kind === 'range' ? '' : ' wide') + (c.enabled ? '' : ' disabled');
      row.dataset.key = c.key;
      row.title = c.note;
      const name = document.createElement('span');
      name.textContent = c.label;
      row.append(name);
      if (c.kind === 'range') {
        const slider = Object.assign(document.createElement('input'),
          { type: 'range', min: 0, max: 1000, step: 1, name: c.key, disabled: !c.enabled });
        const number = Object.assign(document.createElement('input'),
          { type: 'number', step: 'any', disabled: !c.enabled, ariaLabel: `${c.label} value` });
        slider.addEventListener('input', () => setControl(c.key, fromPosition(c, +slider.value)));
        number.addEventListener('change', () => {
          if (Number.isFinite(+number.value) && number.value !== '') setControl(c.key, +number.value);
        });
        row.append(slider, number);
        if (c.unit) {
          const unit = Object.assign(document.createElement('span'), { className: 'unit', textContent: c.unit });
          row.append(unit);
        }
      } else if (c.kind === 'date-time') {
        // The browser's date-time field, read as UTC; the state holds RFC 3339.
        const input = Object.assign(document.createElement('input'),
          { type: 'datetime-local', step: 60, name: c.key, disabled: !c.enabled });
        input.addEventListener('change', () => setControl(c.key, input.value ? `${input.value}:00Z` : ''));
        row.append(input);
      } else if (c.kind === 'colour') {
        const input = Object.assign(document.createElement('input'),
          { type: 'color', name: c.key, disabled: !c.enabled });
        input.addEventListener('input', () => setControl(c.key, input.value));
        row.append(input);
      } else {
        const select = Object.assign(document.createElement('select'), { name: c.key, disabled: !c.enabled });
        for (const o of c.options) select.append(new Option(o, o));
        select.addEventListener('change', () => setControl(c.key, select.value));
        row.append(select);
      }
      fieldset.append(row);
      showControl(c);
    }
  }
  $('play').disabled = !controlByKey('sun_el').enabled;
}

function selectPreset(name) {
  state = { preset: name };
  $('preset').value = name;
  buildPanel();
  changed();
}

// Canvas pixels follow the element's size times the device pixel ratio.
function fitCanvas() {
  const w = Math.max(1, Math.round(canvas.clientWidth * devicePixelRatio));
  const h = Math.max(1, Math.round(canvas.clientHeight * devicePixelRatio));
  if (canvas.width !== w || canvas.height !== h) {
    canvas.width = w;
    canvas.height = h;
    if (viewer) viewer.resize(w, h);
    pending = true;
  }
}

// Apply the state to the renderer; a bad value shows in the status line and the last good
// picture stays.
function applyState() {
  const json = stateJson();
  try {
    viewer.set_state(json);
    $('status').textContent = '';
    $('command').textContent = wasm.command_line(json, canvas.width, canvas.height);
  } catch (e) {
    $('status').textContent = String(e);
  }
  return json;
}

// Draw one frame; resolves to the GPU milliseconds from submit to onSubmittedWorkDone.
async function drawFrame() {
  const json = applyState();
  const ms = await viewer.frame();
  frames++;
  shownState = json;
  const spectral = valueOf('spectral');
  const mode = spectral && spectral !== 'off' ? ` · spectral, ${spectral} wavelengths` : '';
  $('frame-time').textContent = `${ms.toFixed(1)} ms/frame · ${canvas.width}×${canvas.height}${mode}`;
  return ms;
}

// A date-time field's value (YYYY-MM-DDTHH:MM, UTC) for an RFC 3339 time; the text as given
// where it does not parse (the status line shows why).
function utcMinutes(time) {
  const ms = Date.parse(time);
  return Number.isFinite(ms) ? new Date(ms).toISOString().slice(0, 16) : time;
}
// RFC 3339 in UTC to the second, as the state keeps it.
function rfc3339(ms) {
  return new Date(ms).toISOString().replace(/\.\d{3}Z$/, 'Z');
}

// The time-of-day animation: with a date, the date itself (sun and Moon from the ephemeris) at
// the rate chosen beside Play; without, a day at 40° N at an equinox, an hour per second.
const LATITUDE = 40 * Math.PI / 180;
function sunAt(hour) {
  const H = (hour - 12) * 15 * Math.PI / 180;
  const el = Math.asin(Math.cos(LATITUDE) * Math.cos(H));
  const az = Math.atan2(Math.sin(H), Math.cos(H) * Math.sin(LATITUDE)) * 180 / Math.PI + 180;
  return [el * 180 / Math.PI, az];
}
function startPlay() {
  // Start at the current elevation, in the morning.
  const el = valueOf('sun_el') * Math.PI / 180;
  const cosH = Math.min(1, Math.max(-1, Math.sin(el) / Math.cos(LATITUDE)));
  playHour = 12 - Math.acos(cosH) * 180 / Math.PI / 15;
  playing = true;
  $('play').textContent = '⏸ Pause';
  // The sun moves every frame: its sky-view tables from the renderer's stack over its elevation.
  viewer?.set_sun_moving(true);
}
function stopPlay() {
  playing = false;
  $('play').textContent = '▶ Play';
  // Paused, the picture's table is marched again.
  viewer?.set_sun_moving(false);
  pending = true;
}

function loop(time) {
  requestAnimationFrame(loop);
  if (benchFrames) return;
  const dt = lastTime ? Math.min(0.1, (time - lastTime) / 1000) : 0;
  lastTime = time;
  fitCanvas();
  if (playing && valueOf('time')) {
    const hoursPerSecond = Number($('play-rate').value);
    const ms = Date.parse(valueOf('time'));
    if (Number.isFinite(ms)) setControl('time', rfc3339(ms + dt * hoursPerSecond * 3600e3));
  } else if (playing) {
    playHour = (playHour + dt) % 24;
    const [el, az] = sunAt(playHour);
    setControl('sun_el', Math.max(-30, el));
    setControl('sun_az', az);
  }
  if (!pending || inFlight || (paused && window.__skyscatterReady)) return;
  pending = false;
  inFlight = true;
  drawFrame().then(() => {
    window.__skyscatterReady = true;
  }, (e) => {
    $('status').textContent = String(e);
    pending = true;
  }).finally(() => { inFlight = false; });
}

// Look around by dragging; a click without a drag puts the sun where it lands.
function setupPointer() {
  let down = null;
  canvas.addEventListener('pointerdown', (e) => {
    down = { x: e.clientX, y: e.clientY, moved: false, el: valueOf('view_el'), az: valueOf('view_az') };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!down) return;
    const dx = e.clientX - down.x, dy = e.clientY - down.y;
    if (Math.hypot(dx, dy) > 4) down.moved = true;
    if (!down.moved || !controlByKey('view_el').enabled) return;
    const degPerPixel = valueOf('fov') / canvas.clientWidth;
    setControl('view_el', Math.max(-90, Math.min(90, down.el + dy * degPerPixel)));
    setControl('view_az', ((down.az - dx * degPerPixel + 540) % 360) - 180);
  });
  canvas.addEventListener('pointerup', (e) => {
    if (down && !down.moved) placeSun(e.offsetX * devicePixelRatio, e.offsetY * devicePixelRatio);
    down = null;
  });
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    setControl('fov', Math.max(5, Math.min(150, valueOf('fov') * Math.exp(e.deltaY * 0.001))));
  }, { passive: false });
}

function placeSun(x, y) {
  if (!controlByKey('sun_el').enabled) return;
  const hit = wasm.elevation_azimuth_at(stateJson(), canvas.width, canvas.height, x, y);
  if (!hit) return;
  const [el, az] = hit;
  if (el < 0) return;  // the sky only
  // The view azimuth is measured from the sun's: keep the view still while the sun moves.
  const oldSunAz = valueOf('sun_az');
  const viewAz = valueOf('view_az') + oldSunAz - az;
  setControl('sun_el', el);
  setControl('sun_az', az);
  if (controlByKey('view_az').enabled) setControl('view_az', ((viewAz + 540) % 360) - 180);
}

function screenshot() {
  // A WebGPU canvas is readable in the task that drew it: draw, then take the blob at once.
  applyState();
  viewer.frame();
  canvas.toBlob((blob) => {
    const a = document.createElement('a');
    a.href = URL.createObjectURL(blob);
    a.download = `skyscatter-${state.preset}.png`;
    a.click();
    setTimeout(() => URL.revokeObjectURL(a.href), 1000);
  }, 'image/png');
}

// For the browser tests: the picture now, drawn and read back in one task, scaled to w × h.
async function pixels(w = 64, h = 36) {
  const scratch = Object.assign(document.createElement('canvas'), { width: w, height: h });
  const ctx = scratch.getContext('2d', { willReadFrequently: true });
  const json = applyState();
  pending = false;
  const done = viewer.frame();
  ctx.drawImage(canvas, 0, 0, w, h);
  await done;
  shownState = json;
  return Array.from(ctx.getImageData(0, 0, w, h).data);
}

async function bench() {
  if (!(Number.isFinite(sunstep) && sunstep >= 0 && sunstep <= 10)) {
    $('status').textContent = `sunstep: ${params.get('sunstep')} is not a number of degrees in [0, 10]`;
    return;
  }
  // With a sun step, each frame first moves the sun (as Play does): its tables are rebuilt, the
  // sky-view table from the renderer's stack over the sun's elevation, as Play has it.
  if (sunstep > 0) viewer.set_sun_moving(true);
  const step = () => {
    if (sunstep > 0) {
      setControl('sun_el', valueOf('sun_el') + sunstep);
      applyState();
    }
    return viewer.frame();
  };
  applyState();
  for (let i = 0; i < BENCH_WARMUP; i++) await step();
  const times = [];
  for (let i = 0; i < benchFrames; i++) times.push(await step());
  times.sort((a, b) => a - b);
  const mid = times.length >> 1;
  const median = times.length % 2 ? times[mid] : 0.5 * (times[mid - 1] + times[mid]);
  window.__skyscatterBench = {
    ms_per_frame_median: median, frames: benchFrames, width: canvas.width, height: canvas.height,
    adapter: adapterName, renderer: viewer.renderer_name(), sunstep,
  };
  $('frame-time').textContent = `bench: ${median.toFixed(2)} ms/frame median of ${benchFrames}`;
}

async function main() {
  if (!('gpu' in navigator) || !navigator.gpu) {
    unsupported('This browser has no WebGPU: navigator.gpu is not defined.');
    return;
  }
  let adapter = null;
  try {
    adapter = await navigator.gpu.requestAdapter();
  } catch (e) {
    adapter = null;
  }
  if (!adapter) {
    unsupported('This browser has WebGPU but no graphics adapter for it (requestAdapter returned none).');
    return;
  }
  const info = adapter.info || {};
  adapterName = [info.vendor, info.architecture, info.device, info.description].filter(Boolean).join(' ') || 'unknown';

  await init();
  const names = JSON.parse(wasm.preset_names());
  for (const n of names) $('preset').append(new Option(n, n));
  const preset = names.includes(params.get('preset')) ? params.get('preset') : names[0];
  state = { preset };
  $('preset').value = preset;
  buildPanel();
  for (const [k, v] of params) {
    if (k === 'preset' || PAGE_KEYS.has(k)) continue;
    const c = controlByKey(k);
    if (!c || !c.enabled) continue;
    state[k] = c.kind === 'range' ? Number(v) : v;
    showControl(c);
  }

  fitCanvas();
  try {
    viewer = await wasm.Viewer.create(canvas);
  } catch (e) {
    unsupported(`WebGPU could not start: ${e}`);
    return;
  }
  $('renderer').textContent = `renderer: ${viewer.renderer_name()} · adapter: ${adapterName}`;

  $('preset').addEventListener('change', () => { stopPlay(); selectPreset($('preset').value); });
  $('reset').addEventListener('click', () => { stopPlay(); selectPreset(state.preset); });
  $('play').addEventListener('click', () => (playing ? stopPlay() : startPlay()));
  $('screenshot').addEventListener('click', screenshot);
  $('collapse').addEventListener('click', () => { $('panel').hidden = true; $('expand').hidden = false; });
  $('expand').addEventListener('click', () => { $('panel').hidden = false; $('expand').hidden = true; });
  setupPointer();

  window.skyscatter = {
    state: () => ({ ...state }),
    setState: (s) => { state = { ...s }; $('preset').value = state.preset; buildPanel(); changed(); },
    setControl,
    selectPreset,
    pixels,
    shownState: () => shownState,
    frames: () => frames,
    pause: (p = true) => { paused = p; },
  };

  if (benchFrames) {
    await drawFrame();
    window.__skyscatterReady = true;
    await bench();
  }
  requestAnimationFrame(loop);
}

main().catch((e) => {
  console.error(e);
  $('status').textContent = String(e);
});
