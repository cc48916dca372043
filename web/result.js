// result.js - reading a simulation result (SPEC 5, api/result.c) in one
// place, so a change of the result format touches only this file.

export function metric(res, name) {
	const m = res && res.metrics;
	if (!m) return null;
	const v = m[name];
	if (v && typeof v === 'object' && 'value' in v) return v.value;
	return typeof v === 'number' ? v : null;
}

// {value, t1_s, t2_s} of hic15 / hic36.
export function hic(res, which = 'hic15') {
	const m = (res && res.metrics) || {};
	const v = m[which];
	if (v && typeof v === 'object') return { value: v.value, t1_s: v.t1_s, t2_s: v.t2_s };
	return { value: v, t1_s: m[`${which}_t1_s`], t2_s: m[`${which}_t2_s`] };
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
		s += ` ${+(+sc.vehicle_mass_kg).toFixed(1)} kg`;
	const d = sc.design || {};
	const changed = model ? model.design.filter(f => d[f.name] != null && d[f.name] !== f.default) : [];
	if (changed.length) s += ' ' + changed.map(f => `${f.name}=${+(+d[f.name]).toPrecision(3)}`).join(' ');
	return s;
}

// The user-facing metric list: [name, label, unit, digits, scale].
export const METRICS = [
	['hic15', 'HIC15', '', 4, 1],
	['ais3_risk', 'AIS3+ risk', '%', 3, 100],
	['peak_occupant_decel_g', 'Peak occupant decel.', 'g', 4, 1],
	['peak_vehicle_decel_g', 'Peak vehicle decel.', 'g', 4, 1],
	['max_deformation_m', 'Max deformation', 'm', 4, 1],
	['max_occupant_excursion_m', 'Max occupant excursion', 'm', 3, 1],
	['hic36', 'HIC36', '', 4, 1],
	['addon_energy_ratio', 'Add-on energy ratio μE', '%', 3, 1],
	['rebound_velocity_kmh', 'Rebound velocity', 'km/h', 3, 1],
	['delta_err_g', 'ΔErr vs target', 'g', 3, 1],
	['energy_balance_error', 'Energy balance error', '%', 2, 100],
];

export const METRIC_UNITS = {
	hic15: '', hic36: '', ais3_risk: '', peak_vehicle_decel_g: 'g', peak_occupant_decel_g: 'g',
	max_deformation_m: 'm', max_occupant_excursion_m: 'm', rebound_velocity_kmh: 'km/h',
	addon_energy_ratio: '%', addon_energy_ratio_total: '%', delta_err_g: 'g', energy_balance_error: '',
};

const METRIC_LABELS = {
	hic15: 'HIC15', hic36: 'HIC36', ais3_risk: 'AIS3+ risk', peak_vehicle_decel_g: 'peak vehicle decel.',
	peak_occupant_decel_g: 'peak occupant decel.', max_deformation_m: 'max deformation',
	max_occupant_excursion_m: 'occupant excursion', rebound_velocity_kmh: 'rebound velocity',
	addon_energy_ratio: 'add-on energy ratio μE', addon_energy_ratio_total: 'add-on energy (whole run)',
	delta_err_g: 'ΔErr vs target', energy_balance_error: 'energy balance error',
};

// "max deformation (m)": a metric's name for an axis, with its unit.
export function metricLabel(name) {
	const unit = METRIC_UNITS[name];
	return `${METRIC_LABELS[name] || name}${unit ? ` (${unit})` : ''}`;
}
