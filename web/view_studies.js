// view_studies.js - surrogate studies: a problem with "strategy":
// "surrogate" (one stage) or "sequential" (regions that pan and zoom)
// submitted as an optimisation job; the study's warnings, predicted vs
// verified per verified point (per iteration), the iterations and their
// regions, the fit statistics per response, a cut through the optimum
// with the surface's ±2 sd band, the contour of a fitted surface over two
// factors with a slider for each other factor (a polynomial evaluated
// here; kriging and RBF from the result's grid at the optimum, elsewhere
// from the daemon's predictions, POST /api/v1/jobs/{id}/predict), a
// sequential study's iteration regions drawn on it, the design as a
// scatter matrix and as a table.  Figures read by unit (ui.js fmtUnit,
// result.js fmtMetric).  The job id goes into the hash, so a URL reopens
// a finished study.
import { api } from './api.js';
import { h, fmt, fmtUnit, debounce, parseHash, setHash, clearErrors, showError } from './ui.js';
import { runJob, follow, progressBar } from './jobs.js';
import { metricLabel, fmtMetric } from './result.js';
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
		['stop', r.stop || '—'], ['wall', `${fmtUnit(r.wall_s, 's')} ms`]]
		: [['design', `${r.design_type}, ${r.design.length} points`], ['surface', r.surface],
			['D-efficiency', fmt(r.d_efficiency, 3)], ['algorithm', r.algorithm],
			['evaluations', `${r.evaluations} real runs`], ['failed points', String(r.failed.length)],
			['wall', `${fmtUnit(r.wall_s, 's')} ms`]];
	return h('dl', { class: 'kv', id: 'studies-summary' }, items.flatMap(([k, v]) => [h('dt', {}, k), h('dd', { dataset: { key: k } }, v)]));
}

// A fitted response's metric: "hic15@frontal" is hic15's.
const metricOf = m => m.split('@')[0];

// The statistics are plain numbers (4 digits), the RMSE in the metric's
// unit.
function fitTable(r) {
	const rows = Object.entries(r.fit).map(([m, f]) => h('tr', { dataset: { metric: m } }, h('td', {}, m),
		['r2', 'r2_adj', 'r2_pred', 'rmse', 'press'].map(k => h('td', { class: `num ${k}` }, f[k] == null ? '—' : k === 'rmse' ? fmtMetric(metricOf(m), f[k]) : fmt(f[k], 4)))));
	return table(['response', 'R²', 'adjusted R²', 'predicted R²', 'RMSE', 'PRESS'], rows, 'studies-fit');
}

// fmtVar(v, x): a design factor's value by its unit (context below).
function designTable(r, fmtVar = (v, x) => fmt(x, 4)) {
	const vars = Object.keys(r.design[0] || {});
	const mets = Object.keys(r.fit);
	const bad = new Map((r.failed || []).map(f => [f.index, f.reason]));
	const rows = r.design.map((x, i) => h('tr', { class: bad.has(i) ? 'failed' : '', title: bad.get(i) || '' },
		h('td', { class: 'num' }, String(i)), vars.map(v => h('td', { class: 'num', dataset: { var: v } }, fmtVar(v, x[v]))),
		mets.map(m => h('td', { class: 'num', dataset: { metric: m } }, r.responses[i] ? fmtMetric(metricOf(m), r.responses[i][m]) : 'failed'))));
	return table(['#', ...vars, ...mets], rows, 'studies-design');
}

// The study's context for the plots: the variables in the problem's order
// (the surface's terms name them: surface.js), their bounds, axis labels in their
// units, each factor's value by its unit (fmtVar), the design points and
// the optimum; for the daemon's predictions the job id and (sequential)
// the iteration; a sequential study's regions (and the box they span).
async function context(r, problem, jid) {
	const st = stageOf(r), seq = st !== r;
	const vars = Object.keys(problem.variables || {});
	// a sequential study's surfaces live in its best iteration's region
	const bounds = st.region || problem.variables || {};
	const models = await api.models().catch(() => []);
	const model = models.find(m => m.id === problem.model);
	const unitOf = v => {
		const f = model && model.design.find(d => d.name === v);
		return f && f.unit ? f.unit : '';
	};
	const unit = v => (unitOf(v) === '1' ? '–' : unitOf(v));
	const pts = st.front || (st.best ? [st.best] : []);
	const optimum = pts.length ? pts[0].design : st.best_design_point ? st.best_design_point.design : null;
	const regions = seq ? r.iterations.filter(it => it.region).map(it => ({ box: it.region, label: String(it.iteration),
		title: `iteration ${it.iteration}'s region`, best: it.iteration === r.best_iteration })) : null;
	const span = regions && Object.fromEntries(vars.map(v => [v, [Math.min(...regions.map(q => q.box[v][0])), Math.max(...regions.map(q => q.box[v][1]))]]));
	return { r: st, vars, bounds, optimum, label: v => (unit(v) ? `${v} (${unit(v)})` : v), unitOf,
		fmtVar: (v, x) => (unitOf(v) ? fmtUnit(x, unitOf(v)) : fmt(x, 4)), jid, iteration: seq ? st.iteration : null, regions, span };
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
				title: `#${i} ${vars.map(v => `${v} ${ctx.fmtVar(v, x[v])}`).join(', ')} · ${by.value} ${y == null ? 'failed' : fmtMetric(metricOf(by.value), y)}` };
		}),
	});
	by.addEventListener('change', draw);
	box.replaceChildren(h('div', { class: 'filter-row' }, h('label', {}, 'colour by ', by)), plot,
		h('p', { class: 'sub' }, 'every pair of factors over its bounds; a histogram on the diagonal; failed points hollow red; the optimum a red cross'));
	draw();
}

