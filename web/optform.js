// optform.js - the parts of an optimisation problem form shared by the
// Optimise and Speeds views: model, variables with bounds, objectives,
// constraints, algorithm settings; and reading the result's points.
import { h, fmt, shortNum } from './ui.js';
import * as R from './result.js';

// Variable ranges of the source paper where it gives them; the model's
// own design range otherwise.
const PRESETS = {
	eidv: { lambda1: [0.1, 0.3], lambda2: [0.1, 0.3], mu1: [0.1, 2.0], mu2: [0.1, 5.0] },
	evis: { lambda2: [0.1, 0.3], mu1: [0.1, 2.0], mu2: [0.1, 5.0] },
	iv: { lambda1: [0.1, 0.8], mu1: [0.1, 5.0] },
	kamal_eidv: { lambda1: [0.1, 0.3], lambda2: [0.1, 0.3], mu1: [0.1, 2.0], mu2: [0.1, 5.0] },
	kamal_iv: { lambda1: [0.1, 0.8], mu1: [0.1, 5.0] },
};


function num(el) {
	const v = el.value.trim();
	const n = Number(v);
	return v !== '' && Number.isFinite(n) ? n : v;
}

function numInput(field, value, extra) {
	return h('input', { type: 'number', step: 'any', class: 'num', dataset: { field }, value: value == null ? '' : String(value), ...extra });
}

// Build the common fields into `box` for `model`; returns read() giving
// the problem object.  opts: {speeds: true} for the per-speed form,
// values: a problem to show (from the URL or a job).
export function problemFields(box, models, model, opts, values) {
	const v = values || {};
	const vars = v.variables || PRESETS[model.id] || Object.fromEntries(model.design.map(p => [p.name, [p.min, p.max]]));
	const fixed = v.design || {};
	const varRows = model.design.map(p => {
		const on = !!vars[p.name];
		const [lo, hi] = vars[p.name] || PRESETS[model.id]?.[p.name] || [p.min, p.max];
		const cb = h('input', { type: 'checkbox', checked: on, dataset: { var: p.name } });
		const loI = numInput(`variables.${p.name}`, lo), hiI = numInput(`variables.${p.name}.1`, hi);
		const fixI = numInput(`design.${p.name}`, fixed[p.name] ?? p.default);
		const sync = () => { loI.disabled = hiI.disabled = !cb.checked; fixI.disabled = cb.checked; };
		cb.addEventListener('change', sync);
		sync();
		return h('tr', { class: 'field' },
			h('td', {}, h('label', { class: 'inline', title: p.doc }, cb, ' ', p.name)),
			h('td', {}, loI), h('td', {}, hiI), h('td', {}, fixI));
	});
	const objs = (v.objectives || ['hic15', 'max_deformation_m']);
	const objSel = (i, cur) => h('select', { dataset: { field: `objectives.${i}` }, class: 'obj' },
		i === 1 ? h('option', { value: '' }, '— none —') : null,
		R.namedMetrics().flatMap(m => [h('option', { value: m, selected: cur === m }, `min ${m}`), h('option', { value: `-${m}`, selected: cur === `-${m}` }, `max ${m}`)]));
	const cons = {};
	for (const c of v.constraints || []) cons[c.metric] = c.max;
	const algos = opts.single ? ['hybrid', 'sqp', 'ga', 'weighted', 'nsga2'] : ['nsga2', 'ga', 'sqp', 'hybrid', 'weighted'];
	const algo = h('select', { dataset: { field: 'algorithm' }, id: 'opt-algorithm' }, algos.map(a => h('option', { value: a, selected: a === (v.algorithm || algos[0]) }, a)));

	box.replaceChildren(
		h('div', { class: 'form-error', role: 'alert', hidden: true }),
		h('div', { class: 'field' }, h('label', {}, 'Model'),
			h('select', { dataset: { field: 'model' }, class: 'model-select' }, models.filter(m => m.design.length).map(m => h('option', { value: m.id, selected: m.id === model.id, title: m.title || '' }, m.id))),
			h('div', { class: 'range-hint' }, model.title || '')),
		opts.speeds
			? h('div', { class: 'field' }, h('label', {}, 'Speeds', h('span', { class: 'unit' }, 'km/h, comma-separated')),
				h('input', { type: 'text', dataset: { field: 'speeds_kmh' }, id: 'opt-speeds', value: (v.speeds_kmh || [35, 40, 45, 50, 56, 60, 64, 70, 80]).join(', ') }))
			: h('div', { class: 'field' }, h('label', {}, 'Impact speed', h('span', { class: 'unit' }, 'km/h')), numInput('speed_kmh', v.speed_kmh ?? 50, { id: 'opt-speed' })),
		h('div', { class: 'field' }, h('label', { title: 'the car\'s own mass; the model is scaled to it' }, 'Vehicle mass', h('span', { class: 'unit' }, 'kg')),
			numInput('vehicle_mass_kg', shortNum(v.vehicle_mass_kg ?? model.vehicle_mass_kg), { id: 'opt-mass' })),
		h('fieldset', { class: 'field' }, h('legend', {}, 'Variables (design factors)'),
			h('table', { class: 'vars', dataset: { field: 'variables' } }, h('thead', {}, h('tr', {}, h('th', {}, 'vary'), h('th', {}, 'min'), h('th', {}, 'max'), h('th', {}, 'else fixed at'))), h('tbody', {}, varRows))),
		h('fieldset', {}, h('legend', {}, 'Objectives'),
			h('div', { class: 'field' }, objSel(0, objs[0])),
			h('div', { class: 'field' }, objSel(1, objs[1] ?? ''))),
		h('fieldset', {}, h('legend', {}, 'Constraints (optional)'),
			['hic15', 'max_deformation_m'].map(m => h('div', { class: 'field' }, h('label', {}, `${R.metricTitle(m)} at most`, R.metricUnit(m) && h('span', { class: 'unit' }, R.metricUnit(m))),
				numInput(`constraints.${m}`, cons[m], { placeholder: 'none' })))),
		h('fieldset', {}, h('legend', {}, 'Algorithm'),
			h('div', { class: 'field' }, algo),
			h('div', { class: 'grid3' },
				h('div', { class: 'field' }, h('label', {}, 'Population'), numInput('population', v.population ?? (opts.single ? 40 : 60), { id: 'opt-pop' })),
				h('div', { class: 'field' }, h('label', {}, 'Generations'), numInput('generations', v.generations ?? (opts.single ? 30 : 40), { id: 'opt-gen' })),
				h('div', { class: 'field' }, h('label', {}, 'Seed'), numInput('seed', v.seed ?? 1, { id: 'opt-seed' })))));

	return function read() {
		const q = f => box.querySelector(`[data-field="${f}"]`);
		const p = { model: model.id, algorithm: q('algorithm').value };
		if (opts.speeds) {
			const raw = q('speeds_kmh').value.split(/[\s,;]+/).filter(Boolean);
			p.speeds_kmh = raw.map(s => (Number.isFinite(Number(s)) ? Number(s) : s));
			p.speed_kmh = typeof p.speeds_kmh[0] === 'number' ? p.speeds_kmh[0] : 50;
		} else {
			p.speed_kmh = num(q('speed_kmh'));
		}
		// the model's own mass is left out, so a problem without one keeps
		// its id
		const mass = num(q('vehicle_mass_kg'));
		if (mass !== '' && mass !== model.vehicle_mass_kg) p.vehicle_mass_kg = mass;
		p.variables = {};
		const design = {};
		for (const f of model.design) {
			const on = box.querySelector(`[data-var="${f.name}"]`).checked;
			if (on) p.variables[f.name] = [num(q(`variables.${f.name}`)), num(q(`variables.${f.name}.1`))];
			else design[f.name] = num(q(`design.${f.name}`));
		}
		if (Object.keys(design).length) p.design = design;
		p.objectives = [q('objectives.0').value, q('objectives.1').value].filter(Boolean);
		const cons = [];
		for (const m of ['hic15', 'max_deformation_m']) {
			const el = q(`constraints.${m}`);
			delete el.dataset.alias;
			// the API names a constraint by its index in the list sent
			if (el.value.trim() === '') continue;
			let v = num(el);
			// a length limit typed in mm (550 for 0.55 m): no crash
			// deforms 5 m, so it is read as mm, converted, and said
			const note = el.parentElement.querySelector('.unit-note');
			if (note) note.remove();
			if (R.metricUnit(m) === 'm' && typeof v === 'number' && v > 5) {
				const mm = v;
				v = mm / 1000;
				el.value = String(v);
				el.after(h('div', { class: 'range-hint unit-note', role: 'status' }, `${fmt(mm)} read as mm: ${fmt(v)} m (the limit is in m)`));
			}
			el.dataset.alias = `constraints.${cons.length}`;
			cons.push({ metric: m, max: v });
		}
		if (cons.length) p.constraints = cons;
		for (const k of ['population', 'generations', 'seed']) p[k] = num(q(k));
		return p;
	};
}

