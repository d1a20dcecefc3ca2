// The run's report in a real browser, offline: `cellplan run` on the default dataset writes it,
// headless Chromium opens report.html from file:// with the network cut off, checks that the 3D
// view drew the cell, scrubs the timeline (the robot moves: the pixels change), checks that the
// joint plots name every joint's limits as the robot's URDF has them, and saves screenshots.
//   node report_test.mjs --cellplan build/app/cellplan --out DIR [--chromium /usr/bin/chromium]
//                        [--urdf datasets/robots/hironx/hironx.urdf]
import { spawnSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { join, resolve } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { Checks, chromiumPath, launch, openOffline, outputFolder, parseArgs } from './harness.mjs';

const defaultUrdf = fileURLToPath(new URL('../../../datasets/robots/hironx/hironx.urdf', import.meta.url));
const usage = `usage: node report_test.mjs --cellplan PATH --out DIR [--chromium /usr/bin/chromium] [--urdf FILE]
  --cellplan  the cellplan binary whose report is tested (required)
  --out       where the run's output and the screenshots go (default report-screenshots)
  --chromium  the browser to drive (default /usr/bin/chromium; exit 77 when absent)
  --urdf      the robot the default task runs, whose limits the plots must name (default ${defaultUrdf})`;
const args = parseArgs(usage, ['cellplan']);
const browserPath = chromiumPath(args);
const out = resolve(outputFolder(args, 'report-screenshots'));
const checks = new Checks();

// The moving joints of the URDF with their limits, as written there.
function urdfLimits(file) {
  const joints = {};
  for (const m of readFileSync(file, 'utf8').matchAll(/<joint\s+name="([^"]+)"\s+type="(revolute|prismatic)"[\s\S]*?<\/joint>/g)) {
    const limit = m[0].match(/<limit\s[^>]*>/);
    const value = (name) => Number(limit[0].match(new RegExp(`${name}="([^"]+)"`))[1]);
    if (limit && !/<mimic/.test(m[0])) joints[m[1]] = { type: m[2], lower: value('lower'), upper: value('upper'), velocity: value('velocity') };
  }
  return joints;
}

