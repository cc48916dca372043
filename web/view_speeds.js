// view_speeds.js - the optimum design per impact speed (an optimisation
// with speeds_kmh): a table and line plots of the design factors and of
// the resulting HIC15 and deformation over speed.
import { api } from './api.js';
import { h, fmtUnit, parseHash, setHash, clearErrors, showError } from './ui.js';
import { SERIES, ROLE } from './palette.js';
import { runJob, follow, progressBar } from './jobs.js';
import { linePlot, destroy } from './plots.js';
import { problemFields, perSpeed, pointScenario, untrusted, runHref } from './optform.js';
import { fmtMetric, metricShownLabel, loadCaseLabel } from './result.js';

const METRICS = ['hic15', 'max_deformation_m', 'peak_occupant_decel_g'];

export function mount(root) {
	let models = [], model = null, read = null, busy = false, csvUrl = null;
	const signal = { stop: false };
	const form = h('form', { class: 'panel form-panel', novalidate: true, id: 'speeds-form' });
	const fields = h('div');
	const bar = progressBar('idle');
	bar.id = 'speeds-progress';
	const table = h('div', { class: 'table-wrap', id: 'speeds-table' });
	const plotD = h('div', { class: 'chart', id: 'speeds-design' });
	const plotM = h('div', { class: 'chart', id: 'speeds-metrics' });

	root.append(h('section', { class: 'view view-speeds' }, form,
		h('div', { class: 'results-col' },
			h('div', { class: 'card' }, h('h3', {}, 'Progress'), bar),
			h('div', { class: 'card' }, h('h3', {}, 'Optimum design per speed', h('span', { class: 'sub' }, 'the table an adaptive absorber is programmed from')), table),
			h('div', { class: 'card' }, h('h3', {}, 'Design factors over speed'), plotD),
			h('div', { class: 'card' }, h('h3', {}, 'HIC15 and deformation at the optimum'), plotM))));

	function build(values) {
		read = problemFields(fields, models, model, { speeds: true, single: true }, values);
		fields.querySelector('.model-select').addEventListener('change', e => {
			// keep what is not the model's own (speeds, objective, limits,
			// algorithm, budget); variables, design and mass follow the model
			const keep = read();
			delete keep.variables; delete keep.design; delete keep.vehicle_mass_kg;
			model = models.find(m => m.id === e.target.value);
			build({ ...keep, model: model.id });
		});
	}

	function show(result, jid, problem) {
		const rows = perSpeed(result);
		if (!rows.length) {
			table.replaceChildren(h('div', { class: 'placeholder' }, 'The result holds no per-speed optimum.'));
			return;
		}
		const names = [...new Set(rows.flatMap(r => Object.keys(r.design)))];
		// the numbers by unit (ui.js fmtUnit), the exact ones in data-value
		const mdl = models.find(m => m.id === problem.model) || model;
		const unitOf = n => ((mdl && mdl.design.find(d => d.name === n)) || {}).unit || '1';
		table.replaceChildren(h('table', { class: 'list' },
			h('thead', {}, h('tr', {}, h('th', {}, 'impact speed (km/h)'), names.map(n => h('th', { class: 'name' }, n)), METRICS.map(m => h('th', { dataset: { metric: m } }, metricShownLabel(m))), h('th', {}, ''))),
			h('tbody', {}, rows.map(r => {
				// the Run view at this optimum with the job's own scenario
				const sc = pointScenario(problem, r.best, r.speed_kmh);
				const bad = untrusted(r.best);
				return h('tr', { class: bad ? 'untrusted' : '', title: bad ? 'no feasible, valid design at this speed' : null },
					h('td', { class: 'num', dataset: { key: 'speed_kmh', value: String(r.speed_kmh) } }, fmtUnit(r.speed_kmh, 'km/h'), bad && h('span', { class: 'badge bad' }, 'infeasible')),
					names.map(n => h('td', { class: 'num', dataset: { design: n, value: String(r.design[n]) } }, fmtUnit(r.design[n], unitOf(n)))),
					METRICS.map(m => h('td', { class: 'num', dataset: { metric: m, value: String(r.metrics[m]) } }, fmtMetric(m, r.metrics[m]))),
					h('td', {}, h('a', { href: runHref(sc) }, 'plot')));
			}))));
		// the table as shown, as CSV (the daemon's result.csv, linked
		// beside it, has every metric and the valid / feasible columns)
		const mnames = Object.keys(rows[0].metrics || {});
		const csv = [['speed_kmh', ...names, ...mnames].join(','),
			...rows.map(r => [r.speed_kmh, ...names.map(n => r.design[n] ?? ''), ...mnames.map(n => r.metrics[n] ?? '')].join(','))].join('\n') + '\n';
		if (csvUrl) URL.revokeObjectURL(csvUrl);
		csvUrl = URL.createObjectURL(new Blob([csv], { type: 'text/csv' }));
		table.append(h('div', { class: 'links-row' }, 'Download: ',
			h('a', { href: csvUrl, download: `optimum-per-speed-${model.id}.csv`, id: 'speeds-csv' }, 'CSV'),
			jid ? [' · ', h('a', { href: `/api/v1/jobs/${jid}/result.csv`, id: 'speeds-result-csv' }, 'result.csv'),
				' · ', h('a', { href: `/api/v1/jobs/${jid}`, target: '_blank' }, 'job JSON')] : ''));
		// the partner every speed ran against (none: the rigid wall)
		const lc = loadCaseLabel(problem.load_case);
		if (lc) table.prepend(h('div', { class: 'mnotes', id: 'speeds-partner' }, `Every speed ${lc} (the partner's own speed fixed)${problem.load_case.overlap != null && problem.load_case.overlap !== 1 ? '; overlap: 1-D engagement, no yaw' : ''}.`));
		const x = rows.map(r => r.speed_kmh);
		linePlot(plotD, { xLabel: 'impact speed (km/h)', yLabel: 'design factor (–)', x,
			series: names.map((n, i) => ({ label: n, values: rows.map(r => r.design[n] ?? null), color: SERIES[i % SERIES.length], unit: unitOf(n) })) });
		linePlot(plotM, { xLabel: 'impact speed (km/h)', yLabel: 'HIC15', y2Label: 'deformation (m)', x,
			series: [{ label: 'HIC15', values: rows.map(r => r.metrics.hic15 ?? null), color: ROLE.occupant, unit: '1' },
				{ label: 'deformation (m)', values: rows.map(r => r.metrics.max_deformation_m ?? null), color: ROLE.deformation, scale: 'y2', dash: [6, 3], unit: 'm' }] });
	}

	let jobId = null;
	const cancelBtn = h('button', { type: 'button', id: 'speeds-cancel', hidden: true,
		onclick: () => jobId && api.cancel(jobId).catch(() => {}) }, 'Cancel');

	async function start(problem, id) {
		if (busy) return;
		busy = true;
		jobId = id || null;
		cancelBtn.hidden = false;
		clearErrors(form);
		try {
			const r = id ? { result: await follow(id, bar, { signal }) }
				: await runJob('optimizations', problem, bar, { signal, onSubmitted: jid => { jobId = jid; setHash('speeds', { job: jid }); } });
			// a restored job is shown with its own problem, not the form's
			const job = id ? await api.job(id).catch(() => null) : null;
			show(r.result, r.id || id, (job && job.problem) || problem);
		} catch (e) {
			if (!signal.stop && !e.cancelled) showError(form, e);
				if (!signal.stop && !e.reported) bar.set(0, 'failed', `not started: ${e.message}`);
		} finally {
			busy = false;
			cancelBtn.hidden = true;
		}
	}

	(async () => {
		try { models = await api.models(); } catch (e) { form.append(h('div', { class: 'form-error' }, e.message)); return; }
		const { params } = parseHash();
		let values = {};
		const id = params.get('job');
		if (id) {
			try { const job = await api.job(id); values = job.problem; } catch { /* a fresh form */ }
		}
		model = models.find(m => m.id === (values.model || params.get('model'))) || models.find(m => m.id === 'eidv') || models.find(m => m.design.length);
		form.append(h('h2', {}, 'Optimum per speed'), fields,
			h('div', { class: 'buttons' }, h('button', { type: 'submit', class: 'primary', id: 'speeds-start' }, 'Start'), cancelBtn));
		if (!values.model) values = { objectives: ['hic15'], constraints: [{ metric: 'max_deformation_m', max: 0.75 }], algorithm: 'hybrid' };
		build(values);
		form.addEventListener('submit', e => { e.preventDefault(); start(read()); });
		if (id) start(read(), id);
	})();

	return { unmount() { signal.stop = true; destroy(plotD); destroy(plotM); } };
}
