// usvt's host for @foxglove/studio-base: the App with the remote-file (MCAP over HTTP) and Foxglove WebSocket
// data sources, an in-memory layout store and app settings, started from the page URL as a deep link
// (?ds=remote-file&ds.url=... or ?ds=foxglove-websocket&ds.url=ws://...). Plain script, no build step.
/* global React, ReactDOM */
"use strict";

(function () {
  const studio = window;

  // App settings; a query parameter usvt.setting.NAME=VALUE sets one (e.g. usvt.setting.enableNewImagePanel=true).
  function makeConfiguration() {
    const values = new Map([
      ["colorScheme", "dark"],
      ["telemetry.telemetryEnabled", false],
      ["telemetry.crashReportingEnabled", false],
      ["updates.enabled", false],
      ["hideSignInPrompt", true],
      ["ui.open-dialog-startup", false],
      ["launchPreference", "web"],
    ]);
    const params = new URL(window.location.href).searchParams;
    for (const [key, value] of params) {
      if (!key.startsWith("usvt.setting.")) continue;
      const name = key.slice("usvt.setting.".length);
      values.set(name, value === "true" ? true : value === "false" ? false : value);
    }
    const listeners = new Map();
    return {
      get: (key) => values.get(key),
      set: async (key, value) => {
        values.set(key, value);
        for (const cb of listeners.get(key) ?? []) cb(value);
      },
      addChangeListener: (key, cb) => {
        if (!listeners.has(key)) listeners.set(key, new Set());
        listeners.get(key).add(cb);
      },
      removeChangeListener: (key, cb) => listeners.get(key)?.delete(cb),
    };
  }

  // Layouts kept in memory for the page's lifetime, per namespace (ILayoutStorage).
  function makeLayoutStorage() {
    const spaces = new Map();
    const space = (ns) => {
      if (!spaces.has(ns)) spaces.set(ns, new Map());
      return spaces.get(ns);
    };
    const copy = (layout) => JSON.parse(JSON.stringify(layout));
    const storage = {
      list: async (ns) => [...space(ns).values()].map(copy),
      get: async (ns, id) => {
        const layout = space(ns).get(id);
        return layout ? copy(layout) : undefined;
      },
      put: async (ns, layout) => {
        space(ns).set(layout.id, copy(layout));
        return copy(layout);
      },
      delete: async (ns, id) => {
        space(ns).delete(id);
      },
      importLayouts: async ({ fromNamespace, toNamespace }) => {
        for (const [id, layout] of space(fromNamespace)) space(toNamespace).set(id, layout);
        space(fromNamespace).clear();
      },
    };
    window.usvtLayoutStorage = storage; // for the screenshot script's checks
    return storage;
  }

  async function start() {
    studio.overwriteFetch?.();
    await studio.waitForFonts?.();
    await studio.initI18n();
    const dataSources = [new studio.RemoteDataSourceFactory(), new studio.FoxgloveWebSocketDataSourceFactory()];
    const app = React.createElement(studio.App, {
      deepLinks: [window.location.href],
      appConfiguration: makeConfiguration(),
      dataSources,
      layoutStorage: makeLayoutStorage(),
      extensionLoaders: [],
      enableGlobalCss: true,
      enableLaunchPreferenceScreen: false,
    });
    ReactDOM.render(app, document.getElementById("root"));
    window.usvtHostStarted = true;
  }

  start().catch((err) => {
    window.usvtHostError = String(err && err.stack ? err.stack : err);
    console.error("usvt host:", err);
  });
})();