// A slider for each factor not on the axes over the surface's box,
// starting at the optimum.
function sliders(ctx, fixed, axes, onInput, box = ctx.bounds) {
	return ctx.vars.filter(v => !axes.includes(v)).map(v => {
		const [lo, hi] = box[v];
		const out = h('span', { class: 'num', dataset: { var: v } }, ctx.fmtVar(v, fixed[v]));
		const sl = h('input', { type: 'range', min: String(lo), max: String(hi), step: 'any', dataset: { var: v }, class: 'studies-slider' });
		sl.value = String(fixed[v]);
		sl.addEventListener('input', () => { fixed[v] = Number(sl.value); out.textContent = ctx.fmtVar(v, fixed[v]); onInput(); });
		return h('div', { class: 'field' }, h('label', {}, ctx.label(v), out), sl);
	});
}

const PRED_N = 21;       // the result's grids' nodes per side (api/surrogate.c)

// The daemon's predictions over the region's PRED_N x PRED_N grid of x
// and y, the other factors at fixed (POST /api/v1/jobs/{id}/predict):
// a grid as the result's, {x, y, n, mean, sd}, mean[j n + i].
async function predictedGrid(ctx, met, fit, x, y, fixed) {
	const reg = fit.prediction.region, n = PRED_N, pts = [];
	for (let j = 0; j < n; j++) for (let i = 0; i < n; i++)
		pts.push({ ...fixed, [x]: reg[x][0] + (reg[x][1] - reg[x][0]) * i / (n - 1), [y]: reg[y][0] + (reg[y][1] - reg[y][0]) * j / (n - 1) });
	const a = await api.predict(ctx.jid, { metric: met, points: pts, ...(ctx.iteration ? { iteration: ctx.iteration } : {}) });
	return { x, y, n, mean: a.mean, sd: a.sd };
}

// The surface of the contour: a polynomial evaluated here, or a kriging /
// RBF surface (layer 'mean' or 'sd') from the result's grid when the
// other factors are at the optimum, else from the daemon's predictions
// there (cache {key, grid}: the last request, so a layer switch asks
// nothing).  {f, N, source: 'polynomial' | 'result' | 'predict'} or throws.
async function contourSurface(ctx, met, fit, x, y, layer, fixed, cache) {
	if (!fit.prediction) return { f: surfaceOf(fit, ctx.vars, ctx.bounds), N: 60, source: 'polynomial' };
	const at = fit.prediction.at, rest = ctx.vars.filter(v => v !== x && v !== y);
	const stored = rest.every(v => fixed[v] === at[v]) ? gridSurface(fit, x, y, layer) : null;
	if (stored) return { ...stored, source: 'result' };
	if (!ctx.jid) throw new Error(`the ${fit.surface} surface away from the optimum needs the study's job`);
	const key = JSON.stringify([met, x, y, rest.map(v => fixed[v])]);
	if (cache.key !== key) Object.assign(cache, { key, grid: predictedGrid(ctx, met, fit, x, y, fixed) });
	let grid;
	try { grid = await cache.grid; } catch (e) { if (cache.key === key) cache.key = null; throw e; }
	const g = gridSurface({ prediction: { region: fit.prediction.region, grids: [grid] } }, x, y, layer);
	if (!g) throw new Error(`the daemon gave no ${layer} of the ${fit.surface} surface`);
	return { ...g, source: 'predict' };
}

