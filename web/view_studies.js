// view_studies.js - surrogate studies: a problem with "strategy":
// "surrogate" (one stage) or "sequential" (regions that pan and zoom)
// submitted as an optimisation job; the study's warnings, predicted vs
// verified per verified point (per iteration), the iterations and their
// regions, the fit statistics per response, a cut through the optimum
// with the surface's ±2 sd band, the contour of a fitted surface over two
// factors (a polynomial evaluated here, the others at the optimum with a
// slider each; kriging and RBF from the daemon's grid at the optimum),
// the design as a scatter matrix and as a table.  The job id goes into the
// hash, so a URL reopens a finished study.
import { api } from './api.js';
import { h, fmt, parseHash, setHash, clearErrors, showError } from './ui.js';
import { runJob, follow, progressBar } from './jobs.js';
import { metricLabel } from './result.js';
import { surfaceOf, gridSurface, scatterMatrix, contour } from './surface.js';
import { problemFields } from './optform.js';
import { stageOf, warningsCard, pvvCard, iterationsCard, cutCard } from './study_cards.js';

const EXAMPLE = {
	model: 'kamal_eidv', vehicle_mass_kg: 1500, speed_kmh: 56,
	variables: { lambda2: [0.09, 0.11], mu2: [2.75, 4.12], lambda1: [0.27, 0.33], mu1: [1.8, 2.2] },
	objectives: ['hic15'], constraints: [{ metric: 'max_deformation_m', max: 0.25 }],
	algorithm: 'sqp', strategy: 'surrogate',
	surrogate: { design: { type: 'd-optimal', points: 30, seed: 1 }, surface: 'quadratic', verify: true },
};

function table(head, rows, id) {
	return h('table', { class: 'list', id },
		h('thead', {}, h('tr', {}, head.map(c => h('th', {}, c)))),
		h('tbody', {}, rows));
}

function summary(r) {
	const st = stageOf(r), seq = st !== r;
	const items = seq ? [['strategy', `sequential, ${r.iterations.length} iterations`], ['answer', `iteration ${r.best_iteration}`],
		['design', `${r.design_type}, ${st.design.length} points an iteration`], ['surface', r.surface],
		['D-efficiency', fmt(st.d_efficiency, 3)], ['algorithm', r.algorithm], ['evaluations', `${r.evaluations} real runs`],
		['stop', r.stop || '—'], ['wall', `${fmt(r.wall_s, 3)} s`]]
		: [['design', `${r.design_type}, ${r.design.length} points`], ['surface', r.surface],
			['D-efficiency', fmt(r.d_efficiency, 3)], ['algorithm', r.algorithm],
			['evaluations', `${r.evaluations} real runs`], ['failed points', String(r.failed.length)],
			['wall', `${fmt(r.wall_s, 3)} s`]];
	return h('dl', { class: 'kv', id: 'studies-summary' }, items.flatMap(([k, v]) => [h('dt', {}, k), h('dd', { dataset: { key: k } }, v)]));
}

function fitTable(r) {
	const rows = Object.entries(r.fit).map(([m, f]) => h('tr', { dataset: { metric: m } }, h('td', {}, m),
		['r2', 'r2_adj', 'r2_pred', 'rmse', 'press'].map(k => h('td', { class: 'num' }, f[k] == null ? '—' : fmt(f[k], 4)))));
	return table(['response', 'R²', 'adjusted R²', 'predicted R²', 'RMSE', 'PRESS'], rows, 'studies-fit');
}

function designTable(r) {
	const vars = Object.keys(r.design[0] || {});
	const mets = Object.keys(r.fit);
	const bad = new Map((r.failed || []).map(f => [f.index, f.reason]));
	const rows = r.design.map((x, i) => h('tr', { class: bad.has(i) ? 'failed' : '', title: bad.get(i) || '' },
		h('td', { class: 'num' }, String(i)), vars.map(v => h('td', { class: 'num' }, fmt(x[v], 4))),
		mets.map(m => h('td', { class: 'num' }, r.responses[i] ? fmt(r.responses[i][m]) : 'failed'))));
	return table(['#', ...vars, ...mets], rows, 'studies-design');
}

