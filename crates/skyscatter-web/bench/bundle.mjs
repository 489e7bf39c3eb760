// Bundle the WebGL peers' page script (three.js, @takram/three-atmosphere, postprocessing) into
// dist/peers.js, so that the page loads one file from the local server and needs no network.
import { build } from 'esbuild';
import { fileURLToPath } from 'node:url';
import path from 'node:path';

const here = path.dirname(fileURLToPath(import.meta.url));

export async function bundle() {
  const outfile = path.join(here, 'dist/peers.js');
  await build({
    entryPoints: [path.join(here, 'pages/peers.js')],
    outfile,
    bundle: true,
    format: 'esm',
    platform: 'browser',
    target: 'es2022',
    sourcemap: true,
    logLevel: 'warning',
  });
  return outfile;
}

if (process.argv[1] && path.resolve(process.argv[1]) === fileURLToPath(import.meta.url)) {
  console.log(await bundle());
}
