// lumo's bake in a Web Worker: the page (lumo-view's src/export/web.rs)
// posts {target, builtin | name, width, height, rgb}; this worker runs the
// same wasm's bake_zip (crates/lumo-web) in its own instance, so the page
// keeps drawing, and posts {progress} as it goes, then {name, zip} or
// {error}.
import init, { bake_zip } from './lumo_web.js';

const ready = init();

self.onmessage = async (e) => {
  const m = e.data;
  try {
    await ready;
    const out = bake_zip(m.target, m.builtin || '', m.name || '', m.width || 0, m.height || 0,
      m.rgb || new Float32Array(0), (f) => self.postMessage({ progress: f }));
    self.postMessage({ name: out.name, zip: out.zip }, [out.zip.buffer]);
  } catch (err) {
    self.postMessage({ error: String(err && err.message ? err.message : err) });
  }
};
