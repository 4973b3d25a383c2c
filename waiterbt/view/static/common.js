// waiterbt view: what the page's scripts share (docs/view.md): the state of the page and
// small helpers. Plain JavaScript and SVG, no library; the scripts are loaded in order
// (common.js, tree.js, room.js, timeline.js, view.js) and share these globals.
"use strict";

const SVGNS = "http://www.w3.org/2000/svg";
const STATUSES = ["IDLE", "RUNNING", "SUCCESS", "FAILURE"];
const NODE_H = 32, ROW_H = 38, COL_GAP = 46, PAD = 20;
const KEY_EVENTS = ["estop", "dock", "serve", "served", "collision", "spill"];

const $ = (id) => document.getElementById(id);
function el(tag, attrs, parent) {
  const e = document.createElementNS(SVGNS, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (parent) parent.appendChild(e);
  return e;
}
function html(tag, cls, text, parent) {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  if (parent) parent.appendChild(e);
  return e;
}
const fmt = (v, d) => (v === null || v === undefined ? "–" : Number(v).toFixed(d));

// ---- the state of the page ---------------------------------------------------------------
const S = {
  scene: null,
  nodes: [],          // by uid (index 0 unused)
  kids: [],           // uid -> child uids
  status: [],         // uid -> status now (live)
  shown: [],          // uid -> status drawn
  collapsed: new Set(),
  layout: null,
  els: [],            // uid -> {g, edge} for the drawn nodes
  frames: [],         // frames with a pose, in time order
  transitions: [],    // [t, uid, status], in order
  checkpoints: [],    // {i, status}: the statuses before transitions[i]
  events: [],         // [t, text]
  spans: [],          // [t0, t1, tip uid]
  t: 0,               // the live mission time
  viewT: null,        // the scrubbed time, or null: live
  tip: null,
  ended: false,
  summary: null,
  problems: [],
};
const stats = { costs: [] };  // each live frame's handling (ms): the browser tests read it

