// view_tests.js - the Tests view: upload a measured crash test (a CSV, or
// a tar / zip of an ISO-MME folder), the stored tests, and one test's page
// (header, channels, vehicle and head figures, a channel raw and filtered
// on one chart).  State in the hash: #/tests?id=...&channel=...&cfc=...
import { api } from './api.js';
import { h, fmt, fmtUnit, unitShown, parseHash, setHash, clearErrors, showError } from './ui.js';
import { timeChart, destroy } from './plots.js';
import { ROLE } from './palette.js';

export const CFC_CLASSES = [60, 180, 600, 1000];

// The upload's content type from the file's name (the daemon also sniffs
// archives, but a CSV is told apart only by its type).
const TYPES = [
	{ ext: '.csv', type: 'text/csv' },
	{ ext: '.tar', type: 'application/x-tar' },
	{ ext: '.zip', type: 'application/zip' },
];

// The figures of a test document: key, title, unit, digits.
const VEHICLE_FIGURES = [
	['speed_kmh', 'Impact speed', 'km/h'],
	['peak_decel_g', 'Peak deceleration (CFC 60)', 'g'],
	['delta_v_kmh', 'Delta-v', 'km/h'],
	['rebound_velocity_kmh', 'Rebound velocity', 'km/h'],
	['dynamic_crush_m', 'Dynamic crush', 'm'],
	['time_of_dynamic_crush_s', 'Time of dynamic crush', 's'],
	['peak_decel_t_s', 'Time of peak deceleration', 's'],
	['olc_g', 'OLC (Euro NCAP)', 'g'],
	['a3ms_g', '3 ms clip (CFC 60)', 'g'],
	['a3ms_t_s', '3 ms clip reached', 's'],
];
const HEAD_FIGURES = [
	['hic15', 'HIC15 (CFC 1000)', '1'],
	['hic36', 'HIC36 (CFC 1000)', '1'],
	['peak_resultant_g', 'Peak resultant', 'g'],
	['peak_resultant_t_s', 'Time of peak resultant', 's'],
	['a3ms_g', '3 ms clip (CFC 1000)', 'g'],
	['a3ms_t_s', '3 ms clip reached', 's'],
	['ais3_risk', 'AIS3+ risk from HIC15', '%'],
];

function typeOf(file) {
	const n = file.name.toLowerCase();
	const t = TYPES.find(x => n.endsWith(x.ext));
	return t ? t.type : null;
}

// A number field of the upload form.
function field(key, label, unit, attrs) {
	return h('div', { class: 'field' }, h('label', {}, label, unit && h('span', { class: 'unit' }, unit)),
		h('input', { dataset: { field: key }, id: `tests-${key.replace(/_/g, '-')}`, ...attrs }));
}

function uploadForm(onUpload) {
	const form = h('form', { class: 'panel form-panel', novalidate: true, id: 'tests-form' },
		h('h2', {}, 'Upload a test'),
		h('div', { class: 'form-error', role: 'alert', hidden: true }),
		h('div', { class: 'field' }, h('label', {}, 'File', h('span', { class: 'unit' }, '.csv, .tar, .zip')),
			h('input', { type: 'file', id: 'tests-file', accept: '.csv,.tar,.zip', dataset: { field: 'file', alias: 'body' } }),
			h('div', { class: 'range-hint' }, 'CSV: a header row, time in s first, then CODE[unit] columns; tar or zip: an ISO-MME folder')),
		field('speed_kmh', 'Impact speed', 'km/h', { type: 'number', step: 'any', class: 'num', placeholder: 'from the test' }),
		h('div', { class: 'range-hint' }, 'needed for a CSV; overrides a test\'s own impact velocity'),
		field('name', 'Name', '', { type: 'text', placeholder: 'from the test' }),
		h('details', {}, h('summary', {}, 'Channel selectors'),
			field('vehicle', 'Vehicle channel', '', { type: 'text', placeholder: '10VEHC??????ACXP' }),
			field('head', 'Head triaxial set', '', { type: 'text', placeholder: '11HEAD0000??AC?P' })),
		h('div', { class: 'buttons' }, h('button', { type: 'submit', class: 'primary', id: 'tests-upload' }, 'Upload')));
	form.addEventListener('submit', e => { e.preventDefault(); onUpload(form); });
	return form;
}

