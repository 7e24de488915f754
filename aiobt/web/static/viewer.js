// aiobt viewer: draws the trees served by aiobt.web.viewer() and follows their statuses
// through Server-Sent Events; replays a .btlog with a time slider; sets breakpoints when the
// viewer allows it. Plain JavaScript, no build step, no dependency.
"use strict";
(function () {
  const base = new URL(".", window.location.href);
  const api = (path) => new URL(path, base);
  // Above this many nodes, a tree opens with its SubTrees collapsed: the DOM of a collapsed
  // SubTree is built only when it is opened, so a tree of any size loads quickly.
  const COLLAPSE_OVER = 1000;
  const STATUSES = ["IDLE", "RUNNING", "SUCCESS", "FAILURE", "SKIPPED"];
  let views = [];
  let source = null;
  let writable = false;
  let breakpoints = false;
  // Replay playback: the page's clock advances the slider this often (milliseconds).
  const PLAY_STEP_MS = 50;

  function el(tag, cls, text) {
    const e = document.createElement(tag);
    if (cls) e.className = cls;
    if (text !== undefined) e.textContent = text;
    return e;
  }

  function setConnection(on) {
    const c = document.getElementById("connection");
    c.className = "connection " + (on ? "on" : "off");
    c.textContent = on ? "live" : "disconnected";
  }

  function portText(ports) {
    if (!ports) return "";
    const arrows = { input: "\u2190", output: "\u2192", inout: "\u2194" };
    return Object.entries(ports).map(([k, [v, d]]) => `${k} ${arrows[d]} ${v}`).join("  ");
  }

  class TreeView {
    constructor(index, data) {
      this.index = index;
      this.nodes = data.nodes;
      this.status = this.nodes.map(() => ["IDLE", null]);
      this.rows = new Map(); // node index -> its .node element, for the nodes drawn
      this.open = new Set(); // nodes whose children are shown
      const big = this.nodes.length > COLLAPSE_OVER;
      this.nodes.forEach((n, i) => { if (n.children.length && !(big && n.subtree)) this.open.add(i); });
      this.section = el("section", "tree");
      this.section.dataset.tree = String(index);
      const h = el("h2");
      h.append(el("span", "label", data.label));
      this.badge = el("span", "status-badge s-IDLE", "IDLE");
      h.append(this.badge, el("span", "count", `${this.nodes.length} nodes`));
      const bar = el("div", "toolbar");
      const expand = el("button", "expand-all", "Expand all");
      expand.onclick = () => { this.nodes.forEach((n, i) => n.children.length && this.open.add(i)); this.redraw(); };
      const collapse = el("button", "collapse-subtrees", "Collapse SubTrees");
      collapse.onclick = () => { this.nodes.forEach((n, i) => n.subtree && this.open.delete(i)); this.redraw(); };
      bar.append(expand, collapse);
      this.replay = data.replay || null;
      this.bps = new Set(); // nodes with a breakpoint
      this.pausedAt = null; // the node a tick waits before, or null
      this.bpVersion = -1; // the version of the breakpoint state shown
      if (this.replay) bar.append(this.replayBar());
      else if (breakpoints) bar.append(this.debugBar());
      const panes = el("div", "panes");
      this.outline = el("div", "outline");
      this.board = el("aside", "blackboard");
      this.board.append(el("h3", null, "Blackboard"));
      this.boardBody = el("div", "scopes");
      this.board.append(this.boardBody);
      if (writable) this.board.append(this.writeForm());
      panes.append(this.outline, this.board);
      this.section.append(h, bar, panes);
      this.redraw();
    }

    redraw() {
      this.rows.clear();
      this.outline.textContent = "";
      const top = el("ul", "children top");
      top.append(this.item(0));
      this.outline.append(top);
    }

    item(i) {
      const n = this.nodes[i];
      const li = el("li", "item");
      const row = el("div", `node k-${n.kind}`);
      row.dataset.node = String(i);
      row.dataset.path = n.path;
      row.title = `${n.path} [${n.id}] uid ${n.uid}`;
      const toggle = el("span", "toggle" + (n.children.length ? "" : " leaf"),
        this.open.has(i) ? "\u25be" : "\u25b8");
      toggle.onclick = () => this.toggle(i, li, toggle);
      if (breakpoints && !this.replay) {
        const bp = el("span", "bp", "\u25cf");
        bp.title = "breakpoint: pause before ticking this node";
        bp.onclick = () => this.toggleBreakpoint(i);
        row.append(bp);
        row.classList.toggle("has-bp", this.bps.has(i));
        row.classList.toggle("paused", this.pausedAt === i);
      }
      row.append(toggle, el("span", "kind", n.subtree ? "SubTree" : n.kind));
      row.append(el("span", "id", n.subtree ? n.subtree : n.id));
      if (n.name !== n.id && n.name !== n.subtree) row.append(el("span", "name", n.name));
      const ports = portText(n.ports);
      if (ports) row.append(el("span", "ports", ports));
      li.append(row);
      this.rows.set(i, row);
      this.paint(i);
      if (this.open.has(i)) li.append(this.childList(i));
      return li;
    }

    childList(i) {
      const ul = el("ul", "children");
      for (const c of this.nodes[i].children) ul.append(this.item(c));
      return ul;
    }

    toggle(i, li, toggle) {
      if (!this.nodes[i].children.length) return;
      if (this.open.has(i)) {
        this.open.delete(i);
        const ul = li.querySelector(":scope > ul");
        if (ul) { this.forget(i); ul.remove(); }
      } else {
        this.open.add(i);
        li.append(this.childList(i));
      }
      toggle.textContent = this.open.has(i) ? "\u25be" : "\u25b8";
    }

    forget(i) { // rows under i are no longer drawn
      const stack = [...this.nodes[i].children];
      while (stack.length) { const c = stack.pop(); this.rows.delete(c); stack.push(...this.nodes[c].children); }
    }

    paint(i) {
      const row = this.rows.get(i);
      const [status, last] = this.status[i];
      if (row) {
        for (const s of STATUSES) { row.classList.remove("s-" + s); row.classList.remove("was-" + s); }
        row.classList.add("s-" + status);
        if (status === "IDLE" && last) row.classList.add("was-" + last);
        row.dataset.status = status;
      }
      if (i === 0) {
        this.badge.className = "status-badge s-" + status;
        this.badge.textContent = status === "IDLE" && last ? `IDLE (last: ${last})` : status;
      }
    }

    apply(nodes) {
      for (const [i, status, last] of nodes) {
        this.status[i] = [status, last];
        this.paint(i);
      }
    }

    replayBar() {
      const bar = el("span", "replay");
      const play = this.playButton = el("button", "play", "Play");
      const slider = this.slider = el("input", "timeline");
      slider.type = "range"; slider.min = "0"; slider.max = String(this.replay.duration_us);
      slider.step = "1"; slider.value = "0";
      slider.title = `${this.replay.transitions} transitions in ${this.replay.file}`;
      this.timeLabel = el("span", "time");
      slider.oninput = () => this.seek(Number(slider.value));
      play.onclick = () => (this.timer ? this.pause() : this.play());
      bar.append(play, slider, this.timeLabel);
      this.inFlight = false; this.wanted = null;
      this.seek(0);
      return bar;
    }

    seek(time) { // show the statuses at `time` (µs): one request at a time, the latest wins
      this.timeLabel.textContent = `${(time / 1e6).toFixed(3)} s / ${(this.replay.duration_us / 1e6).toFixed(3)} s`;
      this.wanted = time;
      if (this.inFlight) return;
      this.inFlight = true;
      const next = async () => {
        while (this.wanted !== null) {
          const t = this.wanted; this.wanted = null;
          try {
            const data = await (await fetch(api(`api/trees/${this.index}/replay?t=${t}`))).json();
            this.apply(data.nodes);
            this.section.dataset.time = String(data.time_us);
          } catch (_) { setConnection(false); }
        }
        this.inFlight = false;
      };
      next();
    }

    play() {
      if (Number(this.slider.value) >= this.replay.duration_us) this.slider.value = "0";
      let last = performance.now();
      this.playButton.textContent = "Pause";
      this.timer = setInterval(() => {
        const now = performance.now();
        const time = Math.min(Number(this.slider.value) + (now - last) * 1000, this.replay.duration_us);
        last = now;
        this.slider.value = String(time);
        this.seek(Math.round(time));
        if (time >= this.replay.duration_us) this.pause();
      }, PLAY_STEP_MS);
    }

    pause() {
      clearInterval(this.timer); this.timer = null;
      this.playButton.textContent = "Play";
    }

    debugBar() {
      const bar = el("span", "debug");
      this.continueButton = el("button", "continue", "Continue");
      this.continueButton.disabled = true;
      this.continueButton.onclick = () => fetch(api(`api/trees/${this.index}/continue`), { method: "POST" });
      this.pausedLabel = el("span", "paused-at", "");
      bar.append(this.continueButton, this.pausedLabel);
      return bar;
    }

    async toggleBreakpoint(i) {
      const method = this.bps.has(i) ? "DELETE" : "PUT";
      const response = await fetch(api(`api/trees/${this.index}/breakpoints/${i}`), { method });
      if (response.ok) this.showBreakpoints(await response.json());
    }

    showBreakpoints(data) {
      // A reply and the stream can arrive in either order: the newest state wins.
      if (data.version < this.bpVersion) return;
      this.bpVersion = data.version;
      this.bps = new Set(data.breakpoints);
      this.pausedAt = data.paused;
      for (const [i, row] of this.rows) {
        row.classList.toggle("has-bp", this.bps.has(i));
        row.classList.toggle("paused", this.pausedAt === i);
      }
      if (!this.continueButton) return;
      this.continueButton.disabled = this.pausedAt === null;
      this.pausedLabel.textContent = this.pausedAt === null ? "" : `paused before ${this.nodes[this.pausedAt].path}`;
    }

    showBlackboard(scopes) {
      this.boardBody.textContent = "";
      scopes.forEach((scope, index) => {
        const title = el("h4", null, scope.scope + (scope.scope === scope.tree ? "" : ` (${scope.tree})`));
        title.dataset.scope = String(index);
        this.boardBody.append(title);
        const keys = Object.keys(scope.entries);
        if (!keys.length) { this.boardBody.append(el("div", "empty", "no entries")); return; }
        const table = el("table");
        for (const key of keys) {
          const tr = el("tr");
          tr.dataset.key = key;
          const value = el("td", "value");
          value.append(el("code", null, JSON.stringify(scope.entries[key])));
          tr.append(el("td", "key", key), value);
          table.append(tr);
        }
        this.boardBody.append(table);
      });
    }

    writeForm() {
      const form = el("form", "write");
      const scope = el("input"); scope.name = "scope"; scope.value = "0"; scope.title = "scope (0 = the main tree)"; scope.style.width = "3em";
      const key = el("input"); key.name = "key"; key.placeholder = "key";
      const value = el("input"); value.name = "value"; value.placeholder = "value (JSON or text)";
      const button = el("button", null, "Set"); button.type = "submit";
      const error = el("div", "write-error");
      form.append(scope, key, value, button, error);
      form.onsubmit = async (event) => {
        event.preventDefault();
        let parsed;
        try { parsed = JSON.parse(value.value); } catch (_) { parsed = value.value; }
        const response = await fetch(api(`api/trees/${this.index}/blackboard`), {
          method: "POST", headers: { "Content-Type": "application/json" },
          body: JSON.stringify({ scope: Number(scope.value) || 0, key: key.value, value: parsed }),
        });
        const answer = await response.json();
        error.textContent = response.ok ? "" : answer.error;
      };
      return form;
    }
  }

  function connect() {
    if (source) source.close();
    source = new EventSource(api("api/events"));
    source.onopen = () => setConnection(true);
    source.onerror = () => setConnection(false);
    source.addEventListener("state", (e) => {
      const data = JSON.parse(e.data);
      const view = views[data.tree];
      if (view) view.apply(data.nodes);
    });
    source.addEventListener("blackboard", (e) => {
      const data = JSON.parse(e.data);
      const view = views[data.tree];
      if (view) view.showBlackboard(data.scopes);
    });
    source.addEventListener("breakpoints", (e) => {
      const data = JSON.parse(e.data);
      const view = views[data.tree];
      if (view) view.showBreakpoints(data);
    });
    source.addEventListener("trees", () => { source.close(); load(); });
  }

  async function load() {
    const main = document.getElementById("trees");
    let data;
    try {
      data = await (await fetch(api("api/trees"))).json();
    } catch (error) {
      setConnection(false);
      setTimeout(load, 1000);
      return;
    }
    writable = data.writable;
    breakpoints = data.breakpoints;
    main.textContent = "";
    views = data.trees.map((tree, i) => new TreeView(i, tree));
    if (!views.length) main.append(el("p", "empty", "No tree to show yet."));
    for (const view of views) main.append(view.section);
    connect();
  }

  load();
})();
