// Drives Foxglove Studio (studio-base 1.48 in the host page served by server.mjs) in headless Chromium with
// playwright-core: opens a data source by deep link, imports a layout through the Layouts sidebar's
// "Import layout" button (the browser's file picker answered with the layout file), checks that the app stored
// it, moves the playhead, and writes screenshots.
// Usage: node shoot.mjs JOB.json   where JOB is
//   { "chromium": "/usr/bin/chromium", "base": "http://127.0.0.1:PORT/", "source": {"ds": "remote-file",
//     "url": "..."}, "settings": {"enableNewImagePanel": true}, "layout": "/layout/usvt-layout.json",
//     "seek": 0.6, "play": 0, "settle": 6000, "out": "DIR", "report": "report.json",
//     "shots": [{"name": "x.png", "panel": 0}] }
// A shot with "panel": N shows the layout's Nth panel fullscreen (its menu's "Fullscreen"); "problems" shows the
// data source's problem list ("scrollTo": scrolled to the first problem with that text). Prints a line per shot;
// writes a JSON report (layout as stored, player problems, page errors, panel texts) into "out".
import fs from "node:fs";
import path from "node:path";
import { chromium } from "playwright-core";

const job = JSON.parse(fs.readFileSync(process.argv[2], "utf8"));
const width = job.width ?? 1600;
const height = job.height ?? 900;
const report = { problems: [], pageErrors: [], shots: [] };
const problemSet = new Set();

