// loadcase.js - the collision partner of a scenario (docs/load_cases.md):
// the picker the Run, Optimise and Speeds forms share (rigid wall, moving
// barrier, deformable barrier, a partner vehicle; the overlap), and the
// collision figures and the partner's metrics of a result.
import { h, fmtUnit, unitShown, shortNum } from './ui.js';
import * as R from './result.js';

export const TYPES = [
	['rigid_barrier', 'rigid wall (full width)'],
	['moving_barrier', 'moving barrier (trolley)'],
	['deformable_barrier', 'deformable barrier (fixed wall, crushable face)'],
	['vehicle', 'vehicle (head-on)'],
];
// said wherever an overlap is entered or shown
export const OVERLAP_NOTE = '1-D engagement, no yaw';

function value(el) {
	const v = el.value.trim();
	const n = Number(v);
	return v !== '' && Number.isFinite(n) ? n : v;
}

function numField(field, label, unit, val, hint, id) {
	return h('div', { class: 'field' }, h('label', {}, label, unit && h('span', { class: 'unit' }, unit)),
		h('input', { type: 'number', step: 'any', class: 'num', dataset: { field }, id: id || null, value: val == null ? '' : String(shortNum(val)) }),
		hint && h('div', { class: 'range-hint' }, hint));
}

// "0 – 120 km/h" from GET /api/v1/models' scenario_fields, '' when the
// field's doc names no range.
function rangeHint(name, doc) {
	const r = R.scenarioRange(name);
	const span = r ? `${fmtUnit(r.min, r.unit)} – ${fmtUnit(r.max, r.unit)}${r.unit ? ' ' + r.unit : ''}` : '';
	return [span, doc].filter(Boolean).join(' · ');
}

// The defaults a newly picked type starts from (the Euro NCAP MPDB
// trolley, the ODB face, a partner car of the same speed).
function defaults(type, models, speed) {
	if (type === 'moving_barrier') return { type, mass_kg: 1400, speed_kmh: 50, face: 'mpdb' };
	if (type === 'deformable_barrier') return { type, face: 'odb' };
	if (type === 'vehicle') {
		const m = models.find(x => x.id === 'bl') || models[0];
		return { type, speed_kmh: speed ?? 56, partner: { model: m.id, vehicle_mass_kg: m.vehicle_mass_kg } };
	}
	return { type: 'rigid_barrier' };
}

