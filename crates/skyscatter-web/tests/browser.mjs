// Shared by the browser tests and the benchmark: start `skyscatter view`, launch Debian's
// chromium headless with software WebGPU (SwiftShader's Vulkan), never a downloaded browser.

import { spawn } from 'node:child_process';
import { existsSync } from 'node:fs';
import { fileURLToPath } from 'node:url';
import path from 'node:path';
import { chromium } from 'playwright-core';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../../..');
export const CHROMIUM = process.env.CHROMIUM || '/usr/bin/chromium';

// Headless chromium with WebGPU on SwiftShader. `--use-vulkan=swiftshader` is what makes a
// WebGPU canvas present here; `--disable-gpu` is left out because with it the canvas's swap
// chain has no shared-image backing and every frame is blank. Playwright gives each launch a
// fresh profile directory.
export const WEBGPU_ARGS = [
  '--no-sandbox', '--disable-quic', '--no-first-run', '--disable-background-networking',
  '--disable-component-update', '--disable-sync', '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
  '--enable-unsafe-webgpu', '--enable-features=Vulkan', '--use-vulkan=swiftshader',
];

export async function launch(args = WEBGPU_ARGS) {
  return chromium.launch({ executablePath: CHROMIUM, headless: true, args });
}

// `skyscatter view --no-open --port 0`, from target/release (built by scripts/test.sh).
export async function startServer() {
  const bin = process.env.SKYSCATTER || path.join(root, 'target/release/skyscatter');
  if (!existsSync(bin)) throw new Error(`${bin} is missing: run scripts/build-web.sh, then cargo build --release`);
  const child = spawn(bin, ['view', '--no-open', '--port', '0'], { stdio: ['ignore', 'pipe', 'inherit'] });
  const url = await new Promise((resolve, reject) => {
    let out = '';
    child.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/http:\/\/127\.0\.0\.1:\d+\//);
      if (m) resolve(m[0]);
    });
    child.on('exit', (code) => reject(new Error(`skyscatter view exited with ${code}: ${out}`)));
  });
  return { url, stop: () => child.kill('SIGINT') };
}
