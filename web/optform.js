// optform.js - the parts of an optimisation problem form shared by the
// Optimise and Speeds views: model, variables with bounds, objectives,
// constraints, algorithm settings; and reading the result's points.
import { h, fmtUnit, shortNum } from './ui.js';
import * as R from './result.js';
import { loadCasePicker, fromCanonical } from './loadcase.js';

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
	// an objective or constraint as {metric ('-x' maximised), over:
	// 'max' | 'mean' | a case's name}, from any of the API's forms
	const objs = (v.objectives || ['hic15', 'max_deformation_m']).map(readOver);
	const objSel = (i, cur) => h('select', { dataset: { field: `objectives.${i}` }, class: 'obj' },
		i === 1 ? h('option', { value: '' }, '— none —') : null,
		R.namedMetrics().flatMap(m => [h('option', { value: m, selected: cur === m }, `min ${m}`), h('option', { value: `-${m}`, selected: cur === `-${m}` }, `max ${m}`)]));
	const cons = {}, consOver = {};
	for (const c of v.constraints || []) { const o = readOver(c); cons[o.metric] = c.max; consOver[o.metric] = o.over; }
	const algos = opts.single ? ['hybrid', 'sqp', 'ga', 'de', 'weighted', 'nsga2'] : ['nsga2', 'ga', 'de', 'sqp', 'hybrid', 'weighted'];
	const algo = h('select', { dataset: { field: 'algorithm' }, id: 'opt-algorithm' }, algos.map(a => h('option', { value: a, selected: a === (v.algorithm || algos[0]) }, a)));
	// the load cases (Optimise) or the one partner at every speed (Speeds:
	// the API takes load_cases without speeds_kmh only)
	const overs = [];
	const speedNote = h('div', { class: 'range-hint', id: 'opt-speed-note', hidden: true }, 'with load cases each case runs at its own speed');
	const cases = opts.speeds ? null : casesFieldset(models, v, () => {
		overs.forEach(o => o.refresh());
		speedNote.hidden = !cases || !cases.names().length;
	});
	const partner = opts.speeds ? loadCasePicker(models, fromCanonical(v.load_case, models), { id: 'speeds-lc', speed: v.speed_kmh }) : null;
	const over = (field, cur) => { const o = overSelect(field, cur, cases); overs.push(o); return o.el; };

	box.replaceChildren(
		h('div', { class: 'form-error', role: 'alert', hidden: true }),
		h('div', { class: 'field' }, h('label', {}, 'Model'),
			h('select', { dataset: { field: 'model' }, class: 'model-select' }, models.filter(m => m.design.length).map(m => h('option', { value: m.id, selected: m.id === model.id, title: m.title || '' }, m.id))),
			h('div', { class: 'range-hint' }, model.title || '')),
		opts.speeds
			? h('div', { class: 'field' }, h('label', {}, 'Speeds', h('span', { class: 'unit' }, 'km/h, comma-separated')),
				h('input', { type: 'text', dataset: { field: 'speeds_kmh' }, id: 'opt-speeds', value: (v.speeds_kmh || [35, 40, 45, 50, 56, 60, 64, 70, 80]).join(', ') }))
			: h('div', { class: 'field' }, h('label', {}, 'Impact speed', h('span', { class: 'unit' }, 'km/h')), numInput('speed_kmh', v.speed_kmh ?? 50, { id: 'opt-speed' }), speedNote),
		h('div', { class: 'field' }, h('label', { title: 'the car\'s own mass; the model is scaled to it' }, 'Vehicle mass', h('span', { class: 'unit' }, 'kg')),
			numInput('vehicle_mass_kg', shortNum(v.vehicle_mass_kg ?? model.vehicle_mass_kg), { id: 'opt-mass' })),
		h('fieldset', { class: 'field' }, h('legend', {}, 'Variables (design factors)'),
			h('table', { class: 'vars', dataset: { field: 'variables' } }, h('thead', {}, h('tr', {}, h('th', {}, 'vary'), h('th', {}, 'min'), h('th', {}, 'max'), h('th', {}, 'else fixed at'))), h('tbody', {}, varRows))),
		h('fieldset', {}, h('legend', {}, 'Objectives'),
			[0, 1].map(i => h('div', { class: 'field' }, h('div', { class: 'over-row' }, objSel(i, objs[i] ? objs[i].metric : ''), over(`objectives.${i}.over`, objs[i] && objs[i].over))))),
		h('fieldset', {}, h('legend', {}, 'Constraints (optional)'),
			['hic15', 'max_deformation_m'].map(m => h('div', { class: 'field' }, h('label', {}, `${R.metricTitle(m)} at most`, R.metricUnit(m) && h('span', { class: 'unit' }, R.metricUnit(m))),
				h('div', { class: 'over-row' }, numInput(`constraints.${m}`, cons[m], { placeholder: 'none' }), over(`constraints.${m}.over`, consOver[m]))))),
		cases ? cases.el : h('fieldset', { id: 'speeds-loadcase' }, h('legend', {}, 'Load case'), partner.el,
			h('div', { class: 'range-hint' }, 'the same partner at every speed (the partner\'s own speed stays as set)')),
		h('fieldset', {}, h('legend', {}, 'Algorithm'),
			h('div', { class: 'field' }, algo),
			h('div', { class: 'grid3' },
				h('div', { class: 'field' }, h('label', {}, 'Population'), numInput('population', v.population ?? (opts.single ? 40 : 60), { id: 'opt-pop' })),
				h('div', { class: 'field' }, h('label', {}, 'Generations'), numInput('generations', v.generations ?? (opts.single ? 30 : 40), { id: 'opt-gen' })),
				h('div', { class: 'field' }, h('label', {}, 'Seed'), numInput('seed', v.seed ?? 1, { id: 'opt-seed' })))));

	return () => readProblem(box, model, opts, cases, partner);
}