// A metric value from a point {design, metrics} by objective name.
export function objValue(pt, obj) {
	const name = obj.replace(/^-/, '');
	const v = pt.metrics ? pt.metrics[name] : pt[name];
	return typeof v === 'object' && v ? v.value : v;
}

export function designText(d) {
	return Object.entries(d || {}).map(([k, v]) => `${k} = ${fmt(v, 4)}`).join('\n');
}

// The optimum-per-speed entries of a result with speeds_kmh
// (api/optimization_encode.c: {"speeds": [{speed_kmh, best, evaluations,
// ...}]}, a front instead of best for several objectives):
// [{speed_kmh, design, metrics, best, front?}]
export function perSpeed(result) {
	if (!result || !result.speeds) return [];
	return result.speeds.map(sp => {
		const best = sp.best || sp.front[0];
		return { speed_kmh: sp.speed_kmh, design: best.design, metrics: best.metrics, best, front: sp.front };
	}).sort((a, b) => a.speed_kmh - b.speed_kmh);
}

// What a job's problem says of the scenario (everything an optimisation
// adds is left out): a clicked point is simulated with the job's own
// mass, parameters and timing, not the form's.
const SCENARIO_KEYS = ['model', 'speed_kmh', 'vehicle_mass_kg', 'scale_with_mass', 'params', 'end_time_s', 'sample_rate_hz', 'target', 'vehicle'];

// The scenario of a result point: its own canonical scenario when the
// result carries one, else the problem's scenario fields with the point's
// design (and speed, for a per-speed result).
export function pointScenario(problem, pt, speed) {
	if (pt && pt.scenario && pt.scenario.model) return { ...pt.scenario };
	const sc = {};
	for (const k of SCENARIO_KEYS) if (problem[k] !== undefined) sc[k] = problem[k];
	if (speed != null) sc.speed_kmh = speed;
	sc.design = { ...(problem.design || {}), ...((pt && pt.design) || {}) };
	return sc;
}

// A point an engineer must not trust: infeasible (a constraint broken)
// or invalid (the simulation's own checks failed).
export function untrusted(pt) {
	return !!pt && (pt.feasible === false || pt.valid === false);
}
