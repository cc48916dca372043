// view_run.js - the Run view: one scenario from a form, its pulse and
// metrics, and several runs overlaid for comparison.
import { api } from './api.js';
import { h, fmtUnit, shortNum, parseHash, setHash, clearErrors, showError } from './ui.js';
import { SERIES, ROLE, ELEMENT, ELEMENT_MORE } from './palette.js';
import { niceStep } from './ticks.js';
import { timeChart, destroy } from './plots.js';
import * as R from './result.js';
import { paramsPanel, memberField } from './params_panel.js';
import { loadCasePicker, fromCanonical, collisionTable, partnerMetricsTable, OVERLAP_NOTE } from './loadcase.js';

const MAX_RUNS = 6;
// A measured acceleration in g per raw unit (docs/signal.md, Units; g =
// 9.81 m/s² as in SPEC §1).  The channel keeps the ISO sign (a frontal
// impact is a negative X acceleration), so deceleration = -a in g.
const G_PER_UNIT = { 'g': 1, 'm/s**2': 1 / 9.81, 'm/s^2': 1 / 9.81, 'm/s2': 1 / 9.81, 'm/s²': 1 / 9.81 };

// A test's vehicle pulse as {t_s, decel_g} from its CFC 60 channel; null
// when the channel's unit is not an acceleration.
export function testDecel(ch) {
	const k = G_PER_UNIT[ch.unit];
	if (k === undefined) return null;
	return { t_s: ch.t_s, decel_g: ch.values.map(a => -a * k) };
}

// A distinct colour per element of one model: the fixed ones for the
// elements every model shares, the others in turn.
function elemColours(elements) {
	const out = {};
	let k = 0;
	for (const el of elements) out[el.name] = ELEMENT[el.name] || ELEMENT_MORE[k++ % ELEMENT_MORE.length];
	return out;
}

// Value of an input as the user typed it: a number when it reads as one,
// else the raw text, so the API (not the browser) judges it.
function inputValue(el) {
	if (el.type === 'checkbox') return el.checked ? 1 : 0;
	const v = el.value.trim();
	const n = Number(v);
	return v !== '' && Number.isFinite(n) ? n : v;
}

// A number input with a slider beside it (both edit the same value).
// A round slider step near 1/200 of the range (the axes' tick step), so
// the slider lands on values people type.
function sliderStep(lo, hi) {
	if (!(hi > lo)) return 0.01;
	return +niceStep(hi - lo, 200).toPrecision(3);
}

// onRelease: called when a slider is let go (live re-run).
function slider(field, p, value, onRelease) {
	// a stored value as people type it (0.066, not 0.06599999999999999)
	value = shortNum(value);
	const num = h('input', { type: 'number', step: 'any', value: String(value), dataset: { field }, 'aria-label': p.name, class: 'num' });
	const rng = h('input', { type: 'range', min: String(p.min), max: String(p.max), step: String(sliderStep(p.min, p.max)), value: String(value), tabindex: -1 });
	num.addEventListener('input', () => { if (num.value !== '') rng.value = num.value; });
	rng.addEventListener('input', () => { num.value = String(+(+rng.value).toPrecision(4)); });
	rng.addEventListener('change', () => onRelease && onRelease());
	const unit = p.unit && p.unit !== '1' ? p.unit : '';
	return h('div', { class: 'field slider' },
		h('label', { title: p.doc || '' }, h('span', { class: p.label ? 'flabel' : 'fname' }, p.label || p.name), unit && h('span', { class: 'unit' }, unit)),
		h('div', { class: 'slider-row' }, rng, num),
		h('div', { class: 'range-hint' }, `${fmtUnit(p.min, p.unit)} – ${fmtUnit(p.max, p.unit)}${unit ? ' ' + unit : ''}${p.doc ? ' · ' + p.doc : ''}`));
}

