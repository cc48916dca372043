// params_panel.js - a model's parameter inputs for the Run view.  A model
// whose parameters belong to its elements by name (kamal's "F4_d2" is
// member F4's) gets one group per member with its force-deflection curve
// drawn beside the inputs; the rest are grouped as masses (unit kg), one
// group per element or mass the parameter's doc names first (GET
// /api/v1/models: kamal's "restraint stiffness" is the restraint's), and
// the others.  Every input keeps data-field="params.NAME", so reading the
// form and placing the API's errors work as for a flat list.
import { h, fmtUnit, shortNum } from './ui.js';
import { svg as s } from './svg.js';

// A 0/1 parameter whose doc says what 1 means is a switch.
function isSwitch(p) {
	return p.min === 0 && p.max === 1 && /^1:/.test(p.doc || '');
}

export function paramInput(p, value) {
	const unit = p.unit && p.unit !== '1' ? p.unit : '';
	if (isSwitch(p))
		return h('div', { class: 'field param switch' },
			h('label', { class: 'inline', title: p.doc },
				h('input', { type: 'checkbox', checked: +value === 1, dataset: { field: `params.${p.name}`, default: String(p.default) } }),
				h('span', { class: 'fname' }, p.name), h('span', { class: 'range-hint' }, (p.doc || '').replace(/^1:\s*/, ''))));
	return h('div', { class: 'field param', dataset: { param: p.name } },
		h('label', { title: p.doc }, h('span', { class: 'fname' }, p.name), unit && h('span', { class: 'unit' }, unit)),
		h('input', { type: 'number', step: 'any', class: 'num', dataset: { field: `params.${p.name}`, default: String(p.default) }, value: String(shortNum(value)) }),
		h('div', { class: 'range-hint' }, `${fmtUnit(p.min, p.unit)} – ${fmtUnit(p.max, p.unit)} · ${p.doc || ''}`));
}

// The elements and masses of a model that are not members, as the API
// lists them: [{name, doc}] (elements first, in the API's order).
function partOwners(model) {
	const members = new Set(memberGroups(model).map(g => g.name));
	const els = model.elements.filter(e => !members.has(e.name)).map(e => ({ name: e.name, doc: e.doc }));
	const ms = model.masses.filter(n => !els.some(e => e.name === n)).map(n => ({ name: n, doc: '' }));
	return [...els, ...ms];
}

// The element or mass a parameter's doc names first ("restraint
// stiffness", "1: occupant on the seat cushion"), or null.
export function ownerOf(p, parts) {
	const first = /^(?:1:\s*)?([A-Za-z_][A-Za-z0-9_-]*)/.exec(p.doc || '');
	return first && parts.some(x => x.name === first[1]) ? first[1] : null;
}

// Members: elements that own parameters named "<element>_...".
export function memberGroups(model) {
	const out = [];
	for (const el of model.elements) {
		const ps = model.params.filter(p => p.name.startsWith(`${el.name}_`));
		if (ps.length) out.push({ name: el.name, doc: el.doc || '', params: ps });
	}
	return out;
}

// The parameters panel: {el, open(member)}; values: {name: value} of
// the parameters set (the others show their defaults).
export function paramsPanel(model, values) {
	const v = values || {};
	const groups = memberGroups(model);
	if (!groups.length)
		return { el: h('div', { class: 'params' }, model.params.map(p => paramInput(p, v[p.name] ?? p.default))), open() {} };
	const owned = new Set(groups.flatMap(g => g.params.map(p => p.name)));
	const rest = model.params.filter(p => !owned.has(p.name));
	let sets = [['Masses', rest.filter(p => p.unit === 'kg')]];
	const parts = partOwners(model);
	const byPart = new Map(parts.map(x => [x.name, []])), others = [];
	for (const p of rest.filter(p => p.unit !== 'kg')) {
		const o = ownerOf(p, parts);
		(o ? byPart.get(o) : others).push(p);
	}
	for (const x of parts) sets.push([x.doc ? `${x.name}: ${x.doc}` : x.name, byPart.get(x.name)]);
	sets.push(['Others', others]);
	sets = sets.filter(([, ps]) => ps.length);
	const members = groups.map(g => memberGroup(g, v));
	const el = h('div', { class: 'param-groups', id: 'run-params' },
		members.map(m => m.el),
		sets.map(([title, ps]) => h('details', { class: 'pgroup', open: ps.some(p => v[p.name] !== undefined) },
			h('summary', {}, `${title} (${ps.length})`), h('div', { class: 'params' }, ps.map(p => paramInput(p, v[p.name] ?? p.default))))));
	return { el, open(name) { const m = members.find(x => x.name === name); if (m) m.el.open = true; } };
}

