// palette.js - every colour the views draw with, in one table (the
// printable report, api/report.c, takes the same colours in the same
// order).  CSS colours of the page chrome stay in style.css.

// Series told apart by colour alone (overlaid runs, design factors over
// speed), in this order.
export const SERIES = ['#2563eb', '#dc2626', '#059669', '#d97706', '#7c3aed', '#db2777', '#0891b2', '#65a30d'];

// What a curve or mark shows.
export const ROLE = {
	vehicle: '#2563eb',       // vehicle deceleration
	occupant: '#dc2626',      // occupant deceleration, HIC15 over speed
	partner: '#7c3aed',       // the collision partner (vehicle or trolley)
	deformation: '#0f766e',   // structural deformation
	pareto: '#2563eb',        // the points of a Pareto front
	anti_pareto: '#dc2626',   // the points of an anti-Pareto front
	filtered: '#2563eb',      // a measured channel filtered
	measured: '#111827',      // a measured test overlaid on a run
	corridor: '#64748b',      // ISO/TS 18571's corridors around a test
	raw: '#94a3b8',           // an unfiltered channel
	kinetic: '#cbd5e1',       // kinetic energy left at the end
	optimum: '#dc2626',       // the optimum's cross on a surface
	failed: '#dc2626',        // a design point whose run failed
};

// Energy by element: the elements most models share keep their colour;
// the others (kamal's members, the other masses) take ELEMENT_MORE in turn.
export const ELEMENT = { structure: '#64748b', integrated: '#2563eb', extended: '#059669', restraint: '#d97706' };
export const ELEMENT_MORE = ['#7c3aed', '#0891b2', '#db2777', '#65a30d', '#ea580c', '#4f46e5', '#0d9488', '#be123c',
	'#a16207', '#9333ea', '#15803d', '#c2410c'];

// Axes, grids and text of the plots.
export const INK = {
	text: '#0f172a',          // titles and labels
	muted: '#475569',         // tick labels, axis strokes
	axis: '#64748b',          // frames and tick marks
	point: '#334155',         // outline of a coloured point
	grid: '#e2e8f0',          // grid lines
	tick: '#cbd5e1',          // tick strokes, panel frames
	bar: '#94a3b8',           // histogram bars
	panel: '#f8fafc',         // a diagonal panel's background
	paper: '#fff',            // hollow points, iso-lines on the heat map
};

// The ramp of a response's value (dark: low, yellow: high): viridis.
export const RAMP = [[68, 1, 84], [71, 44, 122], [59, 81, 139], [44, 113, 142], [33, 144, 141],
	[39, 173, 129], [92, 200, 99], [170, 220, 50], [253, 231, 37]];

// t in [0, 1] to a colour of the ramp.
export function ramp(t) {
	const f = Math.max(0, Math.min(1, Number.isFinite(t) ? t : 0)) * (RAMP.length - 1);
	const i = Math.min(RAMP.length - 2, Math.floor(f)), w = f - i;
	const c = RAMP[i].map((v, k) => Math.round(v + (RAMP[i + 1][k] - v) * w));
	return `rgb(${c[0]},${c[1]},${c[2]})`;
}
