// Opens the report.html of a reproduce, a compare, a simulate and a mission run in headless Chromium (the
// system's, through playwright-core; no browser download) and checks that it renders without a
// console error and without any network request, that every figure and table is there and
// decoded, and that a screenshot of it is not blank.
//
//   node report.test.mjs DDMR_EXE CHROMIUM SCRATCH_DIR
import { execFileSync } from "node:child_process";
import fs from "node:fs";
import path from "node:path";
import { pathToFileURL } from "node:url";

import { chromium } from "playwright-core";

const [ddmr, chromiumPath, scratch] = process.argv.slice(2);
if (!ddmr || !chromiumPath || !scratch) {
  console.error("usage: node report.test.mjs DDMR_EXE CHROMIUM SCRATCH_DIR");
  process.exit(2);
}

let passed = 0;
let failed = 0;
function check(ok, what) {
  if (ok) {
    passed += 1;
  } else {
    failed += 1;
    console.error(`FAIL: ${what}`);
  }
}

fs.rmSync(scratch, { recursive: true, force: true });
fs.mkdirSync(scratch, { recursive: true });
function run(args) {
  return execFileSync(ddmr, args, { encoding: "utf8", stdio: ["ignore", "pipe", "inherit"] });
}
const reproduceDir = path.join(scratch, "reproduce");
const compareDir = path.join(scratch, "compare");
const simulateDir = path.join(scratch, "simulate");
const printed = run(["reproduce", "--plot", "--out", reproduceDir]);
check(printed.includes(path.join(reproduceDir, "report.html")), "reproduce --plot prints the report's path");
run(["compare", "--plot", "--quiet", "--out", compareDir]);
run(["simulate", "--plot", "--quiet", "--out", simulateDir, "--set", "input.left.amplitude=11"]);
// A profile the supply cannot drive (5 m in 2 s at 12 V): its report opens with two warnings.
const saturatedDir = path.join(scratch, "saturated");
const moveFile = path.join(scratch, "move.toml");
fs.writeFileSync(moveFile, '[motion]\ntype = "trapezoid"\ndistance = 5.0\nduration = 2.0\n' +
                           'accel_fraction = 0.25\n[supply]\nvoltage = 12.0\n');
execFileSync(ddmr, ["compare", moveFile, "--plot", "--quiet", "--out", saturatedDir],
             { encoding: "utf8", stdio: ["ignore", "pipe", "pipe"] });

// A mission that saturates (40 kg at 5 m/s^2 on 6 V): its own page, warned at the top.
const missionDir = path.join(scratch, "mission");
const missionFile = path.join(scratch, "mission.toml");
fs.writeFileSync(missionFile, '[limits]\nmax_accel = 5.0\n[supply]\nvoltage = 6.0\n' +
                              '[[leg]]\nname = "dash"\nwaypoints = [[3.0, 0.0]]\npayload_mass = 40.0\n');
execFileSync(ddmr, ["mission", missionFile, "--plot", "--quiet", "--out", missionDir],
             { encoding: "utf8", stdio: ["ignore", "pipe", "pipe"] });

const readJson = (p) => JSON.parse(fs.readFileSync(p, "utf8"));
function figuresOf(runDir, runName) {
  const index = readJson(path.join(runDir, "figures", "index.json"));
  return index.figures.map((f) => `${runName}/${f.name}`);
}

const cases = [];
{
  const checks = readJson(path.join(reproduceDir, "checks.json"));
  const figures = checks.runs.flatMap((r) => figuresOf(path.join(reproduceDir, r.dir), r.dir));
  cases.push({ name: "reproduce", dir: reproduceDir, figures, checks,
               tables: ["checks", "energy", "balance", "peak", "final", "solver", "parameters"] });
}
cases.push({ name: "compare", dir: compareDir, figures: figuresOf(compareDir, "compare"),
             tables: ["models", "differences", "energy", "balance", "peak", "final", "solver", "parameters"] });
cases.push({ name: "simulate", dir: simulateDir, figures: figuresOf(simulateDir, "simulate"),
             tables: ["energy", "balance", "peak", "final", "solver", "parameters"], warnings: [] });
cases.push({ name: "saturated", dir: saturatedDir, figures: figuresOf(saturatedDir, "saturated"),
             tables: ["models", "energy", "balance", "tracking", "parameters"],
             warnings: ["saturation", "unachievable"] });
cases.push({ name: "mission", dir: missionDir, figures: figuresOf(missionDir, "mission"), minFigures: 3,
             tables: ["totals", "legs", "planned"], warnings: ["saturation", "mission"] });

