// What the browser tests share: their command line, checks that report and go on, and Chromium
// launched headless on this machine's software GL.
import { existsSync, mkdirSync } from 'node:fs';
import { chromium } from 'playwright-core';

// --name value pairs; --help prints the usage and exits 0; a missing required one exits 2.
export function parseArgs(usage, required) {
  if (process.argv.includes('--help') || process.argv.includes('-h')) {
    console.log(usage);
    process.exit(0);
  }
  const args = Object.fromEntries(process.argv.slice(2).reduce((pairs, a, i, all) => (a.startsWith('--') ? [...pairs, [a.slice(2), all[i + 1]]] : pairs), []));
  for (const name of required) {
    if (!args[name]) {
      console.error(`error: --${name} is required\n${usage}`);
      process.exit(2);
    }
  }
  return args;
}

// The browser to drive; exit 77 (CTest's skip) when the machine has none.
export function chromiumPath(args) {
  const path = args.chromium || '/usr/bin/chromium';
  if (!existsSync(path)) {
    console.log(`SKIP: no Chromium at ${path} (scripts/setup.sh installs Debian's chromium)`);
    process.exit(77);
  }
  return path;
}

export function outputFolder(args, fallback) {
  const out = args.out || fallback;
  mkdirSync(out, { recursive: true });
  return out;
}

// A failed check is reported and the test goes on where it can (the screenshots still get taken);
// a required one stops it.
export class Checks {
  constructor() { this.failures = 0; }

  check(condition, what) {
    console.log(`${condition ? 'ok' : 'FAILED'}: ${what}`);
    if (!condition) ++this.failures;
  }

  require(condition, what) {
    this.check(condition, what);
    if (!condition) throw new Error(`cannot go on: ${what}`);
  }
}

// No GPU here: WebGL on Mesa's llvmpipe (libgl1-mesa-dri) through ANGLE's EGL back end. Measured
// on this 2-core machine, a new tab drew the cell in 1.1-1.5 s with it against 1.2-2.0 s on
// Chromium's own SwiftShader (first page of a fresh browser 1.5 s against 2.6 s).
export function launch(path) {
  return chromium.launch({ executablePath: path, headless: true,
    args: ['--no-sandbox', '--ignore-gpu-blocklist', '--use-gl=angle', '--use-angle=gl-egl'] });
}

// A file:// page opened offline: the context has no network, and every request but the file
// itself (and data: URIs) is refused and counted, so a page that needed anything beside it shows
// it in outside(). Returns {page, problems (script errors, watchProblems), outside()}.
export async function openOffline(browser, url, viewport) {
  const context = await browser.newContext({ viewport, offline: true });
  const requests = [];
  await context.route('**/*', (route) => {
    const asked = route.request().url();
    requests.push(asked);
    return asked === url || asked.startsWith('data:') ? route.continue() : route.abort();
  });
  const page = await context.newPage();
  const problems = watchProblems(page);
  await page.goto(url);
  return { page, problems, outside: () => requests.filter((u) => u !== url && !u.startsWith('data:')) };
}

// Script errors and console errors of a page, gathered as they come.
export function watchProblems(page) {
  const problems = [];
  page.on('pageerror', (e) => problems.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') problems.push(m.text()); });
  return problems;
}
