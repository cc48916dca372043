// view_sensitivity.js - a one-at-a-time sensitivity study
// (POST /api/v1/sensitivities, study/sensitivity.c): the model's design
// factors each moved ± range_pct in step_pct steps around the design, every
// other held; a tornado chart per metric (each factor's bar from its value
// at −range to +range, around the base, sorted by swing) and the table.
// #/sensitivity?job=ID reopens a finished study.
import { api } from './api.js';
import { h, shortNum, parseHash, setHash, clearErrors, showError } from './ui.js';
import { ROLE, INK } from './palette.js';
import { svg as s } from './svg.js';
import { runJob, follow, progressBar } from './jobs.js';
import * as R from './result.js';

// [{factor, lo, hi, swing}] of metric at one speed, sorted by swing: lo at
// the lowest step (−range), hi at the highest (+range); base the metric at
// the design.
export function tornadoRows(result, speed, metric) {
	const plot = (result.plot || {})[speed] || {};
	const base = ((result.base || {})[speed] || {})[metric];
	const rows = Object.entries(plot).map(([factor, ms]) => {
		const v = ms[metric] || [];
		const lo = v[0], hi = v[v.length - 1];
		return { factor, lo, hi, swing: Math.abs((hi ?? 0) - (lo ?? 0)) };
	});
	rows.sort((a, b) => b.swing - a.swing);
	return { base, rows };
}

function tornado(box, { base, rows }, metric, rangePct) {
	const label = R.metricShownLabel(metric);
	const W = 640, rowH = 28, L = 110, Rm = 30, T = 26, H = T + rows.length * rowH + 30;
	const vals = rows.flatMap(r => [r.lo, r.hi]).concat([base]).filter(Number.isFinite);
	let lo = Math.min(...vals), hi = Math.max(...vals);
	if (!(hi > lo)) { lo -= 1; hi += 1; }
	const pad = 0.05 * (hi - lo);
	lo -= pad; hi += pad;
	const x = v => L + (v - lo) / (hi - lo) * (W - L - Rm);
	const root = s('svg', { viewBox: `0 0 ${W} ${H}`, class: 'tornado', role: 'img', 'aria-label': `tornado chart of ${label}` });
	s('text', { x: L, y: 14, fill: INK.muted, 'font-size': 12 }, root).textContent = `${label}: each factor −${rangePct} % (light) to +${rangePct} % (dark)`;
	rows.forEach((r, i) => {
		const y = T + i * rowH;
		s('text', { x: L - 8, y: y + 17, 'text-anchor': 'end', 'font-size': 12, fill: INK.text }, root).textContent = r.factor;
		for (const [v, dark] of [[r.lo, false], [r.hi, true]]) {
			if (!Number.isFinite(v)) continue;
			const a = Math.min(x(base), x(v)), w = Math.abs(x(v) - x(base));
			s('rect', { x: a, y: y + 4, width: Math.max(w, 1), height: rowH - 8, fill: dark ? ROLE.vehicle : ROLE.raw, class: 'tbar', 'data-factor': r.factor, 'data-value': String(v), 'data-end': dark ? 'hi' : 'lo' }, root);
		}
	});
	const bx = x(base);
	s('line', { x1: bx, x2: bx, y1: T - 4, y2: T + rows.length * rowH, stroke: INK.text, 'stroke-width': 1.5 }, root);
	s('text', { x: bx, y: H - 8, 'text-anchor': 'middle', 'font-size': 11, fill: INK.muted }, root).textContent = `base ${R.fmtMetric(metric, base)}`;
	box.replaceChildren(root);
	box.dataset.bars = String(rows.length);
}

