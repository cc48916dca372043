// view_robustness.js - a robustness study (POST /api/v1/robustness,
// api/robustness.c): a scenario whose inputs scatter (speed, mass, a
// design factor or a parameter, each with a distribution), sampled by
// Monte Carlo, Latin hypercube or the Saltelli design over a Sobol'
// sequence; per metric the mean, deviation and quantiles, a histogram of
// the samples ("sample_metrics": the metrics whose value at each sample
// the result lists), P(metric > limit) with its 95 % interval, the Sobol'
// first- and total-order indices with their bootstrap intervals, and the
// samples as CSV (every digit).  Figures read by unit (ui.js fmtUnit,
// result.js fmtMetric; a fraction in %).  #/robustness?job=ID reopens a
// finished study.
import { api } from './api.js';
import { h, fmtUnit, shortNum, parseHash, setHash, clearErrors, showError } from './ui.js';
import { runJob, follow, progressBar } from './jobs.js';
import * as R from './result.js';
import { robHistogram, probBars, sobolBars } from './rob_plots.js';

const DISTS = [['normal', 'normal [mean, sd]'], ['uniform', 'uniform [lo, hi]'], ['lognormal', 'lognormal [mean, sd]'], ['normal_rel', 'normal, relative sd']];
const METHODS = ['monte-carlo', 'latin-hypercube', 'sobol'];
const SURFACES = [['', 'the model'], ['kriging', 'a kriging surface'], ['rbf', 'an RBF surface'], ['quadratic', 'a quadratic surface'],
	['linear', 'a linear surface'], ['auto', 'the best surface (auto)']];
// docs/examples/robustness_eidv.json with fewer samples: the same car
// heavier (not scaled with its mass)
const EXAMPLE = {
	model: 'eidv', speed_kmh: 56, vehicle_mass_kg: 1500, scale_with_mass: false,
	uncertainty: { speed_kmh: { normal: [56, 1.5] }, vehicle_mass_kg: { uniform: [1350, 1650] } },
	samples: 256, method: 'sobol', seed: 1, sample_metrics: ['hic15', 'max_deformation_m'],
	limits: [{ metric: 'hic15', max: 35 }, { metric: 'max_deformation_m', max: 0.4 }],
};

const num = el => (el.value.trim() === '' ? '' : Number(el.value));
const numInput = (attrs, v) => h('input', { type: 'number', step: 'any', class: 'num', ...attrs, value: v == null ? '' : String(shortNum(v)) });

// The fields an input may scatter: speed, mass, the model's design
// factors and parameters.
function fieldsOf(model) {
	return ['speed_kmh', 'vehicle_mass_kg', ...model.design.map(f => f.name), ...model.params.map(p => `params.${p.name}`)];
}

// One scattered input: field, distribution, its two numbers (one for a
// relative normal).
function inputRow(model, field, dist) {
	const [kind, arg] = Object.entries(dist || { normal: [0, 1] })[0];
	const fsel = h('select', { class: 'rob-field' }, fieldsOf(model).map(f => h('option', { value: f, selected: f === field }, f)));
	const dsel = h('select', { class: 'rob-dist' }, DISTS.map(([d, t]) => h('option', { value: d, selected: d === kind }, t)));
	const a = numInput({ class: 'num rob-a' }, Array.isArray(arg) ? arg[0] : arg), b = numInput({ class: 'num rob-b' }, Array.isArray(arg) ? arg[1] : '');
	const tr = h('div', { class: 'field rob-input', dataset: { field: `uncertainty.${field}` } },
		h('div', { class: 'rob-input-head' }, fsel, h('button', { type: 'button', class: 'ghost rob-del', title: 'remove', onclick: () => tr.remove() }, '×')),
		h('div', { class: 'rob-input-dist' }, dsel, a, b));
	const sync = () => { b.hidden = dsel.value === 'normal_rel'; tr.dataset.field = `uncertainty.${fsel.value}`; };
	fsel.addEventListener('change', sync);
	dsel.addEventListener('change', sync);
	sync();
	return tr;
}

