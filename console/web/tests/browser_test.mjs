// The console in a real browser: headless Debian Chromium driven by playwright-core. Starts
// `cellplan ui` on a free port, opens the page, clicks a target on the table, plans, checks that
// the robot moves along the timeline, executes, stops, and saves screenshots.
//   node browser_test.mjs --cellplan build/app/cellplan --out DIR [--chromium /usr/bin/chromium]
//                         [--loads N [--loads-only 1]]   (N more reloads timed: median, p90)
import { spawn } from 'node:child_process';
import { join } from 'node:path';
import { Checks, chromiumPath, launch, outputFolder, parseArgs, watchProblems } from './harness.mjs';

const usage = `usage: node browser_test.mjs --cellplan PATH --out DIR [--chromium /usr/bin/chromium] [--loads N [--loads-only 1]]
  --cellplan  the cellplan binary whose console is tested (required)
  --out       where the screenshots go (default console-screenshots)
  --chromium  the browser to drive (default /usr/bin/chromium; exit 77 when absent)
  --loads     N more page loads timed (median, p90); --loads-only 1 skips the rest`;
const args = parseArgs(usage, ['cellplan']);
const browserPath = chromiumPath(args);
const out = outputFolder(args, 'console-screenshots');
const checks = new Checks();
const check = (condition, what) => checks.check(condition, what);
const require = (condition, what) => checks.require(condition, what);

// The console, on a free port, with its own output folder.
function startConsole() {
  return new Promise((resolve, reject) => {
    const server = spawn(args.cellplan, ['ui', '--port', '0', '--out', join(out, 'ui-out'), '--time-scale', '2'],
      { stdio: ['ignore', 'pipe', 'inherit'] });
    let text = '';
    server.stdout.on('data', (d) => {
      text += d;
      const m = text.match(/serving (http:\/\/\S+)/);
      if (m) resolve({ server, url: m[1] });
    });
    server.on('exit', (code) => reject(new Error(`cellplan ui exited with ${code} before serving`)));
  });
}