// The list of stored tests; a row links to the test's page.
function testList(items, current) {
	if (!items.length) return h('p', { class: 'placeholder' }, 'No test stored yet: upload one.');
	return h('table', { class: 'compare', id: 'tests-list' },
		h('thead', {}, h('tr', {}, ['name', 'format', 'channels', 'speed (km/h)', 'peak decel (g)', 'HIC15', 'stored'].map(t => h('th', {}, t)))),
		h('tbody', {}, items.map(t => h('tr', { class: t.id === current ? 'active' : '', dataset: { id: t.id } },
			h('td', {}, h('a', { href: `#/tests?id=${t.id}` }, t.name)),
			h('td', {}, t.format),
			h('td', { class: 'num' }, String((t.channels || []).length)),
			h('td', { class: 'num' }, fmtUnit(t.vehicle?.speed_kmh, 'km/h')),
			h('td', { class: 'num' }, fmtUnit(t.vehicle?.peak_decel_g, 'g')),
			h('td', { class: 'num' }, fmtUnit(t.head?.hic15, '1')),
			h('td', {}, String(t.created_at || '').replace('T', ' ').slice(0, 19))))));
}

// Figure cards: data-figure names the key, data-value the exact number.
function figures(doc, list, title, id) {
	if (!doc) return h('div', { class: 'card', id }, h('h3', {}, title), h('p', { class: 'mnotes' }, 'none in this test'));
	return h('div', { class: 'card', id },
		h('h3', {}, title, doc.channel && h('span', { class: 'sub' }, doc.channel), doc.channels && h('span', { class: 'sub' }, doc.channels.join(', '))),
		h('div', { class: 'mcards' }, list.filter(([k]) => doc[k] != null).map(([k, t, unit]) =>
			h('div', { class: 'mcard', dataset: { figure: k, value: String(doc[k]) } },
				h('div', { class: 'mtitle' }, t),
				// by unit (ui.js fmtUnit): a time in ms, the risk (a fraction) in %
				h('div', { class: 'mvalue' }, h('span', { class: 'v' }, unit === '%' ? fmtUnit(doc[k] * 100, '%') : fmtUnit(doc[k], unit)),
					h('span', { class: 'unit' }, unitShown(unit))),
				doc[`${k}_t1_s`] != null && h('div', { class: 'msub' },
					`window ${fmtUnit(doc[`${k}_t1_s`], 's')}–${fmtUnit(doc[`${k}_t2_s`], 's')} ms`)))));
}

function header(test) {
	const rows = Object.entries(test.test || {});
	return h('div', { class: 'card', id: 'tests-header' }, h('h3', {}, 'Header', h('span', { class: 'sub' }, `${test.format} · ${test.id.slice(0, 12)}…`)),
		rows.length ? h('dl', { class: 'kv' }, rows.map(([k, v]) => [h('dt', {}, k), h('dd', { dataset: { key: k } }, v == null ? '–' : String(v))]))
			: h('p', { class: 'mnotes' }, 'no header lines'));
}

function channelTable(test, chosen, onPick) {
	return h('table', { class: 'compare', id: 'tests-channels' },
		h('thead', {}, h('tr', {}, ['code', 'name', 'unit', 'dt (ms)', 't0 (ms)', 'samples'].map(t => h('th', {}, t)))),
		h('tbody', {}, test.channels.map(c => h('tr', { class: c.code === chosen ? 'active' : '', dataset: { code: c.code } },
			h('td', {}, h('a', { href: '#', onclick: e => { e.preventDefault(); onPick(c.code); } }, h('code', {}, c.code))),
			h('td', {}, c.name || ''), h('td', {}, c.unit),
			h('td', { class: 'num', dataset: { value: String(c.dt_s) } }, fmt(c.dt_s * 1000)), h('td', { class: 'num', dataset: { value: String(c.t0_s) } }, fmtUnit(c.t0_s, 's')),
			h('td', { class: 'num' }, String(c.samples))))));
}

