// gesto playground: plain JavaScript, no dependencies. Plots are drawn on 2D canvases by the
// small functions below; the arm view is an orthographic projection that you can rotate.
"use strict";

(() => {
  const $ = (id) => document.getElementById(id);
  const COLORS = { desired: "#8a8f98", planned: "#2364aa", executed: "#e07b39",
                   envelope: "#3c9d5d", limit: "#b3261e", jerk: "#6a4c93" };
  const FALLBACK_MODES = ["closest", "legible", "time_optimal", "scaled", "exact"];
  const FALLBACK_FORMATS = ["columnar", "ros"];
  const FRAME_SAMPLES = 400; // trajectory samples sent for the stick figure

  // Everything the page knows; on window for the console (and the browser test).
  const state = {
    status: "loading", robots: {}, names: [], spec: null, hasBag: null, profile: null,
    request: null, response: null, trajectory: null, frames: null, speedView: "time",
    hover: { speed: null, usage: null },
    view: { yaw: -2.3, pitch: 0.45, zoom: 1, dragging: null },
    clock: { playing: true, t: 0, last: null },
  };
  window.gestoPlayground = state;

  // --- talking to the service ------------------------------------------------------------

  class Problem extends Error {
    constructor(body) {
      super(body.detail || body.title || "error");
      this.body = body;
    }
  }

  function headers(json) {
    const h = { Accept: "application/json, application/problem+json" };
    if (json) h["Content-Type"] = "application/json";
    const key = $("api-key").value.trim();
    if (key) h["X-API-Key"] = key;
    return h;
  }

  async function api(method, path, body) {
    let response;
    try {
      response = await fetch(path, {
        method, headers: headers(body !== undefined),
        body: body === undefined ? undefined : JSON.stringify(body),
      });
    } catch (error) {
      throw new Problem({ title: "Network error", detail: `${path}: ${error.message}` });
    }
    if (!response.ok) {
      let problem = null;
      try { problem = await response.json(); } catch (_) { /* not JSON */ }
      if (!problem || typeof problem !== "object" || Array.isArray(problem)) {
        problem = { title: response.statusText || "Error",
                    detail: `${method} ${path} answered ${response.status}` };
      }
      problem.status = problem.status || response.status;
      if (response.status === 401) showAuth();
      throw new Problem(problem);
    }
    return response;
  }

  function showAuth() {
    $("auth").classList.remove("hidden");
  }

  function setStatus(name, text) {
    state.status = name;
    const el = $("status");
    el.dataset.state = name;
    el.textContent = text;
    document.body.dataset.state = name;
    $("plan").disabled = name === "planning" || name === "loading";
  }

  function showProblem(error) {
    const body = error instanceof Problem ? error.body
      : { title: "Error in the page", detail: String(error && error.message || error) };
    $("problem-title").textContent = body.title || "Error";
    $("problem-status").textContent = body.status ? `(${body.status})` : "";
    $("problem-detail").textContent = body.detail || "";
    const list = $("problem-errors");
    list.replaceChildren();
    for (const item of body.errors || []) {
      const li = document.createElement("li");
      const value = item.value === undefined || item.value === null ? "" : ` (got ${item.value})`;
      li.textContent = `${item.field}: ${item.message}${value}`;
      list.append(li);
    }
    $("problem").classList.remove("hidden");
  }

  function clearProblem() {
    $("problem").classList.add("hidden");
    $("problem-stale").classList.add("hidden");
  }

  // --- the spec: the enums the form offers, and whether bags exist ------------------------

  async function loadSpec() {
    try {
      const response = await fetch("openapi.json");
      if (!response.ok) return;
      state.spec = await response.json();
    } catch (_) {
      return; // the form falls back to the known values
    }
  }

  function resolve(node) {
    let guard = 0;
    while (node && node.$ref && guard++ < 20) {
      node = node.$ref.replace(/^#\//, "").split("/").reduce((o, k) => (o ? o[k] : undefined),
                                                             state.spec);
    }
    return node || {};
  }

  function enumOf(node) {
    node = resolve(node);
    const out = [];
    if (Array.isArray(node.enum)) out.push(...node.enum);
    if (typeof node.const === "string") out.push(node.const);
    for (const key of ["anyOf", "oneOf", "allOf"]) {
      for (const sub of node[key] || []) out.push(...enumOf(sub));
    }
    return out.filter((v) => typeof v === "string");
  }

  function requestProperties() {
    const post = state.spec && state.spec.paths && state.spec.paths["/v1/trajectories"]
      && state.spec.paths["/v1/trajectories"].post;
    const content = post && post.requestBody && post.requestBody.content;
    const schema = content && content["application/json"] && content["application/json"].schema;
    return schema ? resolve(schema).properties || {} : {};
  }

  function fillSelect(select, values, chosen) {
    select.replaceChildren();
    for (const value of values) {
      const option = document.createElement("option");
      option.value = value;
      option.textContent = value.replace(/_/g, " ");
      select.append(option);
    }
    if (values.includes(chosen)) select.value = chosen;
  }

  function applySpec() {
    const props = requestProperties();
    const modes = props.mode ? enumOf(props.mode) : [];
    const formats = props.format ? enumOf(props.format) : [];
    fillSelect($("mode"), modes.length ? modes : FALLBACK_MODES, "closest");
    fillSelect($("format"), formats.length ? formats : FALLBACK_FORMATS, "columnar");
    state.hasBag = state.spec ? Boolean(state.spec.paths
      && Object.keys(state.spec.paths).some((p) => p.startsWith("/v1/trajectories/bag"))) : null;
    updateMode();
  }

  // --- robots -----------------------------------------------------------------------------

  function loadRobots() {
    // One load at a time (a key's change event and the form's submit may both ask).
    if (!state.loadingRobots) {
      state.loadingRobots = fetchRobots().finally(() => { state.loadingRobots = null; });
    }
    return state.loadingRobots;
  }

  async function fetchRobots() {
    setStatus("loading", "loading robots…");
    try {
      const list = await (await api("GET", "v1/robots")).json();
      const names = list.robots.map((r) => r.name);
      const details = await Promise.all(
        names.map(async (n) => (await api("GET", `v1/robots/${encodeURIComponent(n)}`)).json()));
      state.robots = Object.fromEntries(details.map((d) => [d.name, d]));
      state.names = names;
      const select = $("robot");
      const previous = select.value;
      fillSelect(select, names, previous || names[0]);
      for (const option of select.options) option.textContent = option.value;
      clearProblem();
      selectRobot();
      setStatus("ready", `${names.length} robots`);
    } catch (error) {
      showProblem(error);
      setStatus("error", error.body && error.body.status === 401
        ? "enter a valid API key" : "could not load the robots");
    }
  }

  function current() {
    return state.robots[$("robot").value];
  }

  function fmt(v, digits = 3) {
    return Number(v).toFixed(digits);
  }

  function selectRobot() {
    const robot = current();
    if (!robot) return;
    $("robot-description").textContent =
      `${robot.description} — ${robot.joints.length} joints, controller ${robot.controller.kind}` +
      ` at ${robot.controller.rate} Hz`;
    const planes = Object.keys(robot.planes);
    fillSelect($("plane"), planes, $("plane").value);
    const planeRadio = document.querySelector("input[name=goal][value=plane]");
    planeRadio.disabled = planes.length === 0;
    if (planeRadio.disabled && planeRadio.checked) {
      document.querySelector("input[name=goal][value=target]").checked = true;
    }
    // A target and waypoints the arm can likely reach: along its own planes' lines.
    const hand = robot.hand_start.position;
    const lines = planes.map((p) => robot.planes[p]);
    const along = (point, line, f) => point.map((v, i) => v + f * line.length * line.direction[i]);
    const target = lines.length ? along(hand, lines[0], 0.5) : hand;
    ["x", "y", "z"].forEach((axis, i) => { $(`target-${axis}`).value = fmt(target[i]); });
    const mid = lines.length ? along(hand, lines[0], 0.25) : hand;
    const bent = lines.length > 1 ? along(mid, lines[1], 0.2) : mid;
    $("waypoints").value = [bent, target].map((p) => p.map((v) => fmt(v)).join(" ")).join("\n");
    const body = $("start").tBodies[0];
    body.replaceChildren();
    for (const joint of robot.joints) {
      const row = body.insertRow();
      row.insertCell().textContent = joint.name;
      const input = document.createElement("input");
      Object.assign(input, { type: "number", step: "0.01", value: fmt(joint.start, 4),
                             min: joint.position_lower, max: joint.position_upper });
      input.dataset.joint = joint.name;
      row.insertCell().append(input);
      row.insertCell().textContent = `[${fmt(joint.position_lower, 2)}, ${fmt(joint.position_upper, 2)}]`;
    }
    updateGoal();
  }

  // --- the form ---------------------------------------------------------------------------

  const checked = (name) => document.querySelector(`input[name=${name}]:checked`).value;

  function updateGoal() {
    const goal = checked("goal");
    for (const el of document.querySelectorAll("[data-goal]")) {
      el.classList.toggle("hidden", el.dataset.goal !== goal);
    }
    const source = checked("source");
    for (const el of document.querySelectorAll("[data-source]")) {
      el.classList.toggle("hidden", el.dataset.source !== source);
    }
    $("start").classList.toggle("hidden", !$("custom-start").checked);
    $("repetitions").disabled = !$("validate").checked;
  }

  function updateMode() {
    $("min-legibility").disabled = !["closest", "legible"].includes($("mode").value);
  }

  const number = (id) => {
    const text = $(id).value.trim();
    return text === "" ? null : Number(text);
  };

  function parsePoints(text) {
    return text.split(/\n|;/).map((line) => line.trim()).filter(Boolean)
      .map((line) => line.split(/[\s,]+/).filter(Boolean).map(Number));
  }

  function buildRequest() {
    const request = { robot: $("robot").value };
    const goal = checked("goal");
    if (goal === "plane") {
      request.plane = $("plane").value;
      const length = number("length");
      if (length !== null) request.length = length;
    } else if (goal === "target") {
      request.target = ["x", "y", "z"].map((a) => number(`target-${a}`));
    } else {
      request.waypoints = parsePoints($("waypoints").value);
    }
    request.orientation = $("orientation").value;
    if ($("custom-start").checked) {
      request.start = {};
      for (const input of $("start").querySelectorAll("input[data-joint]")) {
        request.start[input.dataset.joint] = input.value.trim() === "" ? null : Number(input.value);
      }
    }
    const source = checked("source");
    if (source === "style") request.style = $("style").value;
    else if (source === "carefulness") request.carefulness = Number($("carefulness").value);
    else {
      if (!state.profile) {
        throw new Problem({ title: "No profile", detail: "choose a profile JSON file first" });
      }
      request.profile = state.profile;
    }
    request.seed = number("seed");
    request.mode = $("mode").value;
    const floor = number("min-legibility");
    if (floor !== null && !$("min-legibility").disabled) request.min_legibility = floor;
    request.control_rate = number("control-rate");
    request.validate = $("validate").checked;
    if (request.validate) request.repetitions = number("repetitions");
    request.format = $("format").value;
    return request;
  }

  async function readProfile() {
    const file = $("profile-file").files[0];
    state.profile = null;
    if (!file) { $("profile-info").textContent = "no file"; return; }
    try {
      let data = JSON.parse(await file.text());
      if (data && Array.isArray(data.profiles)) data = data.profiles[0];
      if (!data || typeof data.dt !== "number" || !Array.isArray(data.speed)
          || !data.speed.every((v) => typeof v === "number")) {
        throw new Error('expected {"dt": seconds, "speed": [m/s, ...]}');
      }
      state.profile = { dt: data.dt, speed: data.speed };
      const peak = Math.max(...data.speed);
      $("profile-info").textContent = `${file.name}: ${data.speed.length} samples every ` +
        `${fmt(data.dt, 4)} s (${fmt(data.dt * (data.speed.length - 1), 2)} s), peak ` +
        `${fmt(peak)} m/s`;
      clearProblem();
    } catch (error) {
      $("profile-info").textContent = `${file.name}: not a profile`;
      showProblem(new Problem({ title: "Not a profile", detail: `${file.name}: ${error.message}` }));
    }
  }

  // --- planning ---------------------------------------------------------------------------

  function columns(trajectory) {
    if (trajectory.time) return trajectory; // columnar
    // ROS JointTrajectory as JSON: ROS 1 (secs/nsecs) or ROS 2 (sec/nanosec) durations.
    const seconds = (d) => (d.secs ?? d.sec ?? 0) + (d.nsecs ?? d.nanosec ?? 0) * 1e-9;
    const points = trajectory.points || [];
    return {
      joint_names: trajectory.joint_names,
      time: points.map((p) => seconds(p.time_from_start)),
      positions: points.map((p) => p.positions),
      velocities: points.map((p) => p.velocities),
      accelerations: points.map((p) => p.accelerations),
    };
  }

  async function plan(event) {
    event.preventDefault();
    if (!state.names.length) { await loadRobots(); return; }
    clearProblem();
    let request;
    try {
      request = buildRequest();
    } catch (error) {
      showProblem(error);
      setStatus("error", "not sent");
      return;
    }
    setStatus("planning", "planning…");
    const started = performance.now();
    try {
      const response = await (await api("POST", "v1/trajectories", request)).json();
      state.request = request;
      state.response = response;
      state.trajectory = columns(response.trajectory);
      state.frames = null;
      state.clock.t = 0;
      state.clock.playing = true;
      $("play").textContent = "pause";
      autoView();
      $("results").classList.remove("stale");
      renderResults();
      await loadFrames();
      const took = (performance.now() - started) / 1000;
      setStatus("done", `planned in ${fmt(took, 2)} s`);
    } catch (error) {
      showProblem(error);
      if (state.response) { // what is shown is the last plan, not this one
        $("results").classList.add("stale");
        $("problem-stale").classList.remove("hidden");
      }
      setStatus("error", "failed");
    }
  }

  function autoView() {
    // Look across the hand's path (its start-to-end direction about 30 degrees from the
    // screen's x axis), from the side the hand is on.
    const hand = state.response.path.hand;
    const a = hand[0];
    const b = hand[hand.length - 1];
    const d = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    const flat = Math.hypot(d[0], d[1]);
    let yaw = flat > 0.3 * Math.hypot(...d) ? Math.atan2(-d[1], d[0]) + 0.5 : -2.3;
    const mid = [(a[0] + b[0]) / 2, (a[1] + b[1]) / 2];
    if (-(Math.sin(yaw) * mid[0] + Math.cos(yaw) * mid[1]) < 0) yaw += Math.PI;
    Object.assign(state.view, { yaw, pitch: 0.45, zoom: 1 });
  }

  async function loadFrames() {
    const traj = state.trajectory;
    const n = traj.time.length;
    const step = Math.max(1, Math.ceil(n / FRAME_SAMPLES));
    const index = [];
    for (let i = 0; i < n; i += step) index.push(i);
    if (index[index.length - 1] !== n - 1) index.push(n - 1);
    const body = { robot: state.response.robot, positions: index.map((i) => traj.positions[i]) };
    const answer = await (await api("POST", "v1/playground/frames", body)).json();
    state.frames = { time: index.map((i) => traj.time[i]), points: answer.points,
                     frames: answer.frames };
  }

  // --- results: text ----------------------------------------------------------------------

  function renderResults() {
    const r = state.response;
    const s = r.speeds;
    const duration = state.trajectory.time[state.trajectory.time.length - 1];
    const goal = r.plane ? `${r.plane} plane` : r.path.goal;
    $("summary").textContent =
      `${r.robot}, ${goal}: ${fmt(r.path.length)} m in ${fmt(duration, 2)} s (${r.mode}); ` +
      `peak desired ${fmt(Math.max(...s.desired))} m/s, planned ${fmt(Math.max(...s.planned))}` +
      ` m/s; profile ${r.profile.style}` +
      (r.profile.carefulness !== null && r.profile.carefulness !== undefined
        ? ` (carefulness ${fmt(r.profile.carefulness, 2)})` : "") +
      `; computed in ${fmt(r.timings.total ?? 0, 2)} s.`;
    const warnings = $("warnings");
    warnings.replaceChildren();
    for (const text of r.warnings.length ? r.warnings : ["none"]) {
      const li = document.createElement("li");
      li.textContent = text;
      if (!r.warnings.length) li.className = "hint";
      warnings.append(li);
    }
    renderLegibility(r.legibility);
    renderTracking(r.validation);
    state.hover.usage = null;
    drawUsage();
    for (const id of ["download-json", "download-response", "download-csv"]) $(id).disabled = false;
    const bag = state.hasBag !== false;
    $("download-bag").disabled = !bag;
    $("bag-storage").disabled = !bag;
    $("download-bag").title = bag ? "POST /v1/trajectories/bag"
      : "this server has no /v1/trajectories/bag endpoint";
    $("play").disabled = false;
    $("scrub").disabled = false;
  }

  function table(el, head, rows) {
    el.replaceChildren();
    if (head) {
      const tr = el.createTHead().insertRow();
      for (const h of head) {
        const th = document.createElement("th");
        th.textContent = h;
        tr.append(th);
      }
    }
    const body = el.createTBody();
    for (const row of rows) {
      const tr = body.insertRow();
      row.forEach((cell, i) => {
        const c = i === 0 ? document.createElement("th") : document.createElement("td");
        c.textContent = cell;
        tr.append(c);
      });
    }
  }

  const orDash = (v, f) => (v === null || v === undefined ? "–" : f(v));
  const pct = (v) => `${fmt(100 * v, 1)} %`;

  function renderLegibility(l) {
    const read = (r) => (r ? [orDash(r.classifier, pct), orDash(r.style_judge, pct)] : ["–", "–"]);
    table($("legibility"), ["", "classifier", "style judge"], [
      ["desired", ...read(l.desired)],
      ["planned", ...read(l.planned)],
      ["executed", ...read(l.executed)],
      ["style", l.style, ""],
      ["slow-down", `× ${fmt(l.slow_down, 3)}`, ""],
      ["floor", orDash(l.min_legibility, pct), l.reached === null || l.reached === undefined
        ? "" : l.reached ? "reached" : "not reached"],
    ]);
  }

  function renderTracking(v) {
    if (!v) {
      table($("tracking"), null, [["not validated (turn on validate in MuJoCo)", ""]]);
      return;
    }
    const m = v.median;
    const num = (x, d = 3) => orDash(x, (y) => fmt(y, d));
    table($("tracking"), null, [
      ["repetitions", String(v.repetitions.length)],
      ["Pearson r, executed vs planned", num(m.pearson)],
      ["Pearson r, executed vs desired", num(m.pearson_desired)],
      ["Pearson r, aligned", num(m.pearson_aligned)],
      ["peak speed desired / planned / executed [m/s]",
       `${num(m.peak_desired)} / ${num(m.peak_planned)} / ${num(m.peak_executed)}`],
      ["peak ratio, executed / planned", num(m.peak_ratio)],
      ["delay [s]", num(m.delay)],
      ["speed RMSE [m/s]", num(m.speed_rmse, 4)],
      ["path deviation [mm]", orDash(m.path_deviation, (y) => fmt(1000 * y, 2))],
      ["torque used (largest joint)",
       `${orDash(m.torque_fraction, pct)} (${m.torque_joint})`],
      ["limits passed", m.limits_exceeded.length
        ? m.limits_exceeded.map((x) => `${x.joint} ${x.quantity}` +
          (x.ratio === null ? "" : ` ${x.ratio.toFixed(2)}x`)).join(", ")
        : "none"],
      ["legibility, classifier / style judge",
       `${orDash(m.legibility, pct)} / ${orDash(m.legibility_style_judge, pct)}`],
    ]);
  }

  // --- plots: shared helpers --------------------------------------------------------------

  function niceStep(range, count) {
    const raw = range / Math.max(1, count);
    const power = Math.pow(10, Math.floor(Math.log10(raw || 1)));
    const unit = raw / power;
    return (unit < 1.5 ? 1 : unit < 3 ? 2 : unit < 7 ? 5 : 10) * power;
  }

  function ticks(lo, hi, count) {
    const step = niceStep(hi - lo, count);
    const out = [];
    for (let v = Math.ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) out.push(v);
    return { values: out, digits: Math.max(0, -Math.floor(Math.log10(step) + 1e-9)) };
  }

  function canvasPoint(canvas, event) {
    const rect = canvas.getBoundingClientRect();
    return { x: (event.clientX - rect.left) * canvas.width / rect.width,
             y: (event.clientY - rect.top) * canvas.height / rect.height };
  }

  function clear(g, canvas) {
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.fillStyle = "#ffffff";
    g.fillRect(0, 0, canvas.width, canvas.height);
  }

  function lowerBound(xs, x) {
    let lo = 0;
    let hi = xs.length - 1;
    while (lo < hi) {
      const mid = (lo + hi) >> 1;
      if (xs[mid] < x) lo = mid + 1; else hi = mid;
    }
    if (lo > 0 && Math.abs(xs[lo - 1] - x) < Math.abs(xs[lo] - x)) lo -= 1;
    return lo;
  }

  function frameOf(canvas, pad) {
    return { left: pad.left, top: pad.top, right: canvas.width - pad.right,
             bottom: canvas.height - pad.bottom,
             get width() { return this.right - this.left; },
             get height() { return this.bottom - this.top; } };
  }

  function axes(g, box, xr, yr, xLabel, yLabel) {
    g.strokeStyle = "#e4e7ec";
    g.fillStyle = "#5d6675";
    g.lineWidth = 1;
    g.font = "11px system-ui, sans-serif";
    const X = (v) => box.left + (v - xr[0]) / (xr[1] - xr[0]) * box.width;
    const Y = (v) => box.bottom - (v - yr[0]) / (yr[1] - yr[0]) * box.height;
    g.textAlign = "center";
    g.textBaseline = "top";
    const xt = ticks(xr[0], xr[1], 8);
    for (const v of xt.values) {
      g.beginPath(); g.moveTo(X(v), box.top); g.lineTo(X(v), box.bottom); g.stroke();
      g.fillText(v.toFixed(xt.digits), X(v), box.bottom + 4);
    }
    g.textAlign = "right";
    g.textBaseline = "middle";
    const yt = ticks(yr[0], yr[1], 5);
    for (const v of yt.values) {
      g.beginPath(); g.moveTo(box.left, Y(v)); g.lineTo(box.right, Y(v)); g.stroke();
      g.fillText(v.toFixed(yt.digits), box.left - 5, Y(v));
    }
    g.strokeStyle = "#9aa3b0";
    g.strokeRect(box.left, box.top, box.width, box.height);
    g.textAlign = "center";
    g.textBaseline = "bottom";
    if (xLabel) g.fillText(xLabel, box.left + box.width / 2, box.bottom + 30);
    g.save();
    g.translate(14, box.top + box.height / 2);
    g.rotate(-Math.PI / 2);
    g.textBaseline = "middle";
    g.fillText(yLabel, 0, 0);
    g.restore();
    return { X, Y };
  }

  function legend(g, box, items) {
    g.font = "12px system-ui, sans-serif";
    g.textBaseline = "middle";
    g.textAlign = "left";
    let x = box.left + 8;
    for (const item of items) {
      g.strokeStyle = item.color;
      g.lineWidth = 2.5;
      g.setLineDash(item.dash || []);
      g.beginPath(); g.moveTo(x, box.top - 11); g.lineTo(x + 20, box.top - 11); g.stroke();
      g.setLineDash([]);
      g.fillStyle = "#1d2330";
      g.fillText(item.name, x + 25, box.top - 11);
      x += 35 + g.measureText(item.name).width;
    }
  }

  function tooltip(g, canvas, x, y, lines) {
    g.font = "12px ui-monospace, monospace";
    const w = Math.max(...lines.map((l) => g.measureText(l).width)) + 14;
    const h = lines.length * 16 + 8;
    const left = Math.min(Math.max(4, x + 12), canvas.width - w - 4);
    const top = Math.min(Math.max(4, y - h / 2), canvas.height - h - 4);
    g.fillStyle = "rgba(255,255,255,0.94)";
    g.strokeStyle = "#9aa3b0";
    g.lineWidth = 1;
    g.fillRect(left, top, w, h);
    g.strokeRect(left, top, w, h);
    g.fillStyle = "#1d2330";
    g.textAlign = "left";
    g.textBaseline = "top";
    lines.forEach((l, i) => g.fillText(l, left + 7, top + 5 + 16 * i));
  }

  // --- plot: hand speed over time (or along the path, with the TOPP-RA envelope) ------------

  function cumulative(time, speed) {
    const out = [0];
    for (let i = 1; i < time.length; i++) {
      out.push(out[i - 1] + 0.5 * (speed[i] + speed[i - 1]) * (time[i] - time[i - 1]));
    }
    return out;
  }

  function speedSeries() {
    const s = state.response.speeds;
    const series = [];
    if (state.speedView === "path") {
      const e = state.response.envelope;
      series.push({ name: "envelope (TOPP-RA)", x: e.arc_length, y: e.speed_max,
                    color: COLORS.envelope, dash: [2, 3] });
      series.push({ name: "desired", x: cumulative(s.time, s.desired), y: s.desired,
                    color: COLORS.desired, dash: [6, 4] });
      series.push({ name: "planned", x: cumulative(s.time, s.planned), y: s.planned,
                    color: COLORS.planned });
      if (s.executed_mean) {
        series.push({ name: "executed", x: cumulative(s.time, s.executed_mean),
                      y: s.executed_mean, color: COLORS.executed });
      }
      return { series, xLabel: "along the path [m]" };
    }
    series.push({ name: "desired", x: s.time, y: s.desired, color: COLORS.desired, dash: [6, 4] });
    series.push({ name: "planned", x: s.time, y: s.planned, color: COLORS.planned });
    if (s.executed_mean) {
      series.push({ name: "executed", x: s.time, y: s.executed_mean, color: COLORS.executed,
                    band: s.executed_std });
    }
    return { series, xLabel: "time [s]" };
  }

  function drawSpeed() {
    const canvas = $("speed-plot");
    const g = canvas.getContext("2d");
    clear(g, canvas);
    if (!state.response) return;
    const { series, xLabel } = speedSeries();
    const box = frameOf(canvas, { left: 56, right: 14, top: 26, bottom: 40 });
    const xmax = Math.max(...series.map((d) => d.x[d.x.length - 1])) || 1;
    const ymax = 1.1 * Math.max(0.01, ...series.map((d) => Math.max(
      ...d.y.map((v, i) => v + (d.band ? d.band[i] : 0)).filter(Number.isFinite))));
    const { X, Y } = axes(g, box, [0, xmax], [0, ymax], xLabel, "hand speed [m/s]");
    g.save();
    g.beginPath();
    g.rect(box.left, box.top, box.width, box.height);
    g.clip();
    for (const d of series) {
      if (d.band) {
        g.fillStyle = "rgba(224,123,57,0.18)";
        g.beginPath();
        d.x.forEach((x, i) => g.lineTo(X(x), Y(d.y[i] + d.band[i])));
        for (let i = d.x.length - 1; i >= 0; i--) g.lineTo(X(d.x[i]), Y(d.y[i] - d.band[i]));
        g.closePath();
        g.fill();
      }
      g.strokeStyle = d.color;
      g.lineWidth = 2;
      g.setLineDash(d.dash || []);
      g.beginPath();
      d.x.forEach((x, i) => (i ? g.lineTo(X(x), Y(d.y[i])) : g.moveTo(X(x), Y(d.y[i]))));
      g.stroke();
      g.setLineDash([]);
    }
    // Where the animation is (time view).
    if (state.speedView === "time") {
      g.strokeStyle = "rgba(29,35,48,0.35)";
      g.lineWidth = 1;
      g.beginPath();
      g.moveTo(X(state.clock.t), box.top);
      g.lineTo(X(state.clock.t), box.bottom);
      g.stroke();
    }
    g.restore();
    legend(g, box, series);
    const hover = state.hover.speed;
    if (hover !== null && hover >= box.left && hover <= box.right) {
      const x = (hover - box.left) / box.width * xmax;
      g.strokeStyle = "#1d2330";
      g.lineWidth = 1;
      g.beginPath(); g.moveTo(hover, box.top); g.lineTo(hover, box.bottom); g.stroke();
      const unit = state.speedView === "path" ? "m" : "s";
      const lines = [`${state.speedView === "path" ? "s" : "t"} = ${fmt(x, 3)} ${unit}`];
      let ty = box.top + 20;
      for (const d of series) {
        const i = lowerBound(d.x, x);
        g.fillStyle = d.color;
        g.beginPath(); g.arc(X(d.x[i]), Y(d.y[i]), 3.5, 0, 2 * Math.PI); g.fill();
        const band = d.band ? ` ± ${fmt(d.band[i])}` : "";
        lines.push(`${d.name.split(" ")[0].padEnd(9)}${fmt(d.y[i])}${band} m/s`);
        ty = Y(d.y[i]);
      }
      tooltip(g, canvas, hover, ty, lines);
      $("speed-readout").textContent = lines.join("   ");
    }
  }

  // --- plot: joint limits used -----------------------------------------------------------

  function usageKinds() {
    const joints = state.response.distortion.joints;
    const kinds = [
      { key: "velocity_fraction", limit: "velocity", name: "velocity", unit: "rad/s",
        color: COLORS.planned },
      { key: "acceleration_fraction", limit: "acceleration", name: "acceleration",
        unit: "rad/s²", color: COLORS.executed },
      { key: "jerk_fraction", limit: "jerk", name: "jerk", unit: "rad/s³", color: COLORS.jerk },
    ];
    return kinds.filter((k) => joints.some((j) => j[k.key] !== null && j[k.key] !== undefined));
  }

  function usageLayout(canvas) {
    const joints = state.response.distortion.joints;
    const kinds = usageKinds();
    const box = frameOf(canvas, { left: 56, right: 14, top: 26, bottom: 62 });
    const group = box.width / joints.length;
    const bar = Math.min(26, (group * 0.8) / kinds.length);
    const ymax = Math.max(1.2, 1.08 * Math.max(...joints.flatMap(
      (j) => kinds.map((k) => j[k.key] || 0))));
    const bars = [];
    joints.forEach((j, gi) => {
      const start = box.left + gi * group + (group - bar * kinds.length) / 2;
      kinds.forEach((k, ki) => {
        bars.push({ joint: j, index: gi, kind: k, value: j[k.key], x: start + ki * bar, w: bar - 2 });
      });
    });
    return { box, group, ymax, kinds, bars, joints };
  }

  function drawUsage() {
    const canvas = $("usage-plot");
    const g = canvas.getContext("2d");
    clear(g, canvas);
    if (!state.response) return;
    const L = usageLayout(canvas);
    const { Y } = axes(g, L.box, [0, 1], [0, L.ymax], "", "peak / limit");
    // The x ticks of axes() mean nothing here: cover them with the joints' names.
    g.fillStyle = "#ffffff";
    g.fillRect(0, L.box.bottom + 1, canvas.width, canvas.height - L.box.bottom);
    for (const b of L.bars) {
      if (b.value === null || b.value === undefined) continue; // no limit of that kind
      g.fillStyle = b.value > 1 + 1e-3 ? COLORS.limit : b.kind.color;
      g.fillRect(b.x, Y(b.value), b.w, L.box.bottom - Y(b.value));
      if (state.hover.usage === b) {
        g.strokeStyle = "#1d2330";
        g.lineWidth = 1.5;
        g.strokeRect(b.x, Y(b.value), b.w, L.box.bottom - Y(b.value));
      }
    }
    g.strokeStyle = COLORS.limit;
    g.lineWidth = 1.5;
    g.setLineDash([6, 4]);
    g.beginPath(); g.moveTo(L.box.left, Y(1)); g.lineTo(L.box.right, Y(1)); g.stroke();
    g.setLineDash([]);
    g.fillStyle = COLORS.limit;
    g.textAlign = "right";
    g.textBaseline = "bottom";
    g.font = "11px system-ui, sans-serif";
    g.fillText("limit", L.box.right - 4, Y(1) - 2);
    g.fillStyle = "#1d2330";
    g.font = "11px system-ui, sans-serif";
    L.joints.forEach((j, i) => {
      g.save();
      g.translate(L.box.left + (i + 0.5) * L.group, L.box.bottom + 6);
      g.rotate(-Math.PI / 7);
      g.textAlign = "right";
      g.textBaseline = "top";
      g.fillText(j.joint, 6, 0);
      g.restore();
    });
    legend(g, L.box, L.kinds);
    const b = state.hover.usage;
    if (b) tooltip(g, canvas, b.x + b.w, Y(b.value || 0), usageLines(b));
  }

  function usageLines(b) {
    const robot = state.robots[state.response.robot];
    const joint = robot && robot.joints.find((j) => j.name === b.joint.joint);
    const limit = joint ? joint[b.kind.limit] : null;
    const lines = [`${b.joint.joint}, ${b.kind.name}`,
                   `${orDash(b.value, pct)} of its limit`];
    if (limit !== null && limit !== undefined && b.value !== null) {
      lines.push(`peak ${fmt(b.value * limit, 3)} of ${fmt(limit, 3)} ${b.kind.unit}`);
    }
    return lines;
  }

  function hoverUsage(event) {
    if (!state.response) return;
    const canvas = $("usage-plot");
    const p = canvasPoint(canvas, event);
    const L = usageLayout(canvas);
    const hit = L.bars.find((b) => b.value !== null && b.value !== undefined && p.x >= b.x && p.x <= b.x + b.w
                                  && p.y >= L.box.top && p.y <= L.box.bottom) || null;
    state.hover.usage = hit;
    if (hit) $("usage-readout").textContent = usageLines(hit).join("   ");
    drawUsage();
  }

  // --- the arm: stick figure and hand path in 3D -------------------------------------------

  function viewPoints() {
    const points = state.response.path.hand.slice();
    if (state.frames) for (const f of state.frames.frames) points.push(...f);
    else points.push([0, 0, 0]);
    return points;
  }

  function projector(canvas) {
    const pts = viewPoints();
    const lo = [0, 1, 2].map((i) => Math.min(...pts.map((p) => p[i])));
    const hi = [0, 1, 2].map((i) => Math.max(...pts.map((p) => p[i])));
    const center = lo.map((v, i) => (v + hi[i]) / 2);
    const radius = Math.max(0.05, 0.5 * Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]));
    const scale = (0.46 * Math.min(canvas.width, canvas.height) / radius) * state.view.zoom;
    const { yaw, pitch } = state.view;
    const cy = Math.cos(yaw), sy = Math.sin(yaw), cp = Math.cos(pitch), sp = Math.sin(pitch);
    return {
      radius, center,
      project(p) {
        const x = p[0] - center[0], y = p[1] - center[1], z = p[2] - center[2];
        const x1 = x * cy - y * sy;
        const y1 = x * sy + y * cy;
        const z2 = y1 * sp + z * cp;
        const depth = y1 * cp - z * sp;
        return [canvas.width / 2 + scale * x1, canvas.height / 2 - scale * z2, depth];
      },
    };
  }

  function handAt(t) {
    const time = state.trajectory.time;
    const hand = state.response.path.hand;
    const i = Math.min(hand.length - 1, lowerBound(time, t));
    return { index: i, point: hand[i] };
  }

  function figureAt(t) {
    const f = state.frames;
    if (!f) return null;
    let i = lowerBound(f.time, t);
    if (f.time[i] > t && i > 0) i -= 1;
    const j = Math.min(i + 1, f.time.length - 1);
    const span = f.time[j] - f.time[i];
    const a = span > 0 ? Math.min(1, Math.max(0, (t - f.time[i]) / span)) : 0;
    return f.frames[i].map((p, k) => p.map((v, c) => v + a * (f.frames[j][k][c] - v)));
  }

  function line(g, a, b) {
    g.beginPath(); g.moveTo(a[0], a[1]); g.lineTo(b[0], b[1]); g.stroke();
  }

  function drawArm() {
    const canvas = $("arm-view");
    const g = canvas.getContext("2d");
    g.setTransform(1, 0, 0, 1, 0, 0);
    g.fillStyle = "#fbfcfd";
    g.fillRect(0, 0, canvas.width, canvas.height);
    if (!state.response) return;
    const P = projector(canvas);
    const pr = (p) => P.project(p);
    // A floor grid through the base, every 10 cm, and the base's axes.
    const reach = Math.ceil((P.radius * 1.6 + Math.hypot(P.center[0], P.center[1])) * 10) / 10;
    const floorZ = Math.floor(10 * Math.min(0, ...viewPoints().map((p) => p[2]))) / 10;
    g.strokeStyle = "#e6e9ee";
    g.lineWidth = 1;
    for (let v = -reach; v <= reach + 1e-9; v += 0.1) {
      line(g, pr([v, -reach, floorZ]), pr([v, reach, floorZ]));
      line(g, pr([-reach, v, floorZ]), pr([reach, v, floorZ]));
    }
    const axisColors = ["#d0433a", "#3c9d5d", "#2364aa"];
    g.lineWidth = 2;
    g.font = "11px system-ui, sans-serif";
    for (let a = 0; a < 3; a++) {
      const tip = [0, 0, 0];
      tip[a] = 0.12;
      g.strokeStyle = axisColors[a];
      g.fillStyle = axisColors[a];
      const t = pr(tip);
      line(g, pr([0, 0, 0]), t);
      g.fillText("xyz"[a], t[0] + 3, t[1] - 3);
    }
    // The hand path: all of it faint, the part already travelled strong.
    const hand = state.response.path.hand;
    const now = handAt(state.clock.t);
    const screen = hand.map(pr);
    g.lineWidth = 2;
    g.strokeStyle = "rgba(35,100,170,0.25)";
    g.beginPath();
    screen.forEach((p, i) => (i ? g.lineTo(p[0], p[1]) : g.moveTo(p[0], p[1])));
    g.stroke();
    g.strokeStyle = COLORS.planned;
    g.lineWidth = 3;
    g.beginPath();
    for (let i = 0; i <= now.index; i++) {
      if (i) g.lineTo(screen[i][0], screen[i][1]); else g.moveTo(screen[i][0], screen[i][1]);
    }
    g.stroke();
    g.fillStyle = COLORS.planned;
    for (const p of [screen[0], screen[screen.length - 1]]) {
      g.beginPath(); g.arc(p[0], p[1], 3, 0, 2 * Math.PI); g.fill();
    }
    // The arm.
    const figure = figureAt(state.clock.t);
    if (figure) {
      const s = figure.map(pr);
      g.strokeStyle = "#39404d";
      g.lineWidth = 5;
      g.lineCap = "round";
      g.lineJoin = "round";
      g.beginPath();
      s.forEach((p, i) => (i ? g.lineTo(p[0], p[1]) : g.moveTo(p[0], p[1])));
      g.stroke();
      g.fillStyle = "#f2b134";
      for (const p of s.slice(1, -1)) {
        g.beginPath(); g.arc(p[0], p[1], 4, 0, 2 * Math.PI); g.fill();
      }
      g.fillStyle = "#39404d";
      g.fillRect(s[0][0] - 9, s[0][1] - 4, 18, 8);
    }
    const h = pr(now.point);
    g.fillStyle = COLORS.executed;
    g.beginPath(); g.arc(h[0], h[1], 6, 0, 2 * Math.PI); g.fill();
    g.fillStyle = "#5d6675";
    g.textAlign = "left";
    g.textBaseline = "top";
    g.font = "12px system-ui, sans-serif";
    g.fillText(`${state.response.robot}: hand at (${now.point.map((v) => fmt(v, 3)).join(", ")})` +
               " m, base frame", 8, 8);
    if (!state.frames) g.fillText("arm: loading…", 8, 24);
  }

  // --- animation ----------------------------------------------------------------------------

  function duration() {
    const time = state.trajectory.time;
    return time[time.length - 1] || 0;
  }

  function tick(now) {
    if (state.response && state.trajectory) {
      const clock = state.clock;
      if (clock.playing && clock.last !== null) {
        const hold = 0.8; // s at the end before it starts over
        clock.t += (now - clock.last) / 1000;
        if (clock.t > duration() + hold) clock.t = 0;
      }
      clock.last = now;
      const t = Math.min(clock.t, duration());
      $("clock").textContent = `${fmt(t, 2)} s`;
      if (clock.playing) $("scrub").value = String(Math.round(1000 * t / (duration() || 1)));
      drawArm();
      drawSpeed();
    }
    requestAnimationFrame(tick);
  }

  // --- downloads ----------------------------------------------------------------------------

  function save(name, blob) {
    const a = document.createElement("a");
    a.href = URL.createObjectURL(blob);
    a.download = name;
    document.body.append(a);
    a.click();
    setTimeout(() => { URL.revokeObjectURL(a.href); a.remove(); }, 2000);
  }

  function baseName() {
    const r = state.response;
    return `gesto-${r.robot}-${r.plane || r.path.goal}-${r.seed}`;
  }

  function csv() {
    const t = state.trajectory;
    const names = t.joint_names;
    const hand = state.response.path.hand;
    const withHand = hand.length === t.time.length;
    const head = ["time", ...names.map((n) => `position_${n}`), ...names.map((n) => `velocity_${n}`),
                  ...names.map((n) => `acceleration_${n}`),
                  ...(withHand ? ["hand_x", "hand_y", "hand_z"] : [])];
    const rows = [head.join(",")];
    t.time.forEach((time, i) => {
      rows.push([time, ...t.positions[i], ...t.velocities[i], ...t.accelerations[i],
                 ...(withHand ? hand[i] : [])].join(","));
    });
    return rows.join("\n") + "\n";
  }

  async function downloadBag() {
    const storage = $("bag-storage").value;
    const body = { ...state.request };
    delete body.format;
    clearProblem();
    setStatus("planning", "writing the bag…");
    try {
      const response = await api("POST", `v1/trajectories/bag?storage=${storage}`, body);
      const disposition = response.headers.get("content-disposition") || "";
      const named = /filename\*?=(?:UTF-8'')?"?([^";]+)"?/i.exec(disposition);
      const name = named ? decodeURIComponent(named[1])
        : `${baseName()}.${storage === "mcap" ? "mcap" : "db3"}`;
      save(name, await response.blob());
      setStatus("done", `bag saved (${name})`);
    } catch (error) {
      showProblem(error);
      setStatus("error", "no bag");
    }
  }

  // --- wiring -------------------------------------------------------------------------------

  function wire() {
    $("request").addEventListener("submit", plan);
    $("robot").addEventListener("change", selectRobot);
    for (const el of document.querySelectorAll("input[name=goal], input[name=source]")) {
      el.addEventListener("change", updateGoal);
    }
    $("custom-start").addEventListener("change", updateGoal);
    $("validate").addEventListener("change", updateGoal);
    $("mode").addEventListener("change", updateMode);
    $("carefulness").addEventListener("input", () => {
      $("carefulness-value").textContent = fmt($("carefulness").value, 2);
    });
    $("profile-file").addEventListener("change", readProfile);
    $("api-key").addEventListener("change", () => {
      sessionStorage.setItem("gesto-api-key", $("api-key").value.trim());
      if (!state.names.length && $("api-key").value.trim()) loadRobots();
    });
    $("download-json").addEventListener("click", () => save(`${baseName()}.json`, new Blob(
      [JSON.stringify(state.response.trajectory, null, 1)], { type: "application/json" })));
    $("download-response").addEventListener("click", () => save(`${baseName()}-response.json`,
      new Blob([JSON.stringify(state.response, null, 1)], { type: "application/json" })));
    $("download-csv").addEventListener("click", () => save(`${baseName()}.csv`,
      new Blob([csv()], { type: "text/csv" })));
    $("download-bag").addEventListener("click", downloadBag);

    const speed = $("speed-plot");
    speed.addEventListener("mousemove", (e) => { state.hover.speed = canvasPoint(speed, e).x; });
    speed.addEventListener("mouseleave", () => { state.hover.speed = null; });
    speed.addEventListener("dblclick", () => {
      state.speedView = state.speedView === "time" ? "path" : "time";
    });
    speed.title = "double-click: speed over time / along the path with the TOPP-RA envelope";
    const usage = $("usage-plot");
    usage.addEventListener("mousemove", hoverUsage);
    usage.addEventListener("mouseleave", () => { state.hover.usage = null; drawUsage(); });

    const arm = $("arm-view");
    arm.addEventListener("pointerdown", (e) => {
      state.view.dragging = { x: e.clientX, y: e.clientY };
      arm.setPointerCapture(e.pointerId);
    });
    arm.addEventListener("pointermove", (e) => {
      const d = state.view.dragging;
      if (!d) return;
      state.view.yaw += (e.clientX - d.x) * 0.01;
      state.view.pitch = Math.max(-1.5, Math.min(1.5, state.view.pitch + (e.clientY - d.y) * 0.01));
      state.view.dragging = { x: e.clientX, y: e.clientY };
    });
    arm.addEventListener("pointerup", () => { state.view.dragging = null; });
    arm.addEventListener("wheel", (e) => {
      e.preventDefault();
      state.view.zoom = Math.max(0.2, Math.min(8, state.view.zoom * Math.exp(-e.deltaY * 0.001)));
    }, { passive: false });
    $("play").addEventListener("click", () => {
      state.clock.playing = !state.clock.playing;
      $("play").textContent = state.clock.playing ? "pause" : "play";
    });
    $("scrub").addEventListener("input", () => {
      state.clock.playing = false;
      $("play").textContent = "play";
      state.clock.t = Number($("scrub").value) / 1000 * duration();
    });
  }

  async function start() {
    wire();
    updateGoal();
    applySpec(); // the fallbacks, until the spec is read
    const saved = sessionStorage.getItem("gesto-api-key");
    if (saved) $("api-key").value = saved;
    const required = document.querySelector("meta[name=gesto-auth]").content === "required";
    if (required) showAuth();
    await loadSpec();
    applySpec();
    drawSpeed();
    drawUsage();
    drawArm();
    requestAnimationFrame(tick);
    if (required && !$("api-key").value.trim()) {
      setStatus("auth", "enter the API key");
      return;
    }
    await loadRobots();
  }

  if (document.readyState === "loading") document.addEventListener("DOMContentLoaded", start);
  else start();
})();
