// result.js - reading a simulation result (api/result.c) in one
// place, so a change of the result format touches only this file.  The
// metrics are one object of numbers (a metric the run could not compute
// is null), beside them "energy_j" and "stops_reached"; HIC's window is
// hic15_t1_s and hic15_t2_s.
import { fmt, fmtUnit, unitShown } from './ui.js';

// A scalar metric of a result (or of a list item, which carries the same
// "metrics"), null when absent.
export function metric(res, name) {
	const v = res && res.metrics ? res.metrics[name] : null;
	return typeof v === 'number' ? v : null;
}

// {value, t1_s, t2_s} of hic15 / hic36.
export function hic(res, which = 'hic15') {
	const m = res.metrics;
	return { value: m[which], t1_s: m[`${which}_t1_s`], t2_s: m[`${which}_t2_s`] };
}

export function pulse(res) {
	return (res && res.pulse) || null;
}

// Energy account as [{name, stored, dissipated, pct}] plus the initial
// kinetic energy and the kinetic energy left at the end, in J.
export function energy(res) {
	const e = (res && res.metrics && res.metrics.energy_j) || {};
	const initial = e.initial || 0;
	const elements = Object.entries(e.elements || {}).map(([name, x]) => ({
		name,
		stored: x.stored || 0,
		dissipated: x.dissipated || 0,
	}));
	return { initial, kinetic_end: e.kinetic_end || 0, balance_error: e.balance_error, elements };
}

export function stops(res) {
	const s = (res && res.metrics && res.metrics.stops_reached) || {};
	return Object.entries(s).filter(([, v]) => v).map(([k]) => k);
}

// A short label for a run: "eidv 56 km/h λ1=0.3 ...".
export function label(sc, model) {
	if (!sc) return '?';
	let s = `${sc.model} ${+(+sc.speed_kmh).toFixed(2)} km/h`;
	if (model && sc.vehicle_mass_kg && Math.abs(sc.vehicle_mass_kg - (model.vehicle_mass_kg || 0)) > 1e-6)
		s += ` ${fmtUnit(+sc.vehicle_mass_kg, 'kg')} kg`;
	const d = sc.design || {};
	const changed = model ? model.design.filter(f => d[f.name] != null && d[f.name] !== f.default) : [];
	if (changed.length) s += ' ' + changed.map(f => `${f.name}=${+(+d[f.name]).toPrecision(3)}`).join(' ');
	const lc = loadCaseLabel(sc.load_case);
	return lc ? `${s} ${lc}` : s;
}

// The face presets of GET /api/v1/models ("load_case_faces": [{name, doc,
// force_deflection_n, unloading_slope_n_per_m, mass_kg}]).
let facePresets = [];
export function setFaces(list) {
	facePresets = Array.isArray(list) ? list : [];
}
export function faces() {
	return facePresets;
}

// A load case's face by name: the preset's name, 'custom' for another
// curve (a canonical scenario holds the expanded curve), '' for none.
export function faceName(face) {
	if (face == null || face === '') return '';
	if (typeof face === 'string') return face;
	const same = (a, b) => JSON.stringify(a) === JSON.stringify(b);
	const f = facePresets.find(p => same(p.force_deflection_n, face.force_deflection_n) &&
		p.mass_kg === face.mass_kg && p.unloading_slope_n_per_m === face.unloading_slope_n_per_m);
	return f ? f.name : 'custom';
}

// "vs bl 2400 kg @ 56 km/h" for a scenario's load_case; '' for the
// rigid wall (the default).
export function loadCaseLabel(lc) {
	if (!lc || !lc.type || lc.type === 'rigid_barrier') return '';
	const face = faceName(lc.face);
	const ov = lc.overlap != null && lc.overlap !== 1 ? ` ${+(+lc.overlap * 100).toFixed(1)}% overlap` : '';
	const at = lc.speed_kmh ? ` @ ${+(+lc.speed_kmh).toFixed(2)} km/h` : '';
	if (lc.type === 'vehicle') {
		const p = lc.partner || {};
		return `vs ${p.model || '?'}${p.vehicle_mass_kg ? ` ${+(+p.vehicle_mass_kg).toFixed(1)} kg` : ''}${at}${ov}`;
	}
	if (lc.type === 'moving_barrier') return `vs trolley ${+(+lc.mass_kg).toFixed(1)} kg${face ? ` ${face}` : ''}${at}${ov}`;
	return `vs ${face || '?'} barrier${ov}`;
}

// Labels of several runs [{res, model}] that tell them apart: a run
// whose short label another run shares gets the overrides (parameters,
// then other scenario fields) in which the runs of that group differ.
export function distinctLabels(runs) {
	const base = runs.map(r => label(r.res.scenario, r.model));
	return base.map((b, i) => {
		const group = runs.filter((_, j) => base[j] === b);
		if (group.length < 2) return b;
		const sc = runs[i].res.scenario || {};
		const diff = [];
		const params = new Set(group.flatMap(r => Object.keys((r.res.scenario || {}).params || {})));
		for (const k of params) {
			const vals = group.map(r => ((r.res.scenario || {}).params || {})[k]);
			if (vals.some(v => v !== vals[0])) diff.push(`${k}=${short((sc.params || {})[k])}`);
		}
		for (const k of ['end_time_s', 'sample_rate_hz', 'scale_with_mass']) {
			const vals = group.map(r => (r.res.scenario || {})[k]);
			if (vals.some(v => v !== vals[0])) diff.push(`${k}=${short(sc[k])}`);
		}
		if (!diff.length) diff.push(`#${group.indexOf(runs[i]) + 1}`);
		return `${b} ${diff.slice(0, 4).join(' ')}${diff.length > 4 ? ' …' : ''}`;
	});
}

