// The operator console's page: the cell from /api/scene, the operator's target, the plan's
// timeline, the execution's live joint states. The server does the work; the page shows it.
import { Timeline, stepName } from './timeline.js';
import { CellView } from './view.js';

const $ = (id) => document.getElementById(id);
// The cell's data is asked for before the 3D view is made: making its WebGL context takes a few
// hundred milliseconds without a GPU, and the answers arrive meanwhile.
const early = { scene: fetch('/api/scene'), cloud: fetch('/api/cloud'), robot: fetch('/api/robot') };
const view = new CellView($('view'));
const state = { session: null, operator: false, sceneVersion: -1, planVersion: -1, plan: null, target: null, executing: false,
  scene: null };
// The robot follows the timeline, except while it executes (then it follows the live joint states).
const timeline = new Timeline({ play: $('play'), scrub: $('scrub'), time: $('time'), stepNow: $('step-now'), steps: $('steps') },
  (frame) => {
    if (state.executing) return;
    view.setRobotPose(state.plan.frames.links[frame]);
    view.setObjectPose(state.plan.frames.object[frame]);
  });
// What tests and tools read: when the page was ready, and how long that took.
window.cellplan = { ready: false, loadMs: null, view, state };

function showError(message) {
  const e = $('error');
  e.hidden = !message;
  e.textContent = message || '';
}

async function api(method, path, body) {
  const response = await fetch(path, {
    method,
    headers: { 'Content-Type': 'application/json', 'X-Cellplan-Session': state.session || '' },
    body: body === undefined ? undefined : JSON.stringify(body),
  });
  if (!response.ok) {
    let message = `${method} ${path}: HTTP ${response.status}`;
    try { message = (await response.json()).error || message; } catch (_) { /* not JSON */ }
    throw new Error(message);
  }
  return response;
}
const json = async (method, path, body) => (await api(method, path, body)).json();

// Runs an operator's action; whatever goes wrong is said in the page.
async function act(f) {
  try {
    showError(null);
    await f();
  } catch (e) {
    showError(e.message);
  }
}

// ---- the cell ------------------------------------------------------------------------------

async function loadDatasets() {
  const list = await json('GET', '/api/datasets');
  const select = $('dataset');
  select.replaceChildren(...list.datasets.map((d) => new Option(`${d.name} (${d.kind})`, d.name)));
  select.value = list.current;
}

async function loadCell() {
  const get = (what) => {
    const asked = early[what];
    early[what] = null;  // only the first load takes what was asked for early
    return asked ? asked.then((r) => (r.ok ? r : api('GET', `/api/${what}`))) : api('GET', `/api/${what}`);
  };
  const [scene, cloud, robot] = await Promise.all([get('scene').then((r) => r.json()), get('cloud').then((r) => r.arrayBuffer()),
    get('robot').then((r) => r.json())]);
  state.scene = scene;
  state.target = null;
  view.setCell(scene, cloud);
  view.setRobot(robot);
  state.rest = robot.rest;
  state.jointNames = robot.joints;
  const surfaces = scene.support_surfaces.map((s) => `${s.id} (${s.height.toFixed(3)} m, ${s.area_m2.toFixed(3)} m²)`).join(', ');
  $('cell-info').textContent = `${scene.dataset}: ${scene.stats.points} points, ${scene.obstacles.length} obstacles, ` +
    `support surfaces ${surfaces}.\nTask: ${scene.task}` + (scene.notes.length ? `\n${scene.notes.join('\n')}` : '');
  $('face').replaceChildren(new Option('any stable face', ''), ...scene.object.faces.map((f) =>
    new Option(`${f.down} down${f.less_stable ? ' (less stable)' : ''}`, f.down)));
  const objects = (scene.objects || []).map((o) => o.id).join(', ');
  $('target-info').textContent = (objects ? `Click a perceived object (${objects}) to move it, or ` : '') +
    `click a point on a green support surface for the target of ${scene.object.name} (${scene.object.source}).`;
  updateButtons();
}

// ---- the target ----------------------------------------------------------------------------

function yaw() { return $('yaw-any').checked ? null : Number($('yaw').value); }

function setTarget(pick) {
  state.target = { surface: pick.surface, x: pick.point.x, y: pick.point.y, z: pick.point.z };
  $('target-info').textContent = `Target on ${pick.surface} at x ${pick.point.x.toFixed(3)}, y ${pick.point.y.toFixed(3)} m`;
  view.showTarget(pick.point, yaw());
  updateButtons();
}