const browser = await chromium.launch({
  executablePath: chromiumPath,
  headless: true,
  // Root has no user namespace sandbox in a container; the page is our own file.
  args: ["--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"],
});
try {
  for (const c of cases) {
    const context = await browser.newContext({ viewport: { width: 1280, height: 900 } });
    const page = await context.newPage();
    const consoleErrors = [];
    const requests = [];
    page.on("console", (m) => { if (m.type() === "error") consoleErrors.push(m.text()); });
    page.on("pageerror", (e) => consoleErrors.push(String(e)));
    page.on("request", (r) => requests.push(r.url()));
    // Anything but the page itself and its inline data would be a network request: refuse it.
    await context.route("**/*", (route) => {
      const url = route.request().url();
      return url.startsWith("file:") || url.startsWith("data:") ? route.continue() : route.abort();
    });
    const reportPath = path.join(c.dir, "report.html");
    const reportUrl = pathToFileURL(reportPath).href;
    await page.goto(reportUrl, { waitUntil: "load" });

    check(consoleErrors.length === 0, `${c.name}: console errors: ${consoleErrors.join(" | ")}`);
    const foreign = requests.filter((u) => u !== reportUrl && !u.startsWith("data:"));
    check(foreign.length === 0, `${c.name}: requests other than the file itself: ${foreign.join(", ")}`);

    // Every figure of the run folders, decoded at its full size.
    const shown = await page.$$eval("img[data-figure]", (imgs) =>
      imgs.map((i) => ({ id: i.dataset.figure, ok: i.complete && i.naturalWidth > 0,
                         w: i.naturalWidth, h: i.naturalHeight,
                         visible: i.getBoundingClientRect().width > 100 })));
    const byId = new Map(shown.map((s) => [s.id, s]));
    const minFigures = c.minFigures ?? 5;
    check(c.figures.length >= minFigures,
          `${c.name}: at least ${minFigures} figures listed (got ${c.figures.length})`);
    check(shown.length === c.figures.length,
          `${c.name}: ${shown.length} figures in the page, ${c.figures.length} in the folders`);
    for (const id of c.figures) {
      const s = byId.get(id);
      check(s && s.ok && s.w === 1200 && s.h === 700 && s.visible,
            `${c.name}: figure ${id} shown and decoded at 1200x700 (${JSON.stringify(s)})`);
    }

    // Every table, with rows.
    for (const t of c.tables) {
      const rows = await page.$$eval(`table[data-table="${t}"] tr`, (trs) => trs.length);
      check(rows >= 2, `${c.name}: table ${t} has rows (got ${rows})`);
    }
    if (c.warnings) {
      // The warnings, visible above the first run's section (the top of the page).
      const w = await page.evaluate(() => {
        const box = document.querySelector("div[data-warnings]");
        const section = document.querySelector("section");
        return { kinds: [...document.querySelectorAll("li[data-warning]")].map((li) => li.dataset.warning),
                 above: !box || (box.getBoundingClientRect().bottom <= section.getBoundingClientRect().top &&
                                 box.getBoundingClientRect().height > 20) };
      });
      check(JSON.stringify(w.kinds) === JSON.stringify(c.warnings) && w.above,
            `${c.name}: warnings ${JSON.stringify(c.warnings)} shown above the run (got ${JSON.stringify(w)})`);
    }
    const scenario = await page.$$eval("pre[data-scenario]", (p) => p.map((e) => e.textContent));
    check(scenario.length >= 1 && scenario.every((s) => s.includes("[motor]")),
          `${c.name}: the scenario is shown`);

    if (c.checks) {
      // Each check: computed, expected, verdict, and the paper's statement beside it.
      const rows = await page.$$eval('table[data-table="checks"] tr', (trs) =>
        trs.slice(1).map((tr) => [...tr.querySelectorAll("td")].map((td) => td.textContent)));
      check(rows.length === c.checks.checks.length,
            `${c.name}: ${rows.length} check rows, ${c.checks.checks.length} checks in checks.json`);
      c.checks.checks.forEach((ch, k) => {
        const r = rows[k] || [];
        const judged = ch.paper_reason ? `${ch.paper_verdict}: ${ch.paper_reason}` : ch.paper_verdict;
        check(r[1] === ch.name && r[5] === (ch.pass ? "PASS" : "FAIL") && r[7] === ch.paper &&
              r[8] === judged,
              `${c.name}: check row ${k} (${ch.name}) shows its verdict and the paper's statement`);
      });
    }

    // A screenshot of the top of the page is not blank: many colours, much non-white.
    const shot = await page.screenshot({ type: "png" });
    // Decoded in a blank page of its own: the report's policy forbids fetching even data: URIs.
    const blank = await context.newPage();
    const stats = await blank.evaluate(async (b64) => {
      const blob = await (await fetch(`data:image/png;base64,${b64}`)).blob();
      const bitmap = await createImageBitmap(blob);
      const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
      const ctx = canvas.getContext("2d");
      ctx.drawImage(bitmap, 0, 0);
      const data = ctx.getImageData(0, 0, bitmap.width, bitmap.height).data;
      const colours = new Set();
      let nonWhite = 0;
      for (let i = 0; i < data.length; i += 4) {
        if (data[i] < 240 || data[i + 1] < 240 || data[i + 2] < 240) nonWhite += 1;
        colours.add((data[i] << 16) | (data[i + 1] << 8) | data[i + 2]);
      }
      return { colours: colours.size, nonWhite: nonWhite / (data.length / 4),
               width: bitmap.width, height: bitmap.height };
    }, shot.toString("base64"));
    check(stats.width === 1280 && stats.colours > 50 && stats.nonWhite > 0.02,
          `${c.name}: screenshot is not blank (${JSON.stringify(stats)})`);
    fs.writeFileSync(path.join(scratch, `${c.name}-screenshot.png`), shot);
    await context.close();
  }
} finally {
  await browser.close();
}

console.log(`report.html in headless Chromium: ${passed} passed, ${failed} failed`);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed === 0 && passed > 0 ? 0 : 1);