export function mount(root) {
	const signal = { stop: false };
	let models = [], model = null, last = null;
	const form = h('form', { class: 'panel form-panel', novalidate: true, id: 'sens-form' });
	const bar = progressBar('idle');
	bar.id = 'sens-progress';
	const metricSel = h('select', { id: 'sens-metric' });
	const chart = h('div', { id: 'sens-tornado' });
	const table = h('div', { class: 'table-wrap', id: 'sens-table' });
	root.append(h('section', { class: 'view view-sensitivity' }, form,
		h('div', { class: 'results-col' },
			h('div', { class: 'card' }, h('h3', {}, 'Progress'), bar),
			h('div', { class: 'card' }, h('h3', {}, 'Tornado', h('span', { class: 'sub' }, 'the metric at the lowest and highest step of each factor, around the base')), h('div', { class: 'filter-row' }, h('label', {}, 'metric ', metricSel)), chart),
			h('div', { class: 'card' }, h('h3', {}, 'Swing per factor'), table))));

	function build(v = {}) {
		const sel = h('select', { dataset: { field: 'model' }, id: 'sens-model' }, models.filter(m => m.design.length).map(m => h('option', { value: m.id, selected: m.id === model.id }, m.id)));
		sel.addEventListener('change', () => { model = models.find(m => m.id === sel.value); build({ speed_kmh: read().speed_kmh }); });
		const on = new Set(v.factors || model.design.map(f => f.name));
		form.replaceChildren(
			h('h2', {}, 'Sensitivity'),
			h('div', { class: 'form-error', role: 'alert', hidden: true }),
			h('div', { class: 'field' }, h('label', {}, 'Model'), sel, h('div', { class: 'range-hint' }, model.title || '')),
			h('div', { class: 'grid3' },
				h('div', { class: 'field' }, h('label', {}, 'Speed', h('span', { class: 'unit' }, 'km/h')), h('input', { type: 'number', step: 'any', class: 'num', id: 'sens-speed', dataset: { field: 'speed_kmh' }, value: String(v.speed_kmh ?? 56) })),
				h('div', { class: 'field' }, h('label', {}, 'Range', h('span', { class: 'unit' }, '±%')), h('input', { type: 'number', step: 'any', class: 'num', id: 'sens-range', dataset: { field: 'range_pct' }, value: String(v.range_pct ?? 15) })),
				h('div', { class: 'field' }, h('label', {}, 'Step', h('span', { class: 'unit' }, '%')), h('input', { type: 'number', step: 'any', class: 'num', id: 'sens-step', dataset: { field: 'step_pct' }, value: String(v.step_pct ?? 5) }))),
			h('fieldset', { class: 'field', dataset: { field: 'factors' } }, h('legend', {}, 'Factors (around the design below)'),
				model.design.map(f => h('div', { class: 'field' }, h('label', { class: 'inline', title: f.doc || '' },
					h('input', { type: 'checkbox', dataset: { factor: f.name }, checked: on.has(f.name) }), ' ', f.name, ' at ',
					h('input', { type: 'number', step: 'any', class: 'num', dataset: { field: `design.${f.name}` }, value: String(shortNum((v.design || {})[f.name] ?? f.default)) }))))),
			h('div', { class: 'buttons' }, h('button', { type: 'submit', class: 'primary', id: 'sens-start' }, 'Run study')));
	}

	function read() {
		const num = el => (el.value.trim() === '' ? '' : Number(el.value));
		const design = {};
		for (const f of model.design) design[f.name] = num(form.querySelector(`[data-field="design.${f.name}"]`));
		return { model: model.id, speed_kmh: num(form.querySelector('#sens-speed')), design,
			factors: [...form.querySelectorAll('[data-factor]')].filter(c => c.checked).map(c => c.dataset.factor),
			range_pct: num(form.querySelector('#sens-range')), step_pct: num(form.querySelector('#sens-step')) };
	}

	function draw() {
		if (!last) return;
		const { result, problem } = last;
		const speed = Object.keys(result.plot || {})[0];
		const t = tornadoRows(result, speed, metricSel.value);
		const m = metricSel.value, f = v => R.fmtMetric(m, v), unit = R.metricUnitShown(m);
		tornado(chart, t, m, problem.range_pct);
		table.replaceChildren(h('table', { class: 'list' },
			h('thead', {}, h('tr', {}, ['factor', `−${problem.range_pct} %`, 'base', `+${problem.range_pct} %`, 'swing'].map((c, i) => ((i === 2 || i === 4) && unit ? `${c} (${unit})` : c)).map(c => h('th', {}, c)))),
			h('tbody', {}, t.rows.map(r => h('tr', { dataset: { factor: r.factor } }, h('td', {}, r.factor),
				h('td', { class: 'num' }, f(r.lo)), h('td', { class: 'num' }, f(t.base)), h('td', { class: 'num' }, f(r.hi)), h('td', { class: 'num swing' }, f(r.swing)))))));
	}

	function show(result, problem) {
		if (!result || !result.plot) return;
		last = { result, problem };
		const speed = Object.keys(result.plot)[0];
		const f0 = Object.values(result.plot[speed] || {})[0] || {};
		const names = R.namedMetrics().filter(m => Array.isArray(f0[m]));
		const keep = metricSel.value || 'hic15';
		metricSel.replaceChildren(...names.map(m => h('option', { value: m, selected: m === keep }, R.metricShownLabel(m))));
		draw();
	}
	metricSel.addEventListener('change', draw);

	form.addEventListener('submit', async ev => {
		ev.preventDefault();
		clearErrors(form);
		const problem = read();
		form.querySelector('#sens-start').disabled = true;
		try {
			const { id, result } = await runJob('sensitivities', problem, bar, { signal, onSubmitted: jid => setHash('sensitivity', { job: jid }) });
			const job = id ? await api.job(id).catch(() => null) : null;
			show(result, (job && job.problem) || problem);
		} catch (e) {
			if (!e.reported && !signal.stop) showError(form, e);
		} finally {
			const b = form.querySelector('#sens-start');
			if (b) b.disabled = false;
		}
	});

	(async () => {
		try { models = await api.models(); } catch (e) { form.replaceChildren(h('div', { class: 'form-error' }, e.message)); return; }
		const { params } = parseHash();
		model = models.find(m => m.id === 'eidv') || models.find(m => m.design.length);
		const jid = params.get('job');
		if (jid) {
			const job = await api.job(jid).catch(() => null);
			const pr = (job && job.problem) || {};
			model = models.find(m => m.id === pr.model) || model;
			build(pr);
			try { show(await follow(jid, bar, { signal }), pr); } catch { /* the bar says it */ }
		} else build();
	})();
	return { unmount() { signal.stop = true; } };
}