const browser = await chromium.launch({
  executablePath: job.chromium,
  headless: true,
  // WebGL (the 3D and Image panels) through SwiftShader: there is no GPU here.
  args: ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--ignore-gpu-blocklist", "--no-sandbox"],
});
try {
  const page = await browser.newPage({ viewport: { width, height }, deviceScaleFactor: 1 });
  page.on("pageerror", (err) => report.pageErrors.push(String(err).slice(0, 400)));
  page.on("console", (msg) => {
    const text = msg.text();
    if (msg.type() === "error" && text.startsWith("Player problem")) {
      const problem = text.replace(/^Player problem \S+ /, "").slice(0, 260);
      if (!problemSet.has(problem)) report.problems.push(problem);
      problemSet.add(problem);
    }
  });
  // The layout import asks window.showOpenFilePicker for files; answer with the layout from the server.
  await page.addInitScript((layoutUrl) => {
    window.showOpenFilePicker = async () => {
      const response = await fetch(layoutUrl);
      const text = await response.text();
      const name = layoutUrl.split("/").pop();
      return [{ kind: "file", name, getFile: async () => new File([text], name, { type: "application/json" }) }];
    };
  }, job.layout);

  const url = new URL(job.base);
  url.searchParams.set("ds", job.source.ds);
  url.searchParams.set("ds.url", job.source.url);
  for (const [key, value] of Object.entries(job.settings ?? {})) url.searchParams.set(`usvt.setting.${key}`, String(value));
  await page.goto(url.href);
  await page.getByText("Current source", { exact: false }).first().waitFor({ timeout: 90000 });
  const hostError = await page.evaluate(() => window.usvtHostError);
  if (hostError) throw new Error(`host page: ${hostError}`);

  // Import the layout through the app's own UI, then check what the layout store holds.
  await page.locator('[title="Layouts"]').first().click();
  await page.getByRole("button", { name: "Import layout" }).click();
  const layoutName = path.basename(job.layout, ".json");
  await page.getByText(layoutName, { exact: true }).first().waitFor({ timeout: 30000 });
  const file = await (await page.request.get(new URL(job.layout, job.base).href)).json();
  report.layout = await page.evaluate(async ({ name, file }) => {
    const stored = (await window.usvtLayoutStorage.list("local")).find((layout) => layout.name === name);
    if (!stored) return { stored: false };
    const data = (stored.working ?? stored.baseline).data;
    return {
      stored: true,
      name: stored.name,
      panels: Object.keys(data.configById).sort(),
      // Settings of the file the stored layout does not hold as they are (panels may add their defaults).
      changedSettings: Object.entries(file.configById).flatMap(([id, config]) =>
        Object.keys(config)
          .filter((key) => JSON.stringify(data.configById[id]?.[key]) !== JSON.stringify(config[key]))
          .map((key) => `${id}.${key}`)),
      sameTree: JSON.stringify(data.layout) === JSON.stringify(file.layout),
    };
  }, { name: layoutName, file });
  if (!report.layout.stored) throw new Error(`the app did not store the imported layout ${layoutName}`);
  // Close the sidebar so the panels get the window, and the 3D panel's first-use hint.
  await page.locator('[title="Layouts"]').first().click();
  await page.waitForTimeout(3000);
  report.layout.afterLoad = await page.evaluate(async (name) => {
    const stored = (await window.usvtLayoutStorage.list("local")).find((layout) => layout.name === name);
    return stored ? (stored.working ?? stored.baseline).data.configById : undefined;
  }, layoutName);
  for (const hint of await page.getByRole("button", { name: "Dismiss", exact: true }).all()) {
    await hint.click().catch(() => {});
  }

  if (job.source.ds === "remote-file") {
    // Move the playhead: a click on the timeline at the given fraction, then a short play if asked.
    const slider = page.locator(".MuiSlider-root, [role=slider]").first();
    let box = await slider.boundingBox().catch(() => null);
    if (!box) box = { x: 8, y: height - 58, width: width - 16, height: 10 };
    await page.mouse.click(box.x + box.width * (job.seek ?? 0.5), box.y + box.height / 2);
    if (job.play) {
      await page.getByRole("button", { name: "Play" }).click();
      await page.waitForTimeout(job.play);
      await page.getByRole("button", { name: "Pause" }).click();
    }
  }
  await page.mouse.move(width / 2, height / 2);
  await page.waitForTimeout(job.settle ?? 6000);

  fs.mkdirSync(job.out, { recursive: true });
  for (const shot of job.shots) {
    let expanded;
    if (shot.panel !== undefined) {
      // shot.panel: the panel's place in the layout's mosaic (0 = first window).
      const windows = page.locator(".mosaic-window");
      if (shot.panel >= (await windows.count())) throw new Error(`no panel ${shot.panel}`);
      expanded = windows.nth(shot.panel);
      await expanded.locator("[data-testid=panel-menu]").first().click();
      await page.locator("[data-testid=panel-menu-fullscreen]").click();
      await page.waitForTimeout(shot.settle ?? 4000);
      await page.mouse.move(width / 2, height - 5);
      await page.waitForTimeout(500);
    }
    if (shot.problems) {
      await page.locator('[title="Data source"]').first().click();
      await page.getByRole("tab", { name: /Problems/ }).click();
      await page.waitForTimeout(1500);
      // shot.scrollTo: scroll the list to the first problem with this text.
      if (shot.scrollTo) {
        const first = page.getByText(shot.scrollTo, { exact: false }).first();
        await first.evaluate((el) => el.scrollIntoView({ block: "start" })).catch(() => {});
        await page.waitForTimeout(500);
      }
    }
    const file = path.join(job.out, shot.name);
    await page.screenshot({ path: file });
    report.shots.push(file);
    console.log(`shot ${file}`);
    if (shot.problems) {
      await page.locator('[title="Data source"]').first().click();
      await page.waitForTimeout(500);
    }
    if (expanded) {
      await page.locator('[title="Exit fullscreen"]').first().click();
      await page.waitForTimeout(1000);
    }
  }
  report.panelText = await page.evaluate(() =>
    [...document.querySelectorAll(".mosaic-window")].map((el) => el.innerText.replace(/\s+/g, " ").slice(0, 200)));
} finally {
  await browser.close();
}
fs.writeFileSync(path.join(job.out, job.report ?? "report.json"), JSON.stringify(report, null, 1) + "\n");
const layout = report.layout;
console.log(`layout ${layout.name} imported and stored: ${layout.panels.join(", ")}; mosaic ${layout.sameTree ? "as in the file" : "changed"}; settings changed: ${layout.changedSettings.length ? layout.changedSettings.join(", ") : "none"}`);
console.log(`problems ${report.problems.length} (${report.problems.filter((p) => p.includes("omgidl")).length} omgidl topics refused), page errors ${report.pageErrors.length}`);
console.log(`panels ${JSON.stringify(report.panelText)}`);
