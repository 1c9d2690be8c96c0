// Writes the usvt layout for Foxglove Studio 1.48 (the studio-base used for the screenshots), whose Image panel
// with annotations is the older "ImageViewPanel" (camera topic plus a list of annotation topics); the panel of
// type "Image" that the layout uses (current Foxglove) is experimental there and draws no annotations. Every
// other panel is kept as it is.
// Usage: node layout_for_studio148.mjs usvt-layout.json OUT.json
import fs from "node:fs";

const [inFile, outFile] = process.argv.slice(2);
const layout = JSON.parse(fs.readFileSync(inFile, "utf8"));
const renamed = new Map();
const configById = {};
for (const [id, config] of Object.entries(layout.configById)) {
  if (!id.startsWith("Image!")) {
    configById[id] = config;
    continue;
  }
  const newId = `ImageViewPanel!${id.slice("Image!".length)}`;
  renamed.set(id, newId);
  const annotations = config.imageMode?.annotations ?? {};
  configById[newId] = {
    cameraTopic: config.imageMode?.imageTopic ?? "",
    enabledMarkerTopics: Object.keys(annotations).filter((topic) => annotations[topic]?.visible),
    synchronize: config.imageMode?.synchronize ?? false,
    mode: "fit",
    transformMarkers: false,
  };
}
const rename = (node) =>
  typeof node === "string" ? renamed.get(node) ?? node
    : { ...node, first: rename(node.first), second: rename(node.second) };
fs.writeFileSync(outFile, JSON.stringify({ ...layout, configById, layout: rename(layout.layout) }, null, 2) + "\n");