// A click (not a drag of the view) on a surface sets the target.
let pressed = null;
$('view').addEventListener('pointerdown', (e) => { pressed = { x: e.clientX, y: e.clientY }; });
$('view').addEventListener('pointerup', (e) => {
  if (!pressed || Math.hypot(e.clientX - pressed.x, e.clientY - pressed.y) > 4) return;
  const pick = view.pick(e.clientX, e.clientY);
  if (pick && pick.object) {
    if (!state.operator) return;
    act(() => json('POST', '/api/object', { object: pick.object }));  // the scene comes back with it as the object
  } else if (pick) {
    setTarget(pick);
  }
});
function yawChanged() {
  $('yaw-value').textContent = yaw() === null ? 'any' : `${yaw()}°`;
  if (state.target) view.showTarget(state.target, yaw());
}
$('yaw').addEventListener('input', () => { $('yaw-any').checked = false; yawChanged(); });
$('yaw-any').addEventListener('change', yawChanged);

// ---- the plan and its timeline ------------------------------------------------------------

async function loadPlan(hasPlan, version) {
  state.plan = null;
  timeline.setPlan(null);
  $('plan-info').textContent = '';
  $('graph-box').hidden = true;
  view.showTargetPlacement(null);
  if (!hasPlan) {
    if (state.rest) view.setRobotPose(state.rest);
    if (state.scene) view.setObjectPose(state.scene.object.pose);
    return;
  }
  const plan = await json('GET', '/api/plan');
  state.plan = plan;
  $('plan-info').textContent = `${plan.style}, ${plan.regrasps} re-grasp(s), ${plan.steps.length} steps, ` +
    `${plan.duration.toFixed(1)} s of motion; planned in ${plan.seconds.toFixed(2)} s\n` +
    `Graph path: ${plan.path.join(' → ')}`;
  // The component graph with the plan's path highlighted: folded under the plan, full size a click away.
  $('graph-box').hidden = !plan.graph;
  if (plan.graph) {
    $('graph').src = `/api/graph.svg?plan=${version}`;
    $('graph-link').href = $('graph').src;
  }
  view.showTargetPlacement(plan.target);
  timeline.setPlan(plan);
}

// ---- actions -------------------------------------------------------------------------------

$('perceive').addEventListener('click', () => act(() => json('POST', '/api/perceive', { dataset: $('dataset').value })));
$('plan').addEventListener('click', () => act(async () => {
  if (!state.target) throw new Error('Set a target first: click a point on a green support surface.');
  const down = $('face').value || null;
  await json('POST', '/api/plan', { target: { surface: state.target.surface, x: state.target.x, y: state.target.y, yaw_deg: yaw(), down } });
}));
$('execute').addEventListener('click', () => act(() => json('POST', '/api/execute', { resume: state.canResume })));
for (const id of ['stop', 'stop-all']) $(id).addEventListener('click', () => act(() => json('POST', '/api/stop')));
$('take-control').addEventListener('click', () => act(takeControl));

async function takeControl() {
  await json('POST', '/api/control');
  state.operator = true;
  updateButtons();
}

function updateButtons() {
  const busy = state.job && state.job.state === 'running';
  const mine = state.operator;
  $('perceive').disabled = !mine || busy;
  $('plan').disabled = !mine || busy || !state.target;
  $('execute').disabled = !mine || busy || !state.plan;
  $('execute').textContent = state.canResume ? 'Resume' : 'Execute';
  $('dataset').disabled = !mine || busy;
}

// ---- the server's state ---------------------------------------------------------------------

function showJob(job) {
  if (!job) return;
  const progress = job.total ? ` ${job.done}/${job.total}` : '';
  // An execution's outcome is the execution's state (stopped, done), shown below it.
  const ended = job.kind === 'execution' && job.state === 'done' ? 'ended' : job.state;
  $('job').textContent = job.state === 'running' ? `${job.kind}: ${job.stage}${progress}…`
    : `${job.kind} ${ended} after ${job.seconds.toFixed(2)} s`;
  const failed = job.state === 'failed' ? `${job.kind} failed: ${job.error}` : null;
  if (failed && state.lastError !== failed) showError(failed);
  state.lastError = failed;
}