// The problem the form of problemFields describes (numbers as typed).
function readProblem(box, model, opts, cases, partner) {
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
	const lcs = cases ? cases.read() : [];
	if (lcs.length) p.load_cases = lcs;
	const lc = partner && partner.read();
	if (lc) p.load_case = lc;
	const overOf = f => (lcs.length ? q(f).value : '');
	p.objectives = [0, 1].map(i => [q(`objectives.${i}`).value, overOf(`objectives.${i}.over`)]).filter(([m]) => m).map(([m, o]) => writeOver(m, o));
	if (lcs.length && box.querySelector('#opt-adaptive').checked) p.adaptive = true;
	const cons = readConstraints(q, overOf);
	if (cons.length) p.constraints = cons;
	for (const k of ['population', 'generations', 'seed']) p[k] = num(q(k));
	return p;
}

// The HIC15 and deformation limits, each over the cases as its select
// says.
function readConstraints(q, overOf) {
	const cons = [];
	for (const m of ['hic15', 'max_deformation_m']) {
		const el = q(`constraints.${m}`);
		delete el.dataset.alias;
		// the API names a constraint by its index in the list sent
		if (el.value.trim() === '') continue;
		let v = num(el);
		// a length limit typed in mm (550 for 0.55 m): no crash
		// deforms 5 m, so it is read as mm, converted, and said
		const row = el.closest('.field');
		const note = row.querySelector('.unit-note');
		if (note) note.remove();
		if (R.metricUnit(m) === 'm' && typeof v === 'number' && v > 5) {
			const mm = v;
			v = mm / 1000;
			el.value = String(v);
			row.append(h('div', { class: 'range-hint unit-note', role: 'status' }, `${fmtUnit(mm, 'mm')} read as mm: ${fmtUnit(v, 'm')} m (the limit is in m)`));
		}
		el.dataset.alias = `constraints.${cons.length}`;
		const o = writeOver(m, overOf(`constraints.${m}.over`));
		cons.push(typeof o === 'string' ? { metric: o, max: v } : { ...o, max: v });
	}
	return cons;
}