function limitRow(lim, i) {
	const msel = h('select', { class: 'rob-limit-metric' }, R.namedMetrics().map(m => h('option', { value: m, selected: m === lim.metric }, R.metricLabel(m))));
	const tr = h('tr', { class: 'field rob-limit', dataset: { field: `limits.${i}` } }, h('td', {}, msel), h('td', {}, numInput({ class: 'num rob-limit-max' }, lim.max)),
		h('td', {}, h('button', { type: 'button', class: 'ghost rob-del', title: 'remove', onclick: () => tr.remove() }, '×')));
	return tr;
}

function grid(items) {
	return h('div', { class: 'grid3' }, items.map(([label, unit, input]) => h('div', { class: 'field' }, h('label', {}, label, unit ? h('span', { class: 'unit' }, unit) : ''), input)));
}

// Samples, method, seed, and what is sampled: the model, or a surface
// fitted to surface_points runs of it.
function samplingFields(v, method) {
	const surf = h('select', { id: 'rob-surface', dataset: { field: 'surface' } }, SURFACES.map(([k, t]) => h('option', { value: k, selected: k === (v.surface || '') }, t)));
	const pts = numInput({ id: 'rob-surface-points', dataset: { field: 'surface_points' }, placeholder: 'default' }, v.surface ? v.surface_points : '');
	const ptsBox = h('div', { class: 'field', hidden: !v.surface }, h('label', {}, 'Surface runs'), pts);
	surf.addEventListener('change', () => { ptsBox.hidden = !surf.value; });
	return h('fieldset', {}, h('legend', {}, 'Sampling'),
		grid([['Samples', '', numInput({ id: 'rob-samples', dataset: { field: 'samples' } }, v.samples ?? 1000)], ['Method', '', method],
			['Seed', '', numInput({ id: 'rob-seed', dataset: { field: 'seed' } }, v.seed ?? 1)]]),
		h('div', { class: 'range-hint' }, 'sobol runs samples × (inputs + 2) and gives the Sobol\' indices'),
		h('div', { class: 'grid3' }, h('div', { class: 'field', style: { gridColumn: 'span 2' } }, h('label', {}, 'Sample'), surf), ptsBox),
		h('div', { class: 'range-hint' }, 'on a surface the samples cost no runs; the histograms and the download are then the surface\'s predictions'));
}

