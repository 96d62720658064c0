// TRACC-Sim: the browser side of `gridcover sim` (docs/sim.md). No framework, no CDN.
"use strict";

(() => {
  // ---------------------------------------------------------------- constants
  const FREE = 0, OBST = 1, OUT = 2;
  const K_START = 0, K_FLOW = 1, K_DETOUR = 2, K_SWEEP = 3;
  const LOG_MAX = 400;            // entries kept in the traversal log's DOM
  const ARROW_MAX_STEPS = 20000;  // draw every move as an arrow up to this many steps
  const TRAIL = 400;              // on bigger runs, the last moves are drawn as a trail
  const $ = (id) => document.getElementById(id);

  function rgba(hex) {  // "#rrggbb" -> packed little-endian RGBA for a Uint32 ImageData view
    const v = parseInt(hex.slice(1), 16);
    return (0xff << 24 | (v & 0xff) << 16 | (v >> 8 & 0xff) << 8 | v >> 16) >>> 0;
  }
  const C = {
    free: rgba("#ffffff"), obstacle: rgba("#2b313a"), outside: rgba("#39404a"),
    unknown: rgba("#b9bfc8"), unknownObs: rgba("#989fa9"), safe: rgba("#ffffff"),
    unsafe: rgba("#c2412d"), vflow: rgba("#cfe3fb"), vdiv: rgba("#d3f0cf"),
  };
  const INK = { flow: "#1f6fd6", div: "#1f9d48", agent: "#ff8c00", blocked: "#d6336c",
    fpShade: "rgba(255,140,0,0.22)", fpHidden: "rgba(120,60,0,0.55)",
    grid: "rgba(40,50,65,0.16)", label: "rgba(40,50,65,0.45)", start: "#1d2733" };

  // ---------------------------------------------------------------- helpers
  function b64ToBytes(s) {
    const bin = atob(s), n = bin.length, out = new Uint8Array(n);
    for (let i = 0; i < n; i++) out[i] = bin.charCodeAt(i);
    return out;
  }
  function bytesToB64(u8) {
    let s = "";
    for (let i = 0; i < u8.length; i += 0x8000) s += String.fromCharCode.apply(null, u8.subarray(i, i + 0x8000));
    return btoa(s);
  }
  function b64ToI32(s) { const b = b64ToBytes(s); return new Int32Array(b.buffer, 0, b.length >> 2); }
  const b64url = (s) => s.replace(/\+/g, "-").replace(/\//g, "_").replace(/=+$/, "");
  const unb64url = (s) => { s = s.replace(/-/g, "+").replace(/_/g, "/"); while (s.length % 4) s += "="; return s; };
  const fmtInt = (n) => n.toLocaleString("en-US");
  const pct = (x) => (100 * x).toFixed(2) + " %";
  const cid = (i) => "C" + (i + 1);

  async function api(path, body, isForm) {
    const opt = body === undefined ? {} : {
      method: "POST",
      body: isForm ? body : JSON.stringify(body),
      headers: isForm ? {} : { "Content-Type": "application/json" },
    };
    let res;
    try { res = await fetch(path, opt); } catch (e) { throw new Error("the server does not answer"); }
    const ct = res.headers.get("content-type") || "";
    if (!res.ok) {
      let msg = res.status + " " + res.statusText;
      if (ct.includes("json")) { try { msg = (await res.json()).error || msg; } catch (e) { /* keep */ } }
      throw new Error(msg);
    }
    return res;
  }

  let statusTimer = 0;
  function status(text, kind) {
    const el = $("status");
    el.textContent = text;
    el.className = "status" + (kind ? " " + kind : "");
    el.title = text;
    clearTimeout(statusTimer);
  }

  async function deflate(u8) {
    if (typeof CompressionStream === "undefined") return null;
    const cs = new Blob([u8]).stream().pipeThrough(new CompressionStream("deflate"));
    return new Uint8Array(await new Response(cs).arrayBuffer());
  }
  async function inflate(u8) {
    const ds = new Blob([u8]).stream().pipeThrough(new DecompressionStream("deflate"));
    return new Uint8Array(await new Response(ds).arrayBuffer());
  }

  // ---------------------------------------------------------------- app state
  const S = {
    meta: null,
    field: null,        // {name, h, w, cells: Uint8Array, start: [r, c], source, resolution}
    fieldVersion: 0,
    tool: "paint",
    showTruth: true,
    showFootprint: true,
    view: { zoom: 1, cx: 0, cy: 0 },   // zoom relative to "fit", centre in cell units
    panes: [],
    compare: false,
    k: 0, maxK: 0, playing: false, speed: 25, acc: 0, last: 0,
  };

  // ---------------------------------------------------------------- the sensor's footprint
  // The server sends the run's sensor as its offsets (the agent's cell first) and, for line
  // of sight, each offset's ray: the offsets whose obstacle hides it (gridcover.sensors).
  // Sensing from a cell = every in-bounds offset not yet sensed whose ray holds no obstacle
  // of the truth (off the grid and outside cells block nothing), as the library senses.
  const CROSS_FP = { name: "cross", los: false, offsets: [[0, 0], [-1, 0], [0, -1], [0, 1], [1, 0]], ray_ptr: null, ray_cells: null };
  function compileFootprint(fp, w) {
    const k = fp.offsets.length, dr = new Int32Array(k), dc = new Int32Array(k), fd = new Int32Array(k);
    let R = 0;
    const inFp = new Set();
    for (let q = 0; q < k; q++) {
      dr[q] = fp.offsets[q][0]; dc[q] = fp.offsets[q][1]; fd[q] = dr[q] * w + dc[q];
      R = Math.max(R, Math.abs(dr[q]), Math.abs(dc[q]));
      inFp.add(dr[q] + "," + dc[q]);
    }
    const los = !!fp.los && !!fp.ray_ptr;
    const ptr = los ? Int32Array.from(fp.ray_ptr) : null;
    const nc = los ? fp.ray_cells.length : 0;
    const rr = new Int32Array(nc), rc = new Int32Array(nc), rf = new Int32Array(nc);
    for (let p = 0; p < nc; p++) { rr[p] = fp.ray_cells[p][0]; rc[p] = fp.ray_cells[p][1]; rf[p] = rr[p] * w + rc[p]; }
    const cross = k === 5 && CROSS_FP.offsets.every(([a, b]) => inFp.has(a + "," + b));
    return { name: fp.name, k, dr, dc, fd, R, los, ptr, rr, rc, rf, inFp, cross };
  }
  // whether offset q of footprint F, seen from (r, c) of field f, is hidden by an obstacle
  function rayBlocked(F, f, i, r, c, q, interior) {
    if (!F.los) return false;
    const cells = f.cells, h = f.h, w = f.w;
    for (let p = F.ptr[q]; p < F.ptr[q + 1]; p++) {
      if (interior) { if (cells[i + F.rf[p]] === OBST) return true; continue; }
      const br = r + F.rr[p], bc = c + F.rc[p];
      if (br >= 0 && br < h && bc >= 0 && bc < w && cells[br * w + bc] === OBST) return true;
    }
    return false;
  }

  // a step's heading from the signs of its row and column change, in 45-degree units
  // clockwise from east (0 east, 1 south-east, 2 south, ... 7 north-east); -1: no change
  function heading8(dr, dc) {
    if (dr === 0) return dc === 0 ? -1 : dc > 0 ? 0 : 4;
    if (dr > 0) return dc === 0 ? 2 : dc > 0 ? 1 : 3;
    return dc === 0 ? 6 : dc > 0 ? 7 : 5;
  }

  // ---------------------------------------------------------------- a run's playback state
  class Playback {
    constructor(field, run) {
      this.f = field; this.run = run;
      const n = field.h * field.w;
      this.sensed = new Uint8Array(n);
      this.visited = new Uint8Array(n);
      this.laneCnt = new Uint8Array(n);
      this.laneLast = new Int32Array(n);
      this.F = compileFootprint(run.footprint || CROSS_FP, field.w);
      this.motion = run.meta.motion || run.motion || 4;
      // Rr's denominator stays the cross's whatever the sensor (gridcover.metrics)
      this.crossSeen = this.F.cross ? null : new Uint8Array(n);
      let inside = 0;
      for (let i = 0; i < n; i++) if (field.cells[i] !== OUT) inside++;
      this.inside = inside;
      this.k = -1;
    }
    reset() {
      this.sensed.fill(0); this.visited.fill(0); this.laneCnt.fill(0); this.laneLast.fill(0);
      if (this.crossSeen) this.crossSeen.fill(0);
      this.crossInside = 0;
      this.k = -1; this.visitedCount = 0; this.sensedInside = 0; this.found = 0; this.turns = 0;
      this.redundant = 0; this.prevD = 0; this.prevHoriz = false; this.lane = 0;
      this.prevHead = -1; this.length = 0;
    }
    // advance to step k (index into the path); returns true if it had to start over
    seek(k, paint) {
      k = Math.max(0, Math.min(k, this.run.n - 1));
      let restarted = false;
      if (k < this.k || this.k < 0) { this.reset(); restarted = true; }
      for (let j = this.k + 1; j <= k; j++) this.step(j, restarted ? null : paint);
      this.k = k;
      return restarted;
    }
    sense(x, paint) {
      if (this.sensed[x]) return;
      this.sensed[x] = 1;
      const t = this.f.cells[x];
      if (t !== OUT) { this.sensedInside++; if (t === OBST) this.found++; }
      if (paint) paint(x);
    }
    crossSee(x) {
      if (this.crossSeen[x]) return;
      this.crossSeen[x] = 1;
      if (this.f.cells[x] !== OUT) this.crossInside++;
    }
    // sense from cell i (row r, column c) with the run's footprint
    senseFrom(i, r, c, paint) {
      const F = this.F, f = this.f, h = f.h, w = f.w, R = F.R, sensed = this.sensed;
      const interior = r - R >= 0 && r + R < h && c - R >= 0 && c + R < w;
      for (let q = 0; q < F.k; q++) {
        let j;
        if (interior) j = i + F.fd[q];
        else {
          const rr = r + F.dr[q], cc = c + F.dc[q];
          if (rr < 0 || rr >= h || cc < 0 || cc >= w) continue;
          j = rr * w + cc;
        }
        if (sensed[j]) continue;
        if (F.los && rayBlocked(F, f, i, r, c, q, interior)) continue;
        this.sense(j, paint);
      }
    }
    // the footprint's cells around cell i: [flat index, in sight] for each in-bounds offset
    footprintAt(i) {
      const F = this.F, f = this.f, w = f.w, h = f.h, r = (i / w) | 0, c = i - r * w, out = [];
      for (let q = 0; q < F.k; q++) {
        const rr = r + F.dr[q], cc = c + F.dc[q];
        if (rr < 0 || rr >= h || cc < 0 || cc >= w) continue;
        out.push([rr * w + cc, !rayBlocked(F, f, i, r, c, q, false)]);
      }
      return out;
    }
    bump(x) {
      if (this.laneLast[x] === this.lane) return;
      this.laneLast[x] = this.lane;
      if (this.laneCnt[x] < 2 && ++this.laneCnt[x] === 2 && this.f.cells[x] !== OUT) this.redundant++;
    }
    laneCol(i) {
      const w = this.f.w, h = this.f.h, r = (i / w) | 0;
      this.bump(i);
      if (r > 0) this.bump(i - w);
      if (r < h - 1) this.bump(i + w);
    }
    laneEnd(i, d) {
      const w = this.f.w, c = i % w;
      if (c + d >= 0 && c + d < w) this.bump(i + d);
    }
    step(j, paint) {
      const path = this.run.path, i = path[j], w = this.f.w, h = this.f.h;
      const r = (i / w) | 0, c = i - r * w;
      if (!this.visited[i]) {
        const kd = this.run.kinds[j];
        this.visited[i] = kd === K_START ? K_FLOW : kd;
        this.visitedCount++;
      }
      if (this.F.cross) {
        this.sense(i, null);
        if (r > 0) this.sense(i - w, paint);
        if (r < h - 1) this.sense(i + w, paint);
        if (c > 0) this.sense(i - 1, paint);
        if (c < w - 1) this.sense(i + 1, paint);
      } else {
        this.senseFrom(i, r, c, paint);
        this.crossSee(i);
        if (r > 0) this.crossSee(i - w);
        if (r < h - 1) this.crossSee(i + w);
        if (c > 0) this.crossSee(i - 1);
        if (c < w - 1) this.crossSee(i + 1);
      }
      if (paint) paint(i);
      if (j > 0) {  // turns, length and lanes exactly as gridcover.metrics counts them
        const a = path[j - 1], d = i - a, ar = (a / w) | 0, ac = a - ar * w;
        const sr = r - ar, sc = c - ac;
        if (this.motion === 8) {  // the heading change in 45-degree units
          const head = heading8(sr, sc);
          if (head >= 0) {
            if (this.prevHead >= 0) { const t = Math.abs(head - this.prevHead); this.turns += t > 4 ? 8 - t : t; }
            this.prevHead = head;
          }
        } else if (j > 1 && d !== this.prevD) this.turns++;
        this.length += sr === 0 || sc === 0 ? Math.abs(sr + sc) : Math.hypot(sr, sc);
        // a step along the row (a diagonal step is not: it ends a lane)
        const horiz = sr === 0 && (sc === 1 || sc === -1);
        if (horiz) {
          if (!(this.prevHoriz && d === this.prevD)) {
            this.lane++;
            this.laneCol(path[j - 1]);
            this.laneEnd(path[j - 1], -d);
          }
          this.laneCol(i);
          this.laneEnd(i, d);
        }
        this.prevD = d; this.prevHoriz = horiz;
      }
    }
    color(i) {
      const t = this.f.cells[i];
      if (t === OUT) return C.outside;
      const v = this.visited[i];
      if (v) return v === K_FLOW ? C.vflow : C.vdiv;
      if (this.sensed[i]) return t === OBST ? C.unsafe : C.safe;
      return t === OBST && S.showTruth ? C.unknownObs : C.unknown;
    }
  }

  // ---------------------------------------------------------------- a pane: canvas + metrics + log
  class Pane {
    constructor(root) {
      this.root = root;
      this.canvas = root.querySelector("canvas");
      this.ctx = this.canvas.getContext("2d");
      this.title = root.querySelector(".pane-title");
      this.sub = root.querySelector(".pane-sub");
      this.hover = root.querySelector(".hover");
      this.metrics = root.querySelector(".metrics");
      this.unscanned = root.querySelector(".unscanned");
      this.log = root.querySelector(".log");
      this.pb = null;
      this.off = document.createElement("canvas");
      this.offCtx = this.off.getContext("2d");
      this.img = null; this.pix = null;
      this.dirty = null;
      this.logFrom = 0; this.logTo = -1;
      new ResizeObserver(() => this.resize()).observe(this.canvas.parentElement);
      attachPointer(this);
    }
    resize() {
      const el = this.canvas.parentElement, dpr = window.devicePixelRatio || 1;
      const w = Math.max(1, Math.round(el.clientWidth * dpr)), h = Math.max(1, Math.round(el.clientHeight * dpr));
      if (this.canvas.width !== w || this.canvas.height !== h) { this.canvas.width = w; this.canvas.height = h; }
      this.draw();
    }
    setField(f) {
      this.f = f; this.pb = null;
      if (this.off.width !== f.w || this.off.height !== f.h) { this.off.width = f.w; this.off.height = f.h; }
      this.img = this.offCtx.createImageData(f.w, f.h);
      this.pix = new Uint32Array(this.img.data.buffer);
      this.repaintAll();
      this.title.textContent = "Field";
      this.sub.textContent = `${f.name} · ${f.h}×${f.w}`;
      this.metrics.innerHTML = "";
      this.addMetric("Size", `${f.h} × ${f.w}`);
      let obs = 0, out = 0;
      for (let i = 0; i < f.cells.length; i++) { if (f.cells[i] === OBST) obs++; else if (f.cells[i] === OUT) out++; }
      this.addMetric("Obstacles", fmtInt(obs));
      if (out) this.addMetric("Outside", fmtInt(out));
      this.addMetric("Start", `${cid(f.start[0] * f.w + f.start[1])} (${f.start[0]}, ${f.start[1]})`);
      this.unscanned.textContent = "Press Run to cover this field.";
      this.log.innerHTML = ""; this.logFrom = 0; this.logTo = -1;
      this.draw();
    }
    setRun(run, label) {
      this.pb = new Playback(this.f, run);
      this.title.textContent = label;
      const p = run.meta.params, ps = Object.keys(p).map((k) => `${k}=${p[k]}`).join(", ");
      const motion = run.meta.motion || run.motion || 4;
      this.sub.textContent = `${this.f.name} · ${this.f.h}×${this.f.w} · sensor ${run.meta.sensor || "cross"} · motion ${motion}` + (ps ? ` · ${ps}` : "");
      this.metrics.innerHTML = "";
      this.m = {};
      for (const [key, name] of [["step", "Step"], ["moves", "Moves"], ["length", "Length"], ["coverage", "Sensing coverage"], ["vcov", "Visit coverage"],
        ["sensed", "Sensed"], ["visited", "Visited"], ["revisits", "Revisits"], ["rr", "Redundancy Rr"],
        ["turns", "Turns"], ["found", "Obstacles found"], ["unsensed", "Not scanned"], ["status", "Status"]]) {
        this.m[key] = this.addMetric(name, "");
      }
      this.log.innerHTML = ""; this.logFrom = 0; this.logTo = -1;
      this.seek(0);
    }
    addMetric(name, value) {
      const dt = document.createElement("dt"), dd = document.createElement("dd");
      dt.textContent = name; dd.textContent = value;
      this.metrics.append(dt, dd);
      return dd;
    }
    repaintAll() {
      const f = this.f, n = f.h * f.w, pix = this.pix, pb = this.pb;
      if (pb) { for (let i = 0; i < n; i++) pix[i] = pb.color(i); }
      else {
        for (let i = 0; i < n; i++) { const t = f.cells[i]; pix[i] = t === FREE ? C.free : t === OBST ? C.obstacle : C.outside; }
      }
      this.dirty = [0, 0, f.w - 1, f.h - 1];
    }
    markCell(i) {  // repaint cell i into the offscreen image and grow the dirty box
      const w = this.f.w, r = (i / w) | 0, c = i - r * w;
      this.pix[i] = this.pb ? this.pb.color(i) : (this.f.cells[i] === FREE ? C.free : this.f.cells[i] === OBST ? C.obstacle : C.outside);
      const d = this.dirty;
      if (!d) this.dirty = [c, r, c, r];
      else { if (c < d[0]) d[0] = c; if (r < d[1]) d[1] = r; if (c > d[2]) d[2] = c; if (r > d[3]) d[3] = r; }
    }
    seek(k) {
      if (!this.pb) return;
      const restarted = this.pb.seek(k, (x) => this.markCell(x));
      if (restarted) this.repaintAll();
      this.updateMetrics();
      this.updateLog();
      this.draw();
    }
    flush() {
      if (!this.dirty) return;
      const [x0, y0, x1, y1] = this.dirty;
      this.offCtx.putImageData(this.img, 0, 0, x0, y0, x1 - x0 + 1, y1 - y0 + 1);
      this.dirty = null;
    }
    updateMetrics() {
      const pb = this.pb, run = pb.run, m = this.m, k = pb.k, M = run.meta.metrics;
      const atEnd = k === run.n - 1;
      m.step.textContent = `${fmtInt(k)} / ${fmtInt(run.n - 1)}`;
      m.moves.textContent = fmtInt(k);
      const len = pb.length;  // a diagonal step is sqrt 2 long
      m.length.textContent = Math.abs(len - Math.round(len)) < 1e-9 ? fmtInt(Math.round(len)) : len.toFixed(2);
      m.coverage.textContent = pct(M.sensable ? Math.min(1, pb.sensedInside / M.sensable) : 1);
      const comp = M.visit_coverage ? M.visited / M.visit_coverage : 0;  // the start's component
      m.vcov.textContent = pct(comp ? Math.min(1, pb.visitedCount / comp) : 1);
      m.sensed.textContent = `${fmtInt(pb.sensedInside)} / ${fmtInt(M.sensable)}`;
      m.visited.textContent = fmtInt(pb.visitedCount);
      m.revisits.textContent = fmtInt(k + 1 - pb.visitedCount);
      const crossSensed = pb.F.cross ? pb.sensedInside : pb.crossInside;
      m.rr.textContent = pct(crossSensed ? pb.redundant / crossSensed : 0);
      m.turns.textContent = fmtInt(pb.turns);
      m.found.textContent = fmtInt(pb.found);
      // obstacle cells inside walls could never be sensed: they are not "not scanned"
      m.unsensed.textContent = fmtInt(pb.inside - pb.sensedInside - (M.interior_obstacles || 0));
      m.status.textContent = atEnd ? run.meta.status : "running";
      if (atEnd) {
        const w = this.f.w, bl = run.blocked, un = run.unsensed, LIST = 40;
        const blocked = new Set(bl);
        if (!un.length) { this.unscanned.textContent = "Not scanned: none — every sensable cell was sensed."; return; }
        const names = [];
        for (let q = 0; q < Math.min(un.length, LIST); q++) {
          const i = un[q];
          names.push(blocked.has(i) ? `<b>${cid(i)}</b> (blocked)` : cid(i));
        }
        this.unscanned.innerHTML = `Not scanned (${fmtInt(un.length)}, ${fmtInt(bl.length)} blocked): ` +
          names.join(", ") + (un.length > LIST ? ", …" : "") +
          (bl.length > LIST ? `<br>Blocked: ${Array.from(bl.subarray(0, LIST), cid).join(", ")}, …` : "");
        void w;
      } else {
        this.unscanned.textContent = `Not scanned so far: ${fmtInt(pb.inside - pb.sensedInside)} cells`;
      }
    }
    logSpan(j) {
      const kd = this.pb.run.kinds[j], cls = kd === K_START ? "o" : kd === K_FLOW ? "f" : kd === K_DETOUR ? "d" : "s";
      return `<span class="${cls}">${cid(this.pb.run.path[j])}</span> `;
    }
    updateLog() {
      const k = this.pb.k, log = this.log;
      const stick = log.scrollTop + log.clientHeight >= log.scrollHeight - 24;
      if (k > this.logTo && k - this.logTo <= 64 && this.logTo >= 0) {
        let html = "";
        for (let j = this.logTo + 1; j <= k; j++) html += this.logSpan(j);
        log.insertAdjacentHTML("beforeend", html);
        this.logTo = k;
        let extra = (this.logTo - this.logFrom + 1) - LOG_MAX;
        if (extra > 0) {
          const more = log.querySelector(".more");
          while (extra-- > 0) {
            const first = more ? more.nextElementSibling : log.firstElementChild;
            if (!first) break;
            // the entry and the space after it
            if (first.nextSibling && first.nextSibling.nodeType === 3) first.nextSibling.remove();
            first.remove();
            this.logFrom++;
          }
          this.setMore();
        }
      } else if (k !== this.logTo) {
        this.logFrom = Math.max(0, k - LOG_MAX + 1); this.logTo = k;
        let html = "";
        for (let j = this.logFrom; j <= k; j++) html += this.logSpan(j);
        log.innerHTML = html;
        this.setMore();
      }
      if (stick || k === 0) log.scrollTop = log.scrollHeight;
    }
    setMore() {
      let more = this.log.querySelector(".more");
      if (this.logFrom === 0) { if (more) more.remove(); return; }
      if (!more) { more = document.createElement("span"); more.className = "more"; this.log.prepend(more); }
      more.textContent = `… ${fmtInt(this.logFrom)} earlier · `;
    }
    // ---- drawing
    layout() {
      const cw = this.canvas.width, ch = this.canvas.height, f = this.f;
      const fit = Math.min(cw / f.w, ch / f.h) * 0.98;
      const cs = fit * S.view.zoom;
      return { cs, x0: cw / 2 - S.view.cx * cs, y0: ch / 2 - S.view.cy * cs, cw, ch };
    }
    cellAt(px, py) {
      if (!this.f) return null;
      const L = this.layout(), dpr = window.devicePixelRatio || 1;
      const c = Math.floor((px * dpr - L.x0) / L.cs), r = Math.floor((py * dpr - L.y0) / L.cs);
      return r >= 0 && c >= 0 && r < this.f.h && c < this.f.w ? [r, c] : null;
    }
    draw() {
      if (!this.f || this.root.hidden) return;
      this.flush();
      const ctx = this.ctx, f = this.f, L = this.layout(), cs = L.cs;
      ctx.setTransform(1, 0, 0, 1, 0, 0);
      ctx.fillStyle = "#e6e9ee";
      ctx.fillRect(0, 0, L.cw, L.ch);
      ctx.imageSmoothingEnabled = cs < 1;
      ctx.drawImage(this.off, L.x0, L.y0, f.w * cs, f.h * cs);
      // visible cell range
      const c0 = Math.max(0, Math.floor(-L.x0 / cs)), c1 = Math.min(f.w - 1, Math.floor((L.cw - L.x0) / cs));
      const r0 = Math.max(0, Math.floor(-L.y0 / cs)), r1 = Math.min(f.h - 1, Math.floor((L.ch - L.y0) / cs));
      if (cs >= 7 && (c1 - c0 + 1) * (r1 - r0 + 1) < 200000) {
        ctx.strokeStyle = INK.grid; ctx.lineWidth = 1;
        ctx.beginPath();
        for (let c = c0; c <= c1 + 1; c++) { const x = Math.round(L.x0 + c * cs) + 0.5; ctx.moveTo(x, L.y0 + r0 * cs); ctx.lineTo(x, L.y0 + (r1 + 1) * cs); }
        for (let r = r0; r <= r1 + 1; r++) { const y = Math.round(L.y0 + r * cs) + 0.5; ctx.moveTo(L.x0 + c0 * cs, y); ctx.lineTo(L.x0 + (c1 + 1) * cs, y); }
        ctx.stroke();
      }
      if (cs >= 30 && (c1 - c0 + 1) * (r1 - r0 + 1) < 5000) {
        ctx.font = `${Math.round(Math.min(13, cs * 0.22) * 1)}px system-ui, sans-serif`;
        ctx.textBaseline = "top"; ctx.textAlign = "left";
        const pb = this.pb, named = pb && pb.k === pb.run.n - 1 ? new Set(pb.run.blocked) : null;
        for (let r = r0; r <= r1; r++) for (let c = c0; c <= c1; c++) {
          const i = r * f.w + c, t = f.cells[i];
          if (named && named.has(i)) continue;  // named in the middle, under its outline
          const dark = this.pb ? (this.pb.sensed[i] && t === OBST) || t === OUT : t !== FREE;
          const unknown = this.pb && !this.pb.sensed[i];
          ctx.fillStyle = dark ? "rgba(255,255,255,0.75)" : unknown ? "rgba(30,40,52,0.62)" : INK.label;
          ctx.fillText(cid(i), L.x0 + c * cs + 3, L.y0 + r * cs + 3);
        }
      }
      const cx = (i) => L.x0 + ((i % f.w) + 0.5) * cs, cy = (i) => L.y0 + (((i / f.w) | 0) + 0.5) * cs;
      // start marker
      const si = f.start[0] * f.w + f.start[1];
      ctx.strokeStyle = INK.start; ctx.lineWidth = Math.max(1.5, cs * 0.06);
      ctx.beginPath(); ctx.arc(cx(si), cy(si), Math.max(4, cs * 0.36), 0, 2 * Math.PI); ctx.stroke();
      if (!this.pb) return;
      const run = this.pb.run, k = this.pb.k, path = run.path, kinds = run.kinds;
      // path: every move as an arrow on small runs, else a trail of the last moves
      const from = run.n <= ARROW_MAX_STEPS ? 1 : Math.max(1, k - TRAIL + 1);
      if (cs >= 2 && k >= 1) {
        const lw = Math.max(1.2, Math.min(3.5, cs * 0.07));
        const heads = cs >= 12;
        for (const [kset, color, dash] of [[[K_FLOW], INK.flow, []], [[K_DETOUR], INK.div, []], [[K_SWEEP], INK.div, [Math.max(3, cs * 0.12), Math.max(2, cs * 0.08)]]]) {
          ctx.strokeStyle = color; ctx.fillStyle = color; ctx.lineWidth = lw; ctx.setLineDash(dash);
          ctx.beginPath();
          const tips = [];
          for (let j = from; j <= k; j++) {
            if (!kset.includes(kinds[j])) continue;
            const a = path[j - 1], b = path[j];
            const ax = cx(a), ay = cy(a), bx = cx(b), by = cy(b);
            // the unit direction: a diagonal step (motion 8) is drawn corner to corner
            const len = Math.hypot(bx - ax, by - ay) || 1, dx = (bx - ax) / len, dy = (by - ay) / len;
            const sh = heads ? cs * 0.2 : 0;
            ctx.moveTo(ax + dx * cs * 0.12, ay + dy * cs * 0.12); ctx.lineTo(bx - dx * sh, by - dy * sh);
            if (heads) tips.push([bx - dx * sh * 0.5, by - dy * sh * 0.5, dx, dy]);
          }
          ctx.stroke(); ctx.setLineDash([]);
          if (tips.length) {
            const s = Math.max(4, cs * 0.16);
            ctx.beginPath();
            for (const [x, y, dx, dy] of tips) {
              ctx.moveTo(x + dx * s * 0.6, y + dy * s * 0.6);
              ctx.lineTo(x - dx * s * 0.6 - dy * s * 0.55, y - dy * s * 0.6 + dx * s * 0.55);
              ctx.lineTo(x - dx * s * 0.6 + dy * s * 0.55, y - dy * s * 0.6 - dx * s * 0.55);
              ctx.closePath();
            }
            ctx.fill();
          }
        }
      }
      // the sensor's footprint around the agent: outlined, the cells in sight shaded
      if (S.showFootprint && cs >= 1.5) this.drawFootprint(ctx, L, path[k]);
      // blocked cells at the end
      if (k === run.n - 1 && run.blocked.length && run.blocked.length <= 20000) {
        ctx.strokeStyle = INK.blocked; ctx.lineWidth = Math.max(2, cs * 0.08);
        ctx.beginPath();
        for (const i of run.blocked) {
          const x = L.x0 + (i % f.w) * cs, y = L.y0 + ((i / f.w) | 0) * cs, m = Math.max(1, cs * 0.08);
          ctx.rect(x + m, y + m, Math.max(2, cs - 2 * m), Math.max(2, cs - 2 * m));
        }
        ctx.stroke();
        if (cs >= 30 && run.blocked.length <= 5000) {  // name them where the outline is
          ctx.fillStyle = INK.blocked; ctx.textAlign = "center"; ctx.textBaseline = "middle";
          ctx.font = `bold ${Math.round(Math.min(14, cs * 0.26))}px system-ui, sans-serif`;
          for (const i of run.blocked) {
            ctx.fillText(cid(i), L.x0 + ((i % f.w) + 0.5) * cs, L.y0 + (((i / f.w) | 0) + 0.5) * cs);
          }
        }
      }
      // the agent
      const ai = path[k], rad = Math.max(4.5, cs * 0.3);
      ctx.fillStyle = INK.agent; ctx.strokeStyle = "#ffffff"; ctx.lineWidth = Math.max(1.5, rad * 0.25);
      ctx.beginPath(); ctx.arc(cx(ai), cy(ai), rad, 0, 2 * Math.PI); ctx.fill(); ctx.stroke();
    }
  }

  // the footprint of the run's sensor at cell i: every offset in bounds outlined (the edges
  // between a footprint cell and a cell outside it), the cells sensed from here shaded (with
  // line of sight, the ones no obstacle hides: what the run's knowledge shows from i)
  Pane.prototype.drawFootprint = function (ctx, L, i) {
    const pb = this.pb, F = pb.F, f = this.f, w = f.w, cs = L.cs;
    const r0 = (i / w) | 0, c0 = i - r0 * w;
    const cells = pb.footprintAt(i);
    const ds = this.root.dataset;  // what is drawn, for the tests and for the curious
    ds.footprint = F.name; ds.footprintCells = cells.length;
    ds.footprintSeen = cells.reduce((n, x) => n + (x[1] ? 1 : 0), 0);
    ctx.fillStyle = INK.fpShade;
    ctx.beginPath();
    for (const [j, seen] of cells) if (seen) ctx.rect(L.x0 + (j % w) * cs, L.y0 + ((j / w) | 0) * cs, cs, cs);
    ctx.fill();
    if (F.los && cs >= 6) {  // the cells an obstacle hides: hatched
      ctx.strokeStyle = INK.fpHidden; ctx.lineWidth = Math.max(1, cs * 0.04);
      ctx.beginPath();
      for (const [j, seen] of cells) {
        if (seen) continue;
        const x = L.x0 + (j % w) * cs, y = L.y0 + ((j / w) | 0) * cs;
        ctx.moveTo(x + cs * 0.2, y + cs * 0.8); ctx.lineTo(x + cs * 0.8, y + cs * 0.2);
      }
      ctx.stroke();
    }
    ctx.strokeStyle = INK.agent; ctx.lineWidth = Math.max(1.5, Math.min(3, cs * 0.07));
    ctx.beginPath();
    for (const [j] of cells) {
      const r = (j / w) | 0, c = j - r * w, dr = r - r0, dc = c - c0;
      const x = L.x0 + c * cs, y = L.y0 + r * cs;
      if (!F.inFp.has(dr - 1 + "," + dc) || r === 0) { ctx.moveTo(x, y); ctx.lineTo(x + cs, y); }
      if (!F.inFp.has(dr + 1 + "," + dc) || r === f.h - 1) { ctx.moveTo(x, y + cs); ctx.lineTo(x + cs, y + cs); }
      if (!F.inFp.has(dr + "," + (dc - 1)) || c === 0) { ctx.moveTo(x, y); ctx.lineTo(x, y + cs); }
      if (!F.inFp.has(dr + "," + (dc + 1)) || c === w - 1) { ctx.moveTo(x + cs, y); ctx.lineTo(x + cs, y + cs); }
    }
    ctx.stroke();
  };

  // ---------------------------------------------------------------- pointer: paint, pan, zoom
  function attachPointer(pane) {
    const cv = pane.canvas;
    let drag = null;
    cv.addEventListener("contextmenu", (e) => e.preventDefault());
    cv.addEventListener("pointerdown", (e) => {
      if (!pane.f) return;
      cv.setPointerCapture(e.pointerId);
      const pan = S.tool === "pan" || e.shiftKey || e.button === 1 || e.button === 2;
      drag = { pan, x: e.offsetX, y: e.offsetY, last: null };
      if (!pan) editAt(pane, e.offsetX, e.offsetY, drag);
    });
    cv.addEventListener("pointermove", (e) => {
      const cell = pane.cellAt(e.offsetX, e.offsetY);
      showHover(pane, cell);
      if (!drag) return;
      if (drag.pan) {
        const L = pane.layout(), dpr = window.devicePixelRatio || 1;
        S.view.cx -= (e.offsetX - drag.x) * dpr / L.cs; S.view.cy -= (e.offsetY - drag.y) * dpr / L.cs;
        drag.x = e.offsetX; drag.y = e.offsetY;
        drawAll();
      } else editAt(pane, e.offsetX, e.offsetY, drag);
    });
    const end = () => { if (drag && !drag.pan && drag.last) fieldEdited(); drag = null; };
    cv.addEventListener("pointerup", end);
    cv.addEventListener("pointercancel", end);
    cv.addEventListener("pointerleave", () => showHover(pane, null));
    cv.addEventListener("wheel", (e) => {
      if (!pane.f) return;
      e.preventDefault();
      const L = pane.layout(), dpr = window.devicePixelRatio || 1;
      const mx = (e.offsetX * dpr - L.x0) / L.cs, my = (e.offsetY * dpr - L.y0) / L.cs;
      const z = Math.min(400, Math.max(0.5, S.view.zoom * Math.exp(-e.deltaY * 0.0015)));
      const ratio = S.view.zoom / z;
      S.view.cx = mx - (mx - S.view.cx) * ratio; S.view.cy = my - (my - S.view.cy) * ratio;
      S.view.zoom = z;
      drawAll();
    }, { passive: false });
  }

  function showHover(pane, cell) {
    if (!cell) { pane.hover.textContent = ""; return; }
    const f = pane.f, i = cell[0] * f.w + cell[1], t = f.cells[i];
    let what = t === OBST ? "obstacle" : t === OUT ? "outside" : "free";
    if (pane.pb) {
      const pb = pane.pb;
      what = t === OUT ? "outside" : pb.visited[i] ? "visited" : pb.sensed[i] ? (t === OBST ? "sensed unsafe" : "sensed safe") : "unknown";
    }
    pane.hover.textContent = `${cid(i)} · (${cell[0]}, ${cell[1]}) · ${what}`;
  }

  function editAt(pane, x, y, drag) {
    const cell = pane.cellAt(x, y);
    if (!cell) return;
    const f = S.field, i = cell[0] * f.w + cell[1];
    if (drag.last === i) return;
    drag.last = i;
    if (S.panes.some((p) => p.pb)) clearRuns();
    if (S.tool === "start") {
      if (f.cells[i] === FREE) { f.start = cell; }
      else { status(`${cid(i)} is not free: a start must be a free cell`, "error"); return; }
    } else {
      const v = S.tool === "paint" ? OBST : FREE;
      const si = f.start[0] * f.w + f.start[1];
      if (v === OBST && i === si) { status("the start cell cannot be an obstacle; move the start first", "error"); return; }
      if (f.cells[i] === v) return;
      f.cells[i] = v;
    }
    markEdited();
    for (const p of S.panes) { if (p.f === f) p.markCell(i); }
    drawAll();
  }
  function markEdited() {
    const f = S.field;
    if (f.source.type !== "cells") { f.source = { type: "cells" }; f.name = "custom field"; $("scenario").value = ""; }
    S.fieldVersion++;
  }
  function fieldEdited() { S.panes[0].setField(S.field); status("field edited: press Run"); }

  // ---------------------------------------------------------------- field loading
  function fieldFromJson(j, source) {
    return { name: j.name, h: j.height, w: j.width, cells: b64ToBytes(j.cells), start: j.start, source,
      resolution: j.resolution };
  }
  function setField(f, keepView) {
    S.field = f; S.fieldVersion++;
    clearRuns(true);
    if (!keepView) S.view = { zoom: 1, cx: f.w / 2, cy: f.h / 2 };
    $("rows").value = f.h; $("cols").value = f.w;
    $("scenario").value = f.source.type === "scenario" ? f.source.name : "";
    S.panes[0].setField(f);
    S.panes[1].setField(f);
    updateTransport();
  }
  async function loadScenario(name) {
    status(`loading ${name}…`, "busy");
    const j = await (await api("/api/scenario/" + encodeURIComponent(name))).json();
    setField(fieldFromJson(j, { type: "scenario", name }));
    status(`${name}: ${j.title}`);
  }
  async function generate(kind, h, w, seed) {
    status(`generating ${kind} ${h}×${w}…`, "busy");
    const j = await (await api("/api/generate", { kind, height: h, width: w, seed })).json();
    setField(fieldFromJson(j, { type: "gen", kind, h, w, seed }));
    status(`generated ${j.name}`);
  }
  async function upload(files) {
    const fd = new FormData();
    for (const f of files) fd.append("files", f, f.name);
    const cp = $("cellPixels").value.trim();
    if (cp) fd.append("cell_pixels", cp);
    status(`uploading ${Array.from(files, (f) => f.name).join(", ")}…`, "busy");
    const j = await (await api("/api/upload", fd, true)).json();
    setField(fieldFromJson(j, { type: "cells" }));
    status(`loaded ${j.name}: ${j.height}×${j.width}`);
  }
  function emptyField(h, w, keep) {
    const cells = new Uint8Array(h * w);
    let start = [0, 0];
    if (keep) {
      const o = keep;
      for (let r = 0; r < Math.min(h, o.h); r++) for (let c = 0; c < Math.min(w, o.w); c++) cells[r * w + c] = o.cells[r * o.w + c];
      if (o.start[0] < h && o.start[1] < w) start = o.start;
    }
    const si = start[0] * w + start[1];
    if (cells[si] !== FREE) cells[si] = FREE;
    return { name: "custom field", h, w, cells, start, source: { type: "cells" } };
  }
  function sizeFromInputs() {
    const h = parseInt($("rows").value, 10), w = parseInt($("cols").value, 10);
    const max = S.meta.limits.max_cells;
    if (!(h >= 1 && w >= 1)) throw new Error("rows and columns must be at least 1");
    if (h * w > max) throw new Error(`${h}×${w} = ${fmtInt(h * w)} cells is over the limit of ${fmtInt(max)}`);
    return [h, w];
  }

  // ---------------------------------------------------------------- planners and parameters
  function buildParams(container, planner, prefix, values) {
    container.innerHTML = "";
    const spec = S.meta.planners.find((p) => p.name === planner);
    if (!spec) return;
    for (const p of spec.params) {
      const div = document.createElement("div");
      div.className = "param";
      const id = `${prefix}-${p.name}`;
      const v = values && p.name in values ? values[p.name] : p.default;
      let input;
      const label = document.createElement("label");
      label.htmlFor = id;
      if (p.kind === "bool") {
        input = document.createElement("input"); input.type = "checkbox"; input.checked = v === true || v === "true";
        label.append(input, document.createTextNode(" " + p.name));
        div.append(label);
      } else {
        if (p.kind === "choice") {
          input = document.createElement("select");
          p.choices.forEach((ch, q) => { const o = document.createElement("option"); o.value = String(q); o.textContent = String(ch); if (String(ch) === String(v)) o.selected = true; input.append(o); });
        } else {
          input = document.createElement("input");
          input.type = p.kind === "int" || p.kind === "float" ? "number" : "text";
          if (p.kind === "float") input.step = "any";
          if (p.low !== null) input.min = p.low;
          if (p.high !== null) input.max = p.high;
          input.value = v;
        }
        label.textContent = p.name;
        div.append(label, input);
      }
      input.id = id;
      input.dataset.param = p.name;
      input.dataset.kind = p.kind;
      const help = document.createElement("div"); help.className = "ph"; help.textContent = p.help;
      div.append(help);
      container.append(div);
    }
  }
  function readParams(container, planner) {
    const spec = S.meta.planners.find((p) => p.name === planner), out = {};
    for (const el of container.querySelectorAll("[data-param]")) {
      const p = spec.params.find((q) => q.name === el.dataset.param);
      if (p.kind === "bool") out[p.name] = el.checked;
      else if (p.kind === "choice") out[p.name] = p.choices[parseInt(el.value, 10)];
      else if (p.kind === "int") out[p.name] = parseInt(el.value, 10);
      else if (p.kind === "float") out[p.name] = parseFloat(el.value);
      else out[p.name] = el.value;
    }
    return out;
  }
  // ---- the sensor and motion pickers: only what the planner declares (its sensors, motions)
  const SENSOR_KINDS = ["cross", "square", "disc"];
  const R_MAX = 10;
  function parseSensorSpec(text) {  // "disc:3:los" -> {kind, radius, los}; null if unreadable
    const m = /^(cross|square|disc)(?::([^:]+))?(:los)?$/.exec(String(text || "").trim().toLowerCase());
    if (!m || m[2] === "los") return null;
    const out = { kind: m[1], los: !!m[3] };
    if (m[2] !== undefined) out.radius = Number(m[2]);
    else if (m[1] === "square") out.radius = 1;
    return out;
  }
  function sensorSpec(v) {  // as gridcover.sensors.parse_sensor reads it
    let base = v.kind;
    if (v.kind !== "cross" && !(v.kind === "square" && v.radius === 1)) base += ":" + (Number.isFinite(v.radius) ? v.radius : "?");
    return base + (v.los ? ":los" : "");
  }
  function readRobot(prefix) {
    const kind = $(`${prefix}-sensor`).value, rv = $(`${prefix}-radius`).value.trim();
    const radius = rv === "" ? NaN : Number(rv);
    return { kind, radius, los: $(`${prefix}-los`).checked, motion: parseInt($(`${prefix}-motion`).value, 10) };
  }
  function showSpec(prefix) {
    const v = readRobot(prefix);
    $(`${prefix}-radius`).disabled = v.kind === "cross";
    $(`${prefix}-spec`).textContent = sensorSpec(v);
  }
  function buildRobot(container, planner, prefix, values) {
    const spec = S.meta.planners.find((p) => p.name === planner);
    if (!spec) return;
    const old = $(`${prefix}-sensor`) ? readRobot(prefix) : null;
    const v = Object.assign({ kind: "cross", radius: 2, los: false, motion: 4 }, old || {}, values || {});
    const kinds = SENSOR_KINDS.filter((k) => (spec.sensors || ["cross"]).includes(k));
    const motions = (spec.motions || [4]).filter((m) => m === 4 || m === 8);
    if (!kinds.includes(v.kind)) v.kind = kinds[0] || "cross";
    if (!motions.includes(v.motion)) v.motion = motions.includes(4) ? 4 : motions[0];
    container.innerHTML = "";
    const row1 = document.createElement("div"); row1.className = "field-row two";
    const lk = document.createElement("label"); lk.textContent = "Sensor";
    const sel = document.createElement("select"); sel.id = `${prefix}-sensor`;
    for (const k of kinds) { const o = document.createElement("option"); o.value = k; o.textContent = k; sel.append(o); }
    sel.value = v.kind; lk.append(sel);
    const lr = document.createElement("label"); lr.textContent = "Radius R";
    const rad = document.createElement("input"); rad.type = "number"; rad.id = `${prefix}-radius`;
    rad.min = 1; rad.max = R_MAX; rad.step = 1;
    rad.value = Number.isFinite(v.radius) ? String(v.radius) : "";
    rad.title = "square:R senses every cell within R rows and columns; disc:R every cell whose centre is within R";
    lr.append(rad);
    row1.append(lk, lr);
    const row2 = document.createElement("div"); row2.className = "field-row two";
    const ll = document.createElement("label"); ll.className = "check";
    const los = document.createElement("input"); los.type = "checkbox"; los.id = `${prefix}-los`; los.checked = !!v.los;
    ll.append(los, document.createTextNode(" line of sight"));
    ll.title = "a cell is sensed only if no obstacle lies between the centres (a lidar); without it the sensor sees through obstacles";
    const lm = document.createElement("label"); lm.textContent = "Motion";
    const mot = document.createElement("select"); mot.id = `${prefix}-motion`;
    for (const m of motions) {
      const o = document.createElement("option"); o.value = String(m);
      o.textContent = m === 8 ? "8 (diagonal)" : "4 (cardinal)"; mot.append(o);
    }
    mot.value = String(v.motion); mot.disabled = motions.length < 2;
    mot.title = motions.length < 2 ? `${planner} moves in ${motions[0]} directions only` : "8: a step may go to a diagonal neighbour when both cells beside it are known free";
    lm.append(mot);
    row2.append(ll, lm);
    const hint = document.createElement("div"); hint.className = "ph";
    const code = document.createElement("code"); code.id = `${prefix}-spec`;
    hint.append(document.createTextNode("sensor "), code, document.createTextNode(` · ${planner} supports ${kinds.join(", ")}`));
    container.append(row1, row2, hint);
    for (const el of [sel, rad, los, mot]) { el.addEventListener("input", () => showSpec(prefix)); el.addEventListener("change", () => showSpec(prefix)); }
    showSpec(prefix);
  }
  function robotRequest(prefix) {
    const v = readRobot(prefix);
    return { sensor: sensorSpec(v), motion: v.motion };
  }

  function fillPlannerSelect(sel, chosen) {
    sel.innerHTML = "";
    for (const p of S.meta.planners) {
      const o = document.createElement("option"); o.value = p.name; o.textContent = p.name; o.title = p.summary;
      sel.append(o);
    }
    sel.value = chosen;
  }
  function showSummary() {
    const spec = S.meta.planners.find((p) => p.name === $("planner").value);
    $("plannerSummary").textContent = spec ? spec.summary : "";
    $("plannerSummary").title = spec ? spec.citation : "";
  }

  // ---------------------------------------------------------------- runs
  function runRequest(planner, params, robot) {
    const f = S.field, body = { field: { name: f.name, height: f.h, width: f.w, cells: bytesToB64(f.cells), start: f.start }, planner, params };
    if (robot) { body.sensor = robot.sensor; if (robot.motion !== 4) body.motion = robot.motion; }
    const b = $("budget").value.trim();
    if (b) body.budget = parseInt(b, 10);
    return body;
  }
  async function fetchRun(planner, params, robot) {
    const j = await (await api("/api/run", runRequest(planner, params, robot))).json();
    const path = b64ToI32(j.path);
    return { meta: j.meta, footprint: j.footprint, path, n: path.length, kinds: b64ToBytes(j.kinds), obstacles: b64ToI32(j.obstacles_found),
      unsensed: b64ToI32(j.unsensed), blocked: b64ToI32(j.blocked), planner, params, motion: robot ? robot.motion : 4 };
  }
  function clearRuns(silent) {
    stop();
    for (const p of S.panes) p.pb = null;
    if (!silent) for (const p of S.panes) p.setField(S.field);
    setCompare(false);
    S.k = 0; S.maxK = 0;
    updateTransport();
  }
  function setCompare(on) {
    S.compare = on;
    $("panes").classList.toggle("compare", on);
    S.panes[1].root.hidden = !on;
    requestAnimationFrame(() => S.panes.forEach((p) => p.resize()));
  }
  function autoSpeed(n) {  // a small run plays in a few seconds, a big one in about ten
    const sps = n <= 240 ? 25 : Math.min(1e6, Math.max(25, n / 10));
    S.speed = sps;
    $("speed").value = Math.round(Math.log10(sps) / 6 * 100);
    showSpeed();
  }
  async function doRun(compare) {
    const pa = $("planner").value, paramsA = readParams($("params"), pa), robotA = robotRequest("pA");
    const pbn = $("plannerB").value, paramsB = readParams($("paramsB"), pbn), robotB = robotRequest("pB");
    const buttons = [$("run"), $("compare")];
    buttons.forEach((b) => (b.disabled = true));
    status(compare ? `running ${pa} and ${pbn}…` : `running ${pa}…`, "busy");
    try {
      const version = S.fieldVersion;
      const runs = await Promise.all(compare ? [fetchRun(pa, paramsA, robotA), fetchRun(pbn, paramsB, robotB)] : [fetchRun(pa, paramsA, robotA)]);
      if (version !== S.fieldVersion) return;  // the field changed meanwhile
      stop();
      setCompare(compare);
      S.panes[0].setField(S.field); S.panes[0].setRun(runs[0], compare ? `A · ${pa}` : pa);
      if (compare) { S.panes[1].setField(S.field); S.panes[1].setRun(runs[1], `B · ${pbn}`); }
      S.k = 0; S.maxK = Math.max(...runs.map((r) => r.n - 1));
      autoSpeed(S.maxK);
      updateTransport();
      const txt = runs.map((r) => `${r.planner}: ${r.meta.status}, ${fmtInt(r.meta.metrics.moves)} moves, ${(r.meta.metrics.seconds * 1000).toFixed(1)} ms`).join(" · ");
      status(txt);
      play();
    } catch (e) {
      status("error: " + e.message, "error");
    } finally {
      buttons.forEach((b) => (b.disabled = false));
    }
  }

  // ---------------------------------------------------------------- transport
  function seekAll(k) {
    S.k = Math.max(0, Math.min(k, S.maxK));
    for (const p of S.panes) if (p.pb && !p.root.hidden) p.seek(S.k);
    updateTransport();
  }
  function hasRun() { return S.panes[0].pb !== null; }
  function updateTransport() {
    const run = hasRun();
    $("scrub").max = S.maxK; $("scrub").value = S.k; $("scrub").disabled = !run;
    for (const id of ["toStart", "back", "play", "fwd", "toEnd"]) $(id).disabled = !run;
    $("stepLabel").textContent = run ? `step ${fmtInt(S.k)} / ${fmtInt(S.maxK)}` : "no run yet";
    $("play").classList.toggle("playing", S.playing);
    $("play").setAttribute("aria-label", S.playing ? "Pause" : "Play");
  }
  function play() {
    if (!hasRun()) return;
    if (S.k >= S.maxK) seekAll(0);
    S.playing = true; S.acc = 0; S.last = performance.now();
    updateTransport();
    requestAnimationFrame(tick);
  }
  function stop() { S.playing = false; updateTransport(); }
  function tick(t) {
    if (!S.playing) return;
    const dt = Math.min(0.25, (t - S.last) / 1000);
    S.last = t;
    S.acc += dt * S.speed;
    const adv = Math.floor(S.acc);
    if (adv > 0) { S.acc -= adv; seekAll(S.k + adv); }
    if (S.k >= S.maxK) { stop(); return; }
    requestAnimationFrame(tick);
  }
  function showSpeed() {
    const s = S.speed;
    $("speedLabel").textContent = (s >= 1000 ? fmtInt(Math.round(s)) : s < 10 ? s.toFixed(1) : Math.round(s)) + " steps/s";
  }
  function drawAll() { for (const p of S.panes) p.draw(); }

  // ---------------------------------------------------------------- export
  function download(blob, name) {
    const a = document.createElement("a");
    a.href = URL.createObjectURL(blob); a.download = name;
    document.body.append(a); a.click(); a.remove();
    setTimeout(() => URL.revokeObjectURL(a.href), 10000);
  }
  function exportPng() {
    const shown = S.panes.filter((p) => !p.root.hidden);
    const W = shown.reduce((s, p) => s + p.canvas.width, 0) + 10 * (shown.length - 1);
    const H = Math.max(...shown.map((p) => p.canvas.height)) + 30;
    const out = document.createElement("canvas"); out.width = W; out.height = H;
    const ctx = out.getContext("2d");
    ctx.fillStyle = "#ffffff"; ctx.fillRect(0, 0, W, H);
    let x = 0;
    for (const p of shown) {
      ctx.fillStyle = "#1d2733"; ctx.font = "bold 16px system-ui, sans-serif"; ctx.textBaseline = "middle";
      const step = p.pb ? ` · step ${p.pb.k} / ${p.pb.run.n - 1}` : "";
      ctx.fillText(`${p.title.textContent} · ${S.field.name}${step}`, x + 8, 15);
      ctx.drawImage(p.canvas, x, 30);
      x += p.canvas.width + 10;
    }
    out.toBlob((b) => download(b, "gridcover-sim.png"), "image/png");
    status("saved gridcover-sim.png");
  }
  async function exportJson() {
    try {
      const pa = $("planner").value;
      status(`writing the ${pa} result…`, "busy");
      const res = await api("/api/result", runRequest(pa, readParams($("params"), pa), robotRequest("pA")));
      download(await res.blob(), `gridcover-${pa}.json`);
      status(`saved gridcover-${pa}.json (gridcover.result/1)`);
    } catch (e) { status("error: " + e.message, "error"); }
  }
  async function makePermalink() {
    const f = S.field, q = new URLSearchParams();
    q.set("v", "1");
    const src = f.source;
    if (src.type === "scenario") q.set("src", "scenario:" + src.name);
    else if (src.type === "gen") q.set("src", `gen:${src.kind}:${src.h}:${src.w}:${src.seed}`);
    else {
      const z = await deflate(f.cells);
      q.set("src", z ? "z" : "raw");
      q.set("h", f.h); q.set("w", f.w);
      q.set("c", b64url(bytesToB64(z || f.cells)));
      q.set("name", f.name);
    }
    q.set("start", f.start.join(","));
    const pa = $("planner").value;
    q.set("p", pa); q.set("pp", JSON.stringify(readParams($("params"), pa)));
    const ra = robotRequest("pA");
    q.set("s", ra.sensor); q.set("m", String(ra.motion));
    if (S.compare) {
      const pbn = $("plannerB").value, rb = robotRequest("pB");
      q.set("b", pbn); q.set("pb", JSON.stringify(readParams($("paramsB"), pbn)));
      q.set("sb", rb.sensor); q.set("mb", String(rb.motion));
    }
    const bud = $("budget").value.trim();
    if (bud) q.set("budget", bud);
    if (hasRun()) q.set("run", "1");
    const url = location.origin + location.pathname + "#" + q.toString();
    history.replaceState(null, "", url);
    $("permalinkOut").value = url;
    $("permalinkOut").select();
    try { await navigator.clipboard.writeText(url); status("permalink copied (" + fmtInt(url.length) + " characters)"); }
    catch (e) { status("permalink made: copy it from the Export box"); }
  }
  function robotFromQuery(container, planner, prefix, sensor, motion) {
    const v = sensor ? parseSensorSpec(sensor) : {};
    if (v === null) throw new Error(`the permalink's sensor ${JSON.stringify(sensor)} is not a sensor spec`);
    if (motion) v.motion = parseInt(motion, 10);
    buildRobot(container, planner, prefix, v);
    const got = robotRequest(prefix);
    if (sensor && got.sensor !== sensorSpec(Object.assign({ radius: 1 }, v)) || (motion && got.motion !== v.motion)) {
      throw new Error(`${planner} does not run with sensor ${sensor}, motion ${motion || 4}: showing ${got.sensor}, motion ${got.motion}`);
    }
  }
  async function fromPermalink(hash) {
    const q = new URLSearchParams(hash.replace(/^#/, ""));
    if (q.get("v") !== "1") return false;
    const src = q.get("src") || "";
    if (src.startsWith("scenario:")) await loadScenario(src.slice(9));
    else if (src.startsWith("gen:")) {
      const [, kind, h, w, seed] = src.split(":");
      await generate(kind, parseInt(h, 10), parseInt(w, 10), parseInt(seed, 10));
    } else if (src === "z" || src === "raw") {
      const h = parseInt(q.get("h"), 10), w = parseInt(q.get("w"), 10);
      let cells = b64ToBytes(unb64url(q.get("c") || ""));
      if (src === "z") cells = await inflate(cells);
      if (!(h >= 1 && w >= 1) || cells.length !== h * w) throw new Error("the permalink's field is damaged");
      setField({ name: q.get("name") || "custom field", h, w, cells, start: [0, 0], source: { type: "cells" } });
    } else return false;
    const st = (q.get("start") || "").split(",").map((x) => parseInt(x, 10));
    if (st.length === 2 && st.every((x) => x >= 0) && st[0] < S.field.h && st[1] < S.field.w) { S.field.start = st; S.panes[0].setField(S.field); }
    const pa = q.get("p");
    if (pa && S.meta.planners.some((p) => p.name === pa)) {
      $("planner").value = pa; showSummary();
      buildParams($("params"), pa, "pA", JSON.parse(q.get("pp") || "{}"));
    }
    robotFromQuery($("robot"), $("planner").value, "pA", q.get("s"), q.get("m"));
    const pbn = q.get("b");
    if (pbn && S.meta.planners.some((p) => p.name === pbn)) {
      $("plannerB").value = pbn;
      buildParams($("paramsB"), pbn, "pB", JSON.parse(q.get("pb") || "{}"));
      robotFromQuery($("robotB"), pbn, "pB", q.get("sb"), q.get("mb"));
    }
    if (q.get("budget")) $("budget").value = q.get("budget");
    if (q.get("run") === "1") await doRun(!!pbn);
    return true;
  }

  // ---------------------------------------------------------------- wiring
  function guard(fn) { return async (...a) => { try { await fn(...a); } catch (e) { status("error: " + e.message, "error"); } }; }

  async function init() {
    S.panes = [new Pane($("paneA")), new Pane($("paneB"))];
    S.meta = await (await api("/api/meta")).json();
    const sc = $("scenario");
    for (const s of S.meta.scenarios) {
      const o = document.createElement("option"); o.value = s.name; o.textContent = s.name; o.title = s.title; sc.append(o);
    }
    for (const g of S.meta.generators) {
      const o = document.createElement("option"); o.value = g; o.textContent = g; $("genKind").append(o);
    }
    $("genKind").value = S.meta.generators.includes("rooms") ? "rooms" : S.meta.generators[0];
    const names = S.meta.planners.map((p) => p.name);
    fillPlannerSelect($("planner"), names.includes("tracc") ? "tracc" : names[0]);
    fillPlannerSelect($("plannerB"), names.find((n) => n !== $("planner").value) || names[0]);
    buildParams($("params"), $("planner").value, "pA");
    buildParams($("paramsB"), $("plannerB").value, "pB");
    buildRobot($("robot"), $("planner").value, "pA");
    buildRobot($("robotB"), $("plannerB").value, "pB");
    showSummary();
    $("rows").max = S.meta.limits.max_cells; $("cols").max = S.meta.limits.max_cells;

    sc.addEventListener("change", guard(async () => { if (sc.value) await loadScenario(sc.value); }));
    $("planner").addEventListener("change", () => { buildParams($("params"), $("planner").value, "pA"); buildRobot($("robot"), $("planner").value, "pA"); showSummary(); });
    $("plannerB").addEventListener("change", () => { buildParams($("paramsB"), $("plannerB").value, "pB"); buildRobot($("robotB"), $("plannerB").value, "pB"); });
    $("run").addEventListener("click", () => doRun(false));
    $("compare").addEventListener("click", () => doRun(true));
    $("resize").addEventListener("click", guard(() => { const [h, w] = sizeFromInputs(); setField(emptyField(h, w, S.field)); status(`resized to ${h}×${w}`); }));
    $("clear").addEventListener("click", guard(() => { setField(emptyField(S.field.h, S.field.w, null), true); status("cleared"); }));
    $("generate").addEventListener("click", guard(async () => {
      const [h, w] = sizeFromInputs();
      await generate($("genKind").value, h, w, Math.max(0, parseInt($("genSeed").value, 10) || 0));
    }));
    $("upload").addEventListener("change", guard(async (e) => { const files = e.target.files; if (files.length) await upload(files); e.target.value = ""; }));
    for (const r of document.querySelectorAll("input[name=tool]")) r.addEventListener("change", () => { S.tool = r.value; });
    $("showFootprint").addEventListener("change", (e) => { S.showFootprint = e.target.checked; drawAll(); });
    $("showTruth").addEventListener("change", (e) => {
      S.showTruth = e.target.checked;
      for (const p of S.panes) if (p.pb) { p.repaintAll(); p.draw(); }
    });
    $("toStart").addEventListener("click", () => { stop(); seekAll(0); });
    $("back").addEventListener("click", () => { stop(); seekAll(S.k - 1); });
    $("fwd").addEventListener("click", () => { stop(); seekAll(S.k + 1); });
    $("toEnd").addEventListener("click", () => { stop(); seekAll(S.maxK); });
    $("play").addEventListener("click", () => (S.playing ? stop() : play()));
    $("scrub").addEventListener("input", (e) => { const k = parseInt(e.target.value, 10); stop(); seekAll(k); });
    $("speed").addEventListener("input", (e) => { S.speed = Math.pow(10, parseInt(e.target.value, 10) / 100 * 6); showSpeed(); });
    $("fit").addEventListener("click", () => { S.view = { zoom: 1, cx: S.field.w / 2, cy: S.field.h / 2 }; drawAll(); });
    $("exportPng").addEventListener("click", exportPng);
    $("exportJson").addEventListener("click", exportJson);
    $("permalink").addEventListener("click", guard(makePermalink));
    document.addEventListener("keydown", (e) => {
      if (e.target.closest && e.target.closest("input, select, textarea")) return;
      if (!hasRun()) return;
      if (e.key === " ") { e.preventDefault(); S.playing ? stop() : play(); }
      else if (e.key === "ArrowRight") { stop(); seekAll(S.k + 1); }
      else if (e.key === "ArrowLeft") { stop(); seekAll(S.k - 1); }
      else if (e.key === "Home") { stop(); seekAll(0); }
      else if (e.key === "End") { stop(); seekAll(S.maxK); }
    });
    showSpeed();

    if (location.hash) await guard(fromPermalink)(location.hash);
    if (!S.field) {
      if (S.meta.initial) { setField(fieldFromJson(S.meta.initial, { type: "cells" })); status(`opened ${S.meta.initial.name}`); }
      else await loadScenario(S.meta.scenarios.some((s) => s.name === "paper-fig4") ? "paper-fig4" : S.meta.scenarios[0].name);
    }
    document.body.dataset.ready = "1";
  }

  window.addEventListener("DOMContentLoaded", () => { init().catch((e) => status("error: " + e.message, "error")); });
})();
