// ROS 2 message definitions as @foxglove/rosmsg parses them: the .msg text of a type followed by every type it
// uses, each after a "MSG: pkg/Name" separator (the layout ROS 2 tools store). Texts come from the .msg files
// under the given roots (<root>/<pkg>/<Name>.msg or <root>/<pkg>/msg/<Name>.msg).
import { existsSync, readFileSync } from "node:fs";
import { join } from "node:path";
import { parse } from "@foxglove/rosmsg";

const primitives = new Set([
  "bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64", "uint64",
  "float32", "float64", "string", "wstring",
]);

function readMsg(roots, type) {
  const [pkg, name] = type.split("/");
  for (const root of roots) {
    for (const path of [join(root, pkg, `${name}.msg`), join(root, pkg, "msg", `${name}.msg`)]) {
      if (existsSync(path)) return readFileSync(path, "utf8");
    }
  }
  throw new Error(`no definition of ${type} under ${roots.join(", ")}`);
}

// The types a .msg text uses, as pkg/Name.
function dependencies(text, pkg) {
  const out = [];
  for (const raw of text.split("\n")) {
    const line = raw.replace(/#.*/, "").trim();
    if (line === "" || line.includes("=")) continue;
    const type = line.split(/\s+/)[0].replace(/\[.*\]$/, "").replace(/<=\d+$/, "");
    if (primitives.has(type) || type.startsWith("string<")) continue;
    out.push(type.includes("/") ? type.replace("/msg/", "/") : `${pkg}/${type}`);
  }
  return out;
}

export function definitionText(roots, type) {
  const seen = new Set([type]);
  const order = [];
  const visit = (t) => {
    for (const dep of dependencies(readMsg(roots, t), t.split("/")[0])) {
      if (seen.has(dep)) continue;
      seen.add(dep);
      order.push(dep);
      visit(dep);
    }
  };
  visit(type);
  const separator = "=".repeat(80);
  return [readMsg(roots, type), ...order.map((t) => `${separator}\nMSG: ${t}\n${readMsg(roots, t)}`)].join("\n");
}

export function definitions(roots, type) {
  return parse(definitionText(roots, type), { ros2: true });
}
