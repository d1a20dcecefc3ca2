// The run's report page (report.html, written by app/src/report.cpp, this script inlined in it):
// the console's 3D view of the cell with the plan's timeline, from the data the page carries (the
// console's own JSON views: no server, no network), and the joint plots' time cursors following
// the timeline.
import { Timeline } from './timeline.js';
import { CellView } from './view.js';

const $ = (id) => document.getElementById(id);
const data = JSON.parse($('report-data').textContent);

// The cloud's float32 x y z, carried as base64.
function bytes(base64) {
  const text = atob(base64);
  const out = new Uint8Array(text.length);
  for (let i = 0; i < text.length; ++i) out[i] = text.charCodeAt(i);
  return out.buffer;
}

// Every joint plot's cursor to time t (s from the plan's start).
function moveCursors(t) {
  for (const svg of document.querySelectorAll('svg.joint-plots')) {
    const share = Math.min(1, t / (Number(svg.dataset.duration) || 1));
    for (const line of svg.querySelectorAll('line.cursor')) {
      const x = Number(line.dataset.x0) + (Number(line.dataset.x1) - Number(line.dataset.x0)) * share;
      line.setAttribute('x1', x);
      line.setAttribute('x2', x);
    }
  }
}

function say(text) {
  $('view-note').hidden = false;
  $('view-note').textContent = text;
}

let view = null;
try {
  view = new CellView($('view'));
  view.setCell(data.scene, bytes(data.cloud));
  view.setRobot(data.robot);
  view.showTargetPlacement(data.plan.target);
} catch (e) {
  // A browser without WebGL still has the timeline, the plots and the pictures.
  view = null;
  say(`This browser could not show the 3D view (${e.message}); the pictures below show the cell.`);
}

const timeline = new Timeline({ play: $('play'), scrub: $('scrub'), time: $('time'), stepNow: $('step-now'), steps: $('steps') },
  (frame, t) => {
    if (view) {
      view.setRobotPose(data.plan.frames.links[frame]);
      view.setObjectPose(data.plan.frames.object[frame]);
    }
    moveCursors(t);
  });
timeline.setPlan(data.plan);

// A click on a plot takes the timeline to that time: the frame nearest it.
for (const svg of document.querySelectorAll('svg.joint-plots')) {
  svg.addEventListener('click', (e) => {
    const at = new DOMPoint(e.clientX, e.clientY).matrixTransform(svg.getScreenCTM().inverse());
    const line = [...svg.querySelectorAll('line.cursor')].find((l) => at.x >= Number(l.dataset.x0) && at.x <= Number(l.dataset.x1) &&
      at.y >= Number(l.getAttribute('y1')) && at.y <= Number(l.getAttribute('y2')));
    if (!line) return;
    const t = (at.x - Number(line.dataset.x0)) / (Number(line.dataset.x1) - Number(line.dataset.x0)) * Number(svg.dataset.duration);
    let nearest = 0;
    for (let f = 1; f < data.plan.frames.links.length; ++f)
      if (Math.abs(timeline.timeAt(f) - t) < Math.abs(timeline.timeAt(nearest) - t)) nearest = f;
    timeline.setPlaying(false);
    timeline.show(nearest);
  });
}

// What tests and tools read: ready once the first frame has been drawn.
window.report = { ready: false, view, timeline, data };
requestAnimationFrame(() => requestAnimationFrame(() => { window.report.ready = true; }));