// An objective or constraint of any form the API takes or gives back
// ('hic15', '-x', 'hic15@FW56', {metric, over}) as {metric, over}.
export function readOver(o) {
	const raw = typeof o === 'string' ? o : (o && o.metric) || '';
	const at = raw.indexOf('@');
	if (at >= 0) return { metric: raw.slice(0, at), over: raw.slice(at + 1) };
	return { metric: raw, over: (o && o.over) || 'max' };
}

// The objective to send: a case's ('hic15@FW56'), aggregated ({metric,
// over}), or the plain name without load cases.
function writeOver(metric, over) {
	if (!over) return metric;
	if (over === 'max' || over === 'mean') return { metric, over };
	return `${metric}@${over}`;
}

// "over the load cases": the worst case, the mean, or one case; hidden
// while the problem has no load cases.
function overSelect(field, cur, cases) {
	const el = h('select', { dataset: { field }, class: 'over', 'aria-label': 'over the load cases' });
	let want = cur || 'max';
	function refresh() {
		const names = cases ? cases.names() : [];
		if (el.value) want = el.value;
		el.replaceChildren(h('option', { value: 'max' }, 'worst case'), h('option', { value: 'mean' }, 'mean of the cases'),
			...names.map(n => h('option', { value: n }, `in ${n}`)));
		el.value = [...el.options].some(o => o.value === want) ? want : 'max';
		el.hidden = !names.length;
	}
	refresh();
	return { el, refresh };
}

// The example set of docs/load_cases.md: FW56, a 1.6x heavier bl head-on,
// the MPDB and the ODB (1-D overlap).
const EXAMPLE_CASES = [
	{ name: 'FW56', speed_kmh: 56 },
	{ name: 'VTV1.6', speed_kmh: 56, load_case: { type: 'vehicle', speed_kmh: 56, partner: { model: 'bl', vehicle_mass_kg: 2400 } } },
	{ name: 'MPDB', speed_kmh: 50, load_case: { type: 'moving_barrier', mass_kg: 1400, speed_kmh: 50, face: 'mpdb', overlap: 0.5 } },
	{ name: 'ODB', speed_kmh: 64, load_case: { type: 'deformable_barrier', face: 'odb', overlap: 0.4 } },
];