function surfaceHead(fit, f, optimum, r, met) {
	const learned = !!fit.prediction;
	const v = learned ? fit.prediction.at_mean : optimum ? f(optimum) : null;
	const pred = r.best && r.best.predicted ? r.best.predicted[met] : null;
	const fm = x => fmtMetric(metricOf(met), x);
	return { v, text: v == null ? '' : `surface at the optimum: ${fm(v)}${pred != null ? ` (the study's prediction: ${fm(pred)})` : ''}` };
}

// The contour's frame: a sequential study's regions with every
// iteration's box spanned (regions ticked), else the surface's box.
function frameOf(ctx, showRegions) {
	return ctx.regions && showRegions ? { frame: ctx.span, regions: ctx.regions } : {};
}

// The contour of one metric's surface over two factors, a slider for each
// other factor (a learning surface asks the daemon where they moved).
function surfaceCard(ctx, box) {
	const { r, vars, bounds, optimum } = ctx;
	const mets = Object.keys(r.fit);
	const met = select('studies-surface-metric', mets, mets[0], metricLabel);
	const ax = select('studies-surface-x', vars, vars[0]), ay = select('studies-surface-y', vars, vars[1] || vars[0]);
	const layer = select('studies-surface-layer', ['mean', 'sd'], 'mean', l => (l === 'mean' ? 'prediction' : 'its standard deviation'));
	const layerBox = h('label', { hidden: true }, ' show ', layer);
	const regions = h('input', { type: 'checkbox', id: 'studies-surface-regions', checked: true });
	const regionsBox = h('label', { class: 'inline', hidden: !ctx.regions }, ' ', regions, ' every iteration\'s region');
	const plot = h('div', { id: 'studies-surface' }), slBox = h('div', { id: 'studies-sliders' });
	const atOpt = h('p', { id: 'studies-surface-opt', class: 'sub' });
	const centre = Object.fromEntries(vars.map(v => [v, (bounds[v][0] + bounds[v][1]) / 2]));
	const cache = { key: null, grid: null };
	let fixed = { ...centre, ...(optimum || {}) }, frame = 0, drawn = 0;
	const draw = async () => {
		frame = 0;
		const me = ++drawn;
		if (ax.value === ay.value) { plot.replaceChildren(h('p', { class: 'sub' }, 'pick two different factors')); return; }
		let sf;
		plot.dataset.pending = '1';
		try { sf = await contourSurface(ctx, met.value, r.fit[met.value], ax.value, ay.value, layer.value, fixed, cache); } catch (e) {
			if (me === drawn) { plot.replaceChildren(h('div', { class: 'banner bad' }, e.message)); delete plot.dataset.pending; }
			return;
		}
		if (me !== drawn) return;       // a later draw is on its way
		const rest = vars.filter(v => v !== ax.value && v !== ay.value).map(v => `${v} ${ctx.fmtVar(v, fixed[v])}`).join(', ');
		const what = layer.value === 'sd' ? `sd of ${metricLabel(met.value)}` : metricLabel(met.value);
		contour(plot, { f: sf.f, N: sf.N, x: ax.value, y: ay.value, bounds, fixed, label: ctx.label, optimum, valueLabel: what,
			title: `${what} on the surface${rest ? ` at ${rest}` : ''}`, ...frameOf(ctx, regions.checked),
			points: r.design.map((x, i) => ({ x, failed: !r.responses[i] })) });
		Object.assign(plot.dataset, { layer: layer.value, source: sf.source });
		delete plot.dataset.pending;
	};
	const onFrame = () => { if (!frame) frame = requestAnimationFrame(draw); };
	const onAsk = debounce(draw, 150);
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
		const learned = fit.prediction ? [h('p', { class: 'sub', id: 'studies-sliders-note' }, `a ${fit.surface} surface: at the optimum the study's own grid; moved, the daemon's predictions there`)] : [];
		slBox.replaceChildren(...learned, ...sliders(ctx, fixed, [ax.value, ay.value], fit.prediction ? onAsk : onFrame, fit.prediction ? fit.prediction.region : bounds));
		const head = surfaceHead(fit, f, optimum, r, met.value);
		atOpt.dataset.value = head.v == null ? '' : String(head.v);
		atOpt.textContent = head.text;
		draw();
	};
	for (const el of [met, ax, ay]) el.addEventListener('change', rebuild);
	layer.addEventListener('change', draw);
	regions.addEventListener('change', draw);
	const reset = h('button', { type: 'button', id: 'studies-surface-reset', onclick: rebuild }, 'others at the optimum');
	box.replaceChildren(h('div', { class: 'filter-row' }, h('label', {}, 'metric ', met), h('label', {}, ' across ', ax), h('label', {}, ' up ', ay), layerBox, regionsBox),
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
		h('div', { class: 'card' }, h('h3', {}, 'Response surface', h('span', { class: 'sub' }, 'two factors, the others at the optimum or where the sliders put them')), out.surface),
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
	const job = jid ? await api.job(jid).catch(() => null) : null;
	if (!job || !job.problem || signal.stop) { out.design.replaceChildren(designTable(st)); return; }
	const ctx = await context(r, job.problem, jid);
	out.design.replaceChildren(designTable(st, ctx.fmtVar));
	iterationsCard(out.iters, r, (job.problem.objectives || [])[0], ctx.fmtVar);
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
