// view_calibrate.js - calibrate a model to a measured test: the problem
// form from the model table (GET /api/v1/models: each parameter's range and
// default), a stored test (GET /api/v1/tests) and its CFC, a
// POST /api/v1/calibrations job with its progress, then the fitted
// parameters (a bound reached marked), the test's pulse (as the fit saw
// it: the job's canonical target, filtered and resampled) under the run at
// the fitted parameters, and the residuals; the fit's ISO/TS 18571 rating
// of the run against the test (corridor, phase, magnitude, slope, overall,
// grade: the result's) and the test's inner and outer corridors drawn
// around it (± 0.05 and ± 0.5 of its largest |value|); the objective the
// fit maximises: the RMS error (default) or the rating ("objective":
// "iso18571").  #/calibrate?test=ID comes
// from the Tests view; #/calibrate?job=ID reopens a finished calibration.
import { api } from './api.js';
import { h, fmtUnit, unitShown, shortNum, parseHash, setHash, clearErrors, showError } from './ui.js';
import { ROLE } from './palette.js';
import { runJob, follow, progressBar } from './jobs.js';
import { timeChart, destroy } from './plots.js';
import * as R from './result.js';

const CFCS = [60, 180, 600, 1000];

// ISO/TS 18571's corridor half-widths, of the reference's largest |value|
export const ISO_INNER = 0.05, ISO_OUTER = 0.5;
const ISO_SCORES = [['corridor', 'Corridor', '0.4'], ['phase', 'Phase', '0.2'], ['magnitude', 'Magnitude', '0.2'],
	['slope', 'Slope', '0.2'], ['overall', 'Overall', '']];

// The rating cards of a pulse residual's "iso18571" (the result's figures).
function ratingCards(q) {
	if (!q) return h('p', { class: 'mnotes' }, 'no rating: the run and the test share no time');
	return h('div', { class: 'mcards' },
		ISO_SCORES.map(([k, t, w]) => h('div', { class: `mcard${k === 'overall' ? ' big' : ''}`, dataset: { score: k, value: String(q[k]) } },
			h('div', { class: 'mtitle' }, t), h('div', { class: 'mvalue' }, h('span', { class: 'v' }, fmtUnit(q[k], '1'))),
			w && h('div', { class: 'msub' }, `weight ${w}`))),
		h('div', { class: 'mcard', dataset: { score: 'grade', value: q.grade } }, h('div', { class: 'mtitle' }, 'Grade'),
			h('div', { class: 'mvalue' }, h('span', { class: `badge ${q.grade === 'poor' ? 'bad' : 'ok'}` }, q.grade))));
}

// The target curve of a canonical calibration target: its "csv" (t_s,
// decel_g: the test's vehicle channel filtered and put on the run's grid).
function targetCurve(target) {
	const t = [], g = [];
	for (const line of (target.csv || '').split('\n').slice(1)) {
		if (!line) continue;
		const [a, b] = line.split(',');
		t.push(+a); g.push(+b);
	}
	return { t_s: t, decel_g: g };
}

// y of the curve (t, y) at time x, linear, null outside it
function interp(t, y, x) {
	if (!t.length || x < t[0] || x > t[t.length - 1]) return null;
	let lo = 0, hi = t.length - 1;
	while (hi - lo > 1) { const m = (lo + hi) >> 1; if (t[m] <= x) lo = m; else hi = m; }
	const f = t[hi] > t[lo] ? (x - t[lo]) / (t[hi] - t[lo]) : 0;
	return y[lo] + f * (y[hi] - y[lo]);
}

// A variable at a bound: within 1e-6 of the range's width
export function atBound(v, lo, hi) {
	const tol = 1e-6 * Math.abs(hi - lo);
	return Math.abs(v - lo) <= tol ? 'min' : Math.abs(v - hi) <= tol ? 'max' : '';
}

