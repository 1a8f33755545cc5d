// Mounts Studio's App as its web build does, with in-memory layout storage holding the layout the
// test serves at /layout.json (the file a user imports) and nothing that reaches beyond this host.
"use strict";

class MemoryLayoutStorage {
  constructor(layouts) { this.layouts = new Map(layouts.map((l) => [l.id, l])); }
  async list() { return [...this.layouts.values()]; }
  async get(_namespace, id) { return this.layouts.get(id); }
  async put(_namespace, layout) { this.layouts.set(layout.id, layout); return layout; }
  async delete(_namespace, id) { this.layouts.delete(id); }
  async importLayouts() {}
  async migrateUnnamespacedLayouts() {}
}

class MemoryAppConfiguration {
  constructor() { this.values = new Map(); this.listeners = new Map(); }
  get(key) { return this.values.get(key); }
  async set(key, value) {
    this.values.set(key, value);
    for (const listener of this.listeners.get(key) ?? []) listener(value);
  }
  addChangeListener(key, cb) { this.listeners.set(key, [...(this.listeners.get(key) ?? []), cb]); }
  removeChangeListener(key, cb) { this.listeners.set(key, (this.listeners.get(key) ?? []).filter((c) => c !== cb)); }
}

async function main() {
  const layoutName = new URL(window.location.href).searchParams.get("layoutId");
  const data = await (await fetch("/layout.json")).json();
  const layout = { id: layoutName, name: layoutName, permission: "CREATOR_WRITE",
                   baseline: { data, savedAt: new Date().toISOString() }, working: undefined, syncInfo: undefined };
  const dataSources = [new self.FoxgloveWebSocketDataSourceFactory(), new self.RemoteDataSourceFactory()];
  await self.initI18n();
  ReactDOM.render(React.createElement(self.App, {
    deepLinks: [window.location.href],
    dataSources,
    appConfiguration: new MemoryAppConfiguration(),
    layoutStorage: new MemoryLayoutStorage([layout]),
    extensionLoaders: [],
  }), document.getElementById("root"));
}
main();
