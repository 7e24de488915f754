// aiobt viewer: draws the trees served by aiobt.web.viewer() and follows their statuses
// through Server-Sent Events. Plain JavaScript, no build step, no dependency.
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
    main.textContent = "";
    views = data.trees.map((tree, i) => new TreeView(i, tree));
    if (!views.length) main.append(el("p", "empty", "No tree to show yet."));
    for (const view of views) main.append(view.section);
    connect();
  }

  load();
})();