export function mount(root) {
	const { params } = parseHash();
	const state = { id: params.get('id'), channel: params.get('channel'), cfc: +params.get('cfc') || 60 };
	if (!CFC_CLASSES.includes(state.cfc)) state.cfc = 60;
	let test = null;
	let seq = 0;            // the latest plot request wins
	const chart = h('div', { class: 'chart', id: 'chart-test' });
	const listEl = h('div', { id: 'tests-list-box' });
	const page = h('div', { id: 'tests-page' });
	const status = h('div', { class: 'status', id: 'tests-status' });
	const form = uploadForm(upload);

	root.append(h('section', { class: 'view view-tests' }, form,
		h('div', { class: 'results-col' },
			h('div', { class: 'toolbar' }, status),
			h('div', { class: 'card' }, h('h3', {}, 'Stored tests'), listEl),
			page)));

	function say(text, cls) { status.textContent = text; status.className = `status ${cls}`; }

	async function upload() {
		clearErrors(form);
		const file = form.querySelector('#tests-file').files[0];
		if (!file) return showError(form, { field: 'file', message: 'choose a .csv, .tar or .zip file' });
		const type = typeOf(file);
		if (!type) return showError(form, { field: 'file', message: `'${file.name}' is not a .csv, .tar or .zip file` });
		const q = {};
		for (const k of ['speed_kmh', 'name', 'vehicle', 'head']) q[k] = form.querySelector(`[data-field="${k}"]`).value.trim();
		say('uploading…', 'busy');
		try {
			const r = await api.uploadTest(file, type, q);
			say(r.status === 201 ? `stored ${r.body.name}` : `${r.body.name} was stored before`, 'ok');
			state.id = r.body.id; state.channel = null;
			await refreshList();
			show(r.body);
		} catch (e) {
			say(`upload refused (${e.status || 'network'})`, 'bad');
			showError(form, e);
		}
	}

	async function refreshList() {
		try {
			const r = await api.tests();
			listEl.replaceChildren(testList(r.items, state.id));
		} catch (e) {
			listEl.replaceChildren(h('p', { class: 'form-error', role: 'alert' }, `cannot list tests: ${e.message}`));
		}
	}

	function sync() { setHash('tests', { id: state.id, channel: state.channel, cfc: state.cfc }); }

	// One test's page; the channel plotted is the URL's, else the vehicle's.
	function show(doc) {
		test = doc;
		const codes = doc.channels.map(c => c.code);
		if (!codes.includes(state.channel)) state.channel = doc.vehicle?.channel || codes[0];
		for (const tr of listEl.querySelectorAll('tbody tr')) tr.classList.toggle('active', tr.dataset.id === doc.id);
		const chSel = h('select', { id: 'tests-channel', 'aria-label': 'channel' }, doc.channels.map(c =>
			h('option', { value: c.code, selected: c.code === state.channel }, `${c.code} · ${c.name || ''} (${c.unit})`)));
		const cfcSel = h('select', { id: 'tests-cfc', 'aria-label': 'CFC class' }, CFC_CLASSES.map(k =>
			h('option', { value: String(k), selected: k === state.cfc }, `CFC ${k}`)));
		chSel.addEventListener('change', () => pick(chSel.value));
		cfcSel.addEventListener('change', () => { state.cfc = +cfcSel.value; plot(); });
		destroy(chart);
		page.replaceChildren(
			h('h2', { id: 'tests-title', dataset: { id: doc.id } }, doc.name),
			doc.vehicle ? h('p', {}, h('a', { id: 'tests-calibrate', href: `#/calibrate?test=${doc.id}` }, 'Calibrate a model to this test'),
				' · its vehicle pulse, filtered, as the target') : '',
			figures(doc.vehicle, VEHICLE_FIGURES, 'Vehicle', 'tests-vehicle'),
			figures(doc.head, HEAD_FIGURES, 'Head', 'tests-head'),
			h('div', { class: 'card' }, h('h3', {}, 'Channel', h('span', { class: 'sub' }, 'raw and SAE J211 filtered')),
				h('div', { class: 'toolbar' }, chSel, cfcSel,
					h('a', { id: 'tests-csv', href: `/api/v1/tests/${doc.id}/channels/${state.channel}.csv?cfc=${state.cfc}` }, 'CSV')),
				chart),
			h('div', { class: 'card' }, h('h3', {}, 'Channels'), h('div', { id: 'tests-channels-box' }, channelTable(doc, state.channel, pick))),
			header(doc));
		plot();
	}

	function pick(code) {
		state.channel = code;
		page.querySelector('#tests-channel').value = code;
		page.querySelector('#tests-channels-box').replaceChildren(channelTable(test, code, pick));
		plot();
	}

	// Raw and filtered on one chart, in the channel's own unit.
	async function plot() {
		sync();
		const my = ++seq, id = test.id, code = state.channel, cfc = state.cfc;
		const ch = test.channels.find(c => c.code === code);
		page.querySelector('#tests-csv').href = `/api/v1/tests/${id}/channels/${code}.csv?cfc=${cfc}`;
		try {
			const [raw, filt] = await Promise.all([api.testChannel(id, code, 0), api.testChannel(id, code, cfc)]);
			if (my !== seq) return;
			timeChart(chart, {
				yLabel: `${ch.name || code} (${ch.unit})`, unit: ch.unit,
				runs: [{ t_s: raw.t_s, curves: [
					{ label: 'raw', values: raw.values, color: ROLE.raw, width: 1 },
					{ label: `CFC ${cfc}`, values: filt.values, color: ROLE.filtered, width: 2 },
				] }],
			});
			chart.dataset.cfc = String(cfc);
			chart.dataset.channel = code;
		} catch (e) {
			if (my === seq) say(`cannot plot ${code}: ${e.message}`, 'bad');
		}
	}

	(async () => {
		await refreshList();
		if (!state.id) return;
		try {
			show(await api.test(state.id));
		} catch (e) {
			say(`cannot load test ${state.id.slice(0, 12)}: ${e.message}`, 'bad');
		}
	})();

	// a link in the list changes the hash: app.js mounts the view afresh
	return { unmount() { destroy(chart); } };
}
