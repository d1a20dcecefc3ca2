// A plan's timeline under the 3D view: a slider over its frames, play in real time, the time and
// the current step named, the step list with the current step marked (a click on one goes to its
// start). The plan is the timeline JSON of console/cell_views.h (steps, duration, frames). What a
// frame shows is the caller's: onFrame(frame, t) is called for every frame shown.

export function stepName(s) { return `${s.kind} (${s.arm})`; }

export class Timeline {
  // elements: {play, scrub, time, stepNow, steps} (the step list an <ol>)
  constructor(elements, onFrame) {
    this.el = elements;
    this.onFrame = onFrame;
    this.plan = null;
    this.frame = 0;
    this.playing = false;
    elements.scrub.addEventListener('input', () => { this.setPlaying(false); this.show(Number(elements.scrub.value)); });
    elements.play.addEventListener('click', () => this.togglePlay());
  }

  stepAt(frame) {
    if (!this.plan) return -1;
    let i = 0;
    while (i + 1 < this.plan.steps.length && this.plan.steps[i + 1].frame <= frame) ++i;
    return i;
  }

  // The time of a frame from the plan's start.
  timeAt(frame) {
    const step = this.plan.steps[this.stepAt(frame)];
    return step.start + Math.min((frame - step.frame) * this.plan.frames.step, step.duration);
  }

  // A new plan (or none: the timeline off).
  setPlan(plan) {
    this.plan = plan;
    this.setPlaying(false);
    this.el.steps.replaceChildren();
    this.el.scrub.disabled = this.el.play.disabled = !plan;
    if (!plan) return;
    this.el.steps.replaceChildren(...plan.steps.map((s) => {
      const li = document.createElement('li');
      li.textContent = `${stepName(s)} ${s.duration.toFixed(1)} s`;
      li.addEventListener('click', () => { this.setPlaying(false); this.show(s.frame); });
      return li;
    }));
    this.el.scrub.max = plan.frames.links.length - 1;
    this.show(0);
  }

  show(frame) {
    const plan = this.plan;
    if (!plan) return;
    this.frame = Math.max(0, Math.min(frame, plan.frames.links.length - 1));
    this.el.scrub.value = this.frame;
    const i = this.stepAt(this.frame);
    const t = this.timeAt(this.frame);
    this.el.time.textContent = `${t.toFixed(1)} / ${plan.duration.toFixed(1)} s`;
    this.el.stepNow.textContent = `step ${i + 1} of ${plan.steps.length}: ${stepName(plan.steps[i])}`;
    this.el.steps.querySelectorAll('li').forEach((li, k) => li.classList.toggle('now', k === i));
    this.onFrame(this.frame, t);
  }

  setPlaying(on) {
    this.playing = on;
    this.el.play.textContent = on ? '❚❚' : '▶';
  }

  togglePlay() {
    const plan = this.plan;
    if (!plan) return;
    if (this.frame >= plan.frames.links.length - 1) this.show(0);
    this.setPlaying(!this.playing);
    let last = performance.now(), carry = 0;
    const tick = (now) => {
      if (!this.playing || this.plan !== plan) return;
      carry += (now - last) / (1000 * plan.frames.step);  // in real time
      last = now;
      if (carry >= 1) { this.show(this.frame + Math.floor(carry)); carry -= Math.floor(carry); }
      if (this.frame >= plan.frames.links.length - 1) { this.setPlaying(false); return; }
      requestAnimationFrame(tick);
    };
    requestAnimationFrame(tick);
  }
}
