// waiterbt view: the page's script (docs/view.md). Plain JavaScript and SVG, no library.
//
// The server streams the run as Server-Sent Events on /events: one "scene" message per run
// (the tree, the room, the robot, the glass), then "frame" messages about 20 times a second
// (the robot, the ranges, the guests, every node transition and event since the last frame)
// and a "summary" when the run ends; "problems" events carry the watched files' errors.
// The page keeps every message of the run, so the timeline can be scrubbed back to any time.
"use strict";

// ---- messages ----------------------------------------------------------------------------
function handle(msg) {
  if (msg.type === "scene") return onScene(msg);
  if (msg.type === "frame") return onFrame(msg);
  if (msg.type === "summary") return onSummary(msg);
}

function connect() {
  const source = new EventSource("/events");
  source.onmessage = (e) => handle(JSON.parse(e.data));
  source.addEventListener("problems", (e) => showProblems(JSON.parse(e.data)));
  source.onerror = () => {
    if (!S.ended) setState("disconnected", "state-wait");
  };
}

function setState(text, cls) {
  const s = $("state");
  s.textContent = text;
  s.className = cls;
}

function showProblems(lines) {
  S.problems = lines;
  const box = $("problems");
  box.hidden = lines.length === 0;
  box.textContent = lines.join("\n");
}

// ---- a new run ---------------------------------------------------------------------------
function onScene(scene) {
  const keepCollapsed = S.scene && S.scene.mission.source === scene.mission.source;
  const oldCollapsed = keepCollapsed ? collapsedPaths() : null;
  S.scene = scene;
  S.nodes = [null];
  S.kids = [[]];
  for (const n of scene.tree) {
    S.nodes[n.uid] = n;
    S.kids[n.uid] = [];
  }
  for (const n of scene.tree) if (n.parent) S.kids[n.parent].push(n.uid);
  for (const n of scene.tree) n.path = n.parent ? S.nodes[n.parent].path + "/" + n.name : "/" + n.name;
  S.status = S.nodes.map(() => "IDLE");
  S.shown = S.status.slice();
  S.collapsed = new Set();
  if (oldCollapsed) for (const n of scene.tree) if (oldCollapsed.has(n.path)) S.collapsed.add(n.uid);
  S.frames = []; S.transitions = []; S.checkpoints = [{ i: 0, status: S.status.slice() }];
  S.events = []; S.spans = []; S.t = 0; S.viewT = null; S.tip = null;
  S.ended = false; S.summary = null; S.replay = !!scene.replay;
  const m = scene.mission;
  $("meta").textContent = `${m.name} · seed ${m.seed} · ${m.driver}` +
    (scene.sim ? ` · ×${m.speed}` : "") + ` · run ${scene.generation}`;
  document.title = `${m.name} — waiterbt view`;
  $("summary-panel").hidden = true;
  $("events").textContent = "";
  setState("running", "state-running");
  layoutTree();
  drawTree();
  fit(0.5);
  drawRoom();
  drawGlass();
  drawTimeline();
}

function collapsedPaths() {
  const out = new Set();
  for (const uid of S.collapsed) out.add(S.nodes[uid].path);
  return out;
}

// ---- frames ------------------------------------------------------------------------------
function onFrame(f) {
  const t0 = performance.now();
  const changed = takeFrame(f);
  // a recording comes all at once: keep it, draw it when it is all there
  if (S.replay && !S.ended) return;
  showFrame(f, S.viewT === null ? S.status : null, S.tip, changed);
  stats.costs.push(performance.now() - t0);
}

function takeFrame(f) {
  // the frame into the page's record of the run; returns the uids whose status changed
  const changed = [];
  for (const tr of f.tr) {
    S.transitions.push(tr);
    if (S.status[tr[1]] !== tr[2]) changed.push(tr[1]);
    S.status[tr[1]] = tr[2];
    if (S.transitions.length % 256 === 0) {
      S.checkpoints.push({ i: S.transitions.length, status: S.status.slice() });
    }
  }
  for (const ev of f.ev) S.events.push(ev);
  S.t = Math.max(S.t, f.t);
  if (f.pose) {
    S.frames.push(f);
    S.tip = f.tip;
    const last = S.spans[S.spans.length - 1];
    if (last && last[2] === f.tip) last[1] = f.t;
    else {
      if (last) last[1] = f.t;
      S.spans.push([f.t, f.t, f.tip]);
    }
  }
  if (f.end) {
    S.ended = true;
    const last = S.spans[S.spans.length - 1];
    if (last) last[1] = f.t;
  }
  return changed;
}

function showFrame(f, status, tip, changed) {
  // what a frame draws: live (status: the statuses now), the nodes in changed, the running
  // leaf, the room and the glass; scrubbed (status null), none of them. Always its events,
  // the clock and the timeline. (The browser test times it, redrawing frames.)
  if (status !== null) {
    paintStatuses(status, tip, changed);
    if (f.pose) { moveRoom(f); moveGlass(f); }
    followTip();
  }
  if (f.ev.length > 0) appendEvents(f.ev);
  $("clock").textContent = clockText();
  timelineTick();
}

function clockText() {
  const live = `t = ${S.t.toFixed(1)} s`;
  return S.viewT === null ? live : `at ${S.viewT.toFixed(2)} s (run: ${live})`;
}

function onSummary(msg) {
  S.summary = msg.summary;
  S.ended = true;
  if (S.replay) {
    appendEvents(S.events);
    goLive();
    drawRoom();
  }
  setState(`${S.replay ? "recording" : "ended"}: ${msg.summary.status}`, "state-ended");
  const s = msg.summary;
  $("headline").textContent = `${s.mission}: ${s.status} after ${fmt(s.sim_time_s, 1)} s`;
  const table = $("summary");
  table.textContent = "";
  const row = (k, v) => {
    const tr = html("tr", "", undefined, table);
    html("td", "", k, tr);
    html("td", "", v, tr);
  };
  if (s.end && s.end.reason) row("why", s.end.reason + (s.end.node ? ` (in '${s.end.node}')` : ""));
  row("ticks", `${s.ticks}` + (s.wall_time_s ? ` (${fmt(s.wall_time_s, 1)} s wall)` : ""));
  row("distance", `${fmt(s.distance_m, 2)} m`);
  if (s.peak_accel !== undefined) {
    row("peak speed · accel · jerk",
      `${fmt(s.peak_speed, 3)} m/s · ${fmt(s.peak_accel, 3)} m/s² · ${fmt(s.peak_jerk, 3)} m/s³`);
  } else row("peak speed", `${fmt(s.peak_speed, 3)} m/s`);
  row("e-stops · docks · collisions", `${s.estops} · ${s.docks} · ${s.collisions}`);
  if (s.slosh_peak_ratio !== undefined && s.slosh_peak_ratio !== null) {
    row("slosh peak", `${Math.round(100 * s.slosh_peak_ratio)} % of the freeboard` +
      (s.spilled ? " — SPILLED" : ""));
  }
  for (const k of Object.keys(s)) {
    const v = s[k];
    if (/^(served|offers|drinks|glasses|wasted|restock)/.test(k) && typeof v !== "object") row(k, String(v));
  }
  if (s.final_pose) row("final pose", `(${fmt(s.final_pose[0], 3)}, ${fmt(s.final_pose[1], 3)})`);
  $("summary-panel").hidden = false;
  measureSizes();
  drawTimeline();
}

window.waiterbtView = { S, stats, scrubTo, goLive, fit, toggle, expandAll, collapseBelow };
connect();