const { server, url } = await startConsole();
const browser = await launch(browserPath);
let failed = false;
try {
  const page = await browser.newPage({ viewport: { width: 1400, height: 850 } });
  const problems = watchProblems(page);
  const shot = (name) => page.screenshot({ path: join(out, name) });

  // 1. The page loads and draws the cell: first in a browser just started (its software GPU
  // starting with it), then again as an operator reopening it in a running browser.
  const load = async (how) => {
    await how();
    await page.waitForFunction(() => window.cellplan && window.cellplan.ready, null, { timeout: 20000 });
    return page.evaluate(() => window.cellplan.loadMs);
  };
  const coldMs = await load(() => page.goto(url));
  const warmMs = await load(() => page.reload());
  const tab = await browser.newPage({ viewport: { width: 1400, height: 850 } });
  await tab.goto(url);
  await tab.waitForFunction(() => window.cellplan && window.cellplan.ready, null, { timeout: 20000 });
  const tabMs = await tab.evaluate(() => window.cellplan.loadMs);
  await tab.close();
  console.log(`page ready in ${(coldMs / 1000).toFixed(2)} s in a browser just started, ${(tabMs / 1000).toFixed(2)} s in a new tab, ` +
    `${(warmMs / 1000).toFixed(2)} s reloaded (navigation to the cell, cloud and robot drawn)`);
  if (args.loads) {
    const times = [];
    for (let i = 0; i < Number(args.loads); ++i) times.push(await load(() => page.reload()));
    times.sort((a, b) => a - b);
    const at = (q) => times[Math.min(times.length - 1, Math.floor(q * times.length))] / 1000;
    console.log(`page load over ${times.length} reloads: median ${at(0.5).toFixed(2)} s, p90 ${at(0.9).toFixed(2)} s, ` +
      `min ${at(0).toFixed(2)} s, max ${at(1).toFixed(2)} s`);
    if (args['loads-only']) throw new Error('done');
  }
  // A figure, not a check: how long a load takes depends on what else the machine is doing
  // (`scripts/bench.sh` measures it over repeated loads).
  check(Number.isFinite(coldMs) && Number.isFinite(warmMs), 'the page reports its load time');
  check((await page.textContent('#role')).includes('You are the operator'), 'the first page holds the controls');
  const drawn = await page.evaluate(() => ({ surfaces: window.cellplan.view.surfaces.length,
    in_scene: window.cellplan.state.scene.support_surfaces.length, points: window.cellplan.view.cloud.geometry.attributes.position.count,
    links: window.cellplan.view.links.length }));
  check(drawn.surfaces === drawn.in_scene && drawn.surfaces >= 1 && drawn.points > 10000 && drawn.links >= 15,
    `the cell is drawn: ${JSON.stringify(drawn)}`);
  await shot('01-loaded.png');

  // 2. A click on the table sets the target: the point where the paper's task 1 puts the object.
  const where = await page.evaluate(() => {
    const s = window.cellplan.state.scene.support_surfaces.reduce((a, b) => (b.area_m2 > a.area_m2 ? b : a));
    return { id: s.id, ...window.cellplan.view.toScreen(0.30, -0.05, s.height) };
  });
  await page.mouse.click(where.x, where.y);
  const targetText = await page.textContent('#target-info');
  require(targetText.includes(`Target on ${where.id}`), `target set by a click: "${targetText}"`);
  await page.locator('#yaw').fill('90');
  check((await page.textContent('#yaw-value')) === '90°', 'yaw set to 90 deg');
  await shot('02-target.png');

  // 3. Plan, and watch the robot along the timeline.
  await page.click('#plan');
  await page.waitForFunction(() => window.cellplan.state.plan !== null && document.querySelectorAll('#steps li').length > 0, null,
    { timeout: 60000 });
  const planText = await page.textContent('#plan-info');
  console.log(`plan: ${planText.replace(/\n/g, ' | ')}`);
  check(/re-grasp/.test(planText) && planText.includes('Graph path'), 'the plan shows its re-grasps and graph path');
  await page.click('#graph-box summary');
  await page.waitForFunction(() => document.querySelector('#graph').complete, null, { timeout: 10000 });
  check(await page.evaluate(() => document.querySelector('#graph').naturalWidth > 100), 'the manipulation graph is drawn in the page');
  const poseAt = async (frame) => {
    await page.$eval('#scrub', (e, v) => { e.value = v; e.dispatchEvent(new Event('input')); }, frame);
    return page.evaluate(() => Array.from(window.cellplan.view.robotPose));
  };
  const frames = await page.evaluate(() => window.cellplan.state.plan.frames.links.length);
  const first = await poseAt(0);
  const middle = await poseAt(Math.floor(frames / 2));
  const moved = Math.max(...first.map((v, i) => Math.abs(v - middle[i])));
  check(moved > 0.05, `the robot's pose changes along the timeline (${moved.toFixed(3)} m/quaternion units)`);
  const stepText = await page.textContent('#step-now');
  check(/step \d+ of \d+: \w+/.test(stepText), `the current step is named: "${stepText}"`);
  await shot('03-timeline.png');

  // 4. Execute, then Stop while the arms move.
  await page.click('#execute');
  await page.waitForFunction(() => document.querySelector('#execution-info').textContent.startsWith('Running'), null, { timeout: 20000 });
  await page.waitForTimeout(500);
  await page.click('#joints-box summary');
  const angleText = await page.textContent('#joints');
  check(/RARM_JOINT0\S*-?\d+\.\d°/.test(angleText), 'the live joint angles are shown');
  const liveBefore = await page.evaluate(() => Array.from(window.cellplan.view.robotPose));
  await page.waitForTimeout(300);
  const liveAfter = await page.evaluate(() => Array.from(window.cellplan.view.robotPose));
  check(Math.max(...liveBefore.map((v, i) => Math.abs(v - liveAfter[i]))) > 1e-3, 'the robot moves in the page as it executes');
  await shot('04-executing.png');
  await page.click('#stop-all');  // the header's, always in sight
  await page.waitForFunction(() => document.querySelector('#execution-info').textContent.startsWith('Stopped'), null, { timeout: 20000 });
  const stoppedText = await page.textContent('#execution-info');
  check(stoppedText.includes('stopped by the operator'), `stopped: "${stoppedText.replace(/\n/g, ' | ')}"`);
  check((await page.textContent('#execute')) === 'Resume', 'the plan can be resumed from where it stopped');
  await shot('05-stopped.png');

  // 5. A second page watches: it sees the robot but cannot execute.
  const watcher = await browser.newPage({ viewport: { width: 1400, height: 850 } });
  await watcher.goto(url);
  await watcher.waitForFunction(() => window.cellplan && window.cellplan.ready, null, { timeout: 20000 });
  check((await watcher.textContent('#role')).includes('Watching'), 'a second page watches');
  check(await watcher.isDisabled('#execute'), 'and cannot execute');
  await watcher.screenshot({ path: join(out, '06-watcher.png') });

  // 6. An error is said in words: a target at the far end of the table, out of both arms' reach.
  const far = await page.evaluate(() => {
    const s = window.cellplan.state.scene.support_surfaces.reduce((a, b) => (b.area_m2 > a.area_m2 ? b : a));
    const p = s.polygon.reduce((a, b) => (b[0] > a[0] ? b : a));
    return window.cellplan.view.toScreen(p[0] - 0.04, p[1] * 0.5, s.height);
  });
  await page.mouse.click(far.x, far.y);
  await page.click('#plan');
  await page.waitForFunction(() => !document.querySelector('#error').hidden, null, { timeout: 60000 });
  const errorText = await page.textContent('#error');
  check(/planning failed: no plan/.test(errorText), `the reason is said in the page: "${errorText.slice(0, 120)}"`);
  await shot('07-no-plan.png');
  check(problems.length === 0, `no script errors in the page${problems.length ? `: ${problems.join('; ')}` : ''}`);
} catch (e) {
  if (e.message !== 'done') {
    failed = true;
    console.error(e.message);
  }
} finally {
  await browser.close();
  server.kill('SIGTERM');
}
console.log(`screenshots in ${out}`);
process.exit(failed || checks.failures ? 1 : 0);