// One member: its scalars, the curve's points (those past n hidden) and a
// plot of the loading curve with the unloading slope from its last point.
function memberGroup(g, v) {
	const by = suffix => g.params.find(p => p.name === `${g.name}_${suffix}`);
	const val = p => v[p.name] ?? p.default;
	const pts = [];
	for (let i = 1; by(`d${i}`) && by(`f${i}`); i++) pts.push([by(`d${i}`), by(`f${i}`)]);
	const inCurve = new Set(pts.flat().map(p => p.name));
	const scalars = g.params.filter(p => !inCurve.has(p.name));
	const plot = h('div', { class: 'fd-plot', dataset: { member: g.name } });
	const rows = pts.map(([d, f], i) => h('tr', { class: 'field', dataset: { point: String(i + 1) } },
		h('td', { class: 'num' }, String(i + 1)),
		h('td', {}, h('input', { type: 'number', step: 'any', class: 'num', dataset: { field: `params.${d.name}`, default: String(d.default) }, value: String(val(d)), title: d.doc })),
		h('td', {}, h('input', { type: 'number', step: 'any', class: 'num', dataset: { field: `params.${f.name}`, default: String(f.default) }, value: String(val(f)), title: f.doc }))));
	const changed = g.params.some(p => v[p.name] !== undefined);
	const summary = h('span', { class: 'sub' });
	const el = h('details', { class: 'pgroup member field', open: changed, dataset: { member: g.name } },
		h('summary', { dataset: { alias: `vehicle.members.${g.name}` } }, h('b', {}, g.name), ` ${g.doc} `, summary),
		h('div', { class: 'member-body' },
			plot,
			h('div', { class: 'params' }, scalars.map(p => paramInput(p, val(p)))),
			pts.length ? h('table', { class: 'curve' }, h('thead', {}, h('tr', {}, h('th', {}, '#'), h('th', {}, 'deflection m'), h('th', {}, 'force N'))), h('tbody', {}, rows)) : ''));
	const num = name => { const i = el.querySelector(`[data-field="params.${g.name}_${name}"]`); return i ? Number(i.value) : NaN; };
	const redraw = () => {
		const n = Math.round(num('n'));
		for (const r of rows) r.hidden = Number.isFinite(n) && +r.dataset.point > n;
		const curve = [[0, 0]];
		for (let i = 1; i <= Math.min(n, pts.length); i++) curve.push([num(`d${i}`), num(`f${i}`)]);
		const scale = Number.isFinite(num('scale')) ? num('scale') : 1;
		const c0 = Number.isFinite(num('clearance_m')) ? num('clearance_m') : 0;
		const shown = curve.map(([d, f]) => [c0 + d, f * scale]);
		drawCurve(plot, shown, num('S'));
		const peak = Math.max(...shown.map(p => p[1]));
		summary.textContent = `· ${curve.length - 1} point${curve.length === 2 ? '' : 's'} · peak ${fmtUnit(peak / 1000, 'kN')} kN`;
	};
	el.addEventListener('input', redraw);
	redraw();
	return { name: g.name, el };
}

// The force-deflection plot (mm, kN): the loading curve through the
// points, and unloading from its last point down the slope S.
function drawCurve(box, pts, S) {
	const W = 300, H = 150, m = { l: 40, r: 8, t: 8, b: 28 };
	const last = pts[pts.length - 1];
	const unload = S > 0 && last[1] > 0 ? [last, [last[0] - last[1] / S, 0]] : null;
	const xs = pts.map(p => p[0]).concat(unload ? [unload[1][0]] : []), ys = pts.map(p => p[1]);
	const x1 = Math.max(1e-3, ...xs.filter(Number.isFinite)) * 1000, y1 = Math.max(1, ...ys.filter(Number.isFinite)) / 1000;
	const px = x => m.l + x * 1000 / x1 * (W - m.l - m.r), py = y => H - m.b - y / 1000 / y1 * (H - m.t - m.b);
	const svg = s('svg', { viewBox: `0 0 ${W} ${H}`, class: 'fd', role: 'img', 'aria-label': 'force over deflection' });
	s('rect', { x: m.l, y: m.t, width: W - m.l - m.r, height: H - m.t - m.b, class: 'sc-frame' }, svg);
	s('text', { x: (m.l + W - m.r) / 2, y: H - 4, 'text-anchor': 'middle', class: 'sc-tick' }, svg).textContent = `deflection (mm), to ${fmtUnit(x1, 'mm')}`;
	s('text', { x: 10, y: (m.t + H - m.b) / 2, 'text-anchor': 'middle', class: 'sc-tick', transform: `rotate(-90 10 ${(m.t + H - m.b) / 2})` }, svg).textContent = `force (kN), to ${fmtUnit(y1, 'kN')}`;
	const ok = pts.every(p => Number.isFinite(p[0]) && Number.isFinite(p[1]));
	if (ok) {
		s('polyline', { points: pts.map(p => `${px(p[0]).toFixed(1)},${py(p[1]).toFixed(1)}`).join(' '), class: 'fd-load' }, svg);
		for (const p of pts.slice(1)) s('circle', { cx: px(p[0]).toFixed(1), cy: py(p[1]).toFixed(1), r: 2.5, class: 'fd-pt' }, svg);
		if (unload) s('polyline', { points: unload.map(p => `${px(p[0]).toFixed(1)},${py(p[1]).toFixed(1)}`).join(' '), class: 'fd-unload' }, svg);
	}
	box.replaceChildren(svg);
	box.dataset.points = String(ok ? pts.length - 1 : 0);
	box.dataset.unload = unload ? '1' : '0';
}

// An API error about a member's curve, pointed at that member's group:
// "params.F4_d2", "vehicle.members.F4.load_curve.force_n", or "params"
// with a message that starts "member F4:".
export function memberField(err, model) {
	const names = memberGroups(model).map(g => g.name);
	const f = String(err.field || '');
	let m = /^params\.([^.]+?)_/.exec(f) || /^vehicle\.members\.([^.]+)/.exec(f);
	if (!m && f === 'params') m = /^member ([^:\s]+):/.exec(err.message || '');
	return m && names.includes(m[1]) ? m[1] : null;
}