function short(v) {
	return typeof v === 'number' ? String(+v.toPrecision(4)) : String(v);
}

// The pulses of the masses besides vehicle and occupant (a kamal engine,
// cross-member): [{name, values}].
export function otherDecels(p) {
	if (!p) return [];
	return Object.keys(p).filter(k => /_decel_g$/.test(k) && k !== 'vehicle_decel_g' && k !== 'occupant_decel_g' && k !== 'partner_decel_g')
		.map(k => ({ name: k, values: p[k] }));
}

// The scalar metrics as the daemon lists them (GET /api/v1/models,
// "metrics": [{name, unit, label, doc, objective}], from the one table of
// models/metrics.c): labels and units are never written down here.
// api.models() fills it in.
let catalogue = [];

export function setMetricCatalogue(list) {
	catalogue = Array.isArray(list) ? list : [];
}

// The scenario fields of GET /api/v1/models ({name, unit, doc}); a
// field's accepted range is the "A to B" its doc states (the daemon's
// own check, api/scenario.c), so the forms hint what the API accepts.
let scenarioFields = [];
export function setScenarioFields(list) {
	scenarioFields = Array.isArray(list) ? list : [];
}
// {min, max, unit, doc} of a scenario field, null when its doc names no range
export function scenarioRange(name) {
	const f = scenarioFields.find(x => x.name === name);
	const m = f && /(-?\d+(?:\.\d+)?) to (-?\d+(?:\.\d+)?)/.exec(f.doc || '');
	return m ? { min: +m[1], max: +m[2], unit: f.unit, doc: f.doc } : null;
}

export function metricInfo(name) {
	return catalogue.find(m => m.name === name) || null;
}

// A metric's unit for display: '' for a plain number ("1").
export function metricUnit(name) {
	const m = metricInfo(name);
	return m && m.unit !== '1' ? m.unit : '';
}

// A metric's short label, first letter capitalised for a title.
export function metricTitle(name) {
	const m = metricInfo(name);
	const l = m ? m.label : name;
	return l.charAt(0).toUpperCase() + l.slice(1);
}

// "max deformation (m)": a metric's name for an axis, with its unit.
export function metricLabel(name) {
	const m = metricInfo(name);
	const unit = metricUnit(name);
	return `${m ? m.label : name}${unit ? ` (${unit})` : ''}`;
}

// A metric for reading (ui.js fmtUnit by the metric table's unit); a
// fraction (unit "1", a name ending in _risk or _error: the AIS3+ risk,
// the energy balance error) reads in %.  metricUnitShown is the unit of
// that number, metricShownLabel the label with it.
function isFraction(name) {
	const m = metricInfo(name);
	return !!m && m.unit === '1' && /_(risk|error)$/.test(name);
}

export function fmtMetric(name, v) {
	if (isFraction(name)) return fmtUnit(v == null ? v : v * 100, '%');
	const m = metricInfo(name);
	return m ? fmtUnit(v, m.unit) : fmt(v);
}

export function metricUnitShown(name) {
	if (isFraction(name)) return '%';
	const m = metricInfo(name);
	return m ? unitShown(m.unit) : '';
}

export function metricShownLabel(name) {
	const m = metricInfo(name);
	const unit = metricUnitShown(name);
	return `${m ? m.label : name}${unit ? ` (${unit})` : ''}`;
}

// The named metrics (what a comparison lists and an optimisation may
// minimise, maximise or constrain), in the daemon's order.
export function namedMetrics() {
	return catalogue.filter(m => m.objective).map(m => m.name);
}

// The parameters a scenario sets itself (canonical scenarios list every
// parameter after mass scaling): with the model's own mass, those off
// their default; with another mass, those off every scaled default
// B^k * default, k in -1..3, B = (mass / own mass)^(1/3) (mass scaling
// multiplies each parameter by such a power).  {name: value}.
export function overrides(sc, model) {
	const out = {};
	if (!sc || !model) return out;
	const m0 = model.vehicle_mass_kg, m = sc.vehicle_mass_kg ?? m0;
	const B = m0 > 0 && m > 0 ? Math.cbrt(m / m0) : 1;
	const powers = [-1, 0, 1, 2, 3].map(k => B ** k);
	for (const p of model.params) {
		const v = (sc.params || {})[p.name];
		if (typeof v !== 'number') continue;
		const d = p.default;
		const scaled = d === 0 ? v === 0 : powers.some(f => Math.abs(v - f * d) <= 1e-9 * Math.abs(f * d));
		if (!scaled) out[p.name] = v;
	}
	return out;
}