// The problem's load cases: a list of {name, speed, partner}, each with
// its picker; onChange when the names change.  {el, read, names}.
function casesFieldset(models, v, onChange) {
	const list = h('div', { class: 'lc-cases', id: 'opt-cases' });
	let rows = [];
	const adaptive = h('input', { type: 'checkbox', id: 'opt-adaptive', checked: !!v.adaptive, dataset: { field: 'adaptive' } });
	const adaptiveRow = h('label', { class: 'inline', title: 'also solve each case alone: its own optimum and what adapting gains there (one objective)' }, adaptive, ' adaptive: each case\'s own optimum too');
	function add(c) {
		const i = rows.length;
		// a case's own error ('load_cases[1]': a duplicate name) at its name
		const name = h('input', { type: 'text', dataset: { field: `load_cases.${i}.name`, alias: `load_cases.${i}` }, value: c.name, 'aria-label': 'case name' });
		const speed = numInput(`load_cases.${i}.speed_kmh`, c.speed_kmh ?? 56, { 'aria-label': 'case speed' });
		const pick = loadCasePicker(models, fromCanonical(c.load_case, models), { prefix: `load_cases.${i}.load_case`, id: `opt-case-${i}`, speed: c.speed_kmh });
		const row = { name, speed, pick };
		name.addEventListener('change', onChange);
		row.el = h('div', { class: 'lc-case' }, h('div', { class: 'lc-case-head' },
			h('div', { class: 'field' }, h('label', {}, 'Case'), name),
			h('div', { class: 'field' }, h('label', {}, 'Speed', h('span', { class: 'unit' }, 'km/h')), speed),
			h('button', { type: 'button', class: 'ghost x', title: 'remove this case', onclick: () => { keep(rows.filter(r => r !== row)); } }, '×')), pick.el);
		rows.push(row);
	}
	// rebuild from what the rows say (indices follow the list sent)
	function keep(cs) {
		const vals = cs.map(readRow);
		rows = [];
		vals.forEach(add);
		draw();
	}
	function readRow(r) {
		const c = { name: r.name.value.trim(), speed_kmh: num(r.speed) };
		const lc = r.pick.read();
		if (lc) c.load_case = lc;
		return c;
	}
	function draw() {
		list.replaceChildren(...rows.map(r => r.el));
		adaptiveRow.hidden = !rows.length;
		onChange();
	}
	(v.load_cases || []).forEach(add);
	const el = h('fieldset', { id: 'opt-loadcases' }, h('legend', {}, 'Load cases (optional)'),
		h('div', { class: 'range-hint' }, 'one design judged across crashes; objectives and limits read the worst case, the mean, or one case. Overlap: 1-D engagement, no yaw'),
		list,
		h('div', { class: 'buttons' },
			h('button', { type: 'button', id: 'opt-add-case', onclick: () => { add({ name: `case${rows.length + 1}`, speed_kmh: 56 }); draw(); } }, 'Add case'),
			h('button', { type: 'button', id: 'opt-example-cases', title: 'FW56, VTV1.6, MPDB and ODB as in the documentation', onclick: () => { rows = []; EXAMPLE_CASES.forEach(add); draw(); } }, 'Example set')),
		adaptiveRow);
	adaptiveRow.hidden = !rows.length;
	list.replaceChildren(...rows.map(r => r.el));
	queueMicrotask(onChange);
	return { el, read: () => rows.map(readRow), names: () => rows.map(r => r.name.value.trim()).filter(Boolean) };
}

// A metric value from a point {design, metrics} by objective name.
export function objValue(pt, obj) {
	const name = readOver(obj).metric.replace(/^-/, '');
	const v = pt.metrics ? pt.metrics[name] : pt[name];
	return typeof v === 'object' && v ? v.value : v;
}

// A design for reading: its factors by unit (every model's design
// factors are plain numbers, unit "1": 3 significant digits).
export function designText(d) {
	return Object.entries(d || {}).map(([k, v]) => `${k} = ${fmtUnit(v, '1')}`).join('\n');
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
const SCENARIO_KEYS = ['model', 'speed_kmh', 'vehicle_mass_kg', 'scale_with_mass', 'params', 'end_time_s', 'sample_rate_hz', 'target', 'vehicle', 'load_case', 'structure'];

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

// The scenario of a design in one load case of a problem ({name,
// speed_kmh, load_case}): the problem's scenario at the case's speed
// against its partner.
export function caseScenario(problem, design, lc) {
	const sc = pointScenario(problem, { design });
	delete sc.load_case;
	sc.speed_kmh = lc.speed_kmh;
	if (lc.load_case) sc.load_case = lc.load_case;
	return sc;
}

// The Run view's address of a scenario (its design, parameters, partner).
export function runHref(sc) {
	const q = new URLSearchParams({ model: sc.model, speed_kmh: sc.speed_kmh, ...(sc.design || {}) });
	if (sc.vehicle_mass_kg != null) q.set('vehicle_mass_kg', sc.vehicle_mass_kg);
	for (const [k, v] of Object.entries(sc.params || {})) q.set(`p.${k}`, v);
	if (sc.load_case) q.set('lc', JSON.stringify(sc.load_case));
	if (sc.structure) q.set('st', JSON.stringify(sc.structure));
	return `#/run?${q}`;
}

// The objective's name for people: 'hic15 (worst case)', 'hic15 in FW56'.
export function objectiveName(o) {
	const r = readOver(o);
	if (typeof o === 'string' && !o.includes('@')) return r.metric;
	return r.over === 'max' ? `${r.metric} (worst case)` : r.over === 'mean' ? `${r.metric} (mean)` : `${r.metric} in ${r.over}`;
}
