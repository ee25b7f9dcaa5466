// The start of hanim-player.js (issue 16; the build puts it before the emscripten module with
// --extern-pre-js, and the element, hanim-player.js of this folder, after it). What the first
// frame waits for longest starts here, as the script begins to run, before the module's 170 KB of
// glue is evaluated (docs/PERFORMANCE.md, "first frame"):
// - the browser's first WebGL context (on software GL, SwiftShader's start-up, behind the
//   browser's own first display frames in the GPU process; the main thread blocked while a
//   page's getContext waits for it) is made in a worker on an OffscreenCanvas, so that the
//   page's own context later comes at once; the worker stays until the page's context is made;
// - the module is fetched and compiled while the page goes on (compileStreaming, served as
//   application/wasm; a <link rel="preload" href="hanim-player.wasm" as="fetch" crossorigin> in
//   the page starts the fetch sooner still, and this fetch takes the preloaded response).
// Once per page: a second copy of the script finds the first one's.
var hanimPlayerWarm = hanimPlayerWarm || (function () {
  "use strict";
  const scriptUrl = document.currentScript ? document.currentScript.src : document.baseURI;
  let gpu = null, wasm = null;
  function warmGpu() {
    if (gpu) return gpu.ready;
    gpu = { worker: null, ready: Promise.resolve(false) };
    if (typeof Worker !== "function" || typeof OffscreenCanvas !== "function") return gpu.ready;
    try {
      // The worker also says when its context was made, by its own clock (the page's main thread
      // may be busy then): the mark hanim-gpu-made.
      const code = "onmessage = (e) => { let ok = false; try { ok = !!e.data.getContext('webgl2'); }" +
        " catch (x) {} postMessage([ok, performance.timeOrigin + performance.now()]); };";
      const url = URL.createObjectURL(new Blob([code], { type: "text/javascript" }));
      const worker = new Worker(url);
      URL.revokeObjectURL(url);
      const canvas = new OffscreenCanvas(1, 1);
      gpu.worker = worker;
      gpu.ready = new Promise((resolve) => {
        worker.onmessage = (e) => {
          const made = Array.isArray(e.data) ? e.data[1] - performance.timeOrigin : NaN;
          if (made >= 0) performance.mark("hanim-gpu-made", { startTime: made });
          resolve(Array.isArray(e.data) && !!e.data[0]);
        };
        worker.onerror = () => resolve(false);
        setTimeout(() => resolve(false), 20000);  // the page's own getContext then says
      });
      worker.postMessage(canvas, [canvas]);
    } catch (e) {
      gpu.ready = Promise.resolve(false);  // a page whose policy forbids blob: workers
    }
    return gpu.ready;
  }
  function gpuDone() {
    if (gpu && gpu.worker) gpu.worker.terminate();
    if (gpu) gpu.worker = null;
  }
  function compileWasm() {
    if (wasm) return wasm;
    const url = new URL("hanim-player.wasm", scriptUrl).href;
    const bytes = () => fetch(url, { credentials: "same-origin" }).then((r) => {
      if (!r.ok) throw new Error(`${url}: HTTP ${r.status}`);
      return r.arrayBuffer();
    }).then((b) => WebAssembly.compile(b));
    // compileStreaming refuses a server's wrong MIME type: the bytes are compiled whole then.
    wasm = typeof WebAssembly.compileStreaming === "function"
      ? WebAssembly.compileStreaming(fetch(url, { credentials: "same-origin" })).catch(bytes)
      : bytes();
    wasm.catch(() => {});  // reported where it is awaited
    return wasm;
  }
  performance.mark("hanim-script");
  warmGpu();
  compileWasm();
  return { warmGpu, gpuDone, compileWasm, scriptUrl };
})();