// The study's context for the plots: the variables in the problem's order
// (the surface's terms name them: surface.js), their bounds, axis labels in their
// units, the design points and the optimum.
async function context(r, problem) {
	const st = stageOf(r);
	const vars = Object.keys(problem.variables || {});
	// a sequential study's surfaces live in its best iteration's region
	const bounds = st.region || problem.variables || {};
	const models = await api.models().catch(() => []);
	const model = models.find(m => m.id === problem.model);
	const unit = v => {
		const f = model && model.design.find(d => d.name === v);
		return f && f.unit ? (f.unit === '1' ? '–' : f.unit) : '';
	};
	const pts = st.front || (st.best ? [st.best] : []);
	const optimum = pts.length ? pts[0].design : st.best_design_point ? st.best_design_point.design : null;
	return { r: st, vars, bounds, optimum, label: v => (unit(v) ? `${v} (${unit(v)})` : v) };
}

function select(id, names, value, labelOf) {
	const el = h('select', { id }, names.map(n => h('option', { value: n }, labelOf ? labelOf(n) : n)));
	el.value = value;
	return el;
}

// The design's scatter matrix, coloured by a chosen response.
function matrixCard(ctx, box) {
	const { r, vars, bounds, optimum, label } = ctx;
	const mets = Object.keys(r.fit);
	const by = select('studies-matrix-color', mets, mets[0], metricLabel);
	const plot = h('div', { id: 'studies-matrix', class: 'table-wrap' });
	const draw = () => scatterMatrix(plot, {
		vars, bounds, label, optimum, valueLabel: metricLabel(by.value),
		points: r.design.map((x, i) => {
			const y = r.responses[i] ? r.responses[i][by.value] : null;
			return { x, value: Number.isFinite(y) ? y : null,
				title: `#${i} ${vars.map(v => `${v} ${fmt(x[v], 4)}`).join(', ')} · ${by.value} ${y == null ? 'failed' : fmt(y)}` };
		}),
	});
	by.addEventListener('change', draw);
	box.replaceChildren(h('div', { class: 'filter-row' }, h('label', {}, 'colour by ', by)), plot,
		h('p', { class: 'sub' }, 'every pair of factors over its bounds; a histogram on the diagonal; failed points hollow red; the optimum a red cross'));
	draw();
}

// A slider for each factor not on the axes, starting at the optimum.
function sliders(ctx, fixed, axes, onInput) {
	return ctx.vars.filter(v => !axes.includes(v)).map(v => {
		const [lo, hi] = ctx.bounds[v];
		const out = h('span', { class: 'num', dataset: { var: v } }, fmt(fixed[v], 4));
		const sl = h('input', { type: 'range', min: String(lo), max: String(hi), step: 'any', dataset: { var: v }, class: 'studies-slider' });
		sl.value = String(fixed[v]);
		sl.addEventListener('input', () => { fixed[v] = Number(sl.value); out.textContent = fmt(fixed[v], 4); onInput(); });
		return h('div', { class: 'field' }, h('label', {}, ctx.label(v), out), sl);
	});
}

// The surface of the contour: a polynomial evaluated here (sliders move
// the other factors), or a kriging / RBF surface from the daemon's grid at
// the optimum (layer 'mean' or 'sd').  {f, N, learned} or throws.
function contourSurface(ctx, fit, x, y, layer) {
	if (!fit.prediction) return { f: surfaceOf(fit, ctx.vars, ctx.bounds), N: 60, learned: false };
	const g = gridSurface(fit, x, y, layer);
	if (!g) throw new Error(`the study's result has no ${fit.surface} grid over ${x} and ${y} (grids cover the first six factors)`);
	return { ...g, learned: true };
}