// The form of problem v (a canonical problem or the example).
function buildForm(form, models, model, v, rebuild) {
	const msel = h('select', { id: 'rob-model', dataset: { field: 'model' } }, models.map(m => h('option', { value: m.id, selected: m.id === model.id }, m.id)));
	msel.addEventListener('change', () => rebuild(msel.value));
	const inputs = h('div', { id: 'rob-inputs' }, Object.entries(v.uncertainty || {}).map(([f, d]) => inputRow(model, f, d)));
	const limits = h('tbody', { id: 'rob-limits' }, (v.limits || []).map(limitRow));
	const keep = new Set(v.sample_metrics || []);
	const method = h('select', { id: 'rob-method', dataset: { field: 'method' } }, METHODS.map(m => h('option', { value: m, selected: m === (v.method || 'monte-carlo') }, m)));
	form.replaceChildren(h('h2', {}, 'Robustness'), h('div', { class: 'form-error', role: 'alert', hidden: true }),
		h('div', { class: 'field' }, h('label', {}, 'Model'), msel, h('div', { class: 'range-hint' }, model.title || '')),
		grid([['Speed', 'km/h', numInput({ id: 'rob-speed', dataset: { field: 'speed_kmh' } }, v.speed_kmh ?? 56)],
			['Vehicle mass', 'kg', numInput({ id: 'rob-mass', dataset: { field: 'vehicle_mass_kg' } }, v.vehicle_mass_kg ?? model.vehicle_mass_kg)]]),
		h('fieldset', {}, h('legend', {}, 'Scattered inputs'),
			inputs,
			h('button', { type: 'button', id: 'rob-add-input', onclick: () => inputs.append(inputRow(model, 'speed_kmh', { normal: [v.speed_kmh ?? 56, 1] })) }, '+ input')),
		h('div', { class: 'field' }, h('label', { class: 'inline' }, h('input', { type: 'checkbox', id: 'rob-scale', dataset: { field: 'scale_with_mass' }, checked: v.scale_with_mass !== false }),
			' scale the model with the mass (else the same car heavier)')),
		samplingFields(v, method),
		h('fieldset', { class: 'field', dataset: { field: 'sample_metrics' }, id: 'rob-metrics' }, h('legend', {}, 'Metrics (histograms, samples)'),
			h('div', { class: 'rob-metric-list' }, R.namedMetrics().map(m => h('label', { class: 'inline' },
				h('input', { type: 'checkbox', dataset: { metric: m }, checked: keep.has(m) }), ' ', R.metricTitle(m))))),
		h('fieldset', {}, h('legend', {}, 'Limits: P(metric > max)'),
			h('table', { class: 'vars' }, h('thead', {}, h('tr', {}, ['metric', 'max', ''].map(c => h('th', {}, c)))), limits),
			h('button', { type: 'button', id: 'rob-add-limit', onclick: () => limits.append(limitRow({ metric: 'hic15', max: 1000 }, limits.children.length)) }, '+ limit')),
		h('div', { class: 'buttons' }, h('button', { type: 'submit', class: 'primary', id: 'rob-start' }, 'Run study')));
}

// The form's problem.
function readForm(form, model) {
	const uncertainty = {};
	for (const tr of form.querySelectorAll('#rob-inputs .rob-input')) {
		const d = tr.querySelector('.rob-dist').value, a = num(tr.querySelector('.rob-a')), b = num(tr.querySelector('.rob-b'));
		uncertainty[tr.querySelector('.rob-field').value] = { [d]: d === 'normal_rel' ? a : [a, b] };
	}
	const p = { model: model.id, speed_kmh: num(form.querySelector('#rob-speed')), vehicle_mass_kg: num(form.querySelector('#rob-mass')), uncertainty,
		samples: num(form.querySelector('#rob-samples')), method: form.querySelector('#rob-method').value, seed: num(form.querySelector('#rob-seed')) };
	if (!form.querySelector('#rob-scale').checked) p.scale_with_mass = false;
	const surface = form.querySelector('#rob-surface').value;
	if (surface) {
		p.surface = surface;
		const n = num(form.querySelector('#rob-surface-points'));
		if (n !== '') p.surface_points = n;
	}
	// the samples' values (on a surface: its predictions at them)
	const keep = [...form.querySelectorAll('#rob-metrics input[data-metric]')].filter(c => c.checked).map(c => c.dataset.metric);
	if (keep.length) p.sample_metrics = keep;
	const limits = [...form.querySelectorAll('#rob-limits tr')].map(tr => ({ metric: tr.querySelector('.rob-limit-metric').value, max: num(tr.querySelector('.rob-limit-max')) }));
	if (limits.length) p.limits = limits;
	return p;
}

function summary(r) {
	const items = [['method', `${r.method}, ${r.samples} samples`], ['evaluations', `${r.evaluations} runs`], ['failed', String(r.failed)],
		['invalid runs', String(r.invalid_runs)], ['wall', `${fmtUnit(r.wall_s, 's')} ms`]];
	if (r.surface) items.splice(1, 0, ['surface', `${r.surface} over ${r.surface_points} runs`]);
	return h('dl', { class: 'kv', id: 'rob-summary' }, items.flatMap(([k, v]) => [h('dt', {}, k), h('dd', { dataset: { key: k } }, v)]));
}

