// view_results.js - the stored simulations, newest first, paginated and
// filterable by model and speed; each row links to its plot, JSON and CSV.
import { api } from './api.js';
import { h, fmtUnit, shortNum, parseHash, setHash, clearErrors, showError } from './ui.js';
import * as R from './result.js';

const PAGE = 20;
// the metric columns, each read by its unit (result.js fmtMetric), headed
// by a short name and the unit shown
const COLUMNS = [['hic15', 'HIC15'], ['max_deformation_m', 'deformation'], ['peak_occupant_decel_g', 'occupant']];
const columnHeads = () => COLUMNS.map(([n, t]) => `${t} ${R.metricUnitShown(n)}`.trim());


export function mount(root) {
	const { params } = parseHash();
	const state = { model: params.get('model') || '', speed_kmh: params.get('speed_kmh') || '', offset: +params.get('offset') || 0 };
	const form = h('form', { class: 'panel filters', novalidate: true, id: 'results-form' });
	const table = h('div', { class: 'table-wrap', id: 'results-table' });
	const pager = h('div', { class: 'pager', id: 'results-pager' });
	const picked = new Set();   // ids ticked for comparison (kept across pages)
	const compareBtn = h('button', { type: 'button', id: 'results-compare', disabled: true, onclick: () => {
		const ids = [...picked];
		location.hash = `#/run?id=${ids[ids.length - 1]}${ids.length > 1 ? `&with=${ids.slice(0, -1).join(',')}` : ''}`;
	} }, 'Compare selected in Run');
	const syncPick = () => {
		compareBtn.disabled = !picked.size;
		compareBtn.textContent = picked.size ? `Compare ${picked.size} in Run` : 'Compare selected in Run';
	};

	root.append(h('section', { class: 'view view-results' },
		h('div', { class: 'card wide' }, h('h2', {}, 'Stored simulations'), form, table, pager)));

	async function load() {
		clearErrors(form);
		setHash('results', { model: state.model, speed_kmh: state.speed_kmh, offset: state.offset || '' });
		table.classList.add('loading');
		try {
			const body = await api.simulations({ model: state.model, speed_kmh: state.speed_kmh, limit: PAGE, offset: state.offset });
			// server/simulations.c sims_list: {items, total, limit, offset}
			const { items, total } = body;
			renderTable(items);
			renderPager(items.length, total);
		} catch (e) {
			showError(form, e);
			table.replaceChildren();
			pager.replaceChildren();
		} finally {
			table.classList.remove('loading');
		}
	}

	function renderTable(items) {
		if (!items.length) {
			table.replaceChildren(h('div', { class: 'placeholder' }, 'No stored simulations match. Run one in the Run view, or POST a scenario to /api/v1/simulations.'));
			return;
		}
		// one item (server/simulations.c list_item): {id, model, speed_kmh,
		// created_at, model_version, href, metrics, source, and, when its
		// scenario reads, vehicle_mass_kg, scale_with_mass, overrides}
		const row = it => {
			const id = it.id;
			const created = it.created_at;
			const designCell = h('td', { class: 'design' });
			const massCell = h('td', { class: 'num mass' }, '…');
			const overCell = h('td', { class: 'overrides' }, '…');
			const validCell = h('td', { class: 'valid' }, '…');
			// the list gives mass, overrides and source; the stored result
			// adds the validity (and the same mass and overrides again)
			if (it.vehicle_mass_kg != null) massCell.textContent = String(shortNum(it.vehicle_mass_kg));
			const mdl = models.find(x => x.id === it.model);
			const listed = it.overrides ? paramsOnly(it.overrides) : null;
			if (listed) fillOverrides(overCell, listed, mdl);
			const sourceCell = h('td', { class: 'source' }, it.source || '–');
			if (!it.source) sourceCell.title = 'stored before sources were recorded';
			// The list carries neither scenario nor validity: fetch each row's
			// stored result (metrics and scenario, a few kB: no pulse).
			api.simulation(id).then(full => fillRow(full, mdl, { designCell, massCell, overCell: listed ? null : overCell, validCell })).catch(() => {});
			const cb = h('input', { type: 'checkbox', checked: picked.has(id), 'aria-label': `select ${id.slice(0, 12)}`, onchange: e => {
				if (e.target.checked) { if (picked.size >= 6) { e.target.checked = false; return; } picked.add(id); } else picked.delete(id);
				syncPick();
			} });
			return h('tr', {},
				h('td', {}, cb),
				h('td', { class: 'mono', title: id }, id.slice(0, 12)),
				h('td', {}, it.model),
				h('td', { class: 'num' }, fmtUnit(it.speed_kmh, 'km/h')),
				massCell, designCell, overCell,
				COLUMNS.map(([name]) => h('td', { class: 'num', dataset: { metric: name } }, R.fmtMetric(name, R.metric(it, name)))),
				validCell, sourceCell,
				h('td', { class: 'muted' }, created ? fmtDate(created) : ''),
				h('td', { class: 'links' },
					h('a', { href: `#/run?id=${id}` }, 'plot'),
					h('a', { href: `/api/v1/simulations/${id}`, target: '_blank' }, 'JSON'),
					h('a', { href: `/api/v1/simulations/${id}/pulse.csv` }, 'CSV'),
					h('a', { href: `/api/v1/simulations/${id}/report.html`, target: '_blank' }, 'report')));
		};
		table.replaceChildren(h('table', { class: 'list' },
			h('thead', {}, h('tr', {}, ['', 'id', 'model', 'speed km/h', 'mass kg', 'design', 'overrides', ...columnHeads(), 'valid', 'source', 'stored', ''].map(t => h('th', {}, t)))),
			h('tbody', {}, items.map(row))));
	}

	function renderPager(n, total) {
		const from = n ? state.offset + 1 : 0, to = state.offset + n;
		pager.replaceChildren(
			h('button', { type: 'button', disabled: state.offset <= 0, onclick: () => { state.offset = Math.max(0, state.offset - PAGE); load(); } }, '← newer'),
			h('span', { class: 'muted', id: 'results-count' }, total != null ? `${from}–${to} of ${total}` : `${from}–${to}`),
			h('button', { type: 'button', disabled: total != null ? to >= total : n < PAGE, onclick: () => { state.offset += PAGE; load(); } }, 'older →'));
	}

	let models = [];
	(async () => {
		try { models = await api.models(); } catch { /* the list still works */ }
		const sel = h('select', { dataset: { field: 'model' }, id: 'results-model' },
			h('option', { value: '' }, 'all models'), models.map(m => h('option', { value: m.id, selected: m.id === state.model }, m.id)));
		const spd = h('input', { type: 'number', step: 'any', placeholder: 'any', class: 'num', value: state.speed_kmh, dataset: { field: 'speed_kmh' }, id: 'results-speed' });
		form.replaceChildren(
			h('div', { class: 'form-error', role: 'alert', hidden: true }),
			h('div', { class: 'filter-row' },
				h('div', { class: 'field' }, h('label', {}, 'Model'), sel),
				h('div', { class: 'field' }, h('label', {}, 'Speed', h('span', { class: 'unit' }, 'km/h')), spd),
				h('button', { type: 'submit', class: 'primary' }, 'Filter'),
				h('span', { class: 'spacer' }), compareBtn));
		form.addEventListener('submit', e => { e.preventDefault(); state.model = sel.value; state.speed_kmh = spd.value; state.offset = 0; load(); });
		sel.addEventListener('change', () => { state.model = sel.value; state.offset = 0; load(); });
		load();
	})();

	return { unmount() {} };
}

