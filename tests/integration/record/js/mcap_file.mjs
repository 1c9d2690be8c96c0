// The indexed reader over a recording file, shared by the checks in this folder (check.mjs,
// check_pipeline.mjs, check_wire.mjs) and by tests/integration/ros2/js/mcap_check.mjs (its script copies this
// file): @mcap/core reads it through the summary; close() releases the file.
import { McapIndexedReader } from "@mcap/core";
import { open } from "node:fs/promises";

export async function openIndexed(file) {
  const handle = await open(file, "r");
  const readable = {
    size: async () => BigInt((await handle.stat()).size),
    read: async (offset, size) => {
      const buffer = new Uint8Array(Number(size));
      await handle.read(buffer, 0, Number(size), Number(offset));
      return buffer;
    },
  };
  const reader = await McapIndexedReader.Initialize({ readable });
  return { reader, close: () => handle.close() };
}