// A metric's value in its table's own unit (the plots' axes are in it;
// a fraction stays a fraction): ui.js fmtUnit.
function fmtRaw(m, v) {
	const info = R.metricInfo(m);
	return fmtUnit(v, info ? info.unit : '');
}

function statsTable(r, names, id) {
	const rows = names.filter(m => r.metrics[m]).map(m => {
		const s = r.metrics[m], q = s.quantiles || {};
		return h('tr', { dataset: { metric: m } }, h('td', {}, R.metricShownLabel(m)),
			[s.mean, s.std, q.p05, q.p50, q.p95].map((v, k) => h('td', { class: `num ${['mean', 'std', 'p05', 'p50', 'p95'][k]}` }, R.fmtMetric(m, v))));
	});
	return h('table', { class: 'list', id }, h('thead', {}, h('tr', {}, ['metric', 'mean', 'sd', '5 %', 'median', '95 %'].map(c => h('th', {}, c)))), h('tbody', {}, rows));
}

// The samples as CSV: one row a sample, the inputs then the metrics.
export function samplesCsv(s) {
	const cols = [...Object.entries(s.inputs), ...Object.entries(s.metrics)];
	const lines = [['sample', ...cols.map(([k]) => k)].join(',')];
	for (let i = 0; i < s.rows; i++) lines.push([i, ...cols.map(([, a]) => (a[i] == null ? '' : String(a[i])))].join(','));
	return lines.join('\n') + '\n';
}

function downloadLink(r, jid) {
	if (!r.sample_values) return h('p', { class: 'sub', id: 'rob-download-none' }, 'no samples in this result (tick the metrics to keep them)');
	const url = URL.createObjectURL(new Blob([samplesCsv(r.sample_values)], { type: 'text/csv' }));
	const what = r.sample_values.on_surface ? `${r.sample_values.rows} samples on the ${r.surface} surface` : `${r.sample_values.rows} samples`;
	return h('p', {}, h('a', { id: 'rob-download', href: url, download: `robustness-${(jid || 'samples').slice(0, 12)}.csv` }, `download the ${what} (CSV)`),
		jid ? h('span', { class: 'sub' }, ' · ', h('a', { href: `/api/v1/jobs/${encodeURIComponent(jid)}`, target: '_blank' }, 'the result as JSON')) : '');
}

// Everything the result says.
function showResult(out, r, problem, jid) {
	out.sum.replaceChildren(summary(r));
	const w = r.warnings || [];
	out.warn.hidden = !w.length;
	out.warn.replaceChildren(...(w.length ? [h('div', { class: 'banner warn', id: 'rob-warnings', role: 'alert' }, `${w.length} warning${w.length > 1 ? 's' : ''}`,
		h('ul', { class: 'wlist' }, w.map(t => h('li', {}, t))))] : []));
	const named = R.namedMetrics(), lim = (r.probabilities || []).map(p => p.metric);
	const kept = r.sample_values ? Object.keys(r.sample_values.metrics) : [];
	const first = [...new Set([...kept, ...lim])];
	out.stats.replaceChildren(statsTable(r, first.length ? first : ['hic15'], 'rob-stats'),
		h('details', {}, h('summary', {}, 'every metric'), h('div', { class: 'table-wrap' }, statsTable(r, named, 'rob-stats-all'))));
	out.hist.replaceChildren(...(kept.length ? kept.map(m => {
		const box = h('div', { class: 'rob-hist', dataset: { metric: m } });
		robHistogram(box, r.sample_values.metrics[m], { label: R.metricLabel(m), stats: r.metrics[m], limits: (r.probabilities || []).filter(p => p.metric === m),
			fmt: v => fmtRaw(m, v),
			surface: r.sample_values.on_surface ? r.surface : '' });
		return box;
	}) : [h('p', { class: 'sub' }, 'no samples in this result: tick the metrics to keep in the form')]));
	out.prob.replaceChildren(...(r.probabilities && r.probabilities.length ? [probBars(r.probabilities, R.metricLabel, fmtRaw)] : [h('p', { class: 'sub' }, 'no limits in the problem')]));
	showSobol(out, r);
	out.dl.replaceChildren(downloadLink(r, jid));
}

