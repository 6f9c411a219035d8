// lumo's bakes in a Web Worker, so the page keeps drawing (lumo-view's
// src/worker.rs posts the jobs). This worker runs the page's own wasm
// (crates/lumo-web) in an instance of its own:
//   {job: "export", target, builtin | name, width, height, rgb}
//     → {progress} as it goes, then {name, zip}: the bake for an engine;
//   {job: "map", width, height, rgb}
//     → {map}: the prefiltered mode's map bake as f32s;
// either answers {error} on failure.
import init, { bake_zip, bake_map } from './lumo_web.js';

const ready = init();

self.onmessage = async (e) => {
  const m = e.data;
  try {
    await ready;
    if (m.job === 'map') {
      const map = bake_map(m.width, m.height, m.rgb);
      self.postMessage({ map }, [map.buffer]);
      return;
    }
    const out = bake_zip(m.target, m.builtin || '', m.name || '', m.width || 0, m.height || 0,
      m.rgb || new Float32Array(0), (f) => self.postMessage({ progress: f }));
    self.postMessage({ name: out.name, zip: out.zip }, [out.zip.buffer]);
  } catch (err) {
    self.postMessage({ error: String(err && err.message ? err.message : err) });
  }
};