// The picker of load case lc (a scenario's load_case; undefined: the
// rigid wall) for models.  prefix names the inputs as the API names its
// fields ('load_case', 'load_cases.1.load_case'), so an error lands at
// its input.  Returns {el, read}: read() is the load_case to send, or
// undefined for the rigid wall (the default, left out so ids stay).
export function loadCasePicker(models, lc, { prefix = 'load_case', id = 'lc', speed } = {}) {
	let cur = lc && lc.type ? lc : { type: 'rigid_barrier' };
	const custom = cur.face && R.faceName(cur.face) === 'custom' ? cur.face : null;
	const f = k => `${prefix}.${k}`;
	const typeSel = h('select', { dataset: { field: f('type') }, id: `${id}-type`, 'aria-label': 'collision partner' },
		TYPES.map(([v, t]) => h('option', { value: v, selected: v === cur.type }, t)));
	const body = h('div', { class: 'lc-body' });
	const el = h('div', { class: 'loadcase', id }, h('div', { class: 'field' }, h('label', {}, 'Collision partner'), typeSel), body);
	typeSel.addEventListener('change', () => { cur = defaults(typeSel.value, models, speed); build(); });

	function faceSel(required) {
		const name = R.faceName(cur.face);
		const opts = [required ? null : h('option', { value: '' }, 'none (rigid front)'),
			...R.faces().map(p => h('option', { value: p.name, selected: p.name === name, title: p.doc }, `${p.name} (${fmtUnit(p.mass_kg, 'kg')} kg face)`)),
			custom ? h('option', { value: 'custom', selected: name === 'custom' }, 'custom curve (as loaded)') : null];
		const doc = R.faces().find(p => p.name === name);
		const hint = h('div', { class: 'range-hint lc-face-doc' }, doc ? doc.doc : '');
		const sel = h('select', { dataset: { field: f('face') }, id: `${id}-face` }, opts);
		sel.addEventListener('change', () => { const d = R.faces().find(p => p.name === sel.value); hint.textContent = d ? d.doc : ''; });
		return h('div', { class: 'field' }, h('label', {}, 'Face', h('span', { class: 'unit' }, 'crushable honeycomb, plastic unloading')), sel, hint);
	}

	function partnerFields() {
		const p = cur.partner || {};
		const pm = models.find(m => m.id === p.model) || models[0];
		const sel = h('select', { dataset: { field: f('partner.model') }, id: `${id}-partner-model` },
			models.map(m => h('option', { value: m.id, selected: m.id === pm.id, title: m.title || '' }, m.id)));
		sel.addEventListener('change', () => {
			const m = models.find(x => x.id === sel.value);
			cur = { ...read(), partner: { model: m.id, vehicle_mass_kg: m.vehicle_mass_kg } };
			build();
		});
		const design = pm.design.map(d => numField(f(`partner.design.${d.name}`), d.label || d.name, d.unit && d.unit !== '1' ? d.unit : '',
			(p.design || {})[d.name] ?? d.default, `${fmtUnit(d.min, d.unit)} – ${fmtUnit(d.max, d.unit)}`));
		return [h('div', { class: 'field' }, h('label', {}, 'Partner model'), sel, h('div', { class: 'range-hint' }, pm.title || '')),
			numField(f('partner.vehicle_mass_kg'), 'Partner mass', 'kg', p.vehicle_mass_kg ?? pm.vehicle_mass_kg, rangeHint('vehicle_mass_kg', 'the model is scaled to it'), `${id}-partner-mass`),
			numField(f('speed_kmh'), 'Partner speed', 'km/h', cur.speed_kmh ?? 0, rangeHint('speed_kmh', 'toward the vehicle'), `${id}-speed`),
			design.length ? h('details', { class: 'lc-design' }, h('summary', {}, `Partner design (${pm.design.length})`), design) : ''];
	}

	function build() {
		const t = cur.type;
		const parts = [];
		if (t === 'moving_barrier')
			parts.push(numField(f('mass_kg'), 'Trolley mass', 'kg', cur.mass_kg, 'more than 0, at most 1e8 kg; the MPDB trolley is 1400 kg', `${id}-mass`),
				numField(f('speed_kmh'), 'Trolley speed', 'km/h', cur.speed_kmh ?? 0, rangeHint('speed_kmh', 'toward the vehicle'), `${id}-speed`),
				faceSel(false));
		if (t === 'deformable_barrier') parts.push(faceSel(true));
		if (t === 'vehicle') parts.push(...partnerFields());
		if (t !== 'rigid_barrier')
			parts.push(numField(f('overlap'), 'Overlap', 'share of the front engaged', cur.overlap ?? 1, `0 < overlap ≤ 1 · ${OVERLAP_NOTE}`, `${id}-overlap`));
		body.replaceChildren(...parts);
	}
	build();

	const read = () => readLoadCase(el, f, models, typeSel.value, cur, custom);

	return { el, read };
}

// The load_case the picker's inputs (named by f) describe for type t;
// cur: what it showed first (a stored partner's parameters, kept).
function readLoadCase(el, f, models, t, cur, custom) {
	if (t === 'rigid_barrier') return undefined;
	const q = k => el.querySelector(`[data-field="${CSS.escape(f(k))}"]`);
	const lc = { type: t };
	if (t === 'moving_barrier') lc.mass_kg = value(q('mass_kg'));
	if (t === 'moving_barrier' || t === 'vehicle') lc.speed_kmh = value(q('speed_kmh'));
	if (t !== 'vehicle') {
		const fv = q('face').value;
		if (fv === 'custom') lc.face = custom;
		else if (fv) lc.face = fv;
	}
	if (t === 'vehicle') {
		const pm = models.find(m => m.id === q('partner.model').value);
		const old = cur.partner || {};
		const p = { model: pm.id };
		const mass = value(q('partner.vehicle_mass_kg'));
		if (mass !== pm.vehicle_mass_kg) p.vehicle_mass_kg = mass;
		if (pm.design.length) {
			p.design = {};
			for (const d of pm.design) p.design[d.name] = value(q(`partner.design.${d.name}`));
		}
		// what the form does not show is kept as it came (a stored run's)
		if (old.model === pm.id && old.params && Object.keys(old.params).length) p.params = old.params;
		if (old.model === pm.id && old.structure) p.structure = old.structure;
		lc.partner = p;
	}
	const ov = value(q('overlap'));
	if (ov !== 1) lc.overlap = ov;
	return lc;
}

