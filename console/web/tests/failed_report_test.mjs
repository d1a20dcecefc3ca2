// A failed run's report in a real browser, offline: `cellplan run` of a task whose target no hand
// reaches, on the default dataset, ends with exit 1 and still writes its folder; headless
// Chromium opens report.html from file:// with the network cut off and checks that the page says
// the stage and the reason, draws the perceived cell (the pictures decode, and are not blank),
// lists the graph's holds per component and what was assumed, and saves a screenshot.
//   node failed_report_test.mjs --cellplan build/app/cellplan --out DIR [--chromium /usr/bin/chromium]
//                               [--task datasets/tasks/task_unreachable_target.json]
import { spawnSync } from 'node:child_process';
import { join, resolve } from 'node:path';
import { fileURLToPath, pathToFileURL } from 'node:url';
import { Checks, chromiumPath, launch, openOffline, outputFolder, parseArgs } from './harness.mjs';

const defaultTask = fileURLToPath(new URL('../../../datasets/tasks/task_unreachable_target.json', import.meta.url));
const usage = `usage: node failed_report_test.mjs --cellplan PATH --out DIR [--chromium /usr/bin/chromium] [--task FILE]
  --cellplan  the cellplan binary whose failed report is tested (required)
  --out       where the run's output and the screenshot go (default failed-report-screenshots)
  --chromium  the browser to drive (default /usr/bin/chromium; exit 77 when absent)
  --task      a task that cannot be planned on the default dataset (default ${defaultTask})`;
const args = parseArgs(usage, ['cellplan']);
const browserPath = chromiumPath(args);
const out = resolve(outputFolder(args, 'failed-report-screenshots'));
const checks = new Checks();

const runDir = join(out, 'run');
const run = spawnSync(args.cellplan, ['run', '--task', args.task || defaultTask, '--out', runDir, '--force'],
  { encoding: 'utf8', stdio: ['ignore', 'pipe', 'pipe'] });
checks.require(run.status === 1, `the run fails with exit 1 (got ${run.status}: ${run.stdout.trim()} ${run.stderr.trim().split('\n').pop()})`);
const reportUrl = pathToFileURL(join(runDir, 'report.html')).href;

const browser = await launch(browserPath);
let failed = false;
try {
  const { page, problems, outside: asked } = await openOffline(browser, reportUrl, { width: 1200, height: 900 });
  const outside = asked();
  checks.check(outside.length === 0, `the page asks for nothing beside itself${outside.length ? `: ${outside.join(', ')}` : ''}`);
  const failure = await page.textContent('#failure');
  checks.check(/Failed in planning/.test(failure), `the page names the stage: "${failure.slice(0, 80)}"`);
  const reason = (await page.textContent('#reason')).trim();
  checks.check(reason.startsWith('no plan:') && run.stdout.includes(reason), `the page gives the run's reason: "${reason}"`);
  checks.check(await page.isVisible('#reason'), 'the reason is on screen');
  // The perceived cell's picture: decoded, and drawn (more than the background's colour).
  const picture = await page.evaluate(async () => {
    const img = document.querySelector('#top');
    if (!img) return null;
    await img.decode();
    const canvas = document.createElement('canvas');
    canvas.width = img.naturalWidth, canvas.height = img.naturalHeight;
    const g = canvas.getContext('2d');
    g.drawImage(img, 0, 0);
    const { data } = g.getImageData(0, 0, canvas.width, canvas.height);
    const colours = new Set();
    for (let i = 0; i < data.length; i += 16) colours.add((data[i] << 16) | (data[i + 1] << 8) | data[i + 2]);
    return { width: img.naturalWidth, height: img.naturalHeight, colours: colours.size };
  });
  checks.require(picture !== null, 'the page has the perceived cell\'s picture');
  checks.check(picture.width > 0 && picture.colours > 50, `the cell is drawn (${picture.width} x ${picture.height}, ${picture.colours} colours)`);
  const text = await page.textContent('body');
  checks.check(/holds per component/.test(text) && / holds/.test(text), 'the graph\'s holds per component are listed');
  checks.check(/What was done and assumed/.test(text) && /unseen space/.test(text), 'what was assumed is said');
  await page.screenshot({ path: join(out, 'failed-report.png'), fullPage: true });
  checks.check(problems.length === 0, `no script errors in the page${problems.length ? `: ${problems.join('; ')}` : ''}`);
} catch (e) {
  failed = true;
  console.error(e.message);
} finally {
  await browser.close();
}
console.log(`screenshot in ${out}`);
process.exit(failed || checks.failures ? 1 : 0);