export function mount(root) {
	const signal = { stop: false };
	let models = [], model = null, tests = [];
	const form = h('form', { class: 'panel form-panel', novalidate: true, id: 'cal-form' });
	const bar = progressBar('idle');
	bar.id = 'cal-progress';
	const summary = h('div', { id: 'cal-summary' });
	const table = h('div', { class: 'table-wrap', id: 'cal-params' });
	const chart = h('div', { class: 'chart', id: 'cal-fit' });
	const resid = h('div', { class: 'chart', id: 'cal-resid' });
	const iso = h('div', { id: 'cal-iso' });
	root.append(h('section', { class: 'view view-calibrate' }, form,
		h('div', { class: 'results-col' },
			h('div', { class: 'card' }, h('h3', {}, 'Progress'), bar, summary),
			h('div', { class: 'card' }, h('h3', {}, 'Fitted parameters', h('span', { class: 'sub' }, 'a bound reached is marked: widen it and fit again')), table),
			h('div', { class: 'card' }, h('h3', {}, 'Fit', h('span', { class: 'sub' }, 'the test as the fit saw it (filtered, on the run\'s grid) and the run at the fitted parameters; shaded: the test\'s ISO/TS 18571 corridors')), chart),
			h('div', { class: 'card' }, h('h3', {}, 'Correlation', h('span', { class: 'sub' }, 'ISO/TS 18571: overall = 0.4 corridor + 0.2 (phase + magnitude + slope)')), iso),
			h('div', { class: 'card' }, h('h3', {}, 'Residuals', h('span', { class: 'sub' }, 'run − test (g)')), resid))));

	function build(v = {}) {
		const params = model.params.filter(p => !(p.min === 0 && p.max === 1 && /^1:/.test(p.doc || '')));
		const on = new Set(Object.keys(v.variables || {}).length ? Object.keys(v.variables) : params.slice(0, 1).map(p => p.name));
		const rows = params.map(p => {
			const b = (v.variables || {})[p.name] || {};
			return h('tr', { dataset: { param: p.name } },
				h('td', {}, h('label', { class: 'inline', title: p.doc || '' }, h('input', { type: 'checkbox', checked: on.has(p.name), dataset: { var: p.name } }), ' ', p.name,
					p.unit && p.unit !== '1' ? h('span', { class: 'unit' }, ` ${p.unit}`) : '')),
				['min', 'max', 'start'].map(k => h('td', {}, h('input', { type: 'number', step: 'any', class: 'num',
					dataset: { field: k === 'min' ? `variables.${p.name}` : `variables.${p.name}.${k}` },
					value: String(shortNum(b[k] ?? (k === 'min' ? p.min : k === 'max' ? p.max : p.default))) }))));
		});
		const sel = h('select', { dataset: { field: 'model' }, id: 'cal-model' }, models.map(m => h('option', { value: m.id, selected: m.id === model.id }, m.id)));
		sel.addEventListener('change', () => { model = models.find(m => m.id === sel.value); build({ ...read(), variables: {} }); });
		const tsel = h('select', { dataset: { field: 'cases.0.targets.0.test' }, id: 'cal-test' },
			tests.length ? tests.map(t => h('option', { value: t.id, selected: t.id === v.test }, `${t.name} (${fmtUnit(t.vehicle && t.vehicle.speed_kmh, 'km/h')} km/h)`))
				: h('option', { value: '' }, 'no stored test: upload one in Tests'));
		const sr = R.scenarioRange('speed_kmh') || { min: 0, max: 120 };
		const sp = h('input', { type: 'number', step: 'any', class: 'num', id: 'cal-speed', dataset: { field: 'speed_kmh' }, value: String(v.speed_kmh ?? '') , placeholder: 'the test\'s' });
		tsel.addEventListener('change', () => { const t = tests.find(x => x.id === tsel.value); if (t && t.vehicle && t.vehicle.speed_kmh) sp.value = String(shortNum(t.vehicle.speed_kmh)); });
		if (!sp.value) { const t = tests.find(x => x.id === (v.test || tsel.value)); if (t && t.vehicle && t.vehicle.speed_kmh) sp.value = String(shortNum(t.vehicle.speed_kmh)); }
		const cfc = h('select', { id: 'cal-cfc', dataset: { field: 'cases.0.targets.0.cfc' } }, CFCS.map(c => h('option', { value: c, selected: c === (v.cfc ?? 60) }, `CFC ${c}`)));
		const obj = h('select', { id: 'cal-objective', dataset: { field: 'objective' } },
			[['rms', 'RMS error'], ['iso18571', 'ISO 18571']].map(([k, t]) => h('option', { value: k, selected: k === (v.objective || 'rms') }, t)));
		form.replaceChildren(
			h('h2', {}, 'Calibrate to a test'),
			h('div', { class: 'form-error', role: 'alert', hidden: true }),
			h('div', { class: 'field' }, h('label', {}, 'Model'), sel, h('div', { class: 'range-hint' }, model.title || '')),
			h('div', { class: 'field' }, h('label', {}, 'Measured test', h('span', { class: 'unit' }, 'its vehicle pulse')), tsel),
			h('div', { class: 'grid3' },
				h('div', { class: 'field' }, h('label', {}, 'Speed', h('span', { class: 'unit' }, 'km/h')), sp, h('div', { class: 'range-hint' }, `${fmtUnit(sr.min, 'km/h')} – ${fmtUnit(sr.max, 'km/h')}`)),
				h('div', { class: 'field' }, h('label', {}, 'Filter'), cfc),
				h('div', { class: 'field' }, h('label', {}, 'Fit', h('span', { class: 'unit' }, 'minimise / maximise')), obj),
				h('div', { class: 'field' }, h('label', {}, 'Max. evaluations'), h('input', { type: 'number', class: 'num', id: 'cal-maxev', dataset: { field: 'max_evaluations' }, value: String(v.max_evaluations ?? 200) }))),
			h('fieldset', { class: 'field' }, h('legend', {}, 'Parameters to fit (bounds and start from the model table)'),
				h('table', { class: 'vars', dataset: { field: 'variables' } }, h('thead', {}, h('tr', {}, h('th', {}, 'fit'), h('th', {}, 'min'), h('th', {}, 'max'), h('th', {}, 'start'))), h('tbody', {}, rows))),
			h('div', { class: 'buttons' }, h('button', { type: 'submit', class: 'primary', id: 'cal-start', disabled: !tests.length }, 'Calibrate')));
	}

	function read() {
		const q = s => form.querySelector(s);
		const num = el => (el.value.trim() === '' ? '' : Number(el.value));
		const vars = {};
		for (const cb of form.querySelectorAll('[data-var]')) {
			if (!cb.checked) continue;
			const n = cb.dataset.var;
			vars[n] = { min: num(q(`[data-field="variables.${n}"]`)), max: num(q(`[data-field="variables.${n}.max"]`)), start: num(q(`[data-field="variables.${n}.start"]`)) };
		}
		const speed = num(q('#cal-speed'));
		return { model: model.id, speed_kmh: speed, variables: vars, test: q('#cal-test').value, cfc: +q('#cal-cfc').value, max_evaluations: num(q('#cal-maxev')),
			objective: q('#cal-objective').value };
	}

	function problemOf(v) {
		const p = { model: v.model, speed_kmh: v.speed_kmh, variables: v.variables, max_evaluations: v.max_evaluations,
			cases: [{ speed_kmh: v.speed_kmh, targets: [{ quantity: 'pulse', test: v.test, cfc: v.cfc }] }] };
		if (v.objective === 'iso18571') p.objective = 'iso18571';   // the default (rms) is left out
		return p;
	}

	async function show(result, problem) {
		if (!result || !result.variables) return;
		const m = models.find(x => x.id === (problem.model || result.model)) || model;
		const vars = problem.variables || {};
		// by the parameter's unit (ui.js fmtUnit), the exact fit in data-value
		const unitOf = n => ([...m.params, ...m.design].find(p => p.name === n) || {}).unit || '1';
		const obU = problem.objective === 'iso18571' ? '1' : 'g';
		table.replaceChildren(h('table', { class: 'list' },
			h('thead', {}, h('tr', {}, ['parameter', 'start', 'fitted', 'min', 'max', ''].map(c => h('th', {}, c)))),
			h('tbody', {}, Object.entries(result.variables).map(([n, v]) => {
				const b = vars[n] || {}, hit = atBound(v, b.min, b.max);
				const u = unitOf(n), f = x => fmtUnit(typeof x === 'number' ? x : null, u);
				return h('tr', { dataset: { param: n, bound: hit }, class: hit ? 'untrusted' : '' }, h('td', {}, n, unitShown(u) && h('span', { class: 'unit' }, ` ${unitShown(u)}`)),
					h('td', { class: 'num' }, f((result.start || {})[n])), h('td', { class: 'num fitted', dataset: { value: String(v) } }, f(v)),
					h('td', { class: 'num' }, f(b.min)), h('td', { class: 'num' }, f(b.max)),
					h('td', {}, hit ? h('span', { class: 'badge bad' }, `at its ${hit}`) : ''));
			}))));
		summary.replaceChildren(h('dl', { class: 'kv' },
			h('dt', {}, 'objective'), h('dd', { dataset: { key: 'objective' } }, `${fmtUnit(result.objective_start, obU)} → ${fmtUnit(result.objective, obU)}${obU === 'g' ? ' g' : ''}`),
			h('dt', {}, 'evaluations'), h('dd', { dataset: { key: 'evaluations' } }, String(result.evaluations)),
			h('dt', {}, 'algorithm'), h('dd', {}, result.algorithm || ''),
			h('dt', {}, 'valid'), h('dd', {}, result.valid === false ? 'no' : 'yes')));
		// the run at the fitted parameters, and the target the fit used
		const c = (problem.cases || [])[0] || {};
		const ti = (c.targets || []).findIndex(t => t.quantity === 'pulse'), tg = (c.targets || [])[ti];
		if (!tg) { destroy(chart); destroy(resid); iso.replaceChildren(); return; }
		const rated = (((result.cases || [])[0] || {}).residuals || [])[ti] || {};
		iso.replaceChildren(ratingCards(rated.iso18571));
		iso.dataset.objective = rated.objective || 'rms';
		const sc = ((result.cases || [])[0] || {}).scenario ? { ...result.cases[0].scenario, pulse: true } : { model: m.id, speed_kmh: c.speed_kmh ?? problem.speed_kmh, pulse: true, params: {}, design: {} };
		if (problem.vehicle_mass_kg != null) sc.vehicle_mass_kg = problem.vehicle_mass_kg;
		for (const [n, v] of Object.entries(result.variables)) {
			if (m.design.some(f => f.name === n)) sc.design[n] = v; else sc.params[n] = v;
		}
		if (!Object.keys(sc.design).length) delete sc.design;
		let run;
		try { run = await api.simulate(sc); } catch (e) { chart.textContent = `cannot simulate the fitted model: ${e.message}`; return; }
		if (signal.stop) return;
		iso.append(h('p', {}, h('a', { id: 'cal-report', target: '_blank', href: `/api/v1/simulations/${run.id}/report.html` + (tg.test ? `?test=${encodeURIComponent(tg.test)}&cfc=${tg.cfc ?? 60}` + (tg.channel ? `&channel=${encodeURIComponent(tg.channel)}` : '') : '') }, tg.test ? 'report with the test\'s rating' : 'report')));
		const p = R.pulse(run), tc = targetCurve(tg);
		const cmax = tc.decel_g.reduce((a, y) => Math.max(a, Math.abs(y)), 0);
		const corridor = { inner: ISO_INNER * cmax, outer: ISO_OUTER * cmax, color: ROLE.corridor };
		timeChart(chart, { yLabel: 'deceleration (g)', unit: 'g', height: 280, runs: [
			{ t_s: p.t_s, curves: [{ label: 'run at the fitted parameters', values: p.vehicle_decel_g, color: ROLE.vehicle }] },
			{ t_s: tc.t_s, curves: [{ label: `test, CFC ${tg.cfc ?? 60}`, values: tc.decel_g, color: ROLE.measured, dash: [4, 3], corridor }] }] });
		chart.dataset.corridor = JSON.stringify([corridor.inner, corridor.outer]);
		const r = p.t_s.map((t, i) => { const y = interp(tc.t_s, tc.decel_g, t); return y == null ? null : p.vehicle_decel_g[i] - y; });
		const finite = r.filter(x => x != null);
		const rms = finite.length ? Math.sqrt(finite.reduce((a, x) => a + x * x, 0) / finite.length) : null;
		resid.dataset.rms = String(rms);
		timeChart(resid, { yLabel: 'run − test (g)', unit: 'g', height: 200, runs: [{ t_s: p.t_s, curves: [{ label: `residual (RMS ${fmtUnit(rms, 'g')} g)`, values: r, color: ROLE.occupant }] }] });
	}

	form.addEventListener('submit', async ev => {
		ev.preventDefault();
		clearErrors(form);
		const v = read();
		const problem = problemOf(v);
		form.querySelector('#cal-start').disabled = true;
		try {
			const { id, result } = await runJob('calibrations', problem, bar, { signal, onSubmitted: jid => setHash('calibrate', { job: jid }) });
			const job = id ? await api.job(id).catch(() => null) : null;
			await show(result, (job && job.problem) || problem);
		} catch (e) {
			if (!e.reported && !signal.stop) showError(form, e);
		} finally {
			const b = form.querySelector('#cal-start');
			if (b) b.disabled = false;
		}
	});

	(async () => {
		try {
			models = await api.models();
			tests = (await api.tests()).items;
		} catch (e) { form.replaceChildren(h('div', { class: 'form-error' }, e.message)); return; }
		const { params } = parseHash();
		const jid = params.get('job');
		model = models.find(m => m.id === params.get('model')) || models.find(m => m.id === 'bl') || models[0];
		if (jid) {
			const job = await api.job(jid).catch(() => null);
			const pr = (job && job.problem) || {};
			if (pr.model) model = models.find(m => m.id === pr.model) || model;
			const tg = ((pr.cases || [])[0] || {}).targets?.[0] || {};
			build({ speed_kmh: pr.speed_kmh, variables: pr.variables, test: tg.test, cfc: tg.cfc, max_evaluations: pr.max_evaluations, objective: pr.objective });
			try { const r = await follow(jid, bar, { signal }); await show(r, pr); } catch { /* the bar says it */ }
		} else {
			build({ test: params.get('test') || undefined });
		}
	})();
	return { unmount() { signal.stop = true; } };
}
