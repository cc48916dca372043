// jobs.js - submit a job (optimisation, sweep) and follow its resource
// with a progress bar until it is done, failed or cancelled.
import { api, ApiError } from './api.js';
import { h, fmtUnit } from './ui.js';

// A job's duration for reading in s, by the unit rules of a plain number
// (ui.js fmtUnit '1': 3 significant digits, the integer part whole).
const secs = v => fmtUnit(v, '1');

export function progressBar(label) {
	const bar = h('div', { class: 'bar' });
	const text = h('span', { class: 'progress-text' }, label || 'waiting');
	const el = h('div', { class: 'progress', role: 'progressbar', 'aria-valuemin': '0', 'aria-valuemax': '100', 'aria-valuenow': '0', dataset: { status: 'idle' } }, bar, text);
	el.set = (pct, status, msg) => {
		const p = Math.max(0, Math.min(100, pct));
		bar.style.width = p.toFixed(1) + '%';
		el.setAttribute('aria-valuenow', String(Math.round(p)));
		el.dataset.status = status;
		el.className = `progress ${status}`;
		text.textContent = msg;
	};
	return el;
}

// A job's progress (server/jobs.c ctx_progress): null until its first
// report, then {done, planned, generation, elapsed_s, eta_s (null when
// unknown), stage and n_stages (a study in stages), snapshot}.
function progressOf(job) {
	const p = job.progress;
	if (!p) return { done: 0, planned: 0, generation: 0, elapsed: null, eta: null, snapshot: null };
	return { done: p.done, planned: p.planned, generation: p.generation, elapsed: p.elapsed_s, eta: p.eta_s, snapshot: p.snapshot,
		stage: p.stage, n_stages: p.n_stages };
}

// What a stage is: a surrogate study's phase (study/surrogate.c: 0 the
// design points, 1 the optimum on the surfaces, 2 its verification), a
// sequential study's iteration (study/sequential.c), else
// the speed of a per-speed study (its problem's speeds_kmh).
const PHASES = ['design of experiments', 'optimum on the surfaces', 'verifying the optimum'];
function stageName(job, p) {
	const pr = job.problem || {};
	if (pr.strategy === 'sequential') return `iteration ${p.stage + 1} (at most ${p.n_stages})`;
	if (pr.strategy === 'surrogate') return `${PHASES[p.stage] || `phase ${p.stage + 1}`} (${p.stage + 1}/${p.n_stages})`;
	const sp = Array.isArray(pr.speeds_kmh) ? pr.speeds_kmh : null;
	return sp && sp[p.stage] != null ? `speed ${p.stage + 1}/${p.n_stages} (${sp[p.stage]} km/h)` : `stage ${p.stage + 1}/${p.n_stages}`;
}

// A failed or cancelled job's error: the problem document server/jobs.c
// stored ({title, status, detail, field?}).
function jobError(job) {
	// a cancelled job is not a failure, whatever its stored problem says
	if (job.status === 'cancelled')
		return new ApiError(499, { title: 'cancelled', detail: 'the job was cancelled' });
	const e = job.error;
	if (!e) return new ApiError(500, { title: 'job failed', detail: `job ${job.status}` });
	return new ApiError(e.status, e);
}

const sleep = ms => new Promise(r => setTimeout(r, ms));

// Follow job id until it ends; bar: a progressBar.  Returns the job's
// result.  `signal.stop` set to true stops the polling (view left).
export async function follow(id, bar, { onProgress, signal = {}, interval = 400 } = {}) {
	for (;;) {
		if (signal.stop) throw new ApiError(0, { title: 'stopped', detail: 'stopped following the job' });
		const job = await api.job(id);
		const p = progressOf(job);
		const st = job.status;
		if (st === 'done') {
			// the evaluations the result counts (real runs), else the ones done
			const n = job.result && Number.isFinite(job.result.evaluations) ? job.result.evaluations : p.done;
			bar.set(100, 'done', `done · ${n || ''} evaluations${p.elapsed != null ? ` · ${secs(p.elapsed)} s` : ''}`.replace(' ·  evaluations', ''));
			return job.result;
		}
		if (st === 'failed' || st === 'cancelled') {
			const err = jobError(job);
			bar.set(p.planned ? 100 * p.done / p.planned : 0, st,
				st === 'cancelled' ? (p.done ? `cancelled after ${p.done}/${p.planned} evaluations` : 'cancelled before it started') : `failed: ${err.message}`);
			err.reported = true;              // the bar says it already
			err.cancelled = st === 'cancelled';
			throw err;
		}
		const pct = p.planned ? 100 * p.done / p.planned : 0;
		let msg = st === 'queued' ? 'queued' : `${p.done}/${p.planned} evaluations`;
		if (st === 'running' && p.n_stages > 1) msg = `${stageName(job, p)} · ${msg}`;
		// a sequential study's generation is its iteration, said above
		if (p.generation && !(job.problem && job.problem.strategy === 'sequential')) msg += ` · generation ${p.generation}`;
		if (p.eta != null && p.eta >= 0) msg += ` · ETA ${secs(p.eta)} s`;
		bar.set(pct, st, msg);
		onProgress && onProgress(p, job);
		await sleep(interval);
	}
}

// POST the problem, then follow the job.  Returns {id, result}.
export async function runJob(kind, problem, bar, opts = {}) {
	bar.set(0, 'queued', 'submitting');
	const r = await api.submit(kind, problem);
	opts.onSubmitted && opts.onSubmitted(r.job);
	if (r.status === 200) {
		// the finished job of the same problem, its result with it
		bar.set(100, 'done', 'done · stored result');
		return { id: r.job, result: r.body.result };
	}
	return { id: r.job, result: await follow(r.job, bar, opts) };
}
