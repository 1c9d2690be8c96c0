// Static HTTP server for the Foxglove Studio host page: the page and host.js from this folder, React and
// studio-base's assets from the npm cache, the recordings (with Range requests, which studio-base's
// remote-file source uses to read an MCAP's index and chunks) and the layout.
// Usage: node server.mjs PORT NODE_MODULES_DIR LAYOUT_DIR FILE.mcap...   (layouts: /layout/NAME.json)
// Prints "listening PORT" once it accepts connections.
import fs from "node:fs";
import http from "node:http";
import path from "node:path";
import { fileURLToPath } from "node:url";

const [portArg, modules, layoutDir, ...recordings] = process.argv.slice(2);
const here = path.dirname(fileURLToPath(import.meta.url));
const routes = [
  ["/vendor/react.js", path.join(modules, "react/umd/react.production.min.js")],
  ["/vendor/react-dom.js", path.join(modules, "react-dom/umd/react-dom.production.min.js")],
  ["/host.js", path.join(here, "host.js")],
  ["/", path.join(here, "index.html")],
];
const studioAssets = path.join(modules, "@foxglove/studio-base/assets");
const types = {
  ".html": "text/html; charset=utf-8", ".js": "text/javascript", ".json": "application/json",
  ".wasm": "application/wasm", ".png": "image/png", ".svg": "image/svg+xml", ".woff2": "font/woff2",
  ".ttf": "font/ttf", ".mcap": "application/octet-stream",
};

function resolve(urlPath) {
  for (const [route, file] of routes) if (urlPath === route) return file;
  if (urlPath.startsWith("/studio/")) {
    const file = path.join(studioAssets, path.normalize(urlPath.slice("/studio/".length)));
    return file.startsWith(studioAssets + path.sep) ? file : undefined;
  }
  if (urlPath.startsWith("/layout/")) {
    const name = decodeURIComponent(urlPath.slice("/layout/".length));
    return /^[\w.-]+\.json$/.test(name) ? path.join(layoutDir, name) : undefined;
  }
  if (urlPath.startsWith("/data/")) {
    const name = decodeURIComponent(urlPath.slice("/data/".length));
    return recordings.find((file) => path.basename(file) === name);
  }
  return undefined;
}

const server = http.createServer((req, res) => {
  const urlPath = new URL(req.url, "http://localhost").pathname;
  const file = resolve(urlPath);
  let stat;
  try {
    stat = file && fs.statSync(file);
  } catch {
    stat = undefined;
  }
  if (!stat || !stat.isFile()) {
    res.writeHead(404, { "content-type": "text/plain" }).end("not found\n");
    return;
  }
  const headers = {
    "content-type": types[path.extname(file)] ?? "application/octet-stream",
    "accept-ranges": "bytes",
    "cache-control": "no-cache",
    "access-control-allow-origin": "*",
    "access-control-expose-headers": "content-length, content-range, accept-ranges",
  };
  const range = /^bytes=(\d*)-(\d*)$/.exec(req.headers.range ?? "");
  let start = 0;
  let end = stat.size - 1;
  let status = 200;
  if (range) {
    if (range[1] === "") {
      start = Math.max(0, stat.size - Number(range[2]));
    } else {
      start = Number(range[1]);
      if (range[2] !== "") end = Math.min(end, Number(range[2]));
    }
    if (start > end || start >= stat.size) {
      res.writeHead(416, { "content-range": `bytes */${stat.size}` }).end();
      return;
    }
    status = 206;
    headers["content-range"] = `bytes ${start}-${end}/${stat.size}`;
  }
  headers["content-length"] = String(end - start + 1);
  res.writeHead(status, headers);
  if (req.method === "HEAD") {
    res.end();
    return;
  }
  fs.createReadStream(file, { start, end }).pipe(res);
});
server.listen(Number(portArg), "127.0.0.1", () => console.log(`listening ${server.address().port}`));
for (const signal of ["SIGINT", "SIGTERM"]) process.on(signal, () => server.close(() => process.exit(0)));
