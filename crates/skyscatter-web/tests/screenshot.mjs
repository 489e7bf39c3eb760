#!/usr/bin/env node
// The README's picture of the viewer: `skyscatter view` in headless chromium (the browser tests'
// software WebGPU) at 1280×720 with its default scene, the page as a user sees it, controls and
// frame time included, after a few frames. Usage: node screenshot.mjs OUT.png

import { launch, startServer } from './browser.mjs';

const out = process.argv[2];
if (!out) {
  console.error('usage: node screenshot.mjs OUT.png');
  process.exit(2);
}
const server = await startServer();
const browser = await launch();
try {
  const page = await browser.newPage({ viewport: { width: 1280, height: 720 }, deviceScaleFactor: 1 });
  await page.goto(server.url);
  await page.waitForFunction(() => window.__skyscatterReady === true, null, { timeout: 600_000 });
  // Draw the same state again, so that the frame-time label shows a frame drawn with the
  // tables already built (as every frame after the first, while the camera turns).
  for (let i = 0; i < 2; i++) {
    const n = await page.evaluate(() => window.skyscatter.frames());
    await page.evaluate(() => window.skyscatter.setState(window.skyscatter.state()));
    await page.waitForFunction((k) => window.skyscatter.frames() > k, n, { timeout: 600_000 });
  }
  await page.screenshot({ path: out });
  console.log(`wrote ${out}`);
} finally {
  await browser.close();
  server.stop();
}