export function mount(root) {
	let models = [];
	let runs = [];          // [{res, model}]
	let model = null;
	let busy = false;
	let panel = null;       // the parameters panel (params_panel.js)
	let lcPick = null;      // the load-case picker (loadcase.js)
	const liveCb = h('input', { type: 'checkbox', id: 'run-live', checked: true });

	const form = h('form', { class: 'panel form-panel', novalidate: true, id: 'run-form' });
	const chips = h('div', { class: 'chips', id: 'run-chips' });
	const decel = h('div', { class: 'chart', id: 'chart-decel' });
	const deform = h('div', { class: 'chart', id: 'chart-deform' });
	// the other masses (an add-on bumper, kamal's engine and cross-member)
	// on a chart of their own: a bumper's impact spike would flatten the
	// occupant's curve
	const masses = h('div', { class: 'chart', id: 'chart-masses' });
	// a collision's velocities and its figures (hidden for the rigid wall)
	const velocity = h('div', { class: 'chart', id: 'chart-velocity' });
	const velocityCard = h('div', { class: 'card', hidden: true, id: 'run-velocity-card' }, h('h3', {}, 'Velocities', h('span', { class: 'sub' }, 'both vehicles along the vehicle\'s direction of travel: a partner driving toward it is negative')), velocity);
	const collisionEl = h('div', { id: 'run-collision' });
	const collisionCard = h('div', { class: 'card', hidden: true, id: 'run-collision-card' }, h('h3', {}, 'Collision', h('span', { class: 'sub', id: 'run-collision-of' })), collisionEl);
	const massesCard = h('div', { class: 'card', hidden: true }, h('h3', {}, 'Other masses', h('span', { class: 'sub' }, 'deceleration of the masses besides vehicle and occupant (last run)')), masses);
	const metricsEl = h('div', { class: 'metrics', id: 'run-metrics' });
	const warningsEl = h('div', { class: 'warnings', id: 'run-warnings' });
	const metricsOf = h('span', { class: 'sub' });
	const energyEl = h('div', { class: 'energy', id: 'run-energy' });
	const status = h('div', { class: 'status', id: 'run-status' });
	let labels = [];        // the runs' labels, told apart (R.distinctLabels)
	let compare = null;     // a measured test overlaid: {id, name, t_s, decel_g}
	const compareSel = h('select', { id: 'run-compare', 'aria-label': 'compare with a test' }, h('option', { value: '' }, '– none –'));
	compareSel.addEventListener('change', () => loadCompare(compareSel.value).then(() => { syncHash(); render(); }));
	const placeholder = h('div', { class: 'placeholder' },
		h('p', {}, 'Pick a model, speed and design, then Run. Overlay adds a run beside the ones shown.'),
		h('p', {}, 'Try: ',
			h('a', { href: '#/run?model=eidv&speed_kmh=56&with=bl@56', id: 'try-compare' }, 'bl vs eidv at 56 km/h'), ' · ',
			h('a', { href: '#/run?model=bl&speed_kmh=80&with=bl@35,bl@56' }, 'bl at 35, 56 and 80 km/h'), ' · ',
			h('a', { href: '#/run?model=iv&speed_kmh=56&with=id@56,evis@56' }, 'id, evis and iv at 56 km/h')));

	root.append(h('section', { class: 'view view-run' },
		form,
		h('div', { class: 'results-col' },
			h('div', { class: 'toolbar' }, chips, status),
			placeholder,
			h('div', { class: 'card' }, h('h3', {}, 'Deceleration', h('span', { class: 'sub' }, 'vehicle solid, occupant dashed, partner dotted; HIC15 window shaded')),
				h('div', { class: 'field run-compare' }, h('label', {}, 'Compare with a test', h('span', { class: 'unit' }, 'its vehicle channel, CFC 60, in g')), compareSel),
				decel),
			velocityCard,
			collisionCard,
			massesCard,
			h('div', { class: 'card' }, h('h3', {}, 'Structural deformation'), deform),
			h('div', { class: 'card' }, h('h3', {}, 'Metrics', metricsOf), warningsEl, metricsEl),
			h('div', { class: 'card' }, h('h3', {}, 'Energy', h('span', { class: 'sub' }, 'share of the initial kinetic energy at the end of the run')), energyEl))));

	function buildForm(values) {
		const v = values || {};
		const sel = h('select', { dataset: { field: 'model' }, id: 'run-model' },
			models.map(m => h('option', { value: m.id, selected: m.id === model.id, title: m.title || '' }, m.id)));
		sel.addEventListener('change', () => {
			model = models.find(m => m.id === sel.value);
			buildForm({ speed_kmh: inputValue(form.querySelector('[data-field="speed_kmh"]')), load_case: lcPick.read(), structure: readStructure() });
		});
		// a slider let go re-runs the current scenario when Live is on
		const live = () => { if (liveCb.checked && runs.length) run(false); };
		// the ranges the API accepts (GET /api/v1/models scenario_fields)
		const sr = R.scenarioRange('speed_kmh') || { min: 0, max: 120 }, mr = R.scenarioRange('vehicle_mass_kg') || { min: 100, max: 10000 };
		const speed = slider('speed_kmh', { name: 'speed_kmh', label: 'Impact speed', unit: 'km/h', min: sr.min, max: sr.max, doc: 'full frontal, toward the collision partner' }, v.speed_kmh ?? 56, live);
		const mass = slider('vehicle_mass_kg', { name: 'vehicle_mass_kg', label: 'Vehicle mass', unit: 'kg', min: mr.min, max: mr.max, doc: 'scales the model\'s masses, stiffnesses and strokes to this car' }, shortNum(v.vehicle_mass_kg ?? model.vehicle_mass_kg), live);
		const design = model.design.map(p => slider(`design.${p.name}`, p, v.design?.[p.name] ?? p.default, live));
		panel = paramsPanel(model, v.params);
		const nChanged = Object.keys(v.params || {}).length;
		lcPick = loadCasePicker(models, v.load_case, { id: 'run-lc', speed: v.speed_kmh ?? 56 });
		form.replaceChildren(
			h('h2', {}, 'Scenario'),
			h('div', { class: 'form-error', role: 'alert', hidden: true }),
			h('div', { class: 'field' }, h('label', {}, 'Model'), sel, h('div', { class: 'range-hint', id: 'run-model-title' }, h('b', {}, model.title || ''), model.doc ? ` · ${model.doc}` : '')),
			speed, mass,
			h('fieldset', { id: 'run-loadcase' }, h('legend', {}, 'Load case'), lcPick.el, structureField(v.structure)),
			model.design.length ? h('fieldset', {}, h('legend', {}, 'Design factors'), design) : '',
			h('details', { open: nChanged > 0, id: 'run-params-box' }, h('summary', {}, `Model parameters (${model.params.length})`), panel.el),
			h('details', {}, h('summary', {}, 'Simulation'),
				h('div', { class: 'field' }, h('label', {}, 'End time', h('span', { class: 'unit' }, 's')),
					h('input', { type: 'number', step: 'any', class: 'num', dataset: { field: 'end_time_s' }, value: String(v.end_time_s ?? 0.2) })),
				h('div', { class: 'field' }, h('label', {}, 'Sample rate', h('span', { class: 'unit' }, 'Hz')),
					h('input', { type: 'number', step: 'any', class: 'num', dataset: { field: 'sample_rate_hz' }, value: String(v.sample_rate_hz ?? 10000) }))),
			h('div', { class: 'buttons' },
				h('button', { type: 'submit', class: 'primary', id: 'run-btn' }, 'Run'),
				h('button', { type: 'button', id: 'overlay-btn', onclick: () => run(true), title: 'run and keep the runs already shown' }, 'Overlay'),
				h('button', { type: 'button', class: 'ghost', onclick: () => { runs = []; syncHash(); render(); } }, 'Clear')),
			h('label', { class: 'inline live', title: 'letting go of a slider re-runs the current scenario' }, liveCb, ' live: re-run when a slider is let go'));
	}

	// The chain models' structure: elastic (the source's, the default:
	// it rebounds at almost its impact speed) or unloading plastically.
	function structureField(st) {
		const plastic = st && st.unloading === 'plastic';
		const sel = h('select', { dataset: { field: 'structure.unloading' }, id: 'run-structure' },
			h('option', { value: 'elastic', selected: !plastic }, 'elastic (the source\'s: rebounds at almost the impact speed)'),
			h('option', { value: 'plastic', selected: plastic }, 'plastic unloading'));
		const slope = h('input', { type: 'number', step: 'any', class: 'num', dataset: { field: 'structure.unloading_slope_n_per_m' }, id: 'run-structure-slope',
			placeholder: 'default 5e7 × B', value: plastic && st.unloading_slope_n_per_m != null ? String(st.unloading_slope_n_per_m) : '', disabled: !plastic });
		sel.addEventListener('change', () => { slope.disabled = sel.value !== 'plastic'; });
		return h('div', { class: 'field' }, h('label', {}, 'Structure unloading', h('span', { class: 'unit' }, 'chain models')), sel,
			h('div', { class: 'field' }, h('label', {}, 'Unloading slope', h('span', { class: 'unit' }, 'N/m')), slope,
				h('div', { class: 'range-hint' }, '1e3 – 1e11 N/m; blank: 5e7 N/m scaled with the mass')));
	}

	function readStructure() {
		const sel = form.querySelector('[data-field="structure.unloading"]');
		if (!sel || sel.value !== 'plastic') return undefined;
		const st = { unloading: 'plastic' };
		const k = inputValue(form.querySelector('[data-field="structure.unloading_slope_n_per_m"]'));
		if (k !== '') st.unloading_slope_n_per_m = k;
		return st;
	}

	// The scenario the form describes (numbers as typed; the API checks).
	function scenario() {
		const get = f => form.querySelector(`[data-field="${f}"]`);
		const sc = { model: model.id, speed_kmh: inputValue(get('speed_kmh')) };
		const mass = inputValue(get('vehicle_mass_kg'));
		if (mass !== (model.vehicle_mass_kg ?? mass)) sc.vehicle_mass_kg = mass;
		if (model.design.length) {
			sc.design = {};
			for (const p of model.design) sc.design[p.name] = inputValue(get(`design.${p.name}`));
		}
		const params = {};
		for (const p of model.params) {
			const el = get(`params.${p.name}`), val = inputValue(el);
			if (val !== p.default) params[p.name] = val;
		}
		if (Object.keys(params).length) sc.params = params;
		const et = inputValue(get('end_time_s')), sr = inputValue(get('sample_rate_hz'));
		if (et !== 0.2) sc.end_time_s = et;
		if (sr !== 10000) sc.sample_rate_hz = sr;
		const lc = lcPick.read(), st = readStructure();
		if (lc) sc.load_case = lc;
		if (st) sc.structure = st;
		return sc;
	}

	function syncHash() {
		const sc = scenario(), q = { model: sc.model, speed_kmh: sc.speed_kmh, vehicle_mass_kg: sc.vehicle_mass_kg,
			end_time_s: sc.end_time_s, sample_rate_hz: sc.sample_rate_hz };
		for (const [k, v] of Object.entries(sc.design || {})) q[k] = v;
		for (const [k, v] of Object.entries(sc.params || {})) q[`p.${k}`] = v;
		const others = runs.slice(0, -1).map(r => r.res.id);
		if (others.length) q.with = others.join(',');
		if (compare) q.test = compare.id;
		if (sc.load_case) q.lc = JSON.stringify(sc.load_case);
		if (sc.structure) q.st = JSON.stringify(sc.structure);
		setHash('run', q);
	}

	async function run(overlay) {
		if (busy) return;
		busy = true;
		clearErrors(form);
		status.textContent = 'running…';
		status.className = 'status busy';
		const t0 = performance.now();
		try {
			const res = await api.simulate({ ...scenario(), pulse: true });
			const entry = { res, model };
			if (overlay || !runs.length) runs.push(entry);
			else runs[runs.length - 1] = entry;
			if (runs.length > MAX_RUNS) runs.shift();
			const ms = performance.now() - t0;
			status.textContent = `${res.cached ? 'cached' : 'simulated'} · ${fmtUnit(res.solver?.wall_s, 's')} ms solver · ${ms.toFixed(0)} ms round trip`;
			status.className = 'status ok';
			syncHash();
			render();
		} catch (e) {
			status.textContent = 'error';
			status.className = 'status bad';
			showError(form, atMember(e));
		} finally {
			busy = false;
		}
	}

	// An error about a member's curve goes to that member's group (opened),
	// unless it names an input shown there.
	function atMember(err) {
		const name = memberField(err, model);
		if (!name) return err;
		form.querySelector('#run-params-box').open = true;
		panel.open(name);
		const input = form.querySelector(`[data-field="${CSS.escape(String(err.field))}"]`);
		if (input && input.offsetParent) return err;
		return Object.assign(Object.create(Object.getPrototypeOf(err)), err, { message: err.message, field: `vehicle.members.${name}` });
	}

	function colours(i, n) {
		if (n === 1) return { vehicle: ROLE.vehicle, occupant: ROLE.occupant, deform: ROLE.deformation, partner: ROLE.partner };
		const c = SERIES[i % SERIES.length];
		return { vehicle: c, occupant: c, deform: c, partner: c };
	}

	function partnerName(res) {
		const t = res.partner && res.partner.type;
		return res.partner && res.partner.model ? `partner ${res.partner.model}` : t === 'moving_barrier' ? 'trolley' : 'partner';
	}

	// Both vehicles' velocities on the pulses' time axis (runs against a
	// partner only: the rigid wall has no velocity arrays).
	function renderVelocity() {
		const coll = runs.map((r, i) => ({ r, i })).filter(x => x.r.res.collision && R.pulse(x.r.res) && R.pulse(x.r.res).vehicle_velocity_kmh);
		velocityCard.hidden = !coll.length;
		if (!coll.length) { destroy(velocity); velocity.replaceChildren(); return; }
		const n = runs.length, single = n === 1;
		timeChart(velocity, { yLabel: 'velocity (km/h)', unit: 'km/h', height: 260, runs: coll.map(({ r, i }) => {
			const p = R.pulse(r.res), c = colours(i, n), tag = single ? '' : `${labels[i]} · `;
			const curves = [{ label: `${tag}vehicle`, values: p.vehicle_velocity_kmh, color: c.vehicle },
				{ label: `${tag}occupant`, values: p.occupant_velocity_kmh, color: c.occupant, dash: [6, 3] }];
			if (r.res.partner && r.res.partner.type !== 'deformable_barrier')
				curves.push({ label: `${tag}${partnerName(r.res)}`, values: p.partner_velocity_kmh, color: c.partner, dash: [2, 3] });
			return { t_s: p.t_s, curves };
		}) });
	}

	// The last run's collision figures and its partner's metrics.
	function renderCollision() {
		const last = runs.length ? runs[runs.length - 1].res : null;
		const tbl = last && collisionTable(last);
		collisionCard.hidden = !tbl;
		if (!tbl) { collisionEl.replaceChildren(); return; }
		collisionCard.querySelector('#run-collision-of').textContent = `${labels[labels.length - 1]} · ${last.collision.note || OVERLAP_NOTE}`;
		const pm = partnerMetricsTable(last);
		collisionEl.replaceChildren(tbl, pm ? h('h4', { class: 'lc-h4' }, 'Metrics of both vehicles') : h('div', { class: 'mnotes' }, 'A barrier has no occupant: only the vehicle has metrics.'), pm || '');
	}

	function render() {
		placeholder.hidden = runs.length > 0;
		labels = R.distinctLabels(runs);
		chips.replaceChildren(...runs.map((r, i) => {
			const c = colours(i, runs.length).vehicle;
			return h('span', { class: `chip ${r.res.valid === false ? 'invalid' : ''}`, style: { borderColor: c }, dataset: { valid: String(r.res.valid !== false) } },
				h('span', { class: 'swatch', style: { background: c } }),
				labels[i], r.res.valid === false && h('span', { class: 'badge bad', title: 'the simulation\'s own checks failed: see the warnings' }, 'invalid'),
				h('a', { href: `/api/v1/simulations/${r.res.id}/report.html`, target: '_blank', title: 'printable report' }, 'report'),
				h('a', { href: `/api/v1/simulations/${r.res.id}`, target: '_blank', title: 'result JSON' }, 'JSON'),
				h('a', { href: `/api/v1/simulations/${r.res.id}/pulse.csv`, title: 'pulse CSV' }, 'CSV'),
				h('button', { type: 'button', class: 'x', title: 'remove', onclick: () => { runs.splice(i, 1); syncHash(); render(); } }, '×'));
		}));
		const n = runs.length;
		const single = n === 1;
		const measured = compare ? [{ t_s: compare.t_s, curves: [{ label: compare.name, values: compare.decel_g, color: ROLE.measured, width: 1.5, dash: [2, 2] }] }] : [];
		timeChart(decel, {
			yLabel: 'deceleration (g)', unit: 'g',
			runs: [...runs.map((r, i) => {
				const p = R.pulse(r.res), c = colours(i, n), hc = R.hic(r.res);
				const tag = single ? '' : `${labels[i]} · `;
				return { t_s: p.t_s, curves: [
					{ label: `${tag}vehicle`, values: p.vehicle_decel_g, color: c.vehicle },
					{ label: `${tag}occupant`, values: p.occupant_decel_g, color: c.occupant, dash: [6, 3],
						hic: { t1_s: hc.t1_s, t2_s: hc.t2_s, label: `HIC15 ${R.fmtMetric('hic15', hc.value)}` } },
					// the partner's body or trolley, along its own travel
					...(r.res.collision && p.partner_decel_g ? [{ label: `${tag}${partnerName(r.res)}`, values: p.partner_decel_g, color: c.partner, dash: [2, 3] }] : []),
				] };
			}), ...measured],
		});
		timeChart(deform, {
			yLabel: 'deformation (m)', unit: 'm', height: 240,
			runs: runs.map((r, i) => {
				const p = R.pulse(r.res);
				return { t_s: p.t_s, curves: [{ label: single ? 'deformation' : labels[i], values: p.deformation_m, color: colours(i, n).deform }] };
			}),
		});
		renderVelocity();
		renderCollision();
		renderMasses();
		renderMetrics();
		renderEnergy();
	}

	function renderMetrics() {
		if (!runs.length) { metricsEl.replaceChildren(); warningsEl.replaceChildren(); metricsOf.textContent = ''; return; }
		const last = runs[runs.length - 1].res;
		metricsOf.textContent = runs.length > 1 ? `cards: ${labels[labels.length - 1]}; table: every run` : labels[0];
		renderWarnings(last);
		const hc = R.hic(last);
		// titles and units from the daemon's metric list (result.js); the
		// numbers by unit (fmtMetric), the exact value in data-value
		const card = (name, sub, extra) => { const unit = R.metricUnitShown(name); return h('div', { class: `mcard ${extra || ''}`, dataset: { metric: name, value: String(R.metric(last, name)) } },
			h('div', { class: 'mtitle' }, R.metricTitle(name)), h('div', { class: 'mvalue' }, h('span', { class: 'v' }, R.fmtMetric(name, R.metric(last, name))), unit && h('span', { class: 'unit' }, unit)), sub && h('div', { class: 'msub' }, sub)); };
		const ms = t => fmtUnit(t, 's');
		const at = time => `at ${ms(R.metric(last, time))} ms`;
		const risk = R.metric(last, 'ais3_risk');
		const cards = h('div', { class: 'mcards' },
			card('hic15', `window ${ms(hc.t1_s)}–${ms(hc.t2_s)} ms`, 'big'),
			// a probability, shown in per cent
			card('ais3_risk', 'NHTSA lognormal from HIC15', `big ${risk > 0.2 ? 'warn' : ''}`),
			card('peak_occupant_decel_g', at('peak_occupant_decel_t_s')),
			card('peak_vehicle_decel_g', at('peak_vehicle_decel_t_s')),
			card('max_deformation_m', at('max_deformation_t_s')),
			card('max_occupant_excursion_m'),
			card('hic36', R.metric(last, 'hic36_t1_s') != null ? `window ${ms(R.metric(last, 'hic36_t1_s'))}–${ms(R.metric(last, 'hic36_t2_s'))} ms` : ''),
			card('rebound_velocity_kmh'),
			card('max_vehicle_travel_m'),
			card('addon_energy_ratio', `whole run ${R.fmtMetric('addon_energy_ratio_total', R.metric(last, 'addon_energy_ratio_total'))} ${R.metricUnitShown('addon_energy_ratio_total')}`),
			card('delta_err_g'));
		const st = R.stops(last);
		const notes = h('div', { class: 'mnotes' }, st.length ? `End stops reached: ${st.join(', ')}.` : 'No end stop reached.',
			` Energy balance error ${R.fmtMetric('energy_balance_error', R.metric(last, 'energy_balance_error'))} %.`);
		let table = null;
		if (runs.length > 1) {
			table = h('table', { class: 'compare' },
				h('thead', {}, h('tr', {}, h('th', {}, 'metric'), runs.map((r, i) => h('th', {}, h('span', { class: 'swatch', style: { background: colours(i, runs.length).vehicle } }), labels[i])))),
				h('tbody', {}, h('tr', { class: 'valid-row' }, h('td', {}, 'valid'), runs.map(r => h('td', { class: r.res.valid === false ? 'num invalid' : 'num' },
					r.res.valid === false ? `no (${(r.res.warnings || []).filter(w => w.invalid).map(w => w.code).join(', ')})` : 'yes'))),
				R.namedMetrics().map(name => h('tr', {},
					h('td', {}, R.metricTitle(name), R.metricUnitShown(name) && h('span', { class: 'unit' }, ` ${R.metricUnitShown(name)}`)),
					runs.map(r => { const v = R.metric(r.res, name); return h('td', { class: 'num', dataset: { value: String(v) } }, R.fmtMetric(name, v)); })))));
		}
		metricsEl.replaceChildren(cards, notes, table || '');
	}

	function renderMasses() {
		const p = runs.length ? R.pulse(runs[runs.length - 1].res) : null;
		const more = R.otherDecels(p);
		massesCard.hidden = !more.length;
		if (!more.length) { destroy(masses); masses.replaceChildren(); return; }
		timeChart(masses, { yLabel: 'deceleration (g)', unit: 'g', height: 220, runs: [{ t_s: p.t_s, curves: more.map((o, k) => ({
			label: o.name.replace(/_decel_g$/, '').replace(/_/g, ' '), values: o.values, color: ELEMENT_MORE[k % ELEMENT_MORE.length] })) }] });
	}

	// A result's warnings beside its cards: the ones that make it invalid
	// first and prominent, the others as notes.
	function renderWarnings(res) {
		const ws = (res.warnings || []).slice().sort((a, b) => (b.invalid ? 1 : 0) - (a.invalid ? 1 : 0));
		if (!ws.length) { warningsEl.replaceChildren(); return; }
		warningsEl.replaceChildren(
			res.valid === false ? h('div', { class: 'banner bad', role: 'alert', id: 'run-invalid' }, 'This result is invalid: do not use its figures.') : '',
			h('ul', { class: 'wlist' }, ws.map(w => h('li', { class: w.invalid ? 'w-invalid' : 'w-note', dataset: { code: w.code } },
				h('span', { class: `badge ${w.invalid ? 'bad' : 'warn'}` }, w.invalid ? 'invalid' : 'warning'), ' ', h('code', {}, w.code), ': ', w.message))));
	}

	function renderEnergy() {
		energyEl.replaceChildren(...runs.map((r, i) => {
			const e = R.energy(r.res);
			if (!e.initial) return '';
			const segs = [];
			const col = elemColours(e.elements);
			const docs = Object.fromEntries(((r.model && r.model.elements) || []).map(x => [x.name, x.doc]));
			e.elements.forEach(el => {
				const c = col[el.name];
				const what = docs[el.name] ? `${el.name} (${docs[el.name]})` : el.name;
				segs.push({ label: `${what} dissipated`, v: el.dissipated, c, cls: '' });
				if (el.stored > e.initial * 1e-4) segs.push({ label: `${what} stored`, v: el.stored, c, cls: 'stored' });
			});
			segs.push({ label: 'kinetic at end', v: e.kinetic_end, c: ROLE.kinetic, cls: 'kin' });
			const bar = h('div', { class: 'ebar' }, segs.filter(s => s.v > 0).map(s => {
				const pct = 100 * s.v / e.initial;
				return h('div', { class: `eseg ${s.cls}`, style: { width: `${pct}%`, background: s.c }, title: `${s.label}: ${fmtUnit(s.v, 'J')} kJ (${pct.toFixed(1)} %)` },
					pct > 7 ? `${pct.toFixed(0)}%` : '');
			}));
			const legend = h('div', { class: 'elegend' }, e.elements.map(el => h('span', { title: docs[el.name] || '' },
				h('span', { class: 'swatch', style: { background: col[el.name] } }),
				`${el.name}${docs[el.name] ? ` (${docs[el.name]})` : ''} ${(100 * (el.dissipated + el.stored) / e.initial).toFixed(1)} %`)),
				h('span', {}, h('span', { class: 'swatch', style: { background: ROLE.kinetic } }), `kinetic at end ${(100 * e.kinetic_end / e.initial).toFixed(1)} %`),
				h('span', {}, h('span', { class: 'swatch stored' }), 'hatched: stored elastically'));
			return h('div', { class: 'erow' },
				h('div', { class: 'elabel' }, runs.length > 1 && h('span', { class: 'swatch', style: { background: colours(i, runs.length).vehicle } }),
					`${labels[i]} · ${fmtUnit(e.initial, 'J')} kJ initial`),
				bar, legend, sidesBar(r.res));
		}));
	}

	// Against a partner: the energy each side absorbed (the collision
	// block's; the face counts to the partner), as shares of their sum.
	function sidesBar(res) {
		const ea = res.collision && res.collision.energy_absorbed_j;
		const sum = ea ? ea.vehicle + ea.partner : 0;
		if (!(sum > 0)) return '';
		const sides = [['vehicle', ROLE.vehicle, ea.vehicle], ['partner', ROLE.partner, ea.partner]];
		return h('div', { class: 'eside', dataset: { vehicle: String(ea.vehicle), partner: String(ea.partner) } },
			h('div', { class: 'elabel' }, `absorbed per side · ${fmtUnit(sum, 'J')} kJ`),
			h('div', { class: 'ebar' }, sides.filter(x => x[2] > 0).map(([n, c, v]) => {
				const pct = 100 * v / sum;
				return h('div', { class: 'eseg', style: { width: `${pct}%`, background: c }, title: `${n}: ${fmtUnit(v, 'J')} kJ (${pct.toFixed(1)} %)` }, pct > 7 ? `${pct.toFixed(0)}%` : '');
			})),
			h('div', { class: 'elegend' }, sides.map(([n, c, v]) => h('span', {}, h('span', { class: 'swatch', style: { background: c } }),
				`${n === 'partner' ? partnerName(res) : 'vehicle'} ${fmtUnit(v, 'J')} kJ`))));
	}

	// The stored tests in the compare select (those with a vehicle channel).
	async function listTests(chosen) {
		let items = [];
		try { items = (await api.tests()).items.filter(t => t.vehicle); } catch { items = []; }
		compareSel.replaceChildren(h('option', { value: '' }, '– none –'), ...items.map(t =>
			h('option', { value: t.id, selected: t.id === chosen, dataset: { channel: t.vehicle.channel } }, `${t.name} · ${fmtUnit(t.vehicle.speed_kmh, 'km/h')} km/h`)));
		return items;
	}

	// Overlay test id's vehicle pulse (none for ''); the status says why not.
	async function loadCompare(id) {
		compare = null;
		if (!id) return;
		try {
			const t = await api.test(id);
			const d = testDecel(await api.testChannel(id, t.vehicle.channel, 60));
			if (!d) throw new Error(`channel ${t.vehicle.channel} is not an acceleration`);
			compare = { id, name: t.name, ...d };
		} catch (e) {
			status.textContent = `cannot overlay test: ${e.message}`;
			status.className = 'status bad';
		}
	}

	// A run named in the URL: a stored simulation's id, or "model@speed"
	// for that model's defaults.
	async function loadRun(id) {
		const short = /^([a-z][a-z0-9_]*)@([0-9.]+)$/.exec(id);
		if (short) return api.simulate({ model: short[1], speed_kmh: +short[2], pulse: true });
		const stored = await api.simulation(id);
		if (stored.pulse && stored.pulse.t_s) return stored;
		// stored without its pulse: run it again asking for one
		return api.simulate({ ...stored.scenario, pulse: true });
	}

	(async () => {
		try {
			models = await api.models();
		} catch (e) {
			form.replaceChildren(h('div', { class: 'form-error', role: 'alert' }, `cannot load models: ${e.message}`));
			return;
		}
		const { params } = parseHash();
		const get = k => params.get(k);
		const num = k => { const v = get(k); return v == null || v === '' || !Number.isFinite(+v) ? undefined : +v; };
		const jsonParam = k => { try { const o = JSON.parse(get(k) || 'null'); return o && typeof o === 'object' ? o : undefined; } catch { return undefined; } };
		let values = {};
		let fromId = null;
		if (get('id')) {
			try {
				fromId = await loadRun(get('id'));
				values = fromId.scenario;
				model = models.find(m => m.id === values.model);
				const changed = {};
				for (const p of model.params) if (values.params && values.params[p.name] !== p.default) changed[p.name] = values.params[p.name];
				values = { ...values, params: changed, load_case: fromCanonical(values.load_case, models) };
			} catch (e) {
				status.textContent = `cannot load ${get('id')}: ${e.message}`;
				status.className = 'status bad';
			}
		}
		if (!model) {
			model = models.find(m => m.id === get('model')) || models.find(m => m.id === 'bl') || models[0];
			values = { speed_kmh: num('speed_kmh'), vehicle_mass_kg: num('vehicle_mass_kg'), end_time_s: num('end_time_s'), sample_rate_hz: num('sample_rate_hz'), design: {}, params: {} };
			for (const p of model.design) if (num(p.name) !== undefined) values.design[p.name] = num(p.name);
			for (const p of model.params) if (num(`p.${p.name}`) !== undefined) values.params[p.name] = num(`p.${p.name}`);
			values.load_case = fromCanonical(jsonParam('lc'), models);
			values.structure = jsonParam('st');
		}
		buildForm(values);
		if (await listTests(get('test')).then(l => l.some(t => t.id === get('test')))) await loadCompare(get('test'));
		form.addEventListener('submit', e => { e.preventDefault(); run(false); });
		for (const id of (get('with') || '').split(',').filter(Boolean).slice(0, MAX_RUNS - 1)) {
			try {
				const res = await loadRun(id);
				runs.push({ res, model: models.find(m => m.id === res.scenario.model) });
			} catch (e) {
				status.textContent = `cannot load run ${id.slice(0, 12)}: ${e.message}`;
			}
		}
		if (fromId) {
			runs.push({ res: fromId, model });
			syncHash();
			render();
		} else if (get('model')) {
			run(runs.length > 0);
		} else {
			render();
		}
	})();

	return { unmount() { destroy(decel); destroy(deform); destroy(masses); destroy(velocity); } };
}