function showExecution(ex) {
  // The robot follows the live joint states while it runs, and is left where it ended (once) when
  // the run ends; the timeline moves it again from then on.
  const ended = ex.state !== state.execState;
  state.execState = ex.state;
  state.executing = ex.state === 'running';
  state.canResume = ex.state === 'stopped' || ex.state === 'failed';
  const words = { idle: 'Not started.', running: 'Running', stopped: 'Stopped', done: 'Done', failed: 'Failed' };
  $('execution-info').textContent = `${words[ex.state] || ex.state}${ex.steps ? `: step ${Math.min(ex.step + 1, ex.steps)} of ${ex.steps}` : ''}` +
    (ex.message ? `\n${ex.message}` : '');
  if (ex.links && (state.executing || (ended && ex.state !== 'idle'))) {
    view.setRobotPose(ex.links);
    view.setObjectPose(ex.object);
  }
  if (ended && ex.state !== 'running' && ex.state !== 'idle' && state.plan) {
    $('step-now').textContent = `${words[ex.state]} at step ${Math.min(ex.step + 1, ex.steps)} of ${ex.steps}`;
  }
  // While it runs, the step list follows the robot rather than the timeline.
  if (ex.state === 'running' && state.plan && ex.step < state.plan.steps.length) {
    document.querySelectorAll('#steps li').forEach((li, k) => li.classList.toggle('now', k === ex.step));
    $('step-now').textContent = `executing step ${ex.step + 1} of ${ex.steps}: ${stepName(state.plan.steps[ex.step])}`;
  }
  if (ex.angles && state.jointNames) {
    $('joints').replaceChildren(...ex.angles.map((a, i) => {
      const tr = document.createElement('tr');
      const name = tr.insertCell(), angle = tr.insertCell();
      name.textContent = state.jointNames[i];
      angle.textContent = `${(a * 180 / Math.PI).toFixed(1)}°`;
      angle.className = 'angle';
      return tr;
    }));
  }
}

async function poll() {
  try {
    const s = await json('GET', '/api/status');
    state.job = s.job;
    state.operator = s.operator.you;
    $('role').textContent = s.operator.you ? 'You are the operator' : 'Watching: another operator holds the controls';
    if (!s.operator.held) $('role').textContent = 'Watching: the controls are free';
    $('role').classList.toggle('operator', s.operator.you);
    $('take-control').hidden = s.operator.you || s.operator.held;
    // A version is taken once what it names has loaded: a failed load is tried again.
    if (s.scene_version !== state.sceneVersion) {
      await Promise.all([loadCell(), loadDatasets()]);
      state.sceneVersion = s.scene_version;
    }
    if (s.plan_version !== state.planVersion) {
      await loadPlan(s.has_plan, s.plan_version);
      state.planVersion = s.plan_version;
    }
    showJob(s.job);
    showExecution(s.execution);
    updateButtons();
    if (!window.cellplan.ready) {
      // Ready once the cell is on the screen: the frame the view asked for has been drawn.
      await new Promise((drawn) => requestAnimationFrame(drawn));
      window.cellplan.loadMs = performance.now();
      window.cellplan.ready = true;
      $('footer').textContent = `Page ready in ${(window.cellplan.loadMs / 1000).toFixed(2)} s. ` +
        'Drag to turn the view, scroll to zoom, right-drag to pan; click a green surface to set the target.';
    }
    if (state.pollError) showError(null);  // the trouble below has passed
    state.pollError = null;
  } catch (e) {
    // fetch fails with a TypeError when the server cannot be reached at all.
    state.pollError = e instanceof TypeError ? `Lost touch with the console's server (${e.message}): retrying.`
      : `The page could not show the console's state: ${e.message}`;
    showError(state.pollError);
  }
  setTimeout(poll, 200);
}

act(async () => {
  // The cell is drawn while the session is set up: neither waits for the other. The status read
  // first tells which scene version that cell is (a newer one is loaded by the next poll).
  const firstStatus = json('GET', '/api/status');
  const session = (async () => {
    // The tab keeps its session over a reload, and with it the controls it held.
    state.session = sessionStorage.getItem('cellplan-session') || (await json('POST', '/api/hello')).session;
    sessionStorage.setItem('cellplan-session', state.session);
    try { await takeControl(); } catch (_) { /* another operator has them: watch */ }
  })();
  const [s] = await Promise.all([firstStatus, loadCell(), loadDatasets(), session]);
  state.sceneVersion = s.scene_version;
  await poll();
});
