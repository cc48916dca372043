// view_optimise.js - an optimisation job from a form: its progress, the
// Pareto front (and the anti-Pareto front beside it), hover for the
// design, click to plot that design's pulse.
import { api } from './api.js';
import { h, fmt, fmtUnit, parseHash, setHash, clearErrors, showError } from './ui.js';
import { runJob, follow, progressBar } from './jobs.js';
import { scatter, extent } from './scatter.js';
import { timeChart, destroy } from './plots.js';
import { problemFields, objValue, designText, pointScenario, untrusted, readOver, caseScenario, runHref, objectiveName } from './optform.js';
import * as R from './result.js';
import { ROLE, SERIES } from './palette.js';

export function mount(root) {
	let models = [], model = null, read = null;
	const signal = { stop: false };
	let fronts = { pareto: null, anti: null };  // {problem, result}
	let busy = false;

	const form = h('form', { class: 'panel form-panel', novalidate: true, id: 'opt-form' });
	const fields = h('div');
	const antiCb = h('input', { type: 'checkbox', id: 'opt-anti', checked: true });
	const logCb = h('input', { type: 'checkbox', id: 'opt-log', onchange: () => draw() });
	const sharedCb = h('input', { type: 'checkbox', id: 'opt-shared', onchange: () => draw() });
	const barP = progressBar('idle'), barA = progressBar('idle');
	barP.id = 'opt-progress'; barA.id = 'opt-progress-anti';
	const plotP = h('div', { class: 'scatter-box', id: 'front-pareto' });
	const plotA = h('div', { class: 'scatter-box', id: 'front-anti' });
	const tip = h('div', { class: 'tooltip', hidden: true, id: 'opt-tooltip' });
	const stats = h('div', { class: 'stats', id: 'opt-stats' });
	const pulseBox = h('div', { class: 'chart', id: 'opt-pulse' });
	const pulseHead = h('div', { class: 'sub', id: 'opt-pulse-head' }, 'click a point of a front to plot its pulse');
	// a problem over load cases: the chosen design in each case, and the
	// adaptive result's per-case optima
	const casesEl = h('div', { id: 'opt-case-results' });
	const casesCard = h('div', { class: 'card', hidden: true, id: 'opt-cases-card' }, h('h3', {}, 'Load cases', h('span', { class: 'sub' }, 'one design across the crashes; the partner\'s overlap is a 1-D engagement, no yaw')), casesEl);

	root.append(h('section', { class: 'view view-opt' }, form,
		h('div', { class: 'results-col' },
			h('div', { class: 'card' }, h('h3', {}, 'Progress'),
				h('div', { class: 'prow' }, h('span', { class: 'plabel' }, 'Pareto'), barP),
				h('div', { class: 'prow' }, h('span', { class: 'plabel' }, 'anti-Pareto'), barA), stats),
			h('div', { class: 'card' }, h('h3', {}, 'Fronts', h('label', { class: 'inline sub' }, logCb, ' log HIC axis'), h('label', { class: 'inline sub' }, sharedCb, ' same axes for both')),
				h('div', { class: 'fronts' },
					h('div', {}, h('h4', {}, 'Pareto front — best trade-offs'), plotP),
					h('div', {}, h('h4', {}, 'anti-Pareto front — designs to avoid'), plotA)), tip),
			casesCard,
			h('div', { class: 'card' }, h('h3', {}, 'Pulse of the chosen design'), pulseHead, pulseBox))));

	function build(values) {
		read = problemFields(fields, models, model, {}, values);
		fields.querySelector('.model-select').addEventListener('change', e => {
			// keep what is not the model's own; variables, design and mass
			// follow the model
			const keep = read();
			delete keep.variables; delete keep.design; delete keep.vehicle_mass_kg;
			model = models.find(m => m.id === e.target.value);
			build({ ...keep, model: model.id });
		});
	}

	function axisNames(problem) {
		// a metric's name with its sign ('-x' maximised), whatever case
		// or aggregate it is read over
		const o = (problem.objectives || ['hic15', 'max_deformation_m']).map(x => readOver(x).metric);
		return { y: o[0], x: o[1] || o[0] };
	}

	function pointsOf(fr) {
		if (!fr || !fr.result) return [];
		const res = fr.result;
		const list = res.front || (res.best ? [res.best] : []);
		const { x, y } = axisNames(fr.problem);
		return list.map(pt => ({ x: objValue(pt, x), y: objValue(pt, y), pt, hollow: untrusted(pt) }));
	}

	function draw() {
		const log = logCb.checked;
		const p = fronts.pareto || fronts.anti;
		if (!p) return;
		const { x, y } = axisNames(p.problem);
		const sets = { pareto: [{ label: 'pareto', color: ROLE.pareto, points: pointsOf(fronts.pareto) }],
			anti: [{ label: 'anti-pareto', color: ROLE.anti_pareto, points: pointsOf(fronts.anti) }] };
		// each front on its own axes (they usually lie far apart), or both
		// on the same ones to compare them at a glance
		const logY = log && /hic/.test(y);
		const all = [...sets.pareto, ...sets.anti];
		const common = { xLabel: label(x), yLabel: label(y), logY, onHover: hover, onClick: pick };
		if (sharedCb.checked) Object.assign(common, { xDomain: extent(all, 'x', false), yDomain: extent(all, 'y', logY) });
		// a front still being computed (or not asked for) says so
		const waiting = (el, fr, bar) => {
			if (fr) return false;
			el.replaceChildren(h('div', { class: 'placeholder' }, bar.dataset.status === 'idle' ? 'not requested' : `waiting for the job: ${bar.textContent}`));
			el.dataset.points = '0';
			return true;
		};
		if (!waiting(plotP, fronts.pareto, barP)) scatter(plotP, sets.pareto, common);
		if (!waiting(plotA, fronts.anti, barA)) scatter(plotA, sets.anti, common);
	}

	// an objective's axis label (the fronts plot the API's values, in
	// its unit), its label for a value by unit (a fraction in %), and
	// that value (result.js fmtMetric)
	function label(obj) {
		return R.metricLabel(obj.replace(/^-/, '')) + (obj.startsWith('-') ? ' (maximised)' : '');
	}
	function shownLabel(obj) {
		return R.metricShownLabel(obj.replace(/^-/, '')) + (obj.startsWith('-') ? ' (maximised)' : '');
	}
	function num(obj, v) {
		return R.fmtMetric(readOver(obj).metric.replace(/^-/, ''), v);
	}

	function hover(p, evt) {
		if (!p) { tip.hidden = true; return; }
		const fr = fronts.pareto || fronts.anti, { x, y } = axisNames(fr.problem);
		const flags = [p.pt.feasible === false && 'INFEASIBLE: breaks a constraint', p.pt.valid === false && 'INVALID: the simulation\'s checks failed'].filter(Boolean);
		tip.textContent = `${flags.length ? flags.join('\n') + '\n' : ''}${shownLabel(y)} ${num(y, p.y)}\n${shownLabel(x)} ${num(x, p.x)}\n${designText(p.pt.design)}`;
		tip.hidden = false;
		// beside the pointer, flipped to its other side where it would
		// leave the card
		const box = tip.parentElement.getBoundingClientRect();
		const w = tip.offsetWidth, ht = tip.offsetHeight;
		let left = evt.clientX - box.left + 14, top = evt.clientY - box.top + 10;
		if (left + w > box.width) left = Math.max(0, evt.clientX - box.left - w - 14);
		if (top + ht > box.height) top = Math.max(0, evt.clientY - box.top - ht - 10);
		tip.style.left = `${left}px`;
		tip.style.top = `${top}px`;
	}

	async function pick(p, set) {
		const fr = set.label === 'pareto' ? fronts.pareto : fronts.anti;
		if ((fr.problem.load_cases || []).length) return pickCases(fr, p.pt, set.label);
		// the job's own scenario (mass, parameters), never the form's
		const sc = { ...pointScenario(fr.problem, p.pt), pulse: true };
		pulseHead.textContent = 'simulating…';
		try {
			const res = await api.simulate(sc);
			const pl = R.pulse(res), hc = R.hic(res);
			pulseHead.replaceChildren(`${set.label} point: HIC15 ${R.fmtMetric('hic15', hc.value)}, deformation ${R.fmtMetric('max_deformation_m', R.metric(res, 'max_deformation_m'))} m, ${fmtUnit(res.scenario.vehicle_mass_kg, 'kg')} kg · ${designText(sc.design).replace(/\n/g, ', ')} · `,
				res.valid === false ? h('span', { class: 'badge bad' }, 'invalid') : '', ' ',
				h('a', { href: `#/run?id=${res.id}` }, 'open in Run'));
			pulseHead.dataset.hic = String(hc.value);
			timeChart(pulseBox, { yLabel: 'deceleration (g)', unit: 'g', height: 260, runs: [{ t_s: pl.t_s, curves: [
				{ label: 'vehicle', values: pl.vehicle_decel_g, color: ROLE.vehicle },
				{ label: 'occupant', values: pl.occupant_decel_g, color: ROLE.occupant, dash: [6, 3], hic: { t1_s: hc.t1_s, t2_s: hc.t2_s, label: `HIC15 ${R.fmtMetric('hic15', hc.value)}` } }] }] });
		} catch (e) {
			pulseHead.textContent = `cannot simulate this point: ${e.message}`;
		}
	}

	// The chosen point in every load case of the problem: the table reads
	// the API's figures (the point's "cases", each equal to crashpulse run
	// of its scenario); only the pulses, which a result does not keep, are
	// simulated, each case from its own scenario.
	async function pickCases(fr, pt, what) {
		const problem = fr.problem, cs = problem.load_cases;
		showCases(problem, fronts.pareto && fronts.pareto.result, { design: pt.design, cases: pt.cases || [], what });
		pulseHead.textContent = 'simulating every load case for its pulses…';
		try {
			const byName = Object.fromEntries((pt.cases || []).map(c => [c.name, c]));
			const res = await Promise.all(cs.map(c => api.simulate({ ...((byName[c.name] || {}).scenario || caseScenario(problem, pt.design, c)), pulse: true })));
			pulseHead.replaceChildren(`${what} point in ${cs.length} load cases · ${designText(pt.design).replace(/\n/g, ', ')}`);
			pulseHead.dataset.cases = String(cs.length);
			timeChart(pulseBox, { yLabel: 'deceleration (g)', unit: 'g', height: 260, runs: res.map((r, i) => {
				const pl = R.pulse(r), c = SERIES[i % SERIES.length];
				return { t_s: pl.t_s, curves: [{ label: `${cs[i].name} vehicle`, values: pl.vehicle_decel_g, color: c },
					{ label: `${cs[i].name} occupant`, values: pl.occupant_decel_g, color: c, dash: [6, 3] }] };
			}) });
		} catch (e) {
			pulseHead.textContent = `cannot simulate the pulses of this point (the table is the API's): ${e.message}`;
		}
	}

	// The load-case card: the cases of the problem, a point's metrics and
	// validity in each as the API reports them (the clicked point, else a
	// single-objective result's best), and an adaptive result's own
	// optimum per case with the gain of adapting.
	function showCases(problem, result, chosen) {
		const cs = (problem && problem.load_cases) || [];
		casesCard.hidden = !cs.length;
		if (!cs.length) { casesEl.replaceChildren(); return; }
		if (!chosen && result && result.best) chosen = { design: result.best.design, cases: result.best.cases || [], what: 'best' };
		const obj = readOver((problem.objectives || ['hic15'])[0]).metric.replace(/^-/, '');
		const ms = [...new Set([obj, 'hic15', 'max_deformation_m', 'peak_occupant_decel_g'])];
		const ad = result && result.adaptive;
		const byName = Object.fromEntries(((ad && ad.cases) || []).map(c => [c.name, c]));
		const mine = Object.fromEntries(((chosen && chosen.cases) || []).map(c => [c.name, c]));
		const head = [h('th', {}, 'case'), h('th', {}, 'speed and partner'),
			chosen ? [...ms.map(m => h('th', { dataset: { metric: m } }, `${R.metricShownLabel(m)}, ${chosen.what} design`)), h('th', {}, 'valid')] : '',
			ad ? [h('th', {}, `${ad.objective}: passive design`), h('th', {}, 'own optimum'), h('th', {}, 'gain of adapting'), h('th', {}, 'own design')] : '', h('th', {}, '')];
		const rows = cs.map(c => caseRow(problem, c, ms, chosen && (mine[c.name] || {}), ad && byName[c.name], chosen, ad));
		casesEl.replaceChildren(h('div', { class: 'table-wrap' }, h('table', { class: 'list', id: 'opt-cases-table', dataset: { point: chosen ? chosen.what : '' } }, h('thead', {}, h('tr', {}, head)), h('tbody', {}, rows))),
			h('div', { class: 'mnotes' }, `Objectives: ${(problem.objectives || []).map(objectiveName).join(', ')}.`,
				ad ? ` Passive design: ${designText(ad.passive_design).replace(/\n/g, ', ')}; a negative gain means the search found no better design for that case alone.` : ''));
	}

	// One case's row: the point's figures in it (pc: the API's entry of
	// that case, {} when it lacks one), the adaptive figures (a), a link
	// to plot it.  Numbers by unit, the exact ones in data-value.
	function caseRow(problem, c, ms, pc, a, chosen, ad) {
		const obU = m => R.fmtMetric(readOver(ad.objective).metric.replace(/^-/, ''), m);
		const sc = (pc && pc.scenario) || caseScenario(problem, chosen ? chosen.design : (ad ? ad.passive_design : {}), c);
		const val = (pc && pc.metrics) || {};
		return h('tr', { dataset: { case: c.name } }, h('td', {}, c.name), h('td', {}, `${fmtUnit(c.speed_kmh, 'km/h')} km/h ${R.loadCaseLabel(c.load_case) || 'into the rigid wall'}`),
			pc ? [...ms.map(m => h('td', { class: 'num', dataset: { metric: m, value: String(typeof val[m] === 'number' ? val[m] : null) } }, R.fmtMetric(m, typeof val[m] === 'number' ? val[m] : null))),
				h('td', { dataset: { key: 'valid', value: String(pc.valid) } }, pc.valid === false ? h('span', { class: 'badge bad' }, 'invalid') : pc.valid === true ? 'yes' : '–')] : '',
			ad ? [h('td', { class: 'num', dataset: { key: 'passive', value: String(a && a.passive) } }, obU(a && a.passive)), h('td', { class: 'num', dataset: { key: 'own', value: String(a && a.own) } }, obU(a && a.own)),
				h('td', { class: 'num', dataset: { key: 'gain', value: String(a && a.gain) } }, obU(a && a.gain)), h('td', { class: 'design' }, a ? designText(a.design).replace(/\n/g, ', ') : '–')] : '',
			h('td', {}, h('a', { href: runHref(sc) }, 'plot')));
	}

	function showStats() {
		const parts = [];
		for (const [k, fr] of Object.entries(fronts)) {
			if (!fr || !fr.result) continue;
			const r = fr.result;
			const pts = r.front || (r.best ? [r.best] : []);
			if (pts.every(untrusted))
				parts.push(h('div', { class: 'banner bad', role: 'alert', id: `opt-banner-${k}` },
					`${k === 'pareto' ? 'Pareto' : 'anti-Pareto'}: no feasible, valid design was found — every design tried breaks a constraint or fails the simulation's checks.`));
			// reference_point is an object keyed by objective name ('hic15', '-x' when maximised; api/optimization_encode.c)
			const ref = r.reference_point && typeof r.reference_point === 'object' ? ` (reference point ${Object.entries(r.reference_point).map(([o, v]) => `${o} = ${num(o, v)}`).join(', ')})` : '';
			parts.push(h('div', {}, h('b', {}, k === 'pareto' ? 'Pareto: ' : 'anti-Pareto: '),
				`${(r.front || []).length} point${(r.front || []).length === 1 ? '' : 's'}`, r.hypervolume != null ? h('span', { class: 'hv' }, ` · hypervolume ${fmt(r.hypervolume)}${ref}`) : '',
				r.evaluations != null ? ` · ${r.evaluations} evaluations` : '', r.wall_s != null ? ` · ${fmtUnit(r.wall_s, '1')} s` : '',
				fr.id ? [' · ', h('a', { href: `/api/v1/jobs/${fr.id}/result.csv` }, 'CSV'), ' ', h('a', { href: `/api/v1/jobs/${fr.id}`, target: '_blank' }, 'JSON')] : ''));
		}
		stats.replaceChildren(...parts);
	}

	const running = new Set();   // job ids being followed
	const cancelBtn = h('button', { type: 'button', id: 'opt-cancel', hidden: true, onclick: async () => {
		for (const id of running) { try { await api.cancel(id); } catch { /* already over */ } }
	} }, 'Cancel');

	async function start(problem, ids) {
		if (busy) return;
		busy = true;
		cancelBtn.hidden = false;
		clearErrors(form);
		fronts = { pareto: null, anti: null };
		const hashQ = {};
		const one = async (key, bar, pr, id) => {
			try {
				if (id) running.add(id);
				const r = id ? { id, result: await follow(id, bar, { signal }) }
					: await runJob('optimizations', pr, bar, { signal, onSubmitted: jid => { running.add(jid); hashQ[key === 'pareto' ? 'job' : 'anti'] = jid; setHash('optimise', hashQ); } });
				// a restored job keeps its own problem (mass, parameters)
				const job = id ? await api.job(id).catch(() => null) : null;
				fronts[key] = { problem: (job && job.problem) || pr, result: r.result, id: r.id };
				draw();
				showStats();
				if (key === 'pareto') showCases(fronts.pareto.problem, fronts.pareto.result, null);
			} catch (e) {
				if (!signal.stop && !e.cancelled) showError(form, e);
				if (!signal.stop && !e.reported) bar.set(0, 'failed', `not started: ${e.message}`);
			}
		};
		const jobs = [one('pareto', barP, problem, ids && ids.job)];
		if (antiCb.checked || (ids && ids.anti)) jobs.push(one('anti', barA, { ...problem, front: 'anti-pareto' }, ids && ids.anti));
		else barA.set(0, 'idle', 'not requested');
		await Promise.all(jobs);
		running.clear();
		cancelBtn.hidden = true;
		busy = false;
	}

	(async () => {
		try { models = await api.models(); } catch (e) { form.append(h('div', { class: 'form-error' }, e.message)); return; }
		const { params } = parseHash();
		let values = {};
		const ids = { job: params.get('job'), anti: params.get('anti') };
		if (ids.job) {
			try {
				const job = await api.job(ids.job);
				values = job.problem;
			} catch (e) { ids.job = null; }
		}
		model = models.find(m => m.id === (values.model || params.get('model'))) || models.find(m => m.id === 'eidv') || models.find(m => m.design.length);
		form.append(h('h2', {}, 'Optimisation problem'), fields,
			h('label', { class: 'inline' }, antiCb, ' also map the anti-Pareto front'),
			h('div', { class: 'buttons' }, h('button', { type: 'submit', class: 'primary', id: 'opt-start' }, 'Start'), cancelBtn));
		build(values);
		form.addEventListener('submit', e => { e.preventDefault(); start(read()); });
		if (ids.job) start(read(), ids);
	})();

	return { unmount() { signal.stop = true; destroy(pulseBox); } };
}