function surfaceHead(fit, f, optimum, r, met) {
	const learned = !!fit.prediction;
	const v = learned ? fit.prediction.at_mean : optimum ? f(optimum) : null;
	const pred = r.best && r.best.predicted ? r.best.predicted[met] : null;
	return { v, text: v == null ? '' : `surface at the optimum: ${fmt(v, 6)}${pred != null ? ` (the study's prediction: ${fmt(pred, 6)})` : ''}` };
}

// The contour of one metric's surface over two factors.
function surfaceCard(ctx, box) {
	const { r, vars, bounds, optimum } = ctx;
	const mets = Object.keys(r.fit);
	const met = select('studies-surface-metric', mets, mets[0], metricLabel);
	const ax = select('studies-surface-x', vars, vars[0]), ay = select('studies-surface-y', vars, vars[1] || vars[0]);
	const layer = select('studies-surface-layer', ['mean', 'sd'], 'mean', l => (l === 'mean' ? 'prediction' : 'its standard deviation'));
	const layerBox = h('label', { hidden: true }, ' show ', layer);
	const plot = h('div', { id: 'studies-surface' }), slBox = h('div', { id: 'studies-sliders' });
	const atOpt = h('p', { id: 'studies-surface-opt', class: 'sub' });
	const centre = Object.fromEntries(vars.map(v => [v, (bounds[v][0] + bounds[v][1]) / 2]));
	let fixed = { ...centre, ...(optimum || {}) }, frame = 0;
	const draw = () => {
		frame = 0;
		if (ax.value === ay.value) { plot.replaceChildren(h('p', { class: 'sub' }, 'pick two different factors')); return; }
		let sf;
		try { sf = contourSurface(ctx, r.fit[met.value], ax.value, ay.value, layer.value); } catch (e) {
			plot.replaceChildren(h('div', { class: 'banner bad' }, e.message));
			return;
		}
		const rest = vars.filter(v => v !== ax.value && v !== ay.value).map(v => `${v} ${fmt(fixed[v], 4)}`).join(', ');
		const what = layer.value === 'sd' ? `sd of ${metricLabel(met.value)}` : metricLabel(met.value);
		contour(plot, { f: sf.f, N: sf.N, x: ax.value, y: ay.value, bounds, fixed, label: ctx.label, optimum, valueLabel: what,
			title: `${what} on the surface${rest ? ` at ${rest}` : ''}`,
			points: r.design.map((x, i) => ({ x, failed: !r.responses[i] })) });
		plot.dataset.layer = layer.value;
	};
	const redraw = () => { if (!frame) frame = requestAnimationFrame(draw); };
	const rebuild = () => {
		const fit = r.fit[met.value];
		let f = null;
		layerBox.hidden = !(fit.prediction && fit.prediction.at_sd !== undefined);
		if (layerBox.hidden) layer.value = 'mean';
		try {
			if (!fit.prediction) f = surfaceOf(fit, vars, bounds);
		} catch (e) {
			plot.replaceChildren(h('div', { class: 'banner bad' }, e.message));
			return;
		}
		fixed = { ...centre, ...(optimum || {}), ...(fit.prediction ? fit.prediction.at : {}) };
		slBox.replaceChildren(...(fit.prediction ? [h('p', { class: 'sub' }, `a ${fit.surface} surface: drawn from the daemon's grid with the other factors at the optimum (no sliders)`)]
			: sliders(ctx, fixed, [ax.value, ay.value], redraw)));
		const head = surfaceHead(fit, f, optimum, r, met.value);
		atOpt.dataset.value = head.v == null ? '' : String(head.v);
		atOpt.textContent = head.text;
		draw();
	};
	for (const el of [met, ax, ay]) el.addEventListener('change', rebuild);
	layer.addEventListener('change', draw);
	const reset = h('button', { type: 'button', id: 'studies-surface-reset', onclick: rebuild }, 'others at the optimum');
	box.replaceChildren(h('div', { class: 'filter-row' }, h('label', {}, 'metric ', met), h('label', {}, ' across ', ax), h('label', {}, ' up ', ay), layerBox),
		plot, atOpt, slBox, vars.length > 2 ? reset : '');
	if (vars.length < 2) { plot.replaceChildren(h('p', { class: 'sub' }, 'one factor only: no contour')); return; }
	rebuild();
}

const DESIGNS = ['d-optimal', 'latin-hypercube', 'full-factorial'];
const SURFACES = ['quadratic', 'linear', 'kriging', 'rbf', 'auto'];

// The surrogate's settings into the fieldset surr: the strategy (with the
// sequential one's iterations), the design, the surface, verify.
function surrogateFields(surr, sv = {}, strategy = 'surrogate') {
	const d = sv.design || {};
	const strat = h('select', { id: 'studies-strategy', dataset: { field: 'strategy' } },
		[['surrogate', 'one stage'], ['sequential', 'sequential (regions that pan and zoom)']].map(([v, t]) => h('option', { value: v, selected: v === strategy }, t)));
	const iters = h('div', { class: 'field', hidden: strategy !== 'sequential' }, h('label', {}, 'Iterations', h('span', { class: 'unit' }, 'at most')),
		h('input', { type: 'number', class: 'num', id: 'studies-iterations-n', dataset: { field: 'surrogate.iterations' }, value: String(sv.iterations ?? 10) }));
	strat.addEventListener('change', () => { iters.hidden = strat.value !== 'sequential'; });
	surr.replaceChildren(h('legend', {}, 'Design of experiments and surface'),
		h('div', { class: 'grid3' }, h('div', { class: 'field', style: { gridColumn: 'span 2' } }, h('label', {}, 'Strategy'), strat), iters),
		h('div', { class: 'grid3' },
			h('div', { class: 'field' }, h('label', {}, 'Design'), h('select', { id: 'studies-design-type', dataset: { field: 'surrogate.design.type' } },
				DESIGNS.map(t => h('option', { value: t, selected: t === (d.type || 'd-optimal') }, t)))),
			h('div', { class: 'field' }, h('label', {}, 'Points'), h('input', { type: 'number', class: 'num', id: 'studies-points', dataset: { field: 'surrogate.design.points' }, value: String(d.points ?? 30) })),
			h('div', { class: 'field' }, h('label', {}, 'Seed'), h('input', { type: 'number', class: 'num', id: 'studies-seed', dataset: { field: 'surrogate.design.seed' }, value: String(d.seed ?? 1) }))),
		h('div', { class: 'grid3' },
			h('div', { class: 'field' }, h('label', {}, 'Surface'), h('select', { id: 'studies-surface-type', dataset: { field: 'surrogate.surface' } },
				SURFACES.map(t => h('option', { value: t, selected: t === (sv.surface || 'quadratic') }, t)))),
			h('div', { class: 'field' }, h('label', { class: 'inline' }, h('input', { type: 'checkbox', id: 'studies-verify', checked: sv.verify !== false }), ' verify the optimum'))));
}


// The settings surrogateFields shows, into the problem p.
function readSurrogate(surr, p) {
	const num = el => (el.value.trim() === '' ? '' : Number(el.value));
	p.strategy = surr.querySelector('#studies-strategy').value;
	p.surrogate = { design: { type: surr.querySelector('#studies-design-type').value, points: num(surr.querySelector('#studies-points')),
		seed: num(surr.querySelector('#studies-seed')) }, surface: surr.querySelector('#studies-surface-type').value,
		verify: surr.querySelector('#studies-verify').checked };
	if (p.strategy === 'sequential') p.surrogate.iterations = num(surr.querySelector('#studies-iterations-n'));
	return p;
}

// The results column: its cards' boxes in out.
function resultsColumn(bar) {
	const out = { sum: h('div'), warn: h('div', { hidden: true }), fit: h('div'), cmp: h('div'), iters: h('div', { class: 'card', hidden: true }),
		cut: h('div'), design: h('div', { class: 'table-wrap' }), matrix: h('div'), surface: h('div') };
	const col = h('div', { class: 'results-col' },
		h('div', { class: 'card' }, h('h3', {}, 'Progress'), bar, out.warn, out.sum),
		h('div', { class: 'card' }, h('h3', {}, 'Predicted vs verified', h('span', { class: 'sub' }, 'every verified point')), out.cmp),
		out.iters,
		h('div', { class: 'card' }, h('h3', {}, 'Fit of the response surfaces', h('span', { class: 'sub', id: 'studies-fit-of' })), out.fit),
		h('div', { class: 'card' }, h('h3', {}, 'Through the optimum', h('span', { class: 'sub' }, 'one factor moved, the surface\'s uncertainty band')), out.cut),
		h('div', { class: 'card' }, h('h3', {}, 'Response surface', h('span', { class: 'sub' }, 'two factors, the others at the optimum')), out.surface),
		h('div', { class: 'card' }, h('h3', {}, 'Design: scatter matrix'), out.matrix),
		h('div', { class: 'card' }, h('h3', {}, 'Design of experiments', h('span', { class: 'sub' }, 'failed points marked')), out.design));
	return { col, out };
}

// A study's result r (job jid) into the cards of out; the plots take the
// job's canonical problem (bounds, variable order).
async function showStudy(out, r, jid, signal) {
	const st = r ? stageOf(r) : null;
	if (!st || !st.design) return;
	out.sum.replaceChildren(summary(r));
	warningsCard(out.warn, r);
	out.fit.replaceChildren(fitTable(st));
	out.fit.parentNode.querySelector('#studies-fit-of').textContent = st !== r ? `iteration ${st.iteration}'s (the answer's), over its region` : '';
	pvvCard(out.cmp, r);
	out.design.replaceChildren(designTable(st));
	const job = jid ? await api.job(jid).catch(() => null) : null;
	if (!job || !job.problem || signal.stop) return;
	iterationsCard(out.iters, r, (job.problem.objectives || [])[0]);
	const ctx = await context(r, job.problem);
	cutCard(out.cut, ctx, st, st.front ? st.front[0] : st.best);
	surfaceCard(ctx, out.surface);
	matrixCard(ctx, out.matrix);
}

// The problem as a form (model table, variables, objectives,
// constraints, algorithm) plus the surrogate's settings; the JSON text
// as the advanced way (it is what is sent while ticked).
function studyForm() {
	const text = h('textarea', { id: 'studies-problem', class: 'problem-json', rows: '18', spellcheck: 'false' },
		JSON.stringify(EXAMPLE, null, 2));
	const fields = h('div', { id: 'studies-fields' });
	const surr = h('fieldset', { id: 'studies-surrogate' });
	const asJson = h('input', { type: 'checkbox', id: 'studies-json' });
	const jsonBox = h('div', { class: 'field', hidden: true }, text);
	const start = h('button', { type: 'submit', id: 'studies-start', class: 'primary' }, 'Run study');
	const form = h('form', { class: 'panel form-panel', novalidate: true, id: 'studies-form' },
		h('h3', {}, 'Surrogate study', h('span', { class: 'sub' }, 'an optimisation with "strategy": "surrogate" or "sequential"')),
		fields, surr,
		h('div', { class: 'field' }, h('label', { class: 'inline' }, asJson, ' edit the problem as JSON (advanced)')), jsonBox,
		h('div', { class: 'form-error', hidden: true }), start);
	return { text, fields, surr, asJson, jsonBox, start, form };
}

export function mount(root) {
	const signal = { stop: false };
	let models = [], model = null, read = null, varOrder = [], unset = [];
	const { text, fields, surr, asJson, jsonBox, start, form } = studyForm();

	function build(values) {
		const v = values || EXAMPLE;
		model = models.find(m => m.id === v.model) || models.find(m => m.design.length);
		read = problemFields(fields, models, model, { single: true }, v);
		varOrder = Object.keys(v.variables || {});
		// the algorithm settings the shown problem leaves to their defaults
		// stay out while untouched (its id and its run stay the same)
		const first = read();
		unset = ['population', 'generations', 'seed'].filter(k => v[k] === undefined).map(k => [k, first[k]]);
		fields.querySelector('.model-select').addEventListener('change', e => {
			const keep = readForm();
			delete keep.variables; delete keep.design; delete keep.vehicle_mass_kg;
			build({ ...keep, model: e.target.value });
		});
		surrogateFields(surr, v.surrogate, v.strategy);
	}

	// the form's problem
	function readForm() {
		const p = read();
		// the variables in the order the problem shown gave them (a study's
		// plots take its first two), then the others in the model's
		const rank = k => (varOrder.indexOf(k) < 0 ? 1e9 : varOrder.indexOf(k));
		p.variables = Object.fromEntries(Object.entries(p.variables).sort((a, b) => rank(a[0]) - rank(b[0])));
		for (const [k, v0] of unset) if (p[k] === v0) delete p[k];
		return readSurrogate(surr, p);
	}

	asJson.addEventListener('change', () => {
		if (asJson.checked && read) text.value = JSON.stringify(readForm(), null, 2);
		jsonBox.hidden = !asJson.checked;
		fields.hidden = surr.hidden = asJson.checked;
	});
	const bar = progressBar('idle');
	bar.id = 'studies-progress';
	const { col, out } = resultsColumn(bar);
	root.append(h('section', { class: 'view view-studies' }, form, col));
	const show = (r, jid) => showStudy(out, r, jid, signal);

	form.addEventListener('submit', async ev => {
		ev.preventDefault();
		clearErrors(form);
		let problem;
		if (asJson.checked || !read) {
			try { problem = JSON.parse(text.value); } catch (e) { showError(form, new Error(`not JSON: ${e.message}`)); return; }
		} else problem = readForm();
		start.disabled = true;
		try {
			const { id, result } = await runJob('optimizations', problem, bar, { signal, onSubmitted: jid => setHash('studies', { job: jid }) });
			await show(result, id);
		} catch (e) {
			if (!e.reported) showError(form, e);
		} finally {
			start.disabled = false;
		}
	});

	const { params } = parseHash();
	const jid = params.get('job');
	(async () => {
		try { models = await api.models(); } catch (e) { fields.replaceChildren(h('div', { class: 'form-error' }, e.message)); return; }
		// a reopened study: the job's own problem in the form, not the example
		const job = jid ? await api.job(jid).catch(() => null) : null;
		if (signal.stop) return;
		if (job && job.problem) text.value = JSON.stringify(job.problem, null, 2);
		build(job && job.problem ? job.problem : EXAMPLE);
		if (jid) follow(jid, bar, { signal }).then(r => show(r, jid)).catch(() => {});
	})();
	return { unmount() { signal.stop = true; } };
}