// A row's cells from its stored result: mass in shortest form, the
// parameters it overrides, valid or not (with the failed checks).
function fillRow(full, mdl, cells) {
	const sc = full.scenario || {};
	cells.designCell.textContent = designText(sc.design) || '–';
	cells.massCell.textContent = sc.vehicle_mass_kg != null ? String(shortNum(sc.vehicle_mass_kg)) : '–';
	// the daemon's list knows the overrides exactly; older daemons do not
	if (cells.overCell) fillOverrides(cells.overCell, R.overrides(sc, mdl), mdl);
	const bad = (full.warnings || []).filter(w => w.invalid).map(w => w.code);
	cells.validCell.replaceChildren(full.valid === false ? h('span', { class: 'badge bad', title: bad.join(', ') }, 'invalid')
		: full.valid === true ? h('span', { class: 'badge ok' }, 'valid') : '–');
	cells.validCell.dataset.valid = String(full.valid);
}

// The parameter overrides of the list's {"params.X" | "design.X": v}:
// the design has its own column.
function paramsOnly(ov) {
	return Object.fromEntries(Object.entries(ov).filter(([k]) => k.startsWith('params.')));
}

// Overrides {name: value} (the list's "params.k_L" or the stored
// scenario's "k_L"), the first four shown by the unit of the model's
// parameter table, all in the tooltip in full.
function fillOverrides(cell, ov, mdl) {
	const short = k => k.replace(/^(params|design)\./, '');
	const unit = k => (((mdl && mdl.params) || []).find(p => p.name === short(k)) || {}).unit || '1';
	const names = Object.keys(ov);
	cell.textContent = names.length ? names.slice(0, 4).map(k => `${short(k)}=${fmtUnit(ov[k], unit(k))}`).join(' ') + (names.length > 4 ? ` +${names.length - 4}` : '') : '–';
	cell.title = names.map(k => `${short(k)} = ${ov[k]}`).join('\n');
}

function designText(d) {
	return Object.entries(d || {}).map(([k, v]) => `${k}=${fmtUnit(v, '1')}`).join(' ');
}

// created_at is UTC, "2026-12-21T17:30:00.123456Z" (server/api.c api_time_json)
function fmtDate(v) {
	return v.replace('T', ' ').slice(0, 19);
}