// 1. The report, from the whole job on the default dataset and task.
const runDir = join(out, 'run');
const run = spawnSync(args.cellplan, ['run', '--out', runDir, '--force'], { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
if (run.status !== 0) {
  console.error(`cellplan run exited with ${run.status}:\n${run.stdout}\n${run.stderr}`);
  process.exit(1);
}
console.log(run.stdout.trim());
const reportUrl = pathToFileURL(join(runDir, 'report.html')).href;

const browser = await launch(browserPath);
let failed = false;
try {
  // 2. Offline: the context has no network, and every request but the file itself is refused
  // (and counted), so a page that needed anything beside it would show it here.
  const { page, problems, outside: asked } = await openOffline(browser, reportUrl, { width: 1300, height: 900 });
  const shot = (name, options = {}) => page.screenshot({ path: join(out, name), ...options });
  await page.waitForFunction(() => window.report && window.report.ready, null, { timeout: 30000 });
  const outside = asked();
  checks.check(outside.length === 0, `the page asks for nothing beside itself${outside.length ? `: ${outside.join(', ')}` : ''}`);
  checks.require(await page.evaluate(() => window.report.view !== null), 'the 3D view was made (WebGL)');
  checks.check(await page.isHidden('#view-note'), 'no note in place of the 3D view');

  // 3. The view drew the cell: against the background, pixels of many colours (the slabs, the
  // robot's shaded links, the object, the cloud).
  const look = () => page.evaluate(() => {
    const { width, height, data } = window.report.view.pixels();
    const background = [0xdf, 0xe5, 0xec];
    let drawn = 0;
    const colours = new Set();
    for (let i = 0; i < data.length; i += 4) {
      if (Math.abs(data[i] - background[0]) + Math.abs(data[i + 1] - background[1]) + Math.abs(data[i + 2] - background[2]) > 6) ++drawn;
      colours.add((data[i] << 16) | (data[i + 1] << 8) | data[i + 2]);
    }
    window.report.lastPixels = window.report.lastPixels || [];
    window.report.lastPixels.push(data);
    return { width, height, drawn, colours: colours.size };
  });
  const first = await look();
  checks.check(first.drawn > 0.05 * first.width * first.height && first.colours > 50,
    `the 3D view is drawn: ${first.drawn} of ${first.width}x${first.height} pixels off the background, ${first.colours} colours`);
  await page.locator('#stage').scrollIntoViewIfNeeded();
  await shot('report-01-loaded.png');

  // 4. The timeline: the middle frame moves the robot, the pixels change, the plots' cursors follow.
  const frames = await page.evaluate(() => window.report.data.plan.frames.links.length);
  const cursorX = () => page.evaluate(() => Number(document.querySelector('svg.joint-plots line.cursor').getAttribute('x1')));
  const poseAt = async (frame) => {
    await page.$eval('#scrub', (e, v) => { e.value = v; e.dispatchEvent(new Event('input')); }, frame);
    return page.evaluate(() => Array.from(window.report.view.robotPose));
  };
  const x0 = await cursorX();
  const pose0 = await poseAt(0);
  const poseMiddle = await poseAt(Math.floor(frames / 2));
  const moved = Math.max(...pose0.map((v, i) => Math.abs(v - poseMiddle[i])));
  checks.check(moved > 0.05, `the robot's pose changes along the timeline (${moved.toFixed(3)} m/quaternion units)`);
  const middle = await look();
  const changed = await page.evaluate(() => {
    const [a, b] = window.report.lastPixels.slice(-2);
    let n = 0;
    for (let i = 0; i < a.length; i += 4) if (a[i] !== b[i] || a[i + 1] !== b[i + 1] || a[i + 2] !== b[i + 2]) ++n;
    return n;
  });
  checks.check(changed > 0.001 * middle.width * middle.height, `scrubbed to frame ${Math.floor(frames / 2)} of ${frames}: ${changed} pixels changed`);
  const stepText = await page.textContent('#step-now');
  checks.check(/step \d+ of \d+: \w+ \(\w+\)/.test(stepText), `the current step is named: "${stepText}"`);
  checks.check(await cursorX() > x0, 'the plots\' time cursor follows the timeline');
  await shot('report-02-scrubbed.png');

  // 5. The plots: every moving joint of the URDF has its panel with its limits as the URDF says
  // (3 decimals), or is named among those that do not move in this plan.
  const limits = urdfLimits(args.urdf || defaultUrdf);
  const texts = await page.$$eval('svg.joint-plots text', (ts) => ts.map((t) => t.textContent));
  const fixed = (x) => x.toFixed(3);
  const stillText = texts.find((t) => t.startsWith('Not moving in this plan:')) || '';
  let panels = 0;
  for (const [name, l] of Object.entries(limits)) {
    // A finger is plotted as its hand's opening (twice its travel, in mm: checked by test_report).
    const asOpening = texts.some((t) => t.includes(`(2 x ${name})`));
    if (!texts.includes(name) && !asOpening) {
      checks.check(stillText.includes(name), `${name} has a plot or is said not to move`);
      continue;
    }
    ++panels;
    if (asOpening) continue;
    const unit = l.type === 'prismatic' ? 'm' : 'rad';
    const want = [`upper limit ${fixed(l.upper)} ${unit}`, `lower limit ${fixed(l.lower)} ${unit}`, `velocity limit +/-${fixed(l.velocity)} ${unit}/s`];
    const missing = want.filter((w) => !texts.includes(w));
    checks.check(missing.length === 0, `${name}'s plot names its limits${missing.length ? `: missing ${missing.join('; ')}` : ''}`);
  }
  const hands = texts.filter((t) => / hand opening /.test(t));
  checks.check(panels >= 14 && hands.length >= 2, `${panels} joints plotted against their limits (${hands.length} as hand openings)`);
  // A click on a plot, three quarters along its time axis, takes the timeline there.
  const target = await page.evaluate(() => {
    const line = document.querySelector('svg.joint-plots line.cursor');
    const svg = line.ownerSVGElement;
    line.scrollIntoView({ block: 'center' });
    const x = Number(line.dataset.x0) + 0.75 * (Number(line.dataset.x1) - Number(line.dataset.x0));
    const y = 0.5 * (Number(line.getAttribute('y1')) + Number(line.getAttribute('y2')));
    const p = new DOMPoint(x, y).matrixTransform(svg.getScreenCTM());
    return { x: p.x, y: p.y, t: 0.75 * Number(svg.dataset.duration) };
  });
  await page.mouse.click(target.x, target.y);
  const clickedTime = await page.evaluate(() => window.report.timeline.timeAt(window.report.timeline.frame));
  checks.check(Math.abs(clickedTime - target.t) <= 0.1,
    `a click on a plot at ${target.t.toFixed(2)} s takes the timeline there (${clickedTime.toFixed(2)} s; frames 0.1 s apart)`);
  await page.locator('svg.joint-plots').screenshot({ path: join(out, 'report-03-plots.png') });
  await page.locator('img').first().scrollIntoViewIfNeeded();
  await shot('report-04-pictures.png');
  checks.check(problems.length === 0, `no script errors in the page${problems.length ? `: ${problems.join('; ')}` : ''}`);
} catch (e) {
  failed = true;
  console.error(e.message);
} finally {
  await browser.close();
}
console.log(`screenshots in ${out}`);
process.exit(failed || checks.failures ? 1 : 0);