// A stored (canonical) load_case as the picker shows it: the partner's
// parameters only where they differ from its scaled defaults.
export function fromCanonical(lc, models) {
	if (!lc || !lc.type || lc.type === 'rigid_barrier') return undefined;
	const out = { ...lc };
	if (lc.partner) {
		const pm = models.find(m => m.id === lc.partner.model);
		out.partner = { ...lc.partner, params: R.overrides(lc.partner, pm) };
	}
	return out;
}

const pct = v => `${fmtUnit(v * 100, '%')} %`;

// The collision block of a result (null for the rigid wall): closing
// speed, each vehicle's Δv, final velocity, energy absorbed and EES, the
// restitution and the overlap with its 1-D note.
export function collisionTable(res) {
	const c = res && res.collision;
	if (!c) return null;
	const lc = (res.scenario && res.scenario.load_case) || {};
	const partner = res.partner && res.partner.model ? `partner (${res.partner.model})` :
		lc.face ? 'partner (with its face)' : 'partner';
	// the numbers by unit (ui.js fmtUnit: J reads in kJ), exact in data-value
	const pair = (key, label, unit, note = '') => h('tr', { dataset: { key } }, h('td', {}, label, h('span', { class: 'unit' }, ` ${unitShown(unit)}${note}`)),
		['vehicle', 'partner'].map(s => h('td', { class: 'num', dataset: { side: s, value: String(c[key][s]) } }, fmtUnit(c[key][s], unit))));
	const one = (key, label, unit, text) => h('tr', { dataset: { key } }, h('td', {}, label, unit && h('span', { class: 'unit' }, ` ${unit}`)),
		h('td', { class: 'num', colspan: '2', dataset: { value: String(c[key]) } }, text));
	return h('div', { class: 'table-wrap' }, h('table', { class: 'compare collision', id: 'run-collision-table' },
		h('thead', {}, h('tr', {}, h('th', {}, ''), h('th', {}, 'vehicle'), h('th', {}, partner))),
		h('tbody', {},
			one('closing_speed_kmh', 'Closing speed', 'km/h', fmtUnit(c.closing_speed_kmh, 'km/h')),
			pair('delta_v_kmh', 'Δv', 'km/h'),
			pair('final_velocity_kmh', 'Final velocity', 'km/h', ', along the vehicle\'s travel'),
			pair('energy_absorbed_j', 'Energy absorbed', 'J'),
			pair('ees_kmh', 'Energy equivalent speed (EES)', 'km/h'),
			one('restitution', 'Restitution', '', fmtUnit(c.restitution, '1')),
			one('overlap', 'Overlap', '', `${pct(c.overlap)} · ${OVERLAP_NOTE}`))));
}

// The partner vehicle's metrics beside the vehicle's (null when the
// partner is a barrier, which has none).
export function partnerMetricsTable(res) {
	const pm = res && res.partner && res.partner.metrics;
	if (!pm) return null;
	const names = R.namedMetrics().filter(n => typeof pm[n] === 'number' || typeof (res.metrics || {})[n] === 'number');
	return h('div', { class: 'table-wrap' }, h('table', { class: 'compare', id: 'run-partner-metrics' },
		h('thead', {}, h('tr', {}, h('th', {}, 'metric'), h('th', {}, 'vehicle'), h('th', {}, `partner (${res.partner.model})`))),
		h('tbody', {}, names.map(n => h('tr', { dataset: { metric: n } },
			h('td', {}, R.metricTitle(n), R.metricUnitShown(n) && h('span', { class: 'unit' }, ` ${R.metricUnitShown(n)}`)),
			h('td', { class: 'num', title: String(R.metric(res, n)) }, R.fmtMetric(n, R.metric(res, n))),
			h('td', { class: 'num', dataset: { value: String(pm[n]) } }, R.fmtMetric(n, typeof pm[n] === 'number' ? pm[n] : null)))))));
}