function showSobol(out, r) {
	if (!r.sobol) { out.sobol.replaceChildren(h('p', { class: 'sub', id: 'rob-sobol-none' }, 'Sobol\' indices need the sobol method')); return; }
	const names = R.namedMetrics().filter(m => r.sobol[m]);
	const kept = r.sample_values ? Object.keys(r.sample_values.metrics) : [];
	const sel = h('select', { id: 'rob-sobol-metric' }, names.map(m => h('option', { value: m, selected: m === (kept[0] || 'hic15') }, R.metricLabel(m))));
	const plot = h('div', { id: 'rob-sobol' });
	const draw = () => sobolBars(plot, r.sobol[sel.value], { label: R.metricLabel(sel.value), rows: r.sobol_rows });
	sel.addEventListener('change', draw);
	out.sobol.replaceChildren(h('div', { class: 'filter-row' }, h('label', {}, 'metric ', sel)), plot,
		h('p', { class: 'sub' }, 'first order (dark): the share of the variance the input explains alone; total (light): with its interactions; whiskers the 95 % bootstrap intervals'));
	draw();
}

export function mount(root) {
	const signal = { stop: false };
	let models = [], model = null;
	const form = h('form', { class: 'panel form-panel', novalidate: true, id: 'rob-form' });
	const bar = progressBar('idle');
	bar.id = 'rob-progress';
	const out = { sum: h('div'), warn: h('div', { hidden: true }), stats: h('div', { class: 'table-wrap' }), hist: h('div', { id: 'rob-hists', class: 'rob-hists' }),
		prob: h('div', { id: 'rob-prob' }), sobol: h('div'), dl: h('div') };
	const card = (title, sub, ...kids) => h('div', { class: 'card' }, h('h3', {}, title, sub ? h('span', { class: 'sub' }, sub) : ''), ...kids);
	root.append(h('section', { class: 'view view-robustness' }, form,
		h('div', { class: 'results-col' },
			card('Progress', '', bar, out.warn, out.sum, out.dl),
			card('Exceedance', 'P(metric > max) with its 95 % interval', out.prob),
			card('Histograms', 'the samples of each metric kept; limits dashed', out.hist),
			card('Sobol\' indices', 'which input drives the variance', out.sobol),
			card('Statistics', '', out.stats))));

	const rebuild = (id, v) => {
		model = models.find(m => m.id === id) || models.find(m => m.id === 'eidv') || models[0];
		buildForm(form, models, model, v || { ...EXAMPLE, model: model.id, vehicle_mass_kg: model.vehicle_mass_kg }, mid => rebuild(mid));
	};
	form.addEventListener('submit', async ev => {
		ev.preventDefault();
		clearErrors(form);
		const problem = readForm(form, model);
		const start = form.querySelector('#rob-start');
		start.disabled = true;
		try {
			const { id, result } = await runJob('robustness', problem, bar, { signal, onSubmitted: jid => setHash('robustness', { job: jid }) });
			if (!signal.stop && result) showResult(out, result, problem, id);
		} catch (e) {
			if (!e.reported && !signal.stop) showError(form, e);
		} finally {
			start.disabled = false;
		}
	});

	(async () => {
		try { models = await api.models(); } catch (e) { form.replaceChildren(h('div', { class: 'form-error' }, e.message)); return; }
		const jid = parseHash().params.get('job');
		const job = jid ? await api.job(jid).catch(() => null) : null;
		if (signal.stop) return;
		const pr = job && job.problem;
		rebuild(pr ? pr.model : EXAMPLE.model, pr || EXAMPLE);
		if (jid) {
			try { const r = await follow(jid, bar, { signal }); if (!signal.stop) showResult(out, r, pr, jid); } catch { /* the bar says it */ }
		}
	})();
	return { unmount() { signal.stop = true; } };
}
