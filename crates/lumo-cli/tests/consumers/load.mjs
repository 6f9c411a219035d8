// Load one of lumo's bakes with its consumer's own loader, as that
// consumer's runtime would, and write what the loader produced for
// crates/lumo-cli/tests/consumer_loaders.rs to compare:
//
//   node load.mjs three-hdr   FILE.hdr  OUTDIR
//     three.js' HDRLoader (examples/jsm/loaders/HDRLoader.js), FloatType:
//     OUTDIR/texels.f32 (RGBA, rows as the loader returns them) and a JSON
//     line {width, height, type, flipY} on stdout.
//   node load.mjs cesium-ktx2 FILE.ktx2 OUTDIR
//     CesiumJS' KTX2 worker (Source/Workers/transcodeKTX2.js, the code
//     its KTX2 loader posts every file to), run in this process: the
//     worker's message handler initialised with the Basis transcoder it
//     ships, then given the file. OUTDIR/L<level>_<face>.bin (each face's
//     bytes as Cesium uploads them) and a JSON array, per level, of
//     {face: {width, height, internalFormat, datatype}} on stdout.
//
// A loader that throws makes the script exit non-zero with its message.

import { mkdirSync, readFileSync, writeFileSync } from 'node:fs';
import { join } from 'node:path';

const [kind, file, outdir] = process.argv.slice(2);
if (!kind || !file || !outdir) {
  console.error('usage: node load.mjs three-hdr|cesium-ktx2 FILE OUTDIR');
  process.exit(2);
}
mkdirSync(outdir, { recursive: true });
const bytes = readFileSync(file);
const buffer = bytes.buffer.slice(bytes.byteOffset, bytes.byteOffset + bytes.byteLength);
const raw = (view) => Buffer.from(view.buffer, view.byteOffset, view.byteLength);

if (kind === 'three-hdr') {
  const THREE = await import('three');
  const { HDRLoader } = await import('three/addons/loaders/HDRLoader.js');
  const loader = new HDRLoader();
  loader.setDataType(THREE.FloatType);
  const t = loader.parse(buffer);
  writeFileSync(join(outdir, 'texels.f32'), raw(t.data));
  const type = t.type === THREE.FloatType ? 'float' : String(t.type);
  console.log(JSON.stringify({ width: t.width, height: t.height, type, flipY: t.flipY }));
} else if (kind === 'cesium-ktx2') {
  // The worker module registers itself on `self` and answers by
  // postMessage, as in a Web Worker.
  globalThis.self = globalThis;
  let reply;
  globalThis.postMessage = (m) => {
    reply = m;
  };
  await import('@cesium/engine/Source/Workers/transcodeKTX2.js');
  const send = async (id, parameters) => {
    await self.onmessage({ data: { id, parameters } });
    if (reply.error) throw new Error(reply.error.message ?? JSON.stringify(reply.error));
    return reply.result;
  };
  const wasmPath = new URL('./node_modules/@cesium/engine/Source/ThirdParty/basis_transcoder.wasm', import.meta.url);
  const wasmBinary = readFileSync(wasmPath);
  await send(0, { webAssemblyConfig: { wasmBinaryFile: 'basis_transcoder.wasm', wasmBinary } });
  const levels = await send(1, { ktx2Buffer: new Uint8Array(buffer), supportedTargetFormats: {} });
  const summary = levels.map((level, i) =>
    Object.fromEntries(
      Object.entries(level).map(([face, v]) => {
        writeFileSync(join(outdir, `L${i}_${face}.bin`), raw(v.levelBuffer));
        return [face, { width: v.width, height: v.height, internalFormat: v.internalFormat, datatype: v.datatype }];
      }),
    ),
  );
  console.log(JSON.stringify(summary));
} else {
  console.error(`unknown loader ${kind}`);
  process.exit(2);
}
