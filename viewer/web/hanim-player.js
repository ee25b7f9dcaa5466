// <hanim-player>: the web player's element (issue 16). Appended by the build to the emscripten
// module (--extern-post-js), so one script gives both:
//
//   <script src="/player/hanim-player.js"></script>
//   <hanim-player world="figure.wrl" motion="walk.bvh"></hanim-player>
//   <hanim-player world="figure.wrl" stream="/streams/walk/manifest.json"></hanim-player>
//
// Attributes: world (a VRML97 file, plain or gzip: gzip is inflated here by DecompressionStream,
// the module has no zlib), motion (a BVH or .hms file fetched whole), stream (a manifest URL, or
// one representation's .hms URL), played by the shared client logic (stream::ClientCore, in the
// module) with fetch() as its transport: adaptive choice, reconnects from the last timestamp,
// the jitter buffer and the stats are the desktop client's. width and height (drawing
// pixels, default 640 x 480), representation (forced; default auto), autoplay (default on; "off"
// waits for play()), loop (default on: at its end the motion plays again from its start, a
// stream once it has ended, as hanim-view does; "off" holds the last pose), debug (keeps the
// drawing buffer so tests can read the canvas back), scripts (where the world's VRML Scripts
// run: "page", the page's own JavaScript engine, fast but not pre-empted, so an endless loop
// hangs the tab, with no memory limit but the browser's and with the page's powers (window,
// document, fetch, cookies); "sandboxed", Duktape inside the module, hanim-view's sandbox: CPU
// and memory limits per call and script, no access to the page; the default, "auto", is "page"
// for a world of the page's own origin, as trusted as the page's own scripts, and "sandboxed"
// for a world from elsewhere). The scripts property says which was chosen.
// Events (CustomEvent on the element, details in event.detail): ready (world loaded and first
// frame drawn), playing, stall (the core's stall count rose), switch (the representation the
// core requests changed), error ({message}: the core's, when the stream failed; or a runtime
// diagnostic, such as a Script's exception, with code, e.g. "script-exception"), ended (a stream
// played to its end: then it loops, or its last pose holds with loop="off").
// A scene (a stream of several characters, format version 5; a motion or a stream) moves every
// humanoid of the world that its Humanoid's info entry "hanim-stream-character=N" names (else the
// i-th humanoid in file order plays character i), as hanim-view does (hanim/characters.hpp); what
// that mapping says is shown as the other diagnostics are (an error event that plays on).
// Methods: play(), pause(), setRepresentation(id or "auto"), resetCamera(), debugFrame(seconds)
// (pauses, then draws the world at that time at once, deterministically); the loop property
// (true or false) is the loop attribute's.
//
// A live stream's end is a block route's 404 with "Hanim-Stream-Ended: 1": fetch() shows that
// field to a page of the stream's own origin (hanim serve --web-root, hanim pack --web), or to
// another origin only where the server sends Access-Control-Expose-Headers: Hanim-Stream-Ended.
// Without it the 404 is the stream's failure (an error event), not its end. A live long response's
// Hanim-Epoch (its run: an origin's restart is a new one) reaches the page the same way.
(function () {
  "use strict";
  const moduleFactory = typeof HanimPlayerModule === "function" ? HanimPlayerModule : null;
  const scriptUrl = hanimPlayerWarm.scriptUrl;
  // stream::ClientErrorCode values a fetch failure is reported with (transport.hpp).
  const CODE_CONNECTION_CUT = 12, CODE_TRANSFER = 13;
  const sleep = (ms) => new Promise((resolve) => setTimeout(resolve, ms));
  const clock = () => performance.now() / 1000;  // the core's `now`: seconds, monotonic
  let counter = 0;
  // Settled quietly: a promise started early (a fetch) whose failure is reported when awaited.
  const early = (p) => {
    p.catch(() => {});
    return p;
  };

  // Started by hanim-warm.js as the script began (the first WebGL context in a worker, the
  // module's fetch and compile).
  const { warmGpu, gpuDone, compileWasm } = hanimPlayerWarm;

  // The DejaVu files beside this script that a world's Text may be drawn with: render's table
  // (render/src/text.cpp, kFontFiles) for the families and styles the world names, of
  // fonts-dejavu-core's upright faces (the build copies those; italic is slanted from them, as
  // fontconfig does without fonts-dejavu-extra). None for a world with no Text.
  function fontsFor(bytes) {
    const text = new TextDecoder("latin1").decode(bytes);
    if (!/\bText\b/.test(text)) return [];
    const families = ["DejaVuSerif"];  // SERIF, and every family no font is found for
    if (/"SANS"|"DejaVu Sans"/.test(text)) families.push("DejaVuSans");
    if (/"TYPEWRITER"|"DejaVu Sans Mono"/.test(text)) families.push("DejaVuSansMono");
    const bold = /"BOLD(ITALIC)?"/.test(text);
    return families.flatMap((f) => bold ? [`${f}.ttf`, `${f}-Bold.ttf`] : [`${f}.ttf`]);
  }

  // The scripts attribute's choice for a world (see the top).
  const scriptsFor = (attr, worldUrl) => {
    if (attr === "page" || attr === "sandboxed") return attr;
    return new URL(worldUrl).origin === location.origin ? "page" : "sandboxed";
  };
  const isManifest = (url) => /manifest\.json(\?|#|$)/.test(url);

  async function fetchBytes(url, what) {
    let res;
    try {
      res = await fetch(url);
    } catch (e) {
      throw new Error(`${what} ${url}: cannot be fetched (${e.message})`);
    }
    if (!res.ok) throw new Error(`${what} ${url}: HTTP ${res.status} ${res.statusText}`.trim());
    let bytes = new Uint8Array(await res.arrayBuffer());
    if (bytes.length >= 2 && bytes[0] === 0x1f && bytes[1] === 0x8b) {
      // gzip (.wrz, .wrl.gz): the browser's own inflater.
      if (typeof DecompressionStream !== "function")
        throw new Error(`${what} ${url}: gzip, and this browser has no DecompressionStream`);
      try {
        const stream = new Blob([bytes]).stream().pipeThrough(new DecompressionStream("gzip"));
        bytes = new Uint8Array(await new Response(stream).arrayBuffer());
      } catch (e) {
        throw new Error(`${what} ${url}: damaged gzip (${e.message})`);
      }
    }
    return bytes;
  }

  const style = `
hanim-player { display: inline-block; position: relative; font: 12px/1.3 sans-serif; }
hanim-player .hp-canvas { display: block; touch-action: none; background: #000; }
hanim-player .hp-overlay { position: absolute; left: 6px; top: 6px; padding: 2px 6px;
  background: rgba(0,0,0,.55); color: #fff; border-radius: 3px; pointer-events: none;
  white-space: pre; }
hanim-player .hp-bar { display: flex; gap: 6px; align-items: center; padding: 4px 0; }
hanim-player .hp-message { position: absolute; left: 0; right: 0; top: 40%; margin: 0 12px;
  padding: 8px; background: rgba(120,0,0,.85); color: #fff; border-radius: 4px;
  white-space: pre-wrap; display: none; }`;

  class HanimPlayer extends HTMLElement {
    constructor() {
      super();
      this._player = 0;
      this._playing = false;
      this._time = 0;  // world seconds shown
      this._clockStart = 0;
      this._raf = 0;
      this._firstFrame = false;
      this._stats = { representation: "", kbits: 0, buffer: 0, stalls: 0, bytes: 0, fps: 0 };
      this._forced = "";
      this._fetches = new Map();  // request id -> AbortController
      this._timer = 0;
      this._seen = { representation: "", stalls: 0, damaged: 0, failed: false, blocks: 0 };
    }

    connectedCallback() {
      if (this._built) return;
      this._built = true;
      if (!document.getElementById("hanim-player-style")) {
        const s = document.createElement("style");
        s.id = "hanim-player-style";
        s.textContent = style;
        document.head.appendChild(s);
      }
      const w = parseInt(this.getAttribute("width") || "640", 10);
      const h = parseInt(this.getAttribute("height") || "480", 10);
      this._canvas = document.createElement("canvas");
      this._canvas.className = "hp-canvas";
      this._canvas.id = `hanim-player-canvas-${++counter}`;
      this._canvas.width = w;
      this._canvas.height = h;
      this._overlay = document.createElement("div");
      this._overlay.className = "hp-overlay";
      this._messageBox = document.createElement("div");
      this._messageBox.className = "hp-message";
      this._bar = document.createElement("div");
      this._bar.className = "hp-bar";
      this._button = document.createElement("button");
      this._button.textContent = "Play";
      this._button.addEventListener("click", () => (this._playing ? this.pause() : this.play()));
      this._menu = document.createElement("select");
      this._menu.title = "representation";
      this._menu.appendChild(new Option("auto", "auto"));
      this._menu.addEventListener("change", () => this.setRepresentation(this._menu.value));
      this._bar.append(this._button, this._menu);
      this.append(this._canvas, this._overlay, this._messageBox, this._bar);
      this._pointerInput();
      warmGpu();
      compileWasm();
      this._ready = this._start().catch((e) => {
        gpuDone();
        this._fail(e.message || String(e));
      });
    }

    disconnectedCallback() {
      this.pause();
      this._streaming = false;
      clearTimeout(this._timer);
      for (const a of this._fetches.values()) a.abort();
      this._fetches.clear();
    }

    // --- public API -------------------------------------------------------------------------
    play() {
      if (!this._player || this._playing) return;
      this._playing = true;
      this._button.textContent = "Pause";
      this._clockStart = performance.now() - this._time * 1000;
      this._emit("playing", { time: this._time });
      const frames = [];  // draw times over the last second: stats.fps
      const tick = (now) => {
        if (!this._playing) return;
        this._time = (now - this._clockStart) / 1000;
        if (this._live) this._tick();
        this._draw(this._time);
        frames.push(now);
        while (frames.length > 1 && now - frames[0] > 1000) frames.shift();
        this._stats.fps = frames.length > 1 ? ((frames.length - 1) * 1000) / (now - frames[0]) : 0;
        this._raf = requestAnimationFrame(tick);
      };
      this._raf = requestAnimationFrame(tick);
    }

    pause() {
      this._playing = false;
      if (this._button) this._button.textContent = "Play";
      if (this._raf) cancelAnimationFrame(this._raf);
      this._raf = 0;
    }

    // The world at `seconds` drawn now, playback paused: the same time always gives the same
    // picture (the test reads it back with canvas.toDataURL; see the debug attribute).
    debugFrame(seconds) {
      this.pause();
      this._time = seconds;
      this._draw(seconds);
    }

    resetCamera() {
      if (this._player) this._m._hp_reset_camera(this._player);
      if (!this._playing) this._draw(this._time);
    }

    setRepresentation(id) {
      const forced = id === "auto" ? "" : id;
      if (forced === this._forced) return;
      this._forced = forced;
      if (this._menu.value !== (forced || "auto")) this._menu.value = forced || "auto";
      if (!this._live) return;
      // The core ends the response and goes on from the frame after the last block received.
      if (this._m.ccall("hp_stream_set_representation", "number", ["number", "string", "number"],
        [this._player, forced || "auto", clock()]) !== 0) this._fail(this._message(), true);
      this._tick();
    }

    get loop() {
      return this.getAttribute("loop") !== "off";
    }

    set loop(on) {
      this.setAttribute("loop", on ? "on" : "off");
      if (this._player) this._m._hp_set_loop(this._player, on ? 1 : 0);
    }

    get stats() {
      return Object.assign({}, this._stats);
    }

    // Resolves once the world (and the motion or stream, when given) is loaded or has failed.
    get loaded() {
      return this._ready;
    }

    // --- loading ----------------------------------------------------------------------------
    async _start() {
      if (!moduleFactory) throw new Error("the hanim-player module is missing from this script");
      performance.mark("hanim-start");
      const worldAttr = this.getAttribute("world");
      if (!worldAttr) throw new Error("no world attribute");
      // Everything fetched at once, while the module compiles and the GL starts.
      const worldUrl = new URL(worldAttr, document.baseURI).href;
      const worldBytes = early(fetchBytes(worldUrl, "world"));
      const motion = this.getAttribute("motion");
      const motionUrl = motion ? new URL(motion, document.baseURI).href : "";
      const motionBytes = motion ? early(fetchBytes(motionUrl, "motion")) : null;
      const stream = this.getAttribute("stream");
      if (stream) {
        this._streamUrl = new URL(stream, document.baseURI).href;
        if (isManifest(this._streamUrl))
          this._manifestBytes = early(fetchBytes(this._streamUrl, "manifest"));
      }
      let refused;
      const failed = new Promise((_, reject) => (refused = reject));
      const m = await Promise.race([failed, moduleFactory({
        locateFile: (path) => new URL(path, scriptUrl).href,
        // The module compiled already (compileWasm), instantiated here.
        instantiateWasm: (imports, done) => {
          compileWasm().then((module) => WebAssembly.instantiate(module, imports)
            .then((instance) => done(instance, module)))
            .catch((e) => refused(new Error(`the module cannot be loaded (${e.message || e})`)));
          return {};
        },
        print: () => {},
        printErr: () => {},
      })]);
      this._m = m;
      performance.mark("hanim-module");
      this._player = m._hp_new();
      if (!this._player) throw new Error("out of memory");
      m._hp_set_loop(this._player, this.loop ? 1 : 0);
      this._scripts = scriptsFor(this.getAttribute("scripts"), worldUrl);
      m._hp_set_scripts(this._player, this._scripts === "page" ? 1 : 0);
      this._diagnosed = 0;
      // The world and the motion parsed and put on the humanoid before the canvas is: no GL yet.
      const world = await worldBytes;
      performance.mark("hanim-world-fetched");
      // Text's fonts into the module first (a font that cannot be fetched: its Text warns).
      const fonts = await Promise.all(fontsFor(world).map((name) =>
        fetchBytes(new URL(name, scriptUrl).href, "font").then((b) => [name, b], () => null)));
      for (const f of fonts) if (f) this._call("hp_add_font", f[0], f[1]);
      const loaded = this._call("hp_load_world", worldUrl, world);
      if (loaded === 1) throw new Error(this._message() || `world ${worldUrl} cannot be loaded`);
      const worldMessage = loaded === 2 ? this._message() : "";
      performance.mark("hanim-world-loaded");
      if (motion) {
        const r = this._call("hp_load_motion", motionUrl, await motionBytes);
        if (r === 1) throw new Error(this._message());
        if (r === 2) this._fail(this._message(), true);
        this._stats.representation = "file";
        performance.mark("hanim-motion-loaded");
      }
      await warmGpu();
      // The world, the motion and the warm-up's context all there; hanim-gpu-made (hanim-warm.js)
      // is when the context alone was.
      performance.mark("hanim-gpu");
      const debug = this.hasAttribute("debug") ? 1 : 0;
      const attached = m.ccall("hp_attach", "number", ["number", "string", "number", "number",
        "number"], [this._player, "#" + this._canvas.id, this._canvas.width, this._canvas.height,
        debug]);
      gpuDone();
      if (attached !== 0) throw new Error(this._message());
      performance.mark("hanim-context");
      if (worldMessage) this._fail(worldMessage, true);  // drawn as far as it could be read
      this._draw(0);
      this._emit("ready", { world: worldUrl });
      const autoplay = this.getAttribute("autoplay") !== "off";
      if (stream) {
        if (this.getAttribute("representation")) this._forced = this.getAttribute("representation");
        // The first frame finished before the stream starts: software GL compiles the programs
        // at their first draw, and a page blocked meanwhile reads the stream's first burst in one
        // go, which the core's throughput estimate takes for a fast link (it chose raw through a
        // 28.8 kbit/s modem so). One pixel read back waits for the GPU, here rather than then.
        const gl = this._canvas.getContext("webgl2");
        if (gl) gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
        await this._openStream(this._streamUrl, autoplay);
      } else if (autoplay && !this.hasAttribute("debug")) {
        this.play();
      }
      this._overlayText();
    }

    // A manifest (JSON, listing representations: fetched here, read by the core) or one
    // representation's .hms URL.
    async _openStream(url, autoplay) {
      let text = "";
      if (isManifest(url)) {
        text = new TextDecoder().decode(await (this._manifestBytes || fetchBytes(url, "manifest")));
        let manifest = null;
        try {
          manifest = JSON.parse(text);
        } catch (e) {
          manifest = null;  // the core says what is wrong with it
        }
        for (const r of (manifest && manifest.representations) || []) {
          const kbits = ((r.bytes_per_s || 0) * 8) / 1000;
          this._menu.appendChild(new Option(`${r.id} (${kbits.toFixed(1)} kbit/s)`, r.id));
        }
        if (this._forced) this._menu.value = this._forced;
        this._manifest = manifest || {};
      }
      const m = this._m;
      m.hanimTransport = {
        start: (player, id, requestUrl) => this._fetch(player, id, requestUrl),
        cancel: (player, id) => {
          const a = this._fetches.get(id);
          if (a) a.abort();
          this._fetches.delete(id);
        },
      };
      this._autoplay = autoplay;
      this._streaming = true;
      this._live = true;
      const r = m.ccall("hp_stream_open", "number", ["number", "string", "string", "string",
        "number"], [this._player, url, text, this._forced, clock()]);
      if (r !== 0) {
        this._streaming = false;
        this._live = false;
        throw new Error(this._message());
      }
      this._stats.representation = "stream";
      this._tick();
    }

    // The transport's start(): one GET read by a pull-based reader, paused while the core does
    // not want bytes; every report goes to the core with the request's id.
    async _fetch(player, id, url) {
      const m = this._m;
      const abort = new AbortController();
      this._fetches.set(id, abort);
      const finish = (code, text) => {
        this._fetches.delete(id);
        if (abort.signal.aborted) return;
        m.ccall("hp_stream_finish", null, ["number", "number", "number", "number", "string"],
          [player, id, clock(), code, text]);
        this._kick();
      };
      let res;
      try {
        res = await fetch(url, { signal: abort.signal, cache: "no-store" });
      } catch (e) {
        finish(CODE_TRANSFER, `cannot be fetched (${e.message})`);
        return;
      }
      if (abort.signal.aborted) return;
      let head = 17 + res.statusText.length;  // the head's size as fetch() lets it be known
      res.headers.forEach((v, k) => (head += k.length + v.length + 4));
      const retry = parseFloat(res.headers.get("Retry-After") || "0") || 0;
      const location = res.headers.get("Location") || "";
      const ended = res.headers.get("Hanim-Stream-Ended") === "1" ? 1 : 0;
      const epoch = res.headers.get("Hanim-Epoch") || "";
      m.ccall("hp_stream_headers", null, ["number", "number", "number", "number", "number",
        "number", "string", "number", "string"], [player, id, clock(), res.status, head, retry,
        location, ended, epoch]);
      this._kick();
      if (!res.body) {
        finish(0, "");
        return;
      }
      const reader = res.body.getReader();
      abort.signal.addEventListener("abort", () => reader.cancel().catch(() => {}));
      let got = 0;
      for (;;) {
        let wants;
        while ((wants = m._hp_stream_wants(player, id)) === 0) await sleep(20);
        if (wants < 0 || abort.signal.aborted) {
          reader.cancel().catch(() => {});
          this._fetches.delete(id);
          return;
        }
        let next;
        try {
          next = await reader.read();
        } catch (e) {
          finish(got ? CODE_CONNECTION_CUT : CODE_TRANSFER, e.message || String(e));
          return;
        }
        if (abort.signal.aborted) return;
        if (next.done) break;
        const chunk = next.value;
        got += chunk.length;
        const p = m._malloc(Math.max(1, chunk.length));
        m.HEAPU8.set(chunk, p);
        m._hp_stream_bytes(player, id, clock(), p, chunk.length);
        m._free(p);
        this._kick();
      }
      finish(0, "");
    }

    // A tick soon (bytes arrived, a request ended): the core decodes them without waiting for
    // the next animation frame or timer.
    _kick() {
      if (!this._kickPending) {
        this._kickPending = true;
        setTimeout(() => {
          this._kickPending = false;
          this._tick();
        }, 0);
      }
    }

    // The core pumped (bounded work), frames taken while playing, the stats read and the
    // events fired; then the next tick is scheduled: soon while work is left, else by the
    // core's wake_at (at most 250 ms away: its stall timers want a pump every second or so).
    _tick() {
      if (!this._live || !this._player) return;
      const m = this._m;
      const now = clock();
      const r = m._hp_stream_tick(this._player, now, this._playing ? 1 : 0);
      this._readStats(now);
      // Played to its end (next_frame said Ended): it loops, or the last pose holds (loop).
      if (r >= 0 && (r & 15) === 3 && !this._seen.ended) {
        this._seen.ended = true;
        this._emit("ended", { time: this._time, played: this._stats.played });
      }
      clearTimeout(this._timer);
      this._timer = 0;
      if (!this._live) return;
      let wait = 250;
      const wake = m._hp_stream_wake_at(this._player);
      if (wake >= 0) wait = Math.min(wait, Math.max(0, (wake - now) * 1000));
      if (r >= 16) wait = 0;
      this._timer = setTimeout(() => this._tick(), wait);
    }

    _readStats(now) {
      let st;
      try {
        st = JSON.parse(this._m.UTF8ToString(this._m._hp_stream_stats(this._player, now)));
      } catch (e) {
        return;
      }
      const s = this._stats, seen = this._seen;
      s.representation = st.representation || "stream";
      s.kbits = st.kbits;
      s.rate_kbits = st.rate_kbits;
      s.buffer = st.buffer;
      s.stalls = st.stalls;
      s.bytes = st.bytes;
      s.blocks = st.blocks;
      s.switches = st.switches;
      s.reconnects = st.reconnects;
      s.damaged = st.damaged;
      s.startup_ms = st.startup_ms;
      s.played = st.played;
      s.looping = st.looping;
      s.core = st;
      if (st.representation && seen.representation && st.representation !== seen.representation)
        this._emit("switch", { from: seen.representation, to: st.representation });
      if (st.representation) seen.representation = st.representation;
      if (st.stalls > seen.stalls) this._emit("stall", { stalls: st.stalls, time: this._time });
      seen.stalls = st.stalls;
      if (st.damaged > seen.damaged) {
        // Skipped, as on the desktop: said, and the stream plays on.
        this._fail(`damaged stream: ${st.damaged} damaged packet(s) skipped` +
          (st.damage ? ` (${st.damage})` : ""), true);
      }
      seen.damaged = st.damaged;
      // A scene's characters put on the world's humanoids at its first frame, and again when a
      // character first plays or its joints change (its definition sent later): what a mapping
      // said (a humanoid naming a character the stream lacks, ...), shown as a .hms file's is,
      // once per mapping that says something new.
      if (st.mapping && st.mappings > (seen.mappings || 0) && st.mapping !== seen.mapping)
        this._fail(st.mapping, true);
      if (st.mappings > (seen.mappings || 0)) seen.mapping = st.mapping;
      seen.mappings = st.mappings;
      if (st.failed && !seen.failed) {
        seen.failed = true;
        this._fail(st.error || "the stream failed");
      }
      if (st.ended || st.failed) this._streaming = false;
      // Playback starts with the first block.
      if (st.blocks > 0 && !seen.blocks && this._autoplay && !this._playing &&
          !this.hasAttribute("debug")) {
        this._time = 0;
        this.play();
      }
      seen.blocks = st.blocks;
      if (!this._playing || now * 1000 - (this._overlayAt || 0) > 250) {
        this._overlayAt = now * 1000;
        this._overlayText();
      }
    }

    _status() {
      try {
        return JSON.parse(this._m.UTF8ToString(this._m._hp_status(this._player)));
      } catch (e) {
        return {};
      }
    }

    // Calls fn(player, name, bytes, size) with `bytes` copied into the module's heap.
    _call(fn, name, bytes) {
      const m = this._m;
      const p = m._malloc(Math.max(1, bytes.length));
      m.HEAPU8.set(bytes, p);
      const r = m.ccall(fn, "number", ["number", "string", "number", "number"],
        [this._player, name, p, bytes.length]);
      m._free(p);
      return r;
    }

    _message() {
      return this._m ? this._m.UTF8ToString(this._m._hp_message(this._player)).trim() : "";
    }

    _draw(seconds) {
      if (!this._player) return;
      if (this._m._hp_frame(this._player, seconds) !== 0) {
        this.pause();
        this._fail(this._message());
        return;
      }
      this._runtimeDiagnostics();
      if (!this._firstFrame) {
        this._firstFrame = true;
        performance.mark("hanim-first-frame");
        // A debug page (the tests, scripts/web_first_frame.py) also marks when the GPU has
        // finished the frame's pixels: one pixel read back waits for them.
        if (this.hasAttribute("debug")) {
          const gl = this._canvas.getContext("webgl2");
          if (gl) gl.readPixels(0, 0, 1, 1, gl.RGBA, gl.UNSIGNED_BYTE, new Uint8Array(4));
          performance.mark("hanim-first-pixels");
        }
      }
      if (this._playing && performance.now() - (this._overlayAt || 0) > 250) {
        this._overlayAt = performance.now();
        this._overlayText();
      }
    }

    _overlayText() {
      const s = this._stats;
      if (!s.representation) {
        this._overlay.style.display = "none";
        return;
      }
      this._overlay.style.display = "";
      if (!this._live) s.buffer = this._status().duration || 0;  // a file: all of it
      const mode = this._forced ? " (forced)" : this._manifest ? " (auto)" : "";
      // A scene: how many humanoids its characters move.
      const playing = (this._status().playing || []).length;
      this._overlay.textContent = `${s.representation}${mode}  ${s.kbits.toFixed(1)} kbit/s  ` +
        `buffer ${s.buffer.toFixed(1)} s  stalls ${s.stalls}` +
        (playing > 1 ? `  ${playing} humanoids` : "");
    }

    // Shows `message` in the element and fires `error`; `keepGoing`: the page plays on (a
    // damaged stream whose bad packets were skipped).
    // The runtime's new diagnostics (a Script's exception, ...) as error events that go on.
    _runtimeDiagnostics() {
      const r = JSON.parse(this._m.UTF8ToString(
        this._m._hp_runtime_diagnostics(this._player, this._diagnosed)));
      // Fewer than before: the runtime started again (time went back), its load's said already.
      this._diagnosed = r.count;
      for (const d of r.new) this._fail(`${d.text}: ${d.detail}`, true, d.code);
    }

    // Where Scripts run (see the scripts attribute at the top).
    get scripts() {
      return this._scripts || "";
    }

    _fail(message, keepGoing = false, code = "") {
      this._messageBox.textContent = message;
      this._messageBox.style.display = "block";
      if (keepGoing) setTimeout(() => (this._messageBox.style.display = "none"), 6000);
      this._emit("error", code ? { message, code } : { message });
    }

    _emit(name, detail) {
      this.dispatchEvent(new CustomEvent(name, { detail }));
    }

    // Orbit (left drag, one finger), pan (shift or middle drag, two fingers), zoom (wheel, right
    // drag, pinch).
    _pointerInput() {
      const c = this._canvas;
      const down = new Map();
      let pinch = 0;
      const redraw = () => {
        if (!this._playing) this._draw(this._time);
      };
      c.addEventListener("contextmenu", (e) => e.preventDefault());
      c.addEventListener("pointerdown", (e) => {
        c.setPointerCapture(e.pointerId);
        down.set(e.pointerId, { x: e.clientX, y: e.clientY, button: e.button, shift: e.shiftKey });
      });
      const up = (e) => {
        down.delete(e.pointerId);
        pinch = 0;
      };
      c.addEventListener("pointerup", up);
      c.addEventListener("pointercancel", up);
      c.addEventListener("pointermove", (e) => {
        const d = down.get(e.pointerId);
        if (!d || !this._player) return;
        const dx = e.clientX - d.x, dy = e.clientY - d.y;
        d.x = e.clientX;
        d.y = e.clientY;
        const m = this._m;
        if (down.size === 2) {
          const [a, b] = [...down.values()];
          const dist = Math.hypot(a.x - b.x, a.y - b.y);
          if (pinch > 0 && dist > 0) m._hp_zoom(this._player, pinch / dist);
          pinch = dist;
          m._hp_pan(this._player, dx / 2, dy / 2);
        } else if (d.button === 1 || d.shift) {
          m._hp_pan(this._player, dx, dy);
        } else if (d.button === 2) {
          m._hp_zoom(this._player, Math.exp(dy * 0.01));
        } else {
          m._hp_orbit(this._player, dx, dy);
        }
        redraw();
      });
      c.addEventListener("wheel", (e) => {
        if (!this._player) return;
        e.preventDefault();
        this._m._hp_zoom(this._player, Math.pow(0.9, -Math.sign(e.deltaY)));
        redraw();
      }, { passive: false });
    }
  }

  if (!customElements.get("hanim-player")) customElements.define("hanim-player", HanimPlayer);
})();
