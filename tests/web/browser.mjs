// browser.mjs - the web views in real Chromium (Debian's package) driven by
// playwright-core, against a running crashpulsed.
//   node tests/web/browser.mjs http://127.0.0.1:PORT/ SCREENSHOT_DIR
// Prints "ok NAME" / "FAIL NAME: why" per test and "N passed, N failed".
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import path from 'node:path';
import { execFileSync } from 'node:child_process';

const base = process.argv[2];
const shots = process.argv[3] || 'tests/web/screenshots';
const origin = new URL(base).origin;
const chrome = process.env.CHROMIUM || '/usr/bin/chromium';
fs.mkdirSync(shots, { recursive: true });

let passed = 0, failed = 0, skipped = 0;
const requests = [];      // every URL the browser asked for
const pageErrors = [];    // uncaught exceptions and console errors

function assert(cond, msg) { if (!cond) throw new Error(msg); }
function near(a, b, rel, msg) {
	assert(Number.isFinite(a) && Number.isFinite(b) && Math.abs(a - b) <= rel * Math.max(Math.abs(a), Math.abs(b)), `${msg}: ${a} vs ${b} (rel ${rel})`);
}

class Skip extends Error {}

async function test(name, fn) {
	const t0 = Date.now();
	try {
		await fn();
		passed++;
		console.log(`ok   ${name} (${Date.now() - t0} ms)`);
	} catch (e) {
		if (e instanceof Skip) { skipped++; console.log(`SKIP ${name}: ${e.message}`); return; }
		failed++;
		console.log(`FAIL ${name}: ${e.message.split('\n')[0]}`);
	}
}

// The API straight from node (same origin as the page), to compare what
// the page shows with what the daemon says.
async function api(method, p, body) {
	const r = await fetch(new URL(p, base), { method, headers: body ? { 'Content-Type': 'application/json' } : {}, body: body ? JSON.stringify(body) : undefined });
	const text = await r.text();
	return { status: r.status, headers: r.headers, body: text ? JSON.parse(text) : null };
}

// The page's number formatting (web/ui.js fmt) for the HIC shown.
function fmt(v, digits = 4) {
	if (v === 0) return '0';
	const a = Math.abs(v);
	if (a >= 1e6 || a < 1e-3) return v.toExponential(2);
	return Number(v.toPrecision(digits)).toString();
}

// The page's numbers by unit (web/ui.js fmtUnit, report/report.c
// report_fmt_unit) for the views that read them so.
const BY_UNIT = { 'g': { sig: 3 }, '1': { sig: 3 }, '%': { sig: 3 }, 'm': { dec: 3 }, 'mm': { dec: 1 }, 'km/h': { dec: 1 }, 'kg': { dec: 1 },
	's': { dec: 1, scale: 1e3 }, 'ms': { dec: 1 }, 'J': { sig: 3, scale: 1e-3 }, 'kJ': { sig: 3 }, 'N': { sig: 4 }, 'kN': { sig: 3 }, 'N/m': { sig: 4 }, 'N*s/m': { sig: 4 } };
function sigText(v, sig) {
	const a = Math.abs(v);
	if (a >= 1e6 || a < 1e-3) return v.toExponential(sig - 1).replace(/\.?0+e/, 'e');
	return String(Number(v.toFixed(Math.max(0, sig - 1 - Math.floor(Math.log10(a))))));
}
function fmtUnit(v, unit) {
	if (v == null || !Number.isFinite(v)) return '–';
	const r = BY_UNIT[unit];
	if (!r) return fmt(v);
	const x = v * (r.scale || 1);
	if (x === 0) return '0';
	if (r.sig) return sigText(x, r.sig);
	const t = String(Number(x.toFixed(r.dec)));
	return t === '0' ? sigText(x, 2) : t;
}

const userDir = fs.mkdtempSync(path.join(os.tmpdir(), 'crashpulse-chromium-'));
const ctx = await chromium.launchPersistentContext(userDir, {
	executablePath: chrome,
	headless: true,
	viewport: { width: 1400, height: 1000 },
	args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
		'--disable-component-update', '--disable-sync', '--disable-default-apps', '--no-default-browser-check'],
});
ctx.on('request', r => requests.push(r.url()));
const page = ctx.pages()[0] || await ctx.newPage();
page.setDefaultTimeout(20000);
page.on('pageerror', e => pageErrors.push(`pageerror: ${e.message}`));
page.on('console', m => {
	// a 4xx answer the test provoked is logged by Chromium as an error: not the page's fault
	if (m.type() === 'error' && !/status of 4\d\d/.test(m.text())) pageErrors.push(`console: ${m.text()}`);
});

async function go(hash) {
	await page.goto(new URL(hash, base).href);
}
async function shot(name) {
	await page.waitForTimeout(150);
	await page.screenshot({ path: path.join(shots, `${name}.png`), fullPage: true });
}
const hicText = () => page.textContent('[data-metric="hic15"] .v');
let optUrl = null;   // the optimise test's page (both jobs in the hash)
// a job submitted through the API, followed to its end
async function jobDone(kind, problem, timeout = 120000) {
	const r = await api('POST', `/api/v1/${kind}`, problem);
	assert(r.status === 200 || r.status === 202, `POST ${kind}: ${r.status} ${JSON.stringify(r.body).slice(0, 200)}`);
	const t0 = Date.now();
	for (;;) {
		const j = (await api('GET', `/api/v1/jobs/${r.body.id}`)).body;
		if (j.status === 'done' || j.status === 'failed' || j.status === 'cancelled') return j;
		assert(Date.now() - t0 < timeout, `job ${r.body.id} still ${j.status}`);
		await new Promise(res => setTimeout(res, 200));
	}
}

try {
	const models = (await api('GET', '/api/v1/models')).body.models;

	await test('load / shows the Run view with every model', async () => {
		const r = await page.goto(base);
		assert(r.status() === 200, `GET / -> ${r.status()}`);
		await page.waitForSelector('#run-model option', { state: 'attached' });
		const opts = await page.$$eval('#run-model option', o => o.map(x => x.value));
		assert(opts.length === models.length, `${opts.length} models in the picker, API has ${models.length}`);
		assert(await page.getAttribute('nav a.active', 'data-view') === 'run', 'Run tab not active');
		assert(await page.title() === 'Run · crashpulse', `title ${await page.title()}`);
		await page.waitForSelector('#health.ok');
		assert(await page.getAttribute('body', 'data-ready') === '1', 'the modules did not start');
	});

	const sc56 = { model: 'bl', speed_kmh: 56 };
	let apiBl = null;
	await test('run a scenario through the form: points drawn and HIC equal the API\'s', async () => {
		await go('/#/run');
		await page.waitForSelector('#run-model option', { state: 'attached' });
		await page.selectOption('#run-model', 'bl');
		await page.fill('[data-field="speed_kmh"]', '56');
		await page.click('#run-btn');
		await page.waitForSelector('.chip');
		await page.waitForFunction(() => document.querySelector('#chart-decel')?._uplot);
		apiBl = (await api('POST', '/api/v1/simulations', { ...sc56, pulse: true })).body;
		const n = apiBl.pulse.t_s.length;
		const drawn = await page.evaluate(() => {
			const u = document.querySelector('#chart-decel')._uplot, d = document.querySelector('#chart-deform')._uplot;
			return { x: u.data[0].length, series: u.data.slice(1).map(s => s.length), attr: +document.querySelector('#chart-decel').dataset.points, dx: d.data[0].length,
				labels: u.axes.map(a => a.label), canvas: u.ctx.canvas.width };
		});
		assert(n === 2001, `API pulse has ${n} samples, expected 0.2 s x 10 kHz + 1 = 2001`);
		assert(drawn.x === n && drawn.attr === n && drawn.dx === n, `chart x has ${drawn.x} points (attr ${drawn.attr}, deformation ${drawn.dx}), API ${n}`);
		assert(drawn.series.length === 2 && drawn.series.every(l => l === n), `series lengths ${drawn.series}`);
		assert(drawn.labels[0] === 'time (ms)' && drawn.labels[1] === 'deceleration (g)', `axis labels ${drawn.labels}`);
		assert(drawn.canvas > 300, 'canvas not sized');
		const shown = await hicText();
		assert(shown === fmtUnit(apiBl.metrics.hic15, '1'), `HIC shown ${shown}, API ${apiBl.metrics.hic15}`);
		const exact = +(await page.getAttribute('[data-metric="hic15"]', 'data-value'));
		assert(exact === apiBl.metrics.hic15, `HIC data-value ${exact} != API ${apiBl.metrics.hic15}`);
		const win = await page.textContent('[data-metric="hic15"] .msub');
		assert(win.includes(`${fmtUnit(apiBl.metrics.hic15_t1_s, 's')}–${fmtUnit(apiBl.metrics.hic15_t2_s, 's')} ms`), `HIC window text '${win}'`);
		const hash = await page.evaluate(() => location.hash);
		assert(/model=bl/.test(hash) && /speed_kmh=56/.test(hash), `URL does not hold the scenario: ${hash}`);
	});

	await test('the HIC15 window is shaded on the occupant curve', async () => {
		const r = await page.evaluate(() => {
			const u = document.querySelector('#chart-decel')._uplot;
			const s = u.series.find(x => x._hic);
			if (!s) return null;
			// sample a pixel inside the window just above the zero line
			const x = Math.round(u.valToPos((s._hic.t1 + s._hic.t2) / 2, 'x', true));
			const y = Math.round(u.valToPos(1, 'y', true));
			const px = u.ctx.getImageData(x, y, 1, 1).data;
			return { label: s.label, t1: s._hic.t1, t2: s._hic.t2, px: Array.from(px) };
		});
		assert(r, 'no series carries the HIC window');
		assert(/occupant/.test(r.label), `window on series '${r.label}'`);
		near(r.t1, apiBl.metrics.hic15_t1_s * 1000, 1e-9, 'window t1');
		near(r.t2, apiBl.metrics.hic15_t2_s * 1000, 1e-9, 'window t2');
		// shaded: reddish tint, not the white plot background
		assert(r.px[3] > 0 && r.px[0] > r.px[2] + 10, `pixel inside the window is ${r.px}`);
	});

	await test('live: letting go of the speed slider re-runs the scenario', async () => {
		const slid = '.slider:has([data-field="speed_kmh"]) input[type=range]';
		await page.$eval(slid, el => { el.value = '40'; el.dispatchEvent(new Event('input')); el.dispatchEvent(new Event('change')); });
		const want = (await api('POST', '/api/v1/simulations', { model: 'bl', speed_kmh: 40 })).body.metrics.hic15;
		await page.waitForFunction(v => document.querySelector('[data-metric="hic15"]')?.dataset.value === String(v), want);
		assert(await page.inputValue('[data-field="speed_kmh"]') === '40', 'number field not following the slider');
		assert(await page.$$eval('.chip', c => c.length) === 1, 'live run added a run instead of replacing it');
		await page.fill('[data-field="speed_kmh"]', '56');
		await page.click('#run-btn');
		await page.waitForFunction(v => document.querySelector('[data-metric="hic15"]')?.dataset.value === String(v), apiBl.metrics.hic15);
	});

	await test('overlay bl vs eidv at 56 km/h, URL restores both', async () => {
		await page.selectOption('#run-model', 'eidv');
		await page.fill('[data-field="speed_kmh"]', '56');
		await page.click('#overlay-btn');
		await page.waitForFunction(() => document.querySelectorAll('.chip').length === 2);
		await page.waitForFunction(() => document.querySelector('#chart-decel')._uplot.series.length === 5);
		const eidv = (await api('POST', '/api/v1/simulations', { model: 'eidv', speed_kmh: 56 })).body;
		const cols = await page.$$eval('table.compare thead th', t => t.length);
		assert(cols === 3, `comparison table has ${cols - 1} run columns`);
		assert(await hicText() === fmtUnit(eidv.metrics.hic15, '1'), `HIC shown ${await hicText()}, eidv API ${eidv.metrics.hic15}`);
		assert(eidv.metrics.hic15 < apiBl.metrics.hic15, 'eidv should lower HIC15 against bl at 56 km/h');
		const bars = await page.$$eval('.ebar', b => b.length);
		assert(bars === 2, `${bars} energy bars`);
		await shot('run');
		const url = page.url();
		await page.goto('about:blank');
		await page.goto(url);
		await page.waitForFunction(() => document.querySelectorAll('.chip').length === 2, null, { timeout: 20000 });
		const labels = await page.$$eval('.chip', c => c.map(x => x.textContent));
		assert(labels[0].startsWith('bl 56') && labels[1].startsWith('eidv 56'), `restored runs ${labels}`);
	});

	await test('the empty Run view offers ready comparisons (model@speed in the URL)', async () => {
		await page.goto('about:blank');
		await go('/#/run');
		await page.click('#try-compare');
		await page.waitForFunction(() => document.querySelectorAll('.chip').length === 2);
		const labels = await page.$$eval('.chip', c => c.map(x => x.textContent));
		assert(labels[0].startsWith('bl 56') && labels[1].startsWith('eidv 56'), `runs ${labels}`);
		assert(/with=[0-9a-f]{64}/.test(page.url()), `URL not rewritten to ids: ${page.url()}`);
	});

	await test('invalid input shows the API\'s message at the field', async () => {
		await go('/#/run?model=bl&speed_kmh=50');
		await page.waitForSelector('.chip');
		await page.fill('[data-field="speed_kmh"]', '500');
		await page.click('#run-btn');
		await page.waitForSelector('.field-error');
		const want = await api('POST', '/api/v1/simulations', { model: 'bl', speed_kmh: 500 });
		assert(want.status === 400 && want.body.field === 'speed_kmh', `API said ${want.status} ${JSON.stringify(want.body)}`);
		const at = await page.$eval('.field-error', e => ({ text: e.textContent, field: e.closest('.field').querySelector('[data-field]').dataset.field }));
		assert(at.text === want.body.detail, `shown '${at.text}', API '${want.body.detail}'`);
		assert(at.field === 'speed_kmh', `message beside ${at.field}`);
		await shot('run-error');
		// a nested field: a design factor out of its range
		await page.fill('[data-field="speed_kmh"]', '50');
		await page.selectOption('#run-model', 'eidv');
		await page.fill('[data-field="design.mu1"]', '99');
		await page.click('#run-btn');
		await page.waitForSelector('.has-error [data-field="design.mu1"]');
		const want2 = await api('POST', '/api/v1/simulations', { model: 'eidv', speed_kmh: 50, design: { lambda1: 0.3, lambda2: 0.1, mu1: 99, mu2: 3 } });
		const t2 = await page.$eval('.field-error', e => e.textContent);
		assert(want2.body.field === 'design.mu1' && t2 === want2.body.detail, `shown '${t2}', API ${JSON.stringify(want2.body)}`);
		assert(await page.$$eval('.field-error', e => e.length) === 1, 'stale error left');
	});

	await test('results: paginated, filterable, links to plot/JSON/CSV', async () => {
		// enough stored runs for two pages
		for (let s = 30; s < 52; s++) await api('POST', '/api/v1/simulations', { model: 'bl', speed_kmh: s });
		const all = (await api('GET', '/api/v1/simulations?limit=20')).body;
		await go('/#/results');
		await page.waitForSelector('#results-table table');
		let rows = await page.$$eval('#results-table tbody tr', r => r.length);
		assert(rows === 20, `${rows} rows on page 1`);
		assert((await page.textContent('#results-count')) === `1–20 of ${all.total}`, `count '${await page.textContent('#results-count')}', total ${all.total}`);
		const ids = await page.$$eval('#results-table tbody tr td.mono', t => t.map(x => x.title));
		assert(ids.join() === all.items.map(i => i.id).join(), 'rows not in the API\'s order');
		const firstHic = await page.textContent('#results-table tbody tr td:nth-child(8)');
		assert(firstHic === fmtUnit(all.items[0].metrics.hic15, '1'), `first row HIC ${firstHic} vs ${all.items[0].metrics.hic15}`);
		await shot('results');
		await page.click('text=older →');
		await page.waitForFunction(() => document.querySelector('#results-count').textContent.startsWith('21–'));
		assert(/offset=20/.test(page.url()), `page 2 not in URL: ${page.url()}`);
		await page.selectOption('#results-model', 'eidv');
		await page.waitForFunction(() => document.querySelector('#results-count').textContent.startsWith('1–'));
		const models2 = await page.$$eval('#results-table tbody tr td:nth-child(3)', t => t.map(x => x.textContent));
		assert(models2.length > 0 && models2.every(m => m === 'eidv'), `filtered rows ${models2}`);
		await page.waitForFunction(() => /lambda1=0\.3 lambda2=0\.1 mu1=2 mu2=3/.test(document.querySelector('#results-table tbody td.design').textContent));
		const links = await page.$$eval('#results-table tbody tr:first-child td.links a', a => a.map(x => x.getAttribute('href')));
		const id = await page.getAttribute('#results-table tbody tr:first-child td.mono', 'title');
		assert(links[0] === `#/run?id=${id}` && links[1] === `/api/v1/simulations/${id}` && links[2] === `/api/v1/simulations/${id}/pulse.csv`, `links ${links}`);
		const csv = await fetch(new URL(links[2], base));
		assert(csv.status === 200 && /^t_s,/.test(await csv.text()), 'CSV link does not serve the pulse');
		const json = await fetch(new URL(links[1], base));
		assert(json.status === 200 && (await json.json()).id === id, 'JSON link does not serve the result');
		await page.click('#results-table tbody tr:first-child td.links a:first-child');
		await page.waitForSelector('.chip');
		assert(await page.getAttribute('nav a.active', 'data-view') === 'run', 'plot link did not open Run');
		const stored = (await api('GET', `/api/v1/simulations/${id}`)).body;
		assert(await hicText() === fmtUnit(stored.metrics.hic15, '1'), 'plotted run is not the stored one');
		// tick two rows, compare them in Run
		await go('/#/results?model=bl');
		await page.waitForSelector('#results-table tbody tr');
		await page.check('#results-table tbody tr:nth-child(1) input[type=checkbox]');
		await page.check('#results-table tbody tr:nth-child(2) input[type=checkbox]');
		await page.click('#results-compare');
		await page.waitForFunction(() => document.querySelectorAll('.chip').length === 2);
		assert(await page.$$eval('table.compare thead th', t => t.length) === 3, 'comparison table missing');
	});

	await test('run: a result\'s warnings beside the metric cards, invalid ones prominent', async () => {
		// stopped at 20 ms the crash is unfinished: the API says invalid
		const want = (await api('POST', '/api/v1/simulations', { model: 'bl', speed_kmh: 56, end_time_s: 0.02 })).body;
		assert(want.valid === false && want.warnings.some(w => w.invalid), `API: valid ${want.valid}, ${JSON.stringify(want.warnings)}`);
		await page.goto('about:blank');
		await go(`/#/run?id=${want.id}`);
		await page.waitForSelector('#run-warnings li');
		const shown = await page.$$eval('#run-warnings li', l => l.map(x => ({ code: x.dataset.code, invalid: x.classList.contains('w-invalid'), text: x.textContent })));
		assert(shown.length === want.warnings.length, `${shown.length} warnings shown, API ${want.warnings.length}`);
		for (const w of want.warnings) {
			const s = shown.find(x => x.code === w.code);
			assert(s && s.invalid === w.invalid && s.text.includes(w.message), `warning ${w.code} shown as ${JSON.stringify(s)}`);
		}
		assert(shown[0].invalid, 'the invalid warning does not come first');
		assert(await page.isVisible('#run-invalid'), 'no invalid banner');
		assert(await page.$eval('.chip', c => c.dataset.valid) === 'false', 'the chip does not say invalid');
		// a valid run shows none
		await go('/#/run?model=bl&speed_kmh=56');
		await page.waitForFunction(() => document.querySelector('.chip')?.dataset.valid === 'true');
		assert(await page.$$eval('#run-warnings li', l => l.length) === 0 && !(await page.$('#run-invalid')), 'a valid run shows warnings');
		// overlaid with the invalid one: the comparison table says which
		await go(`/#/run?id=${want.id}&with=${apiBl.id}`);
		await page.waitForFunction(() => document.querySelectorAll('.chip').length === 2);
		const row = await page.$$eval('table.compare tr.valid-row td', t => t.map(x => x.textContent));
		assert(row[1] === 'yes' && row[2].startsWith('no'), `valid row ${row}`);
		await shot('run-invalid');
	});

	await test('run: runs that differ only by a parameter get distinct labels; kamal pulses and member names', async () => {
		const bl = models.find(m => m.id === 'bl');
		const p = bl.params.find(x => x.unit !== 'kg' && x.default > 0);
		const a = (await api('POST', '/api/v1/simulations', { model: 'bl', speed_kmh: 56, params: { [p.name]: p.default * 1.2 } })).body;
		await go(`/#/run?id=${a.id}&with=${apiBl.id}`);
		await page.waitForFunction(() => document.querySelectorAll('.chip').length === 2);
		const labels = await page.$$eval('.chip', c => c.map(x => x.firstChild.nextSibling.textContent));
		assert(labels[0] !== labels[1], `labels alike: ${labels}`);
		assert(labels[1].includes(`${p.name}=`), `override not in the label: ${labels}`);
		await go('/#/run?model=kamal&speed_kmh=56');
		await page.waitForFunction(() => document.querySelector('.chip') && document.querySelector('#chart-decel')._uplot);
		await page.waitForFunction(() => document.querySelector('#chart-masses')._uplot);
		const series = await page.evaluate(() => document.querySelector('#chart-masses')._uplot.series.slice(1).map(s => s.label));
		assert(series.includes('engine') && series.some(l => /cross/.test(l)), `kamal's other masses plotted: ${series}`);
		const main = await page.evaluate(() => document.querySelector('#chart-decel')._uplot.series.length);
		assert(main === 3, `the vehicle/occupant chart has ${main - 1} series`);
		const legend = await page.textContent('#run-energy .elegend');
		const kamal = models.find(m => m.id === 'kamal');
		const f4 = kamal.elements.find(e => e.name === 'F4');
		assert(f4 && f4.doc && legend.includes(`F4 (${f4.doc})`), `energy legend without member names: ${legend.slice(0, 200)}`);
	});

	await test('run: the kamal parameters in groups per member, curves drawn, seat a switch, curve errors at the member', async () => {
		const kamal = models.find(m => m.id === 'kamal');
		const members = kamal.elements.filter(e => kamal.params.some(p => p.name.startsWith(`${e.name}_`))).map(e => e.name);
		assert(members.join() === 'F1,F2,F3,F4,F5,F6,F7,F8', `members ${members}`);
		await page.goto('about:blank');
		await go('/#/run?model=kamal&speed_kmh=56');
		await page.waitForSelector('.chip');
		await page.click('#run-params-box > summary');
		const groups = await page.$$eval('#run-params details.member', d => d.map(x => x.dataset.member));
		assert(groups.join() === members.join(), `groups ${groups}`);
		// 168 inputs, yet the panel is short while the groups are closed
		assert(await page.$$eval('#run-params [data-field^="params."]', i => i.length) === kamal.params.length, 'not every parameter has an input');
		const tall = await page.$eval('#run-params', e => e.getBoundingClientRect().height);
		assert(tall < 1200, `closed panel is ${tall} px tall`);
		assert(await page.getAttribute('[data-field="params.seat"]', 'type') === 'checkbox', 'seat is not a checkbox');
		const def = n => kamal.params.find(p => p.name === n).default;
		await page.click('#run-params details.member[data-member="F4"] > summary');
		const f4 = '#run-params details.member[data-member="F4"]';
		const visible = () => page.$$eval(`${f4} tr[data-point]`, r => r.filter(x => !x.hidden).length);
		assert(await visible() === def('F4_n'), `F4 shows ${await visible()} curve points, F4_n = ${def('F4_n')}`);
		assert(+(await page.getAttribute(`${f4} .fd-plot`, 'data-points')) === def('F4_n') && await page.getAttribute(`${f4} .fd-plot`, 'data-unload') === '1', 'F4 curve not drawn with its unloading slope');
		// the plot follows the points: the last loading vertex sits at (d_n, f_n)
		const last = await page.$eval(`${f4} .fd-load`, e => e.getAttribute('points').trim().split(' ').length);
		assert(last === def('F4_n') + 1, `loading polyline has ${last} vertices`);
		await page.fill('[data-field="params.F4_n"]', '2');
		assert(await visible() === 2 && +(await page.getAttribute(`${f4} .fd-plot`, 'data-points')) === 2, 'fewer points did not hide rows or redraw');
		await page.fill('[data-field="params.F4_n"]', String(def('F4_n')));
		await shot('run-kamal-params');
		// a curve whose deflections do not increase: the API names "params"
		// and the member in its message; the page puts it at F4
		await page.fill('[data-field="params.F4_d2"]', '0.05');
		await page.click('#run-btn');
		await page.waitForSelector(`${f4} .field-error`);
		const want = await api('POST', '/api/v1/simulations', { model: 'kamal', speed_kmh: 56, params: { F4_d2: 0.05 } });
		assert(want.status === 400 && /F4/.test(want.body.detail), `API ${want.status} ${JSON.stringify(want.body)}`);
		assert(await page.textContent(`${f4} .field-error`) === want.body.detail, 'message at F4 is not the API\'s');
		await page.fill('[data-field="params.F4_d2"]', String(def('F4_d2')));
		// the seat switch runs with seat = 1
		await page.click('#run-params details.pgroup:has([data-field="params.seat"]) > summary');
		await page.check('[data-field="params.seat"]');
		await page.click('#run-btn');
		await page.waitForFunction(() => /p\.seat=1/.test(location.hash));
		assert(!(await page.$('.field-error')), 'stale error after a good run');
	});

	await test('results: each row says valid or invalid, its mass and overrides, and links its report', async () => {
		const bl = models.find(m => m.id === 'bl');
		const p = bl.params.find(x => x.unit !== 'kg' && x.default > 0);
		const r = (await api('POST', '/api/v1/simulations', { model: 'bl', speed_kmh: 23, vehicle_mass_kg: 1200, params: { [p.name]: p.default * 1.3 } })).body;
		const bad = (await api('POST', '/api/v1/simulations', { model: 'bl', speed_kmh: 24, end_time_s: 0.02 })).body;
		await go('/#/results?model=bl');
		await page.waitForSelector(`#results-table td.mono[title="${bad.id}"]`);
		const cells = async id => page.$eval(`#results-table tr:has(td.mono[title="${id}"])`, tr => ({
			valid: tr.querySelector('td.valid').dataset.valid, mass: tr.querySelector('td.mass').textContent,
			over: tr.querySelector('td.overrides').textContent, report: tr.querySelector('td.links a:last-child').getAttribute('href') }));
		await page.waitForFunction(id => document.querySelector(`#results-table tr:has(td.mono[title="${id}"]) td.valid`).dataset.valid, r.id);
		const a = await cells(r.id), b = await cells(bad.id);
		assert(a.valid === 'true' && b.valid === 'false', `valid cells ${a.valid} ${b.valid}`);
		assert(a.mass === '1200', `mass shown '${a.mass}' (stored ${r.scenario.vehicle_mass_kg})`);
		assert(a.over.startsWith(`${p.name}=`) && !a.over.includes(' '), `overrides '${a.over}', set ${p.name} only`);
		assert(b.over === '–', `overrides of a default run '${b.over}'`);
		assert(a.report === `/api/v1/simulations/${r.id}/report.html`, `report link ${a.report}`);
		await shot('results-valid');
	});

	await test('results: each row names its source (web for the Run view, api for a POST)', async () => {
		const viaApi = (await api('POST', '/api/v1/simulations', { model: 'bl', speed_kmh: 27.5 })).body;
		await go('/#/run');
		await page.waitForSelector('#run-model option', { state: 'attached' });
		await page.selectOption('#run-model', 'bl');
		await page.fill('[data-field="speed_kmh"]', '28.5');
		await page.click('#run-btn');
		await page.waitForSelector('.chip');
		const list = (await api('GET', '/api/v1/simulations?model=bl&speed_kmh=28.5')).body;
		assert(list.items.length === 1, `one stored run at 28.5 km/h (${list.items.length})`);
		const web = list.items[0];
		assert(web.source === 'web' && web.vehicle_mass_kg === 1500, `the Run view's run: source ${web.source}, mass ${web.vehicle_mass_kg}`);
		await go('/#/results?model=bl');
		const cell = id => page.$eval(`#results-table tr:has(td.mono[title="${id}"]) td.source`, td => td.textContent);
		await page.waitForSelector(`#results-table td.mono[title="${web.id}"]`);
		const a = await cell(web.id), b = await cell(viaApi.id);
		assert(a === 'web' && b === 'api', `source cells '${a}' '${b}'`);
	});

	await test('report: a self-contained page that prints to PDF', async () => {
		const k = (await api('POST', '/api/v1/simulations', { model: 'kamal', speed_kmh: 56 })).body;
		const before = requests.length;
		const r = await page.goto(new URL(`/api/v1/simulations/${k.id}/report.html`, base).href);
		assert(r.status() === 200 && /^text\/html/.test(r.headers()['content-type']), `report ${r.status()}`);
		const loaded = requests.slice(before);
		assert(loaded.length === 1, `the report loaded ${loaded.length - 1} more resources: ${loaded.slice(1, 4)}`);
		// the inline style applies (the page's own CSP allows it)
		const h1 = await page.$eval('h1', e => getComputedStyle(e).fontSize);
		assert(h1 === '22px', `inline style not applied: h1 ${h1}`);
		assert(await page.$$eval('svg polyline', p => p.length) >= 4, 'pulse plots missing');
		assert((await page.textContent('#result-id')) === k.id, 'id not shown');
		const hic = await page.$eval('#metrics', e => e.textContent);
		assert(hic.includes(fmtUnit(k.metrics.hic15, '1')), 'HIC15 not in the metrics');
		await page.screenshot({ path: path.join(shots, 'report.png'), fullPage: true });
		const pdf = await page.pdf({ format: 'A4', printBackground: true });
		const pages = (pdf.toString('latin1').match(/\/Type\s*\/Page[^s]/g) || []).length;
		assert(pdf.length > 10000 && pdf.subarray(0, 5).toString() === '%PDF-' && pages >= 1, `PDF ${pdf.length} bytes, ${pages} pages`);
		fs.writeFileSync(path.join(shots, 'report.pdf'), pdf);
	});

	const optAvailable = (await api('POST', '/api/v1/optimizations', {})).status !== 501;

	await test('optimise: a small NSGA-II job, progress completes, both fronts drawn', async () => {
		if (!optAvailable) throw new Skip('the daemon answers 501: job kind \'optimization\' not available in this build');
		await go('/#/optimise');
		await page.waitForSelector('#opt-pop');
		await page.selectOption('[data-field="model"]', 'eidv');
		await page.fill('#opt-speed', '50');
		await page.fill('#opt-pop', '32');
		await page.fill('#opt-gen', '40');
		await page.fill('#opt-seed', String(1 + (Date.now() % 1000)));
		// every state the bar passes through
		await page.evaluate(() => {
			const el = document.querySelector('#opt-progress');
			window.__bar = [];
			new MutationObserver(() => window.__bar.push([el.dataset.status, +el.getAttribute('aria-valuenow')]))
				.observe(el, { attributes: true, attributeFilter: ['aria-valuenow', 'data-status'] });
		});
		await page.click('#opt-start');
		await page.waitForSelector('#opt-progress[data-status="done"]', { timeout: 120000 });
		await page.waitForSelector('#opt-progress-anti[data-status="done"]', { timeout: 120000 });
		assert(await page.getAttribute('#opt-progress', 'aria-valuenow') === '100', 'progress not at 100');
		assert(await page.isHidden('#opt-cancel'), 'cancel button still shown');
		const jobId = new URLSearchParams(page.url().split('?')[1]).get('job');
		assert(jobId, `no job in the URL ${page.url()}`);
		const job = (await api('GET', `/api/v1/jobs/${jobId}`)).body;
		const seen = await page.evaluate(() => window.__bar);
		const vals = seen.map(x => x[1]);
		assert(vals.every((v, i) => !i || v >= vals[i - 1]), `progress went backwards: ${vals}`);
		// a job reports progress about once a second; one that ran 2.5 s
		// must have shown the bar part-way
		const ran = (Date.parse(job.finished_at) - Date.parse(job.started_at)) / 1000;
		if (ran > 2.5) assert(seen.some(x => x[0] === 'running' && x[1] > 0 && x[1] < 100), `no partial progress seen in ${ran} s: ${JSON.stringify(seen)}`);
		assert(seen[seen.length - 1][0] === 'done', 'last state not done');
		assert(job.status === 'done', `job ${job.status}`);
		const n = (job.result.front || []).length;
		assert(n > 0, 'empty front');
		await page.waitForFunction(() => +document.querySelector('#front-pareto').dataset.points > 0);
		const drawn = +(await page.getAttribute('#front-pareto', 'data-points'));
		assert(drawn === n, `${drawn} points drawn, front has ${n}`);
		assert(+(await page.getAttribute('#front-anti', 'data-points')) > 0, 'anti-Pareto front not drawn');
		// tick labels readable: no two alike on one axis, even for a tight cluster
		for (const sel of ['#front-pareto', '#front-anti'])
			for (const anchor of ['middle', 'end']) {
				const t = await page.$$eval(`${sel} .sc-tick[text-anchor="${anchor}"]`, e => e.map(x => x.textContent));
				assert(t.length >= 2 && new Set(t).size === t.length, `${sel} ticks ${t}`);
			}
		const csv = await fetch(new URL(`/api/v1/jobs/${jobId}/result.csv`, base));
		const lines = (await csv.text()).trim().split('\n');
		assert(csv.status === 200 && lines.length === n + 1, `front CSV: ${csv.status}, ${lines.length} lines for ${n} points`);
		assert(await page.$eval('#opt-stats a', a => a.getAttribute('href')) === `/api/v1/jobs/${jobId}/result.csv`, 'no CSV link in the stats');
		await page.hover('#front-pareto circle >> nth=-1');
		const tip = await page.textContent('#opt-tooltip');
		assert(/HIC15/.test(tip) && /mu2 = /.test(tip), `tooltip '${tip}'`);
		await shot('optimise');
		await page.click('#opt-log');
		assert(/\(log\)/.test(await page.textContent('#front-pareto .sc-label:last-of-type')), 'log axis not labelled');
		await page.click('#front-pareto circle >> nth=-1');
		await page.waitForFunction(() => document.querySelector('#opt-pulse')._uplot);
		const pts = +(await page.getAttribute('#opt-pulse', 'data-points'));
		assert(pts === 2001, `clicked design's pulse has ${pts} points`);
		await shot('optimise-pulse');
		// the URL names both jobs: a reload draws the same fronts
		const url = page.url();
		optUrl = url;
		assert(/anti=/.test(url), `anti job not in URL ${url}`);
		await page.goto('about:blank');
		await page.goto(url);
		await page.waitForSelector('#opt-progress-anti[data-status="done"]');
		await page.waitForFunction(n => +document.querySelector('#front-pareto').dataset.points === n, n);
	});

	await test('optimise: a bad problem shows the API\'s message at the field', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		await go('/#/optimise');
		await page.waitForSelector('#opt-pop');
		await page.fill('#opt-pop', '0');
		await page.click('#opt-start');
		await page.waitForSelector('.field-error');
		const t = await page.$eval('.field-error', e => ({ text: e.textContent, field: e.closest('.field').querySelector('[data-field]')?.dataset.field }));
		assert(t.field === 'population', `error shown at ${t.field}: ${t.text}`);
		// inverted bounds: the message goes in a row under that variable
		await page.fill('#opt-pop', '12');
		await page.fill('[data-field="variables.mu2"]', '5');
		await page.fill('[data-field="variables.mu2.1"]', '0.1');
		await page.click('#opt-start');
		await page.waitForSelector('.field-error-row');
		const want = await api('POST', '/api/v1/optimizations', { model: 'eidv', speed_kmh: 50, algorithm: 'nsga2',
			variables: { lambda1: [0.1, 0.3], lambda2: [0.1, 0.3], mu1: [0.1, 2], mu2: [5, 0.1] }, objectives: ['hic15', 'max_deformation_m'], population: 12, generations: 40, seed: 1 });
		assert(want.body.field === 'variables.mu2', `API field ${want.body.field}`);
		const r = await page.$eval('.field-error-row', e => ({ text: e.textContent, prev: e.previousElementSibling.querySelector('[data-var]').dataset.var }));
		assert(r.text === want.body.detail && r.prev === 'mu2', `shown '${r.text}' under ${r.prev}; API '${want.body.detail}'`);
		assert(await page.$$eval('.field-error', e => e.length) === 1, 'the population error was not cleared');
		await shot('optimise-error');
	});

	await test('speeds: optimum per speed as table and line plot', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		await go('/#/speeds');
		await page.waitForSelector('#speeds-start');
		await page.fill('#opt-speeds', '40, 56, 64');
		await page.fill('#opt-pop', '10');
		await page.fill('#opt-gen', '3');
		await page.click('#speeds-start');
		await page.waitForSelector('#speeds-progress[data-status="done"]', { timeout: 180000 });
		await page.waitForSelector('#speeds-table tbody tr');
		const rows = await page.$$eval('#speeds-table tbody tr', r => r.length);
		assert(rows === 3, `${rows} rows for 3 speeds`);
		assert(+(await page.getAttribute('#speeds-design', 'data-points')) === 3, 'design plot not drawn with 3 speeds');
		const jid = new URLSearchParams(page.url().split('?')[1]).get('job');
		const job = (await api('GET', `/api/v1/jobs/${jid}`)).body;
		const csv = await page.evaluate(async () => (await fetch(document.querySelector('#speeds-csv').href)).text());
		const lines = csv.trim().split('\n');
		assert(lines.length === 4 && lines[0].startsWith('speed_kmh,') && lines[1].startsWith('40,'), `table CSV: ${lines.slice(0, 2)}`);
		// the daemon's own result.csv serves the per-speed result too
		const rcsv = await page.evaluate(async () => (await fetch(document.querySelector('#speeds-result-csv').href)).text());
		const rl = rcsv.trim().split('\n');
		assert(rl.length === 4 && rl[0].startsWith('speed_kmh,') && rl[0].endsWith(',valid,feasible') &&
			rl.slice(1).map(l => +l.split(',')[0]).join() === '40,56,64', `result.csv: ${rl[0].slice(-40)} ${rl.length} lines`);
		const first = job.result.speeds[0].best;
		const cell = await page.textContent('#speeds-table tbody tr:first-child td:nth-child(2)');
		const name = Object.keys(first.design)[0];
		assert(cell === fmtUnit(first.design[name], '1'), `first row ${name} ${cell}, API ${first.design[name]}`);
		await shot('speeds');
		const url = page.url();
		await page.goto('about:blank');
		await page.goto(url);
		await page.waitForSelector('#speeds-table tbody tr');
		assert(await page.$$eval('#speeds-table tbody tr', r => r.length) === 3, 'URL did not restore the table');
		assert(await page.inputValue('#opt-speeds') === '40, 56, 64', `speeds field ${await page.inputValue('#opt-speeds')}`);
	});
	await test('optimise offers every model that has design factors', async () => {
		await go('/#/optimise');
		await page.waitForSelector('#opt-start');
		const opts = await page.$$eval('[data-field="model"] option', o => o.map(x => x.value));
		const want = models.filter(m => (m.design || []).length).map(m => m.id);
		assert(opts.join() === want.join(), `offered ${opts}, API models with design factors ${want}`);
	});

	await test('speeds: switching the model keeps the form, and Start runs', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		await go('/#/speeds');
		await page.waitForSelector('#speeds-start');
		await page.fill('#opt-speeds', '40, 56');
		await page.fill('[data-field="constraints.max_deformation_m"]', '0.6');
		await page.fill('#opt-mass', '1300');
		await page.fill('#opt-pop', '8');
		await page.fill('#opt-gen', '2');
		await page.selectOption('[data-field="model"]', 'iv');
		await page.waitForSelector('[data-var="mu1"]');
		assert(await page.inputValue('[data-field="objectives.1"]') === '', `objective 2 after the switch: ${await page.inputValue('[data-field="objectives.1"]')}`);
		assert(await page.inputValue('[data-field="constraints.max_deformation_m"]') === '0.6', 'the limit was cleared');
		assert(await page.inputValue('#opt-speeds') === '40, 56' && await page.inputValue('#opt-pop') === '8', 'speeds or budget cleared');
		assert(await page.inputValue('#opt-mass') === String(models.find(m => m.id === 'iv').vehicle_mass_kg), 'mass not the new model\'s');
		await page.click('#speeds-start');
		await page.waitForSelector('#speeds-progress[data-status="done"], #speeds-progress[data-status="failed"]', { timeout: 180000 });
		assert(await page.getAttribute('#speeds-progress', 'data-status') === 'done', `job ${await page.textContent('#speeds-progress')}`);
		assert(await page.$$eval('#speeds-table tbody tr', r => r.length) === 2, 'no table for 2 speeds');
		assert(!(await page.$('.field-error')), 'an error was shown');
	});

	await test('optimise: the mass field; a restored 1200 kg job re-simulates its points at 1200 kg', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		await go('/#/optimise');
		await page.waitForSelector('#opt-mass');
		assert(await page.inputValue('#opt-mass') === '1500', `default mass ${await page.inputValue('#opt-mass')}`);
		await page.selectOption('[data-field="model"]', 'eidv');
		await page.fill('#opt-mass', '1200');
		await page.fill('#opt-speed', '56');
		await page.fill('#opt-pop', '12');
		await page.fill('#opt-gen', '4');
		await page.uncheck('#opt-anti');
		await page.click('#opt-start');
		await page.waitForSelector('#opt-progress[data-status="done"]', { timeout: 120000 });
		const jobId = new URLSearchParams(page.url().split('?')[1]).get('job');
		const job = (await api('GET', `/api/v1/jobs/${jobId}`)).body;
		assert(job.problem.vehicle_mass_kg === 1200, `job mass ${job.problem.vehicle_mass_kg}`);
		// a fresh page from the URL: the form is the job's
		await page.goto('about:blank');
		await go(`/#/optimise?job=${jobId}`);
		await page.waitForFunction(() => +document.querySelector('#front-pareto')?.dataset.points > 0, null, { timeout: 60000 });
		assert(await page.inputValue('#opt-mass') === '1200', `restored mass ${await page.inputValue('#opt-mass')}`);
		await page.hover('#front-pareto circle >> nth=-1');
		const tip = await page.textContent('#opt-tooltip');
		const tipHic = /HIC15 (\S+)/.exec(tip)[1];
		// the tooltip stays inside the card
		const inside = await page.evaluate(() => {
			const t = document.querySelector('#opt-tooltip').getBoundingClientRect(), c = document.querySelector('#opt-tooltip').parentElement.getBoundingClientRect();
			return t.left >= c.left - 1 && t.right <= c.right + 1;
		});
		assert(inside, 'tooltip outside its card');
		await page.click('#front-pareto circle >> nth=-1');
		await page.waitForFunction(() => document.querySelector('#opt-pulse-head').dataset.hic);
		const pulseHic = +(await page.getAttribute('#opt-pulse-head', 'data-hic'));
		assert(fmtUnit(pulseHic, '1') === tipHic, `pulse HIC15 ${pulseHic}, tooltip ${tipHic}`);
		assert(/1200 kg/.test(await page.textContent('#opt-pulse-head')), `pulse not at 1200 kg: ${await page.textContent('#opt-pulse-head')}`);
		assert(/reference point/.test(await page.textContent('#opt-stats')), 'hypervolume without its reference point');
	});

	await test('optimise: infeasible points are hollow, with a legend and a banner', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		await go('/#/optimise');
		await page.waitForSelector('#opt-mass');
		await page.selectOption('[data-field="model"]', 'eidv');
		// no design reaches HIC15 <= 0.001 at 50 km/h; a single-objective
		// GA reports its best all the same, flagged infeasible
		await page.fill('[data-field="constraints.hic15"]', '0.001');
		await page.selectOption('[data-field="objectives.1"]', '');
		await page.selectOption('#opt-algorithm', 'ga');
		await page.fill('#opt-pop', '8');
		await page.fill('#opt-gen', '2');
		await page.uncheck('#opt-anti');
		await page.click('#opt-start');
		await page.waitForSelector('#opt-progress[data-status="done"]', { timeout: 120000 });
		const jobId = new URLSearchParams(page.url().split('?')[1]).get('job');
		const job = (await api('GET', `/api/v1/jobs/${jobId}`)).body;
		const pts = job.result.front || [job.result.best];
		const nBad = pts.filter(p => p.feasible === false || p.valid === false).length;
		assert(nBad > 0, `the API calls ${pts.length - nBad} of ${pts.length} points feasible`);
		await page.waitForFunction(() => +document.querySelector('#front-pareto').dataset.points > 0);
		assert(await page.$$eval('#front-pareto .sc-pt.hollow', c => c.length) === nBad, 'hollow markers do not match the infeasible points');
		assert(/infeasible or invalid/.test(await page.textContent('#front-pareto .sc-legend')), 'no legend for hollow markers');
		if (nBad === pts.length) assert(await page.isVisible('#opt-banner-pareto'), 'no banner for a front without a feasible point');
		await shot('optimise-infeasible');
	});

	if (!optAvailable) {
		// still look at the empty views
		await go('/#/optimise'); await page.waitForSelector('#opt-start'); await shot('optimise');
		await go('/#/speeds'); await page.waitForSelector('#speeds-start'); await shot('speeds');
	}

	await test('studies: surrogate design, fit, predicted vs verified', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		await go('/#/studies');
		await page.waitForSelector('#studies-start');
		await page.click('#studies-start');
		await page.waitForSelector('#studies-progress[data-status="done"]', { timeout: 180000 });
		await page.waitForSelector('#studies-design tbody tr');
		// the job the page ran, from the daemon
		const jid = new URLSearchParams(page.url().split('?')[1]).get('job');
		const res = (await api('GET', `/api/v1/jobs/${jid}`)).body.result;
		assert(res && res.design, 'no surrogate result from the API');
		const rows = await page.$$eval('#studies-design tbody tr', t => t.length);
		assert(rows === res.design.length && rows === 30, `${rows} design rows, API ${res.design.length}`);
		const fitRows = await page.$$eval('#studies-fit tbody tr', t => t.length);
		assert(fitRows === Object.keys(res.fit).length, `${fitRows} fit rows`);
		const r2 = await page.textContent('#studies-fit tr[data-metric="hic15"] td:nth-child(2)');
		assert(r2 === fmt(res.fit.hic15.r2), `R2 shown ${r2}, API ${fmt(res.fit.hic15.r2)}`);
		const pred = await page.textContent('#studies-compare tr[data-metric="hic15"] .pred');
		const ver = await page.textContent('#studies-compare tr[data-metric="hic15"] .ver');
		assert(pred === fmtUnit(res.best.predicted.hic15, '1') && ver === fmtUnit(res.best.metrics.hic15, '1'),
			`predicted ${pred} / verified ${ver} vs API ${fmtUnit(res.best.predicted.hic15, '1')} / ${fmtUnit(res.best.metrics.hic15, '1')}`);
		const deff = await page.textContent('#studies-summary dd[data-key="D-efficiency"]');
		assert(deff === fmt(res.d_efficiency, 3), `D-efficiency ${deff}`);
		await shot('studies');
	});

	// ---- the Tests view: a generated ISO-MME test (tests/signal/gen_test.py:
	// 50 km/h, vehicle a = -30 g sin(pi t / 0.1 s), 2101 samples at 10 kHz)
	// tarred with python3's tarfile, uploaded through the file input ----
	const work = fs.mkdtempSync(path.join(os.tmpdir(), 'crashpulse-webtests-'));
	const tarPath = path.join(work, 'T1.tar');
	execFileSync('python3', ['tests/signal/gen_test.py', path.join(work, 'T1')]);
	execFileSync('python3', ['-c', 'import sys, tarfile\nwith tarfile.open(sys.argv[1], "w") as t: t.add(sys.argv[2], arcname="T1")', tarPath, path.join(work, 'T1')]);
	let gen = null;           // the API's document of the uploaded test
	const chartData = () => page.evaluate(() => {
		const el = document.querySelector('#chart-test'), u = el._uplot;
		return { x: u.data[0], raw: u.data[1], filt: u.data[2], labels: u.axes.map(a => a.label), names: u.series.map(s => s.label),
			cfc: el.dataset.cfc, channel: el.dataset.channel };
	});

	await test('tests: upload an ISO-MME tar through the file input; the figures shown are the API\'s', async () => {
		await go('/#/tests');
		await page.waitForSelector('#tests-file');
		assert(await page.getAttribute('nav a.active', 'data-view') === 'tests', 'Tests tab not active');
		await page.setInputFiles('#tests-file', tarPath);
		await page.click('#tests-upload');
		await page.waitForSelector('#tests-title');
		const id = await page.getAttribute('#tests-title', 'data-id');
		gen = (await api('GET', `/api/v1/tests/${id}`)).body;
		assert(gen && gen.format === 'isomme' && gen.channels.length === 5, `API test ${JSON.stringify(gen).slice(0, 120)}`);
		// the closed form of gen_test.py (run_signal.sh checks the same within 0.5 %)
		near(gen.vehicle.peak_decel_g, 30, 5e-3, 'API peak_decel_g vs 30 g');
		assert(gen.vehicle.speed_kmh === 50, `speed ${gen.vehicle.speed_kmh}`);
		for (const [box, doc] of [['#tests-vehicle', gen.vehicle], ['#tests-head', gen.head]]) {
			const shown = await page.$$eval(`${box} [data-figure]`, els => els.map(e => ({ k: e.dataset.figure, v: +e.dataset.value, text: e.querySelector('.v').textContent, unit: e.querySelector('.unit').textContent })));
			const want = Object.entries(doc).filter(([k, v]) => typeof v === 'number' && !/_t[12]_s$/.test(k) && k !== 'ais3_risk');
			assert(shown.length >= want.length, `${box}: ${shown.length} figures shown, API has ${want.length}`);
			for (const [k, v] of want) {
				const s = shown.find(x => x.k === k);
				// by unit: the unit shown says which ('' a plain number, ms a time in s)
				const unit = s && ({ '': '1', ms: 's' }[s.unit] ?? s.unit);
				assert(s && s.v === v && s.text === fmtUnit(v, unit), `${box} ${k}: shown ${s && s.text} (${s && s.v}), API ${v}`);
			}
		}
		const units = Object.fromEntries(await page.$$eval('#tests-vehicle [data-figure]', els => els.map(e => [e.dataset.figure, e.querySelector('.unit').textContent])));
		assert(units.peak_decel_g === 'g' && units.delta_v_kmh === 'km/h' && units.dynamic_crush_m === 'm', `units ${JSON.stringify(units)}`);
		assert(await page.$$eval('#tests-channels tbody tr', r => r.length) === 5, 'channel table rows');
		assert(await page.textContent('#tests-header [data-key="Impact velocity"]') === '50', 'header Impact velocity');
		assert(await page.$(`#tests-list tr[data-id="${id}"]`), 'the test is not in the list');
		const hash = await page.evaluate(() => location.hash);
		assert(hash.includes(`id=${id}`) && hash.includes('channel=10VEHC000000ACXP') && hash.includes('cfc=60'), `hash ${hash}`);
		await shot('tests');
	});

	await test('tests: the channel plot has the channel\'s sample count, raw and filtered, unit on the axis', async () => {
		if (!gen) throw new Error('no uploaded test');
		await page.waitForFunction(() => document.querySelector('#chart-test')?.dataset.cfc === '60');
		const d = await chartData();
		const ch = gen.channels.find(c => c.code === '10VEHC000000ACXP');
		assert(d.x.length === ch.samples && ch.samples === 2101, `chart has ${d.x.length} points, channel ${ch.samples}`);
		assert(+await page.getAttribute('#chart-test', 'data-points') === ch.samples, 'data-points');
		assert(d.raw.length === ch.samples && d.filt.length === ch.samples, 'series lengths');
		assert(d.names[1] === 'raw' && d.names[2] === 'CFC 60', `series ${d.names}`);
		assert(d.labels[0] === 'time (ms)' && /\(m\/s\*\*2\)$/.test(d.labels[1]), `axis labels ${d.labels}`);
		// x in ms from t0 = -10 ms; the filtered peak is the API's figure
		near(d.x[0], -10, 1e-9, 'first time (ms)');
		near(Math.max(...d.filt.map(a => -a / 9.81)), gen.vehicle.peak_decel_g, 1e-9, 'CFC 60 peak of the plot vs API peak_decel_g');
	});

	await test('tests: switching the CFC class changes the filtered series (and only it)', async () => {
		if (!gen) throw new Error('no uploaded test');
		const before = await chartData();
		await page.selectOption('#tests-channel', '11HEAD0000H3ACXP');
		await page.waitForFunction(() => document.querySelector('#chart-test').dataset.channel === '11HEAD0000H3ACXP');
		const h60 = await chartData();
		assert(/\(g\)$/.test(h60.labels[1]), `head axis ${h60.labels[1]}`);
		await page.selectOption('#tests-cfc', '1000');
		await page.waitForFunction(() => document.querySelector('#chart-test').dataset.cfc === '1000');
		const h1000 = await chartData();
		const diff = Math.max(...h60.filt.map((v, i) => Math.abs(v - h1000.filt[i])));
		// a 10 ms half-sine (50 Hz) through CFC 60 (100 Hz) loses several g; CFC 1000 keeps it
		assert(diff > 1, `filtered series moved by only ${diff} g`);
		assert(h60.raw.every((v, i) => v === h1000.raw[i]), 'the raw series changed with the CFC');
		const csv = await (await fetch(new URL(`/api/v1/tests/${gen.id}/channels/11HEAD0000H3ACXP.csv?cfc=1000`, base))).text();
		const vals = csv.trim().split('\n').slice(1).map(l => +l.split(',')[1]);
		assert(vals.length === h1000.filt.length && vals.every((v, i) => v === h1000.filt[i]), 'plotted CFC 1000 values differ from the API CSV');
		assert(before.filt.length === 2101, 'vehicle series before');
		const hash = await page.evaluate(() => location.hash);
		assert(hash.includes('channel=11HEAD0000H3ACXP') && hash.includes('cfc=1000'), `hash ${hash}`);
		await shot('tests-cfc1000');
	});

	await test('tests: the URL is shareable (test, channel and CFC from the hash)', async () => {
		if (!gen) throw new Error('no uploaded test');
		await page.goto('about:blank');
		await go(`/#/tests?id=${gen.id}&channel=11HEAD0000H3ACZP&cfc=180`);
		await page.waitForFunction(() => document.querySelector('#chart-test')?.dataset.cfc === '180');
		const d = await chartData();
		assert(d.channel === '11HEAD0000H3ACZP' && d.names[2] === 'CFC 180', `channel ${d.channel}, series ${d.names}`);
		assert(await page.inputValue('#tests-channel') === '11HEAD0000H3ACZP' && await page.inputValue('#tests-cfc') === '180', 'selectors not from the URL');
	});

	await test('tests: a zip of the same folder uploads too, with the same figures', async () => {
		if (!gen) throw new Error('no uploaded test');
		const zipPath = path.join(work, 'T1.zip');
		execFileSync('python3', ['-c', 'import os, sys, zipfile\nwith zipfile.ZipFile(sys.argv[1], "w") as z:\n for d, _, fs in os.walk(sys.argv[2]):\n  for f in fs: z.write(os.path.join(d, f), os.path.relpath(os.path.join(d, f), os.path.dirname(sys.argv[2])))', zipPath, path.join(work, 'T1')]);
		await go('/#/tests');
		await page.waitForSelector('#tests-file');
		await page.setInputFiles('#tests-file', zipPath);
		await page.fill('[data-field="name"]', 'T1 zipped');
		await page.click('#tests-upload');
		await page.waitForFunction(() => document.querySelector('#tests-title')?.textContent === 'T1 zipped');
		const z = (await api('GET', `/api/v1/tests/${await page.getAttribute('#tests-title', 'data-id')}`)).body;
		assert(z.id !== gen.id && z.format === gen.format, `zip test ${z.id} ${z.format}`);
		for (const k of ['peak_decel_g', 'delta_v_kmh', 'dynamic_crush_m']) assert(z.vehicle[k] === gen.vehicle[k], `${k}: zip ${z.vehicle[k]}, tar ${gen.vehicle[k]}`);
		assert(await page.$$eval('#tests-list tbody tr', r => r.length) === 2, 'the list does not hold both tests');
	});

	await test('tests: a CSV without a speed shows the API\'s problem at the speed field', async () => {
		const csvPath = path.join(work, 'nospeed.csv');
		fs.writeFileSync(csvPath, 'time_s,10VEHC000000ACXP[g]\n0,0\n0.0001,-1\n0.0002,-2\n0.0003,-1\n0.0004,0\n');
		const r = await fetch(new URL('/api/v1/tests', base), { method: 'POST', headers: { 'Content-Type': 'text/csv' }, body: fs.readFileSync(csvPath) });
		const prob = await r.json();
		assert(r.status === 400 && prob.field === 'speed_kmh', `API ${r.status} ${JSON.stringify(prob)}`);
		await go('/#/tests');
		await page.waitForSelector('#tests-file');
		await page.setInputFiles('#tests-file', csvPath);
		await page.fill('[data-field="speed_kmh"]', '');
		await page.click('#tests-upload');
		const msg = await page.waitForSelector('#tests-form .field-error[data-for="speed_kmh"]');
		assert(await msg.textContent() === prob.detail, `shown '${await msg.textContent()}', API '${prob.detail}'`);
		assert(await page.$eval('#tests-speed-kmh', el => el.closest('.field').classList.contains('has-error')), 'speed field not marked');
		// a file that is none of the three kinds is refused at the file input
		const txt = path.join(work, 'notes.txt');
		fs.writeFileSync(txt, 'hello\n');
		await page.setInputFiles('#tests-file', txt);
		await page.click('#tests-upload');
		await page.waitForSelector('#tests-form .field-error[data-for="file"]');
		assert(!await page.$('#tests-form .field-error[data-for="speed_kmh"]'), 'the old error stayed');
		await page.setInputFiles('#tests-file', csvPath);
		await page.click('#tests-upload');
		await page.waitForSelector('#tests-form .field-error[data-for="speed_kmh"]');
		await shot('tests-error');
	});

	await test('run: "compare with a test" overlays the test\'s vehicle pulse in g, named after it', async () => {
		if (!gen) throw new Error('no uploaded test');
		// a second test in g (ISO sign: a = -decel) to check the sign of a g channel:
		// a 20 g, 80 ms half-sine at 40 km/h
		const rows = ['time_s,10VEHC000000ACXP[g]'];
		for (let i = 0; i <= 2000; i++) { const t = i * 1e-4; rows.push(`${t.toFixed(4)},${t <= 0.08 ? -20 * Math.sin(Math.PI * t / 0.08) : 0}`); }
		const r = await fetch(new URL('/api/v1/tests?speed_kmh=40&name=csv-g', base), { method: 'POST', headers: { 'Content-Type': 'text/csv' }, body: rows.join('\n') + '\n' });
		const csvG = await r.json();
		assert(r.status === 201 || r.status === 200, `CSV upload ${r.status} ${JSON.stringify(csvG)}`);
		await go('/#/run?model=bl&speed_kmh=50');
		await page.waitForSelector('.chip');
		await page.waitForSelector(`#run-compare option[value="${gen.id}"]`, { state: 'attached' });
		for (const t of [csvG, gen]) {
			await page.selectOption('#run-compare', t.id);
			await page.waitForFunction(name => document.querySelector('#chart-decel')._uplot.series.some(s => s.label === name), t.name);
			const d = await page.evaluate(name => {
				const u = document.querySelector('#chart-decel')._uplot, k = u.series.findIndex(s => s.label === name);
				return { n: u.series.length - 1, max: Math.max(...u.data[k].filter(v => v != null)), labels: u.series.map(s => s.label) };
			}, t.name);
			// the simulation's vehicle and occupant, and the test
			assert(d.n === 3, `${d.n} series: ${d.labels}`);
			// CFC 60 on the simulation's grid (interpolated): the API's peak within 0.1 %
			near(d.max, t.vehicle.peak_decel_g, 1e-3, `${t.name}: overlay peak vs API peak_decel_g`);
			assert((await page.evaluate(() => location.hash)).includes(`test=${t.id}`), 'the test is not in the URL');
		}
		near(csvG.vehicle.peak_decel_g, 20, 5e-3, 'CSV test peak_decel_g vs 20 g');
		await shot('run-test-overlay');
		// from the URL on a fresh page
		const hash = await page.evaluate(() => location.hash);
		await page.goto('about:blank');
		await go(`/${hash}`);
		await page.waitForFunction(name => document.querySelector('#chart-decel')?._uplot?.series.some(s => s.label === name), gen.name);
		assert(await page.inputValue('#run-compare') === gen.id, 'select not from the URL');
		await page.selectOption('#run-compare', '');
		await page.waitForFunction(() => document.querySelector('#chart-decel')._uplot.series.length === 3);
		assert(!(await page.evaluate(() => location.hash)).includes('test='), 'the test stayed in the URL');
	});
	fs.rmSync(work, { recursive: true, force: true });

	await test('studies: scatter matrix of the design, response surface contour with sliders', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		// a plot alone, the sticky header out of its way
		const elementShot = async (sel, name) => {
			await page.evaluate(() => { document.querySelector('header').style.visibility = 'hidden'; });
			await page.locator(sel).screenshot({ path: path.join(shots, `${name}.png`) });
			await page.evaluate(() => { document.querySelector('header').style.visibility = ''; });
		};
		let jid = page.url().includes('#/studies') ? new URLSearchParams(page.url().split('?')[1] || '').get('job') : null;
		if (!jid) {
			await go('/#/studies');
			await page.click('#studies-start');
			await page.waitForSelector('#studies-progress[data-status="done"]', { timeout: 180000 });
			jid = new URLSearchParams(page.url().split('?')[1]).get('job');
		}
		// reopened from its URL: the plots follow the stored job
		await go('/#/run');
		await go(`/#/studies?job=${jid}`);
		await page.waitForSelector('#studies-surface svg.contour');
		await page.waitForSelector('#studies-matrix svg.scatter-matrix');
		const job = (await api('GET', `/api/v1/jobs/${jid}`)).body, res = job.result;
		const vars = Object.keys(job.problem.variables), n = vars.length, N = res.design.length;
		// the matrix: n(n-1) off-diagonal panels, each with every design row
		const counts = await page.$$eval('#studies-matrix g.sm-panel.off', gs => gs.map(g => g.querySelectorAll('circle.sm-pt').length));
		assert(counts.length === n * (n - 1) && n === 4, `${counts.length} off-diagonal panels for ${n} factors`);
		assert(counts.every(c => c === N), `points per panel ${counts.join(',')}, design rows ${N}`);
		const diag = await page.$$eval('#studies-matrix g.sm-panel.diag', gs => gs.map(g => g.dataset.var));
		assert(diag.join() === vars.join(), `diagonal ${diag} vs ${vars}`);
		const optMarks = await page.$$eval('#studies-matrix g.sm-opt', gs => gs.length);
		assert(optMarks === n * (n - 1), `${optMarks} optimum marks`);
		// coloured by the response: the panel's fills are not all one colour
		const nFill = await page.$eval('#studies-matrix g.sm-panel.off', g => new Set([...g.querySelectorAll('circle.sm-pt')].map(c => c.getAttribute('fill'))).size);
		assert(nFill > 5, `${nFill} distinct point colours`);
		await elementShot('#studies-matrix', 'studies-matrix');
		// the surface at the optimum equals the API's prediction (term order)
		const metrics = await page.$$eval('#studies-surface-metric option', os => os.map(o => o.value));
		assert(metrics.join() === Object.keys(res.fit).join(), `surface metrics ${metrics}`);
		for (const m of metrics) {
			await page.selectOption('#studies-surface-metric', m);
			const v = Number(await page.getAttribute('#studies-surface-opt', 'data-value'));
			near(v, res.best.predicted[m], 1e-9, `surface ${m} at the optimum vs best.predicted`);
		}
		await page.selectOption('#studies-surface-metric', 'hic15');
		// the contour: 60 x 60 cells, the design points, the optimum, labels in units
		const cells = await page.$$eval('#studies-surface .ct-heat rect', r => r.length);
		const pts = await page.$$eval('#studies-surface circle.ct-pt', r => r.length);
		assert(cells === 3600 && pts === N, `${cells} cells, ${pts} points`);
		assert(await page.$('#studies-surface g.ct-opt'), 'no optimum mark on the contour');
		assert(Number(await page.getAttribute('#studies-surface', 'data-levels')) >= 3, 'fewer than 3 iso-lines');
		const xl = await page.textContent('#studies-surface .ct-xlabel'), yl = await page.textContent('#studies-surface .ct-ylabel');
		assert(xl === `${vars[0]} (–)` && yl === `${vars[1]} (–)`, `axis labels ${xl} / ${yl}`);
		const sl = await page.$$eval('#studies-sliders input[type=range]', s => s.map(e => e.dataset.var));
		assert(sl.join() === vars.slice(2).join(), `sliders for ${sl}`);
		const before = { min: await page.getAttribute('#studies-surface', 'data-min'), svg: await page.innerHTML('#studies-surface') };
		const slider = `#studies-sliders input[data-var="${vars[3]}"]`;
		await page.click(slider);       // the middle of its range: away from the optimum's corner
		await page.waitForFunction(m => document.querySelector('#studies-surface').dataset.min !== m, before.min);
		const after = await page.innerHTML('#studies-surface');
		assert(after !== before.svg, 'the contour did not change with the slider');
		const shown = Number(await page.textContent(`#studies-sliders span[data-var="${vars[3]}"]`));
		const [lo, hi] = job.problem.variables[vars[3]];
		assert(Math.abs(shown - (lo + hi) / 2) < 0.1 * (hi - lo), `slider at ${shown}, not mid-range`);
		await elementShot('#studies-surface', 'studies-surface');
		await page.click('#studies-surface-reset');
		assert(await page.getAttribute('#studies-surface', 'data-min') === before.min, 'reset: not back at the optimum');
		// other axes: the sliders follow
		await page.selectOption('#studies-surface-y', vars[3]);
		const sl2 = await page.$$eval('#studies-sliders input[type=range]', s => s.map(e => e.dataset.var));
		assert(sl2.join() === [vars[1], vars[2]].join(), `sliders for ${sl2}`);
		// colour by another response: the points change colour
		const fillsOf = () => page.$$eval('#studies-matrix circle.sm-pt', cs => cs.map(c => c.getAttribute('fill')).join());
		const f0 = await fillsOf();
		await page.selectOption('#studies-matrix-color', 'max_deformation_m');
		assert(await fillsOf() !== f0, 'colour by max_deformation_m changed nothing');
		await shot('studies-plots');
		// the helpers themselves: the terms are the study's coefficients in
		// the daemon's order (the job above: its "fit"), a term naming no
		// variable of the problem refused, and the iso-line of x^2 + y^2 =
		// 0.25 on the 61 x 61 grid within 3e-4 of radius 0.5 (linear
		// interpolation along a cell edge h = 1/30 errs by at most h^2 f''/8
		// = 2.8e-4 in f, i.e. 2.8e-4 / |grad f| = 2.8e-4 in the radius,
		// |grad f| = 2r = 1)
		const fitOfJob = res.fit[Object.keys(res.fit)[0]];
		const h = await page.evaluate(async ({ fitOfJob, vars }) => {
			const m = await import('/surface.js');
			const names = m.terms(vars, fitOfJob).map(t => t.name).join(' ');
			const fit = { coefficients: { 1: 1, a: 2, b: 3, 'a*b': 4, 'a^2': 5, 'b^2': 6 } };
			let refused = false;
			try { m.surfaceOf({ coefficients: { 1: 1, a: 2, z: 3 } }, ['a', 'b'], { a: [0, 1], b: [0, 1] }); } catch (e) { refused = true; }
			// at a = 1, b = 0 (coded 1, -1): 1 + 2 - 3 - 4 + 5 + 6, in either variable order
			const v = m.surfaceOf(fit, ['a', 'b'], { a: [0, 1], b: [0, 1] })({ a: 1, b: 0 });
			const v2 = m.surfaceOf(fit, ['b', 'a'], { a: [0, 1], b: [0, 1] })({ a: 1, b: 0 });
			const N = 60, z = [];
			for (let j = 0; j <= N; j++) z.push(Array.from({ length: N + 1 }, (_, i) => (-1 + 2 * i / N) ** 2 + (-1 + 2 * j / N) ** 2));
			const seg = m.isoSegments(z, N + 1, N + 1, 0.25);
			let dev = 0;
			for (const s of seg) for (const [i, j] of s) dev = Math.max(dev, Math.abs(Math.hypot(-1 + 2 * i / N, -1 + 2 * j / N) - 0.5));
			return { names, refused, v, v2, n: seg.length, dev };
		}, { fitOfJob, vars });
		assert(h.names === Object.keys(fitOfJob.coefficients).join(' ') && h.names.split(' ').length === 1 + 2 * vars.length + vars.length * (vars.length - 1) / 2,
			`terms ${h.names} are not the study's ${Object.keys(fitOfJob.coefficients).join(' ')}`);
		assert(h.refused, 'a coefficient naming no variable was accepted');
		assert(h.v === 7 && h.v2 === 7, `surface at (1, -1) coded: ${h.v} / ${h.v2}, expected 7`);
		assert(h.n > 50 && h.dev < 3e-4, `iso-line: ${h.n} segments, ${h.dev} off the circle`);
	});

	await test('one palette: overlaid runs take web/palette.js SERIES in order, the single run its ROLE colours', async () => {
		await page.goto('about:blank');
		await go('/#/run?model=bl&speed_kmh=80&with=bl@35,bl@56');
		await page.waitForFunction(() => document.querySelectorAll('#run-chips .chip').length === 3);
		const got = await page.evaluate(async () => {
			const p = await import('/palette.js');
			const rgb = hex => { const n = parseInt(hex.slice(1), 16); return `rgb(${n >> 16}, ${(n >> 8) & 255}, ${n & 255})`; };
			const sw = [...document.querySelectorAll('#run-chips .chip .swatch')].map(e => getComputedStyle(e).backgroundColor);
			const u = document.querySelector('#chart-decel')._uplot;
			return { sw, want: p.SERIES.slice(0, 3).map(rgb), strokes: u.series.slice(1, 3).map(x => x.stroke()), series0: p.SERIES[0] };
		});
		assert(got.sw.join() === got.want.join(), `chips ${got.sw} want ${got.want}`);
		assert(got.strokes.every(c => c === got.series0), `first run's curves ${got.strokes}, want ${got.series0}`);
		await go('/#/run?model=bl&speed_kmh=56');
		await page.waitForFunction(() => document.querySelectorAll('#run-chips .chip').length === 1);
		const one = await page.evaluate(async () => {
			const p = await import('/palette.js');
			const u = document.querySelector('#chart-decel')._uplot;
			return { strokes: u.series.slice(1).map(x => x.stroke()), want: [p.ROLE.vehicle, p.ROLE.occupant] };
		});
		assert(one.strokes.join() === one.want.join(), `single run ${one.strokes}, want ${one.want}`);
	});

	await test('model knowledge from the API: kamal\'s other parameters grouped by the element or mass their doc names', async () => {
		const kamal = models.find(m => m.id === 'kamal');
		await page.goto('about:blank');
		await go('/#/run?model=kamal&speed_kmh=56');
		await page.waitForSelector('.chip');
		const groups = await page.$$eval('#run-params details.pgroup:not(.member)', ds => ds.map(d => ({
			title: d.querySelector('summary').textContent, names: [...d.querySelectorAll('[data-field^="params."]')].map(i => i.dataset.field.slice(7)) })));
		const members = new Set(kamal.elements.filter(e => kamal.params.some(p => p.name.startsWith(`${e.name}_`))).map(e => e.name));
		const parts = [...kamal.elements.filter(e => !members.has(e.name)).map(e => e.name), ...kamal.masses];
		for (const p of kamal.params.filter(p => ![...members].some(m => p.name.startsWith(`${m}_`)))) {
			const m = /^(?:1:\s*)?([A-Za-z_][A-Za-z0-9_-]*)/.exec(p.doc), first = m && m[1];
			const g = groups.find(x => x.names.includes(p.name));
			assert(g, `${p.name} in no group`);
			const want = p.unit === 'kg' ? 'Masses' : parts.includes(first) ? first : 'Others';
			assert(g.title.startsWith(want), `${p.name} ("${p.doc}") in "${g.title}", want "${want}"`);
		}
		const restraint = groups.find(g => g.title.startsWith('restraint'));
		const doc = kamal.elements.find(e => e.name === 'restraint').doc;
		assert(restraint && restraint.title.includes(doc) && restraint.names.includes('k_o'), `restraint group ${JSON.stringify(restraint)}`);
		assert(await page.textContent('#health') === 'daemon ok', `health says ${await page.textContent('#health')}`);
	});


	// ---- issue 25: the engineer's daily loop ----
	await test('optimise: the reference point is the API\'s (an object by objective), not "–"', async () => {
		if (!optUrl) throw new Skip('the optimise test did not run');
		await page.goto('about:blank');
		await page.goto(optUrl);
		await page.waitForSelector('#opt-progress[data-status="done"]');
		await page.waitForSelector('#opt-stats .hv');
		const jid = new URLSearchParams(optUrl.split('?')[1]).get('job');
		const ref = (await api('GET', `/api/v1/jobs/${jid}`)).body.result.reference_point;
		assert(ref && typeof ref === 'object' && !Array.isArray(ref), `API reference_point ${JSON.stringify(ref)}`);
		const text = await page.textContent('#opt-stats .hv');
		const cat = (await api('GET', '/api/v1/models')).body.metrics;
		const unitOf = k => (cat.find(m => m.name === k.replace(/^-/, '').replace(/@.*/, '')) || {}).unit;
		for (const [k, v] of Object.entries(ref))
			assert(text.includes(`${k} = ${fmtUnit(v, unitOf(k))}`), `stats '${text}' miss ${k} = ${fmtUnit(v, unitOf(k))}`);
		assert(!/= –/.test(text), `stats say '${text}'`);
	});

	await test('run: cards for HIC36, rebound velocity and vehicle travel, as the API says', async () => {
		await go('/#/run?model=bl&speed_kmh=56');
		await page.waitForSelector('[data-metric="hic15"] .v');
		const res = (await api('POST', '/api/v1/simulations', { model: 'bl', speed_kmh: 56 })).body;
		for (const [m, unit] of [['hic36', '1'], ['rebound_velocity_kmh', 'km/h'], ['max_vehicle_travel_m', 'm']]) {
			const el = await page.$(`.mcard[data-metric="${m}"] .v`);
			assert(el, `no card for ${m}`);
			const v = await el.textContent();
			assert(v === fmtUnit(res.metrics[m], unit), `${m} card ${v}, API ${res.metrics[m]}`);
		}
		assert(/km\/h/.test(await page.textContent('.mcard[data-metric="rebound_velocity_kmh"]')), 'rebound velocity without its unit');
	});

	await test('run: a stored value shows as typed (0.066, not 0.06599999999999999)', async () => {
		await go('/#/run?model=eidv&speed_kmh=56&mu2=0.06599999999999999');
		await page.waitForSelector('[data-field="design.mu2"]');
		const v = await page.inputValue('[data-field="design.mu2"]');
		assert(v === '0.066', `mu2 input reads ${v}`);
	});

	await test('run: the speed and mass ranges are the API\'s (scenario_fields)', async () => {
		const fields = (await api('GET', '/api/v1/models')).body.scenario_fields;
		const range = n => /(-?[\d.]+) to (-?[\d.]+)/.exec(fields.find(f => f.name === n).doc).slice(1, 3).map(Number);
		await go('/#/run?model=bl&speed_kmh=56');
		await page.waitForSelector('[data-metric="hic15"] .v');
		for (const [n, unit] of [['speed_kmh', 'km/h'], ['vehicle_mass_kg', 'kg']]) {
			const [lo, hi] = range(n);
			const r = await page.$eval(`.slider:has([data-field="${n}"]) input[type=range]`, e => [+e.min, +e.max]);
			assert(r[0] === lo && r[1] === hi, `${n} slider ${r}, API ${lo} to ${hi}`);
			const hint = await page.$eval(`.slider:has([data-field="${n}"]) .range-hint`, e => e.textContent);
			assert(hint.startsWith(`${fmtUnit(lo, unit)} – ${fmtUnit(hi, unit)}`), `${n} hint '${hint}'`);
		}
	});

	await test('run: two runs whose HIC15 windows overlap get labels that do not', async () => {
		await go('/#/run?model=eidv&speed_kmh=56');
		await page.waitForSelector('.chip');
		await page.fill('[data-field="speed_kmh"]', '57');
		await page.click('#overlay-btn');
		await page.waitForFunction(() => document.querySelectorAll('.chip').length === 2);
		await page.waitForFunction(() => (document.querySelector('#chart-decel')._uplot._hicLabels || []).length === 2);
		const boxes = await page.evaluate(() => document.querySelector('#chart-decel')._uplot._hicLabels);
		const [a, b] = boxes;
		const overlap = a.x < b.x + b.w && b.x < a.x + a.w && Math.abs(a.y - b.y) < a.h;
		assert(!overlap, `labels overlap: ${JSON.stringify(boxes)}`);
	});

	await test('results at 800 px: the table scrolls in its box, the page is no wider than the window', async () => {
		await page.setViewportSize({ width: 800, height: 900 });
		try {
			await go('/#/results');
			await page.waitForSelector('#results-table tbody tr');
			await page.waitForTimeout(200);
			const w = await page.evaluate(() => ({ doc: document.documentElement.scrollWidth, body: document.body.scrollWidth,
				header: document.querySelector('header').getBoundingClientRect().width,
				box: document.querySelector('#results-table').clientWidth, table: document.querySelector('#results-table table').scrollWidth }));
			assert(w.doc <= 800 && w.body <= 800, `page ${w.doc} px wide at 800`);
			assert(w.box <= 800 && w.table >= w.box, `table ${w.table} in a box of ${w.box}`);
			await shot('results-800');
		} finally {
			await page.setViewportSize({ width: 1400, height: 1000 });
		}
	});

	await test('speeds: headers are the metric table\'s labels with units', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		const job = await jobDone('optimizations', { model: 'eidv', speeds_kmh: [40, 56], speed_kmh: 40, variables: { mu2: [0.1, 0.9] },
			objectives: ['hic15'], algorithm: 'ga', population: 6, generations: 1, seed: 3 });
		assert(job.status === 'done', `job ${job.status}`);
		await go(`/#/speeds?job=${job.id}`);
		await page.waitForSelector('#speeds-table tbody tr');
		const metrics = (await api('GET', '/api/v1/models')).body.metrics;
		for (const m of ['hic15', 'max_deformation_m', 'peak_occupant_decel_g']) {
			const info = metrics.find(x => x.name === m);
			const want = `${info.label}${info.unit !== '1' ? ` (${info.unit})` : ''}`;
			const th = await page.$eval(`#speeds-table th[data-metric="${m}"]`, e => [e.innerText, getComputedStyle(e).textTransform]);
			assert(th[0] === want && th[1] === 'none', `header of ${m} reads '${th[0]}' (${th[1]}), want '${want}'`);
		}
	});

	await test('optimise: a deformation limit typed in mm is converted to m, and the form says so', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		await go('/#/optimise');
		await page.waitForSelector('#opt-pop');
		await page.selectOption('[data-field="model"]', 'eidv');
		await page.fill('#opt-pop', '8');
		await page.fill('#opt-gen', '2');
		await page.fill('[data-field="constraints.max_deformation_m"]', '550');
		await page.click('#opt-start');
		await page.waitForSelector('.unit-note');
		const note = await page.textContent('.unit-note');
		assert(/550 read as mm: 0\.55 m/.test(note), `note '${note}'`);
		assert(await page.inputValue('[data-field="constraints.max_deformation_m"]') === '0.55', 'field not converted');
		await page.waitForFunction(() => /job=/.test(location.hash));
		const jid = new URLSearchParams(page.url().split('?')[1]).get('job');
		const pr = (await api('GET', `/api/v1/jobs/${jid}`)).body.problem;
		const c = pr.constraints.find(x => x.metric === 'max_deformation_m');
		assert(c && c.max === 0.55, `job constraint ${JSON.stringify(pr.constraints)}`);
		await page.waitForSelector('#opt-progress[data-status="done"]', { timeout: 120000 });
		await page.waitForSelector('#opt-progress-anti[data-status="done"]', { timeout: 120000 });
	});

	await test('studies: the problem is a form (model table, variables, design, surface), the JSON an advanced toggle', async () => {
		await go('/#/studies');
		await page.waitForSelector('#studies-fields .model-select');
		assert(await page.isHidden('#studies-problem'), 'the JSON text shown by default');
		assert(await page.inputValue('#studies-fields .model-select') === 'kamal_eidv', 'the example model not in the form');
		await page.selectOption('#studies-fields .model-select', 'eidv');
		await page.waitForSelector('[data-var="mu2"]');
		const eidv = models.find(m => m.id === 'eidv');
		const vars = await page.$$eval('#studies-fields [data-var]', e => e.map(x => x.dataset.var));
		assert(JSON.stringify(vars) === JSON.stringify(eidv.design.map(f => f.name)), `variables ${vars}`);
		await page.selectOption('#studies-design-type', 'latin-hypercube');
		await page.fill('#studies-points', '20');
		await page.selectOption('#studies-surface-type', 'quadratic');
		await page.check('#studies-json');
		const p = JSON.parse(await page.inputValue('#studies-problem'));
		assert(p.model === 'eidv' && p.strategy === 'surrogate' && p.surrogate.design.type === 'latin-hypercube' && p.surrogate.design.points === 20 &&
			p.surrogate.surface === 'quadratic' && p.surrogate.verify === true && Object.keys(p.variables).length > 0, `JSON ${JSON.stringify(p).slice(0, 300)}`);
		assert(await page.isHidden('#studies-fields'), 'the form still shown beside the JSON');
		// the form's problem is one the API takes
		const r = await api('POST', '/api/v1/optimizations', p);
		assert(r.status === 202 || r.status === 200, `POST of the form's problem: ${r.status} ${JSON.stringify(r.body).slice(0, 200)}`);
		await api('DELETE', `/api/v1/jobs/${r.body.id}`);
	});

	await test('studies: a study reopened from its URL shows its own problem; evaluations agree', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		const job = await jobDone('optimizations', { model: 'eidv', speed_kmh: 50, variables: { mu2: [0.1, 0.9] }, objectives: ['hic15'],
			algorithm: 'sqp', strategy: 'surrogate', surrogate: { design: { type: 'full-factorial', points: 3, seed: 1 }, surface: 'quadratic', verify: true } });
		assert(job.status === 'done', `job ${job.status}: ${JSON.stringify(job.error)}`);
		await page.goto('about:blank');
		await go(`/#/studies?job=${job.id}`);
		await page.waitForSelector('#studies-progress[data-status="done"]');
		await page.waitForSelector('#studies-summary');
		await page.waitForFunction(() => /"eidv"/.test(document.querySelector('#studies-problem').value));
		const shown = JSON.parse(await page.inputValue('#studies-problem'));
		assert(JSON.stringify(shown) === JSON.stringify(job.problem), `form problem ${JSON.stringify(shown).slice(0, 120)}`);
		const bar = await page.textContent('#studies-progress .progress-text');
		const dd = await page.textContent('#studies-summary dd[data-key="evaluations"]');
		const n = job.result.evaluations;
		assert(bar.includes(`${n} evaluations`) && dd.startsWith(`${n} `), `bar '${bar}', summary '${dd}', result ${n}`);
	});

	await test('a cancelled job reads "cancelled", not the stored problem document', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		const r = await api('POST', '/api/v1/optimizations', { model: 'eidv', speeds_kmh: [40, 50, 60], speed_kmh: 40, variables: { mu2: [0.1, 0.9] },
			objectives: ['hic15', 'max_deformation_m'], algorithm: 'nsga2', population: 64, generations: 300, seed: 77 });
		assert(r.status === 202, `POST ${r.status}`);
		await page.goto('about:blank');
		await go(`/#/studies?job=${r.body.id}`);
		await page.waitForSelector('#studies-progress[data-status="running"]', { timeout: 60000 });
		await api('DELETE', `/api/v1/jobs/${r.body.id}`);
		await page.waitForSelector('#studies-progress[data-status="cancelled"]', { timeout: 60000 });
		const text = await page.evaluate(() => document.querySelector('main').innerText);
		assert(/cancelled/.test(await page.textContent('#studies-progress')), 'bar does not say cancelled');
		assert(!/job failed|499|"status"/.test(text), `page says ${/.{0,40}(job failed|499|"status").{0,40}/.exec(text)}`);
	});

	// a bl crash with k_L = 130 kN/m at 50 km/h as an ISO-MME test: a
	// calibration from 100 kN/m must find it again (noise-free: 0.5 %)
	let calTest = null;
	await test('tests: "calibrate a model to this test" opens Calibrate with the test chosen', async () => {
		const bin = path.join(process.env.BUILD || 'build', 'crashpulse');
		const wd = fs.mkdtempSync(path.join(os.tmpdir(), 'crashpulse-cal-'));
		const run = execFileSync(bin, ['run', '-'], { input: '{"model":"bl","speed_kmh":50,"params":{"k_L":130000},"pulse":true}' });
		fs.writeFileSync(path.join(wd, 'r.json'), run);
		execFileSync(bin, ['export', path.join(wd, 'r.json'), '--isomme', path.join(wd, 'BL130')]);
		execFileSync('tar', ['-cf', path.join(wd, 'bl130.tar'), '-C', wd, 'BL130']);
		const r = await fetch(new URL('/api/v1/tests?name=bl130', base), { method: 'POST', headers: { 'Content-Type': 'application/x-tar' }, body: fs.readFileSync(path.join(wd, 'bl130.tar')) });
		calTest = await r.json();
		fs.rmSync(wd, { recursive: true, force: true });
		assert(r.status === 201 || r.status === 200, `upload ${r.status}`);
		await go(`/#/tests?id=${calTest.id}`);
		await page.waitForSelector('#tests-calibrate');
		await page.click('#tests-calibrate');
		await page.waitForSelector('#cal-test');
		assert(await page.inputValue('#cal-test') === calTest.id, `test chosen ${await page.inputValue('#cal-test')}`);
		assert(await page.getAttribute('nav a.active', 'data-view') === 'calibrate', 'Calibrate tab not active');
	});

	await test('calibrate: k_L fitted to the test, bounds from the model table, the fit over the test, residuals', async () => {
		if (!calTest) throw new Skip('no test uploaded');
		await page.selectOption('#cal-model', 'bl');
		await page.waitForSelector('[data-var="k_L"]');
		const bl = models.find(m => m.id === 'bl'), kL = bl.params.find(p => p.name === 'k_L');
		// the form's bounds and start are the model table's
		assert(+(await page.inputValue('[data-field="variables.k_L"]')) === kL.min && +(await page.inputValue('[data-field="variables.k_L.max"]')) === kL.max &&
			+(await page.inputValue('[data-field="variables.k_L.start"]')) === kL.default, 'bounds not the model table\'s');
		for (const cb of await page.$$('[data-var]')) await cb.uncheck();
		await page.check('[data-var="k_L"]');
		await page.selectOption('#cal-test', calTest.id);
		assert(+(await page.inputValue('#cal-speed')) === 50, `speed ${await page.inputValue('#cal-speed')} (the test's 50)`);
		await page.fill('[data-field="variables.k_L"]', '50000');
		await page.fill('[data-field="variables.k_L.max"]', '200000');
		await page.fill('[data-field="variables.k_L.start"]', '100000');
		await page.click('#cal-start');
		await page.waitForSelector('#cal-progress[data-status="done"]', { timeout: 120000 });
		await page.waitForSelector('#cal-params tr[data-param="k_L"]');
		const jid = new URLSearchParams(page.url().split('?')[1]).get('job');
		const job = (await api('GET', `/api/v1/jobs/${jid}`)).body;
		const k = job.result.variables.k_L;
		near(k, 130000, 0.005, 'fitted k_L');
		assert(await page.textContent('#cal-params tr[data-param="k_L"] .fitted') === fmtUnit(k, 'N/m'), 'fitted cell not the API\'s');
		assert(await page.getAttribute('#cal-params tr[data-param="k_L"]', 'data-bound') === '', 'k_L marked at a bound');
		await page.waitForFunction(() => document.querySelector('#cal-fit')?._uplot && document.querySelector('#cal-resid').dataset.rms);
		const n = await page.evaluate(() => document.querySelector('#cal-fit')._uplot.series.length - 1);
		assert(n === 2, `${n} curves on the fit chart`);
		const rms = +(await page.getAttribute('#cal-resid', 'data-rms'));
		assert(rms < 0.5, `residual RMS ${rms} g`);
		await shot('calibrate');
		// a bound that stops the fit is marked
		await page.fill('[data-field="variables.k_L.max"]', '120000');
		await page.click('#cal-start');
		await page.waitForFunction(j => !location.hash.includes(j), jid);
		await page.waitForSelector('#cal-progress[data-status="done"]', { timeout: 120000 });
		await page.waitForSelector('#cal-params tr[data-bound="max"] .badge');
	});

	await test('sensitivity: a tornado per metric, bars at the API\'s values, sorted by swing', async () => {
		await go('/#/sensitivity');
		await page.waitForSelector('#sens-start');
		await page.selectOption('#sens-model', 'eidv');
		await page.fill('#sens-speed', '56');
		await page.click('#sens-start');
		await page.waitForSelector('#sens-progress[data-status="done"]', { timeout: 120000 });
		await page.waitForSelector('#sens-tornado .tbar');
		const jid = new URLSearchParams(page.url().split('?')[1]).get('job');
		const res = (await api('GET', `/api/v1/jobs/${jid}`)).body.result;
		const sp = Object.keys(res.plot)[0];
		const factors = Object.keys(res.plot[sp]);
		const eidv = models.find(m => m.id === 'eidv');
		assert(factors.length === eidv.design.length, `${factors.length} factors, eidv has ${eidv.design.length}`);
		assert(+(await page.getAttribute('#sens-tornado', 'data-bars')) === factors.length, 'one bar per factor');
		const bars = await page.$$eval('#sens-tornado .tbar', b => b.map(x => [x.dataset.factor, x.dataset.end, +x.dataset.value]));
		for (const [f, end, v] of bars) {
			const a = res.plot[sp][f].hic15;
			assert(v === (end === 'hi' ? a[a.length - 1] : a[0]), `${f} ${end} bar ${v}, API ${a}`);
		}
		const swings = await page.$$eval('#sens-table td.swing', t => t.map(x => x.textContent));
		const want = factors.map(f => Math.abs(res.plot[sp][f].hic15.at(-1) - res.plot[sp][f].hic15[0])).sort((a, b) => b - a).map(v => fmtUnit(v, '1'));
		assert(JSON.stringify(swings) === JSON.stringify(want), `swings ${swings}, want ${want}`);
		await page.selectOption('#sens-metric', 'max_deformation_m');
		await page.waitForFunction(() => /deformation/.test(document.querySelector('#sens-tornado svg').getAttribute('aria-label')));
		await shot('sensitivity');
	});

	// ---- room daily ----
	// numbers by unit: web/ui.js fmtUnit (3-4 significant digits chosen per
	// unit, metres to the mm, km/h to 0.1, times in ms, energy in kJ), used
	// by the Results and Sensitivity views and the report; downloads keep
	// every digit.  The known answers are worked by hand (tests/test_report.c
	// checks the report's C twin against the same table).
	await test('numbers by unit: fmtUnit\'s hand-worked answers in the page', async () => {
		await go('/#/results');
		await page.waitForSelector('#results-table table');
		const known = [[28.437, 'g', '28.4', 'g'], [2437.2, 'g', '2437', 'g'], [563.27, '1', '563', ''], [1234.56, '1', '1235', ''],
			[87.65, '1', '87.7', ''], [0.54321, 'm', '0.543', 'm'], [0.06599999999999999, 'm', '0.066', 'm'], [0.0004, 'm', '4e-4', 'm'],
			[56.25, 'km/h', '56.3', 'km/h'], [-3.04, 'km/h', '-3', 'km/h'], [1199.9999999999998, 'kg', '1200', 'kg'],
			[0.05234, 's', '52.3', 'ms'], [181481.5, 'J', '181', 'kJ'], [12.345, '%', '12.3', '%'], [130000, 'N/m', '130000', 'N/m'],
			[5e7, 'N/m', '5e+7', 'N/m'], [0, 'g', '0', 'g'], [9.996, 'g', '10', 'g'], [null, 'g', '–', 'g']];
		const got = await page.evaluate(async k => {
			const u = await import('/ui.js');
			return k.map(([v, unit]) => [u.fmtUnit(v, unit), u.unitShown(unit)]);
		}, known);
		const bad = known.filter((k, i) => got[i][0] !== k[2] || got[i][1] !== k[3]).map(k => `${k[0]} ${k[1]} -> ${JSON.stringify(got[known.indexOf(k)])}, want ${k[2]} ${k[3]}`);
		assert(!bad.length, bad.slice(0, 4).join('; '));
		// the harness's copy reads alike
		const copy = known.filter(k => fmtUnit(k[0], k[1]) !== k[2]);
		assert(!copy.length, `browser.mjs fmtUnit differs for ${copy.map(k => k[0])}`);
		// a fraction of the metric table (unit "1", *_risk, *_error) reads in %
		const frac = await page.evaluate(async () => {
			const R = await import('/result.js');
			return [R.fmtMetric('ais3_risk', 0.123456), R.metricUnitShown('ais3_risk'), R.fmtMetric('hic15_t1_s', 0.0123), R.metricUnitShown('hic15_t1_s'), R.metricShownLabel('energy_balance_error')];
		});
		assert(JSON.stringify(frac) === JSON.stringify(['12.3', '%', '12.3', 'ms', 'energy balance error (%)']), `metric reading ${JSON.stringify(frac)}`);
	});

	await test('results: metric cells by unit (HIC 3 digits, deformation to the mm), overrides by the parameter\'s unit; the JSON exact', async () => {
		const r = (await api('POST', '/api/v1/simulations', { model: 'bl', speed_kmh: 47.25, params: { k_L: 131599 } })).body;
		await go('/#/results?model=bl');
		const row = `#results-table tr:has(td.mono[title="${r.id}"])`;
		await page.waitForSelector(row);
		const cells = await page.$eval(row, tr => Object.fromEntries([...tr.querySelectorAll('td[data-metric]')].map(td => [td.dataset.metric, td.textContent])
			.concat([['speed', tr.children[3].textContent], ['over', tr.querySelector('td.overrides').textContent]])));
		for (const [name, unit] of [['hic15', '1'], ['max_deformation_m', 'm'], ['peak_occupant_decel_g', 'g']])
			assert(cells[name] === fmtUnit(r.metrics[name], unit), `${name} cell ${cells[name]}, API ${r.metrics[name]} (want ${fmtUnit(r.metrics[name], unit)})`);
		assert(cells.speed === '47.3', `speed cell ${cells.speed} (47.25 km/h to 0.1)`);
		assert(cells.over === 'k_L=131599', `overrides cell '${cells.over}' (k_L in N/m, 4 digits, the integer whole)`);
		const heads = await page.$$eval('#results-table thead th', t => t.map(x => x.textContent));
		assert(heads.includes('HIC15') && heads.includes('deformation m') && heads.includes('occupant g'), `headers ${heads}`);
		// the downloads keep every digit
		const json = await (await fetch(new URL(`/api/v1/simulations/${r.id}`, base))).json();
		assert(json.metrics.hic15 === r.metrics.hic15 && String(json.metrics.hic15).replace(/\D/g, '').length > 4, `JSON hic15 ${json.metrics.hic15}`);
	});

	await test('sensitivity: cells read by the metric\'s unit (AIS3+ risk in %, the unit in the headers)', async () => {
		const job = await jobDone('sensitivities', { model: 'iv', speed_kmh: 56, range_pct: 10, step_pct: 5 });
		assert(job.status === 'done', `job ${job.status}`);
		await go(`/#/sensitivity?job=${job.id}`);
		await page.waitForSelector('#sens-progress[data-status="done"]');
		await page.waitForSelector('#sens-table td.swing');
		const sp = Object.keys(job.result.plot)[0];
		const read = async () => page.$$eval('#sens-table tbody tr', trs => trs.map(tr => [tr.dataset.factor, ...[...tr.querySelectorAll('td.num')].map(td => td.textContent)]));
		for (const [metric, f, unit] of [['hic15', v => fmtUnit(v, '1'), ''], ['ais3_risk', v => fmtUnit(v * 100, '%'), '%'], ['max_deformation_m', v => fmtUnit(v, 'm'), 'm']]) {
			await page.selectOption('#sens-metric', metric);
			await page.waitForFunction(m => document.querySelector('#sens-tornado svg')?.getAttribute('aria-label').includes(m), metric === 'hic15' ? 'HIC15' : metric === 'ais3_risk' ? 'AIS3+' : 'deformation');
			const base = job.result.base[sp][metric];
			for (const [factor, lo, b, hi] of await read()) {
				const a = job.result.plot[sp][factor][metric];
				assert(lo === f(a[0]) && b === f(base) && hi === f(a[a.length - 1]), `${metric} ${factor}: ${lo} ${b} ${hi}, want ${f(a[0])} ${f(base)} ${f(a[a.length - 1])}`);
			}
			const heads = await page.$$eval('#sens-table thead th', t => t.map(x => x.textContent));
			assert(heads[2] === (unit ? `base (${unit})` : 'base') && heads[4] === (unit ? `swing (${unit})` : 'swing'), `${metric} headers ${heads}`);
			assert((await page.textContent('#sens-tornado svg')).includes(`base ${f(base)}`), `${metric}: tornado base label`);
		}
	});

	await test('report: metrics by unit (HIC 3 digits, times in ms, fractions in %), each exact in data-value', async () => {
		const k = (await api('POST', '/api/v1/simulations', { model: 'eidv', speed_kmh: 56 })).body;
		await page.goto(new URL(`/api/v1/simulations/${k.id}/report.html`, base).href);
		const rows = await page.$$eval('#metrics tr', trs => Object.fromEntries(trs.filter(tr => tr.querySelector('td.mono')).map(tr => {
			const td = tr.querySelectorAll('td');
			return [td[3].textContent, { text: td[1].textContent, exact: td[1].dataset.value, unit: td[2].textContent }];
		})));
		const want = { hic15: [fmtUnit(k.metrics.hic15, '1'), ''], hic15_t1_s: [fmtUnit(k.metrics.hic15_t1_s, 's'), 'ms'],
			max_deformation_m: [fmtUnit(k.metrics.max_deformation_m, 'm'), 'm'], peak_vehicle_decel_g: [fmtUnit(k.metrics.peak_vehicle_decel_g, 'g'), 'g'],
			ais3_risk: [fmtUnit(k.metrics.ais3_risk * 100, '%'), '%'], rebound_velocity_kmh: [fmtUnit(k.metrics.rebound_velocity_kmh, 'km/h'), 'km/h'] };
		for (const [name, [text, unit]] of Object.entries(want)) {
			const r = rows[name] || {};
			assert(r.text === text && r.unit === unit, `${name}: ${r.text} ${r.unit}, want ${text} ${unit} (API ${k.metrics[name]})`);
			assert(+r.exact === k.metrics[name], `${name} data-value ${r.exact}, API ${k.metrics[name]}`);
		}
		const e = await page.textContent('#energy');
		assert(e.includes(`initial kinetic${fmtUnit(k.metrics.energy_j.initial, 'J')}`) || e.includes(fmtUnit(k.metrics.energy_j.initial, 'J')), `energy table lacks the initial ${fmtUnit(k.metrics.energy_j.initial, 'J')} kJ`);
		assert(e.includes(`Energy balance error ${fmtUnit(k.metrics.energy_balance_error * 100, '%')} %`), `energy balance '${/Energy balance error[^.]*/.exec(e)}'`);
	});

	// ---- room crit ----
	// SPEC 13: a calibration to the stored bl test that maximises the
	// ISO/TS 18571 rating (the problem's "objective": "iso18571"); the view
	// shows the result's rating figures and draws the test's corridors
	// (± 0.05 and ± 0.5 of its largest |value|) around it on the fit chart
	await test('calibrate: objective iso18571, the rating\'s figures as the API\'s, the test\'s corridors drawn around it', async () => {
		if (!calTest) throw new Skip('no test uploaded');
		await go(`/#/calibrate?test=${calTest.id}`);
		await page.waitForSelector('#cal-objective');
		await page.selectOption('#cal-model', 'bl');
		await page.waitForSelector('[data-var="k_L"]');
		for (const cb of await page.$$('[data-var]')) await cb.uncheck();
		await page.check('[data-var="k_L"]');
		await page.selectOption('#cal-test', calTest.id);
		await page.fill('[data-field="variables.k_L"]', '50000');
		await page.fill('[data-field="variables.k_L.max"]', '200000');
		await page.fill('[data-field="variables.k_L.start"]', '100000');
		await page.selectOption('#cal-objective', 'iso18571');
		await page.click('#cal-start');
		await page.waitForSelector('#cal-progress[data-status="done"]', { timeout: 120000 });
		const jid = new URLSearchParams(page.url().split('?')[1]).get('job');
		const job = (await api('GET', `/api/v1/jobs/${jid}`)).body;
		assert(job.problem.objective === 'iso18571', `problem objective ${job.problem.objective}`);
		const res = job.result.cases[0].residuals[0], q = res.iso18571;
		assert(res.objective === 'iso18571' && q && q.overall === res.iso18571_overall, `residual ${JSON.stringify(res).slice(0, 200)}`);
		near(job.result.variables.k_L, 130000, 0.005, 'k_L fitted by the rating');
		await page.waitForSelector('#cal-iso [data-score="overall"]');
		for (const k of ['corridor', 'phase', 'magnitude', 'slope', 'overall', 'grade']) {
			const v = await page.getAttribute(`#cal-iso [data-score="${k}"]`, 'data-value');
			assert(v === String(q[k]), `${k} card ${v}, API ${q[k]}`);
		}
		assert(await page.getAttribute('#cal-iso', 'data-objective') === 'iso18571', 'the objective not said');
		// the corridors: 0.05 and 0.5 of the largest |value| of the target the fit used
		await page.waitForFunction(() => document.querySelector('#cal-fit')?._uplot?._corridors?.length);
		const g = job.problem.cases[0].targets[0].csv.split('\n').slice(1).filter(Boolean).map(l => +l.split(',')[1]);
		const cmax = Math.max(...g.map(Math.abs));
		const [inner, outer] = JSON.parse(await page.getAttribute('#cal-fit', 'data-corridor'));
		near(inner, 0.05 * cmax, 1e-12, 'inner corridor half-width');
		near(outer, 0.5 * cmax, 1e-12, 'outer corridor half-width');
		// painted where the band is, and only there: at the test's peak, a
		// point between the corridors changes when the band is taken away,
		// a point below the outer corridor does not
		const px = await page.evaluate(async ([inner, outer]) => {
			const u = document.querySelector('#cal-fit')._uplot, si = u._corridors[0].series;
			const ys = u.data[si];
			let ip = 0;
			for (let i = 0; i < ys.length; i++) if (ys[i] != null && ys[i] > (ys[ip] ?? -Infinity)) ip = i;
			const x = Math.round(u.valToPos(u.data[0][ip], 'x', true));
			const at = y => Math.round(u.valToPos(y, 'y', true));
			const pts = [at(ys[ip] - (inner + outer) / 2), at(ys[ip] - outer * 1.5)];
			const read = () => pts.map(y => Array.from(u.ctx.getImageData(x, y, 1, 1).data).join(','));
			const on = read();
			const keep = u.series[si]._corridor;
			// uPlot redraws on a microtask: wait for the frame before reading
			const frame = () => new Promise(r => setTimeout(() => requestAnimationFrame(r), 0));
			u.series[si]._corridor = null; u.redraw(false, false);
			await frame();
			const off = read();
			u.series[si]._corridor = keep; u.redraw(false, false);
			await frame();
			return { on, off, series: si, label: u.series[si].label };
		}, [inner, outer]);
		assert(/^test/.test(px.label), `the corridor is on '${px.label}', not the test`);
		assert(px.on[0] !== px.off[0], `between the corridors: ${px.on[0]} with the band, ${px.off[0]} without`);
		assert(px.on[1] === px.off[1], `below the outer corridor: ${px.on[1]} with the band, ${px.off[1]} without`);
		await shot('calibrate-iso18571');
	});

	// ---- room loadweb ----
	// The page is no wider than the window at 1400 and 800 px; a
	// screenshot of each.
	async function noOverflow(name) {
		for (const width of [1400, 800]) {
			await page.setViewportSize({ width, height: 1000 });
			await page.waitForTimeout(300);
			const w = await page.evaluate(() => Math.max(document.documentElement.scrollWidth, document.body.scrollWidth));
			assert(w <= width, `${name}: the page is ${w} px wide at ${width}`);
			await shot(`${name}-${width}`);
		}
		await page.setViewportSize({ width: 1400, height: 1000 });
	}
	const vtv = { model: 'eidv', speed_kmh: 56, load_case: { type: 'vehicle', speed_kmh: 56, partner: { model: 'bl', vehicle_mass_kg: 2400 } } };
	let vtvId = null;
	await test('loadweb run: a head-on VTV from the picker; both vehicles\' pulses and velocities, the API\'s collision block and partner metrics', async () => {
		await go('/#/run');
		await page.waitForSelector('#run-lc-type');
		await page.selectOption('#run-model', 'eidv');
		await page.selectOption('#run-lc-type', 'vehicle');
		assert(/0 – 120 km\/h/.test(await page.evaluate(() => document.querySelector('#run-lc-speed').parentElement.innerText)), 'partner speed: no range hint from scenario_fields');
		assert(/1-D engagement, no yaw/.test(await page.evaluate(() => document.querySelector('#run-lc-overlap').parentElement.innerText)), 'overlap without its note');
		await page.fill('#run-lc-partner-mass', '2400');
		await page.fill('#run-lc-speed', '56');
		await page.click('#run-btn');
		await page.waitForSelector('#run-collision-table');
		const want = (await api('POST', '/api/v1/simulations', { ...vtv, pulse: true })).body;
		vtvId = want.id;
		const cells = await page.$$eval('#run-collision-table td[data-value]', t => t.map(x => [x.closest('tr').dataset.key, x.dataset.side || '', +x.dataset.value]));
		assert(cells.length === 11, `${cells.length} collision figures`);
		for (const [key, side, v] of cells) {
			const a = side ? want.collision[key][side] : want.collision[key];
			assert(v === a, `${key} ${side}: page ${v}, API ${a}`);
		}
		near(want.collision.closing_speed_kmh, 112, 1e-12, 'closing speed is 56 + 56');
		const pm = await page.$$eval('#run-partner-metrics tr[data-metric="hic15"] td[data-value]', t => t.map(x => +x.dataset.value));
		assert(pm.length === 1 && pm[0] === want.partner.metrics.hic15, `partner HIC15 ${pm}, API ${want.partner.metrics.hic15}`);
		const charts = await page.evaluate(() => {
			const d = document.querySelector('#chart-decel')._uplot, v = document.querySelector('#chart-velocity')._uplot;
			return { dl: d.series.map(s => s.label), vl: v.series.map(s => s.label), pd: d.data[3], vv: v.data[1], pv: v.data[3], t: v.data[0].length };
		});
		assert(charts.dl.some(l => /partner bl/.test(l)), `decel series ${charts.dl}`);
		assert(charts.vl.length === 4, `velocity series ${charts.vl}`);
		assert(JSON.stringify(charts.pd) === JSON.stringify(want.pulse.partner_decel_g), 'partner deceleration is not the API\'s');
		assert(JSON.stringify(charts.vv) === JSON.stringify(want.pulse.vehicle_velocity_kmh), 'vehicle velocity is not the API\'s');
		assert(JSON.stringify(charts.pv) === JSON.stringify(want.pulse.partner_velocity_kmh), 'partner velocity is not the API\'s');
		assert(charts.pv[0] < 0, 'the partner drives toward the vehicle: a negative velocity');
		assert(/2400 kg/.test(await page.textContent('#run-chips')), 'the chip does not name the partner');
		const side = await page.evaluate(() => ({ ...document.querySelector('#run-energy .eside').dataset }));
		assert(+side.vehicle === want.collision.energy_absorbed_j.vehicle && +side.partner === want.collision.energy_absorbed_j.partner, `energy per side ${JSON.stringify(side)}`);
		// the URL restores the load case: the form's own, and a stored run's
		const url = page.url();
		assert(JSON.parse(new URLSearchParams(url.split('?')[1]).get('lc')).partner.vehicle_mass_kg === 2400, `no partner in ${url}`);
		await page.goto('about:blank');
		await page.goto(url);
		await page.waitForSelector('#run-collision-table');
		assert(await page.inputValue('#run-lc-partner-mass') === '2400', 'the URL does not restore the partner');
		await page.goto('about:blank');
		await go(`/#/run?id=${vtvId}`);
		await page.waitForSelector('#run-collision-table');
		assert(await page.inputValue('#run-lc-type') === 'vehicle' && await page.inputValue('#run-lc-partner-mass') === '2400', 'a stored VTV run does not restore its partner');
		await noOverflow('loadweb-run-vtv');
	});

	await test('loadweb run: a moving barrier with the API\'s face presets; a bad trolley mass at its field; overlap shown with its 1-D note', async () => {
		const faces = (await api('GET', '/api/v1/models')).body.load_case_faces.map(f => f.name);
		await go('/#/run?model=bl&speed_kmh=50');
		await page.waitForSelector('#run-lc-type');
		await page.selectOption('#run-lc-type', 'moving_barrier');
		const opts = await page.$$eval('#run-lc-face option', o => o.map(x => x.value).filter(Boolean));
		assert(JSON.stringify(opts) === JSON.stringify(faces), `faces ${opts}, API ${faces}`);
		await page.fill('#run-lc-mass', '0');
		await page.click('#run-btn');
		const err = await page.waitForSelector('.field-error[data-for="load_case.mass_kg"]');
		assert(/\(0, 1e8\]/.test(await err.textContent()), `message ${await err.textContent()}`);
		assert(await page.evaluate(() => !!document.querySelector('#run-lc-mass').closest('.field').querySelector('.field-error')), 'the message is not at the mass field');
		await page.fill('#run-lc-mass', '1400');
		await page.fill('#run-lc-overlap', '0.5');
		await page.selectOption('#run-lc-face', 'mpdb');
		await page.click('#run-btn');
		await page.waitForSelector('#run-collision-table');
		const want = (await api('POST', '/api/v1/simulations', { model: 'bl', speed_kmh: 50, load_case: { type: 'moving_barrier', mass_kg: 1400, speed_kmh: 50, face: 'mpdb', overlap: 0.5 } })).body;
		assert(+(await page.getAttribute('#run-collision-table tr[data-key="overlap"] td[data-value]', 'data-value')) === 0.5, 'overlap');
		assert(/no yaw/.test(await page.textContent('#run-collision-table tr[data-key="overlap"]')), 'the overlap without its note');
		const dv = +(await page.getAttribute('#run-collision-table tr[data-key="delta_v_kmh"] td[data-side="vehicle"]', 'data-value'));
		assert(dv === want.collision.delta_v_kmh.vehicle, `delta-v ${dv}, API ${want.collision.delta_v_kmh.vehicle}`);
		assert(!(await page.$('#run-partner-metrics')), 'a barrier has no metrics, yet a table is shown');
		assert(await page.getAttribute('#chart-masses', 'data-series') == null || !(await page.evaluate(() => (document.querySelector('#chart-masses')._uplot?.series || []).some(s => /partner/.test(s.label)))), 'the partner is among the other masses');
		await noOverflow('loadweb-run-mpdb');
	});

	await test('loadweb report: a load case\'s page has the collision block and both vehicles\' plots', async () => {
		// the run of the test before (or the same scenario through the API)
		if (!vtvId) vtvId = (await api('POST', '/api/v1/simulations', vtv)).body.id;
		const r = await page.goto(new URL(`/api/v1/simulations/${vtvId}/report.html`, base).href);
		assert(r.status() === 200, `report ${r.status()}`);
		const got = await page.evaluate(() => ({
			coll: !!document.querySelector('section#collision'),
			closing: document.querySelector('#collision-table tr[data-key="closing_speed_kmh"] td')?.textContent,
			vel: document.querySelectorAll('#plot-velocity polyline').length,
			dec: document.querySelectorAll('#plot-decel-both polyline').length,
			pm: document.querySelectorAll('#partner-metrics tr').length,
			note: /no yaw/.test(document.querySelector('#partner')?.textContent || ''),
			w: document.documentElement.scrollWidth,
		}));
		assert(got.coll && got.closing === '112', `collision block ${JSON.stringify(got)}`);
		assert(got.vel === 3 && got.dec === 3, `plots: ${got.dec} decelerations, ${got.vel} velocities`);
		assert(got.pm > 10 && got.note, `partner metrics rows ${got.pm}, note ${got.note}`);
		await noOverflow('loadweb-report');
	});

	await test('loadweb optimise: load cases, objectives per case or over the cases, adaptive per-case table, de offered', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		await go('/#/optimise');
		await page.waitForSelector('#opt-add-case');
		assert(await page.$('#opt-algorithm option[value="de"]'), 'de is not in the algorithm list');
		assert(await page.isHidden('[data-field="objectives.0.over"]'), 'the "over" select is shown without load cases');
		// a duplicate name: the API's message at the case
		await page.click('#opt-add-case');
		await page.click('#opt-add-case');
		await page.fill('[data-field="load_cases.1.name"]', 'case1');
		await page.click('#opt-start');
		const dup = await page.waitForSelector('.field-error[data-for="load_cases.1"]');
		assert(/duplicate/.test(await dup.textContent()), `duplicate: ${await dup.textContent()}`);
		await page.click('#opt-example-cases');
		assert((await page.$$('#opt-cases .lc-case')).length === 4, 'the example set is not 4 cases');
		assert(await page.isVisible('#opt-speed-note'), 'the impact speed does not say each case has its own');
		await page.selectOption('[data-field="objectives.1"]', '');
		await page.selectOption('[data-field="objectives.0.over"]', 'max');
		await page.fill('[data-field="constraints.hic15"]', '2000');
		await page.selectOption('[data-field="constraints.hic15.over"]', 'VTV1.6');
		await page.selectOption('#opt-algorithm', 'ga');
		await page.fill('#opt-pop', '6');
		await page.fill('#opt-gen', '1');
		await page.check('#opt-adaptive');
		await page.uncheck('#opt-anti');
		await page.click('#opt-start');
		await page.waitForSelector('#opt-progress[data-status="done"]', { timeout: 180000 });
		await page.waitForSelector('#opt-cases-table tbody tr');
		const jid = new URLSearchParams(page.url().split('?')[1]).get('job');
		const job = (await api('GET', `/api/v1/jobs/${jid}`)).body;
		const pr = job.problem;
		assert(JSON.stringify(pr.load_cases.map(c => c.name)) === '["FW56","VTV1.6","MPDB","ODB"]', `cases ${pr.load_cases.map(c => c.name)}`);
		assert(pr.adaptive === true && JSON.stringify(pr.objectives) === '[{"metric":"hic15","over":"max"}]', `objectives ${JSON.stringify(pr.objectives)}`);
		assert(pr.constraints.length === 1 && /^hic15@VTV1\.6$/.test(pr.constraints[0].metric) && pr.constraints[0].max === 2000, `constraints ${JSON.stringify(pr.constraints)}`);
		const gains = await page.$$eval('#opt-cases-table td[data-key="gain"]', t => t.map(x => +x.dataset.value));
		assert(JSON.stringify(gains) === JSON.stringify(job.result.adaptive.cases.map(c => c.gain)), `gains ${gains}, API ${job.result.adaptive.cases.map(c => c.gain)}`);
		// the chosen design in every case equals a run of that case
		await page.click('#front-pareto circle');
		await page.waitForSelector('#opt-pulse-head[data-cases="4"]');
		await page.waitForSelector('#opt-cases-table td[data-metric="hic15"]');
		const hics = await page.$$eval('#opt-cases-table td[data-metric="hic15"]', t => t.map(x => +x.dataset.value));
		const best = job.result.best;
		for (let i = 0; i < pr.load_cases.length; i++) {
			const c = pr.load_cases[i];
			const sc = { ...best.scenario, speed_kmh: c.speed_kmh };
			delete sc.pulse;
			delete sc.target;
			if (c.load_case) sc.load_case = c.load_case;
			const run = (await api('POST', '/api/v1/simulations', sc)).body;
			assert(hics[i] === run.metrics.hic15, `${c.name}: page HIC15 ${hics[i]}, a run of the case ${run.metrics.hic15}`);
		}
		assert(Math.max(...hics) === best.metrics.hic15, `worst case ${Math.max(...hics)}, the API's point ${best.metrics.hic15}`);
		// the job's URL restores its cases, objectives over them and limits
		const url = page.url();
		await page.goto('about:blank');
		await page.goto(url);
		await page.waitForSelector('#opt-cases-table tbody tr');
		assert((await page.$$('#opt-cases .lc-case')).length === 4, 'the restored form has not the 4 cases');
		assert(await page.inputValue('[data-field="constraints.hic15.over"]') === 'VTV1.6', 'the limit\'s case is not restored');
		assert(await page.inputValue('[data-field="load_cases.2.load_case.face"]') === 'mpdb', 'the MPDB case\'s face is not restored as its preset');
		assert(await page.isChecked('#opt-adaptive'), 'adaptive not restored');
		await noOverflow('loadweb-optimise');
	});

	await test('loadweb speeds: one partner at every speed; the plot links carry it', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		await go('/#/speeds');
		await page.waitForSelector('#speeds-lc-type');
		await page.selectOption('#speeds-lc-type', 'moving_barrier');
		await page.fill('#opt-speeds', '40, 56');
		await page.selectOption('#opt-algorithm', 'ga');
		await page.fill('#opt-pop', '6');
		await page.fill('#opt-gen', '1');
		await page.click('#speeds-start');
		await page.waitForSelector('#speeds-progress[data-status="done"]', { timeout: 120000 });
		await page.waitForSelector('#speeds-partner');
		const jid = new URLSearchParams(page.url().split('?')[1]).get('job');
		const pr = (await api('GET', `/api/v1/jobs/${jid}`)).body.problem;
		assert(pr.load_case && pr.load_case.type === 'moving_barrier' && pr.load_case.mass_kg === 1400, `problem load_case ${JSON.stringify(pr.load_case)}`);
		assert(/trolley 1400 kg/.test(await page.textContent('#speeds-partner')), await page.textContent('#speeds-partner'));
		const href = await page.getAttribute('#speeds-table tbody tr a', 'href');
		const lc = JSON.parse(new URLSearchParams(href.split('?')[1]).get('lc'));
		assert(lc.type === 'moving_barrier', `plot link ${href.slice(0, 120)}`);
		await noOverflow('loadweb-speeds');
	});

	// ---- room learnweb ----
	// Issue 23's views: Studies shows a study's warnings, predicted vs
	// verified per verified point (per iteration for a sequential study),
	// the iterations' regions, a cut with kriging's ±2 sd band and kriging
	// contours from the daemon's grid; the Robustness view (form, exceedance
	// with its interval, histograms, Sobol' bars, the samples as CSV).
	// the view drawn afresh at each width, then narrowed from the last to 800 px
	const lwNoOverflow = async (sel, widths) => {
		const url = page.url();
		const check = async w => {
			await page.waitForTimeout(250);
			const sw = await page.evaluate(() => Math.max(document.documentElement.scrollWidth, document.body.scrollWidth));
			assert(sw <= w, `${sel}: the page is ${sw} px wide at ${w}`);
		};
		for (const w of widths) {
			await page.setViewportSize({ width: w, height: 900 });
			await page.goto('about:blank');
			await page.goto(url);
			await page.waitForSelector(sel);
			await check(w);
		}
		await page.setViewportSize({ width: 800, height: 900 });
		await check(800);
		await page.setViewportSize({ width: 1400, height: 1000 });
	};
	const lwSeq = { model: 'kamal_eidv', vehicle_mass_kg: 1500, speed_kmh: 56,
		variables: { lambda2: [0.09, 0.11], mu2: [2.75, 4.12], lambda1: [0.27, 0.33], mu1: [1.8, 2.2] },
		strategy: 'sequential', objectives: ['hic15'], algorithm: 'sqp', constraints: [{ metric: 'max_deformation_m', max: 0.215 }],
		surrogate: { design: { type: 'd-optimal', points: 30, seed: 1 }, surface: 'kriging', verify: true } };
	let lwSeqJob = null;

	await test('studies: a sequential kriging study: predicted vs verified per iteration, the regions, the ±2 sd band, the kriging contour', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		const job = await jobDone('optimizations', lwSeq);
		assert(job.status === 'done', `job ${job.status}: ${JSON.stringify(job.error)}`);
		lwSeqJob = job;
		const r = job.result, its = r.iterations, best = its.find(it => it.iteration === r.best_iteration);
		assert(its.length >= 2, `${its.length} iterations`);
		await page.goto('about:blank');
		await go(`/#/studies?job=${job.id}`);
		await page.waitForSelector('#studies-pvv svg');
		await page.waitForSelector('#studies-surface svg.contour');
		// one point per iteration at (verified, predicted), a colour each
		for (const it of its) {
			const c = await page.$(`#studies-pvv g.sc-points[data-set="iteration ${it.iteration}"] circle.sc-pt`);
			assert(c, `no point for iteration ${it.iteration}`);
			const x = Number(await c.getAttribute('data-x')), y = Number(await c.getAttribute('data-y'));
			assert(x === it.best.metrics.hic15 && y === it.best.predicted.hic15, `iteration ${it.iteration}: (${x}, ${y}) vs API (${it.best.metrics.hic15}, ${it.best.predicted.hic15})`);
		}
		// and the surface error by iteration
		const errs = await page.$$eval('#studies-pvv-iter circle.sc-pt', cs => cs.map(c => [Number(c.dataset.x), Number(c.dataset.y)]));
		assert(errs.length === its.length, `${errs.length} error points`);
		its.forEach((it, k) => near(errs.find(e => e[0] === k + 1)[1], it.best.predicted.hic15 - it.best.metrics.hic15, 1e-12, `iteration ${it.iteration}'s error`));
		const fills = await page.$$eval('#studies-pvv circle.sc-pt', cs => new Set(cs.map(c => c.getAttribute('fill') === '#fff' ? c.getAttribute('stroke') : c.getAttribute('fill'))).size);
		assert(fills === Math.min(its.length, 8), `${fills} colours for ${its.length} iterations`);
		// ±2 sd whiskers: one per iteration whose kriging sd at its optimum is > 0, 4 sd long
		const withSd = its.filter(it => it.fit.hic15.prediction.at_sd > 0).length;
		const nErr = await page.$$eval('#studies-pvv line.sc-err', l => l.length);
		assert(nErr === withSd, `${nErr} whiskers, ${withSd} iterations with an sd`);
		// the iterations: one row each, its region as the API's, the answer marked
		const rows = await page.$$eval('#studies-iterations tbody tr', t => t.map(r => ({ it: Number(r.dataset.iteration), best: r.classList.contains('best'), region: r.querySelector('.region').textContent })));
		assert(rows.length === its.length, `${rows.length} iteration rows`);
		for (const it of its) {
			const row = rows.find(q => q.it === it.iteration);
			for (const [v, [lo, hi]] of Object.entries(it.region))
				assert(row.region.includes(`${v} ${fmtUnit(lo, '1')}–${fmtUnit(hi, '1')}`), `iteration ${it.iteration}: region '${row.region}' lacks ${v} ${fmtUnit(lo, '1')}–${fmtUnit(hi, '1')}`);
			assert(row.best === (it.iteration === r.best_iteration), `iteration ${it.iteration} best ${row.best}`);
		}
		// the cut through the optimum: the band is ±2 sd of the daemon's cut
		for (const v of Object.keys(lwSeq.variables)) {
			await page.selectOption('#studies-cut-var', v);
			const cut = best.fit.hic15.prediction.cuts[v];
			const d = await page.$eval('#studies-cut', el => ({ ...el.dataset }));
			assert(d.band === '1' && Number(d.points) === cut.x.length, `cut ${v}: band ${d.band}, ${d.points} points`);
			near(Number(d.bandMax), 2 * Math.max(...cut.sd), 1e-12, `cut ${v}: the widest band`);
		}
		assert(await page.$('#studies-cut path.cut-band'), 'no band drawn');
		// the kriging contour: the daemon's grid over the first two factors (the others at the optimum)
		const vars = Object.keys(job.problem.variables);
		const g = best.fit.hic15.prediction.grids.find(q => q.x === vars[0] && q.y === vars[1]);
		let dm = await page.$eval('#studies-surface', el => ({ ...el.dataset }));
		near(Number(dm.min), Math.min(...g.mean), 1e-12, 'contour min');
		near(Number(dm.max), Math.max(...g.mean), 1e-12, 'contour max');
		assert(dm.source === 'result', `contour from ${dm.source}`);
		await page.selectOption('#studies-surface-layer', 'sd');
		dm = await page.$eval('#studies-surface', el => ({ ...el.dataset }));
		assert(dm.layer === 'sd', `layer ${dm.layer}`);
		near(Number(dm.max), Math.max(...g.sd), 1e-12, 'sd contour max');
		// the study's answer at its optimum is the surface's value there
		near(Number(await page.getAttribute('#studies-surface-opt', 'data-value')), best.best.predicted.hic15, 1e-5, 'surface at the optimum');
		await shot('studies-sequential');
	});

	await test('studies: the eidv wide box warns prominently; every front point predicted vs verified, the dropped hollow', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		const job = await jobDone('optimizations', { model: 'eidv', speed_kmh: 56, objectives: ['hic15', 'max_deformation_m'], algorithm: 'nsga2',
			population: 24, generations: 40, seed: 1, variables: { lambda1: [0.1, 0.3], mu1: [0.1, 2], lambda2: [0.1, 0.3], mu2: [0.1, 5] },
			strategy: 'surrogate', surrogate: { design: { type: 'd-optimal', points: 30, seed: 1 }, surface: 'quadratic', verify: true } });
		assert(job.status === 'done', `job ${job.status}`);
		const r = job.result, dropped = r.front_dropped || [];
		assert(r.warnings && r.warnings.length, 'the wide box gave no warning');
		await page.goto('about:blank');
		await go(`/#/studies?job=${job.id}`);
		await page.waitForSelector('#studies-warnings li');
		const shown = await page.$$eval('#studies-warnings li', l => l.map(x => x.textContent));
		assert(JSON.stringify(shown) === JSON.stringify(r.warnings), `warnings ${JSON.stringify(shown).slice(0, 200)}`);
		assert(await page.isVisible('#studies-warnings'), 'the warnings are not visible');
		await page.waitForSelector('#studies-pvv svg');
		const pts = await page.$$eval('#studies-pvv circle.sc-pt', cs => cs.map(c => ({ x: Number(c.dataset.x), y: Number(c.dataset.y), hollow: c.classList.contains('hollow') })));
		assert(pts.length === r.front.length + dropped.length, `${pts.length} points, front ${r.front.length} + dropped ${dropped.length}`);
		for (const p of [...r.front, ...dropped])
			assert(pts.some(q => q.x === p.metrics.hic15 && q.y === p.predicted.hic15), `no point at (${p.metrics.hic15}, ${p.predicted.hic15})`);
		const hollow = pts.filter(q => q.hollow).length, want = dropped.length + r.front.filter(p => p.feasible === false).length;
		assert(hollow === want, `${hollow} hollow points, want ${want}`);
		// the long table stays, collapsed
		assert(!(await page.$eval('#studies-compare-box', d => d.open)), 'the compare table is not collapsed');
		const rows = await page.$$eval('#studies-compare tbody tr', t => t.length);
		assert(rows === (r.front.length + dropped.length) * Object.keys(r.fit).length, `${rows} compare rows`);
		await lwNoOverflow('#studies-pvv svg', [800, 1400]);
	});

	await test('studies at 800 and 1400 px: a sequential study fits the window', async () => {
		if (!lwSeqJob) throw new Skip('no sequential study');
		await go(`/#/studies?job=${lwSeqJob.id}`);
		await page.waitForSelector('#studies-surface svg.contour');
		await lwNoOverflow('#studies-iterations', [800, 1400]);
		await page.setViewportSize({ width: 800, height: 900 });
		await shot('studies-sequential-800');
		await page.setViewportSize({ width: 1400, height: 1000 });
	});

	await test('studies: a running sequential study\'s bar names its iteration', async () => {
		// the daemon's job document of a study in its second iteration (a real one ends in 0.4 s)
		const fake = { id: 'lwseqrunning', kind: 'optimization', status: 'running', problem: lwSeq,
			progress: { done: 40, planned: 310, generation: 2, stage: 1, n_stages: 10, elapsed_s: 1.5, eta_s: null } };
		await page.route('**/api/v1/jobs/lwseqrunning', route => route.fulfill({ status: 200, contentType: 'application/json', body: JSON.stringify(fake) }));
		try {
			await page.goto('about:blank');
			await go('/#/studies?job=lwseqrunning');
			await page.waitForSelector('#studies-progress[data-status="running"]');
			const t = await page.textContent('#studies-progress .progress-text');
			assert(t.startsWith('iteration 2 (at most 10) · 40/310 evaluations') && !/generation/.test(t), `bar says '${t}'`);
		} finally {
			await page.goto('about:blank');
			await page.unroute('**/api/v1/jobs/lwseqrunning');
		}
	});

	let lwRob = null;
	await test('robustness: the form runs a Sobol study; exceedance, histograms, Sobol bars and the CSV are the API\'s', async () => {
		await go('/#/robustness');
		await page.waitForSelector('#rob-start');
		assert(await page.getAttribute('nav a[data-view="robustness"]', 'class') === 'active', 'no active Robustness nav entry');
		await page.fill('#rob-samples', '128');
		await page.click('#rob-start');
		await page.waitForSelector('#rob-progress[data-status="done"]', { timeout: 120000 });
		await page.waitForSelector('#rob-sobol svg');
		const jid = new URLSearchParams(page.url().split('?')[1]).get('job');
		const job = (await api('GET', `/api/v1/jobs/${jid}`)).body, r = job.result;
		lwRob = job;
		assert(job.problem.method === 'sobol' && job.problem.samples === 128, `problem ${JSON.stringify(job.problem).slice(0, 200)}`);
		assert(JSON.stringify(job.problem.sample_metrics) === '["hic15","max_deformation_m"]', `sample_metrics ${job.problem.sample_metrics}`);
		const sv = r.sample_values;
		assert(sv && sv.rows === 256, `sample_values rows ${sv && sv.rows}`);
		// the histograms count every sample kept
		for (const m of ['hic15', 'max_deformation_m']) {
			const d = await page.$eval(`.rob-hist[data-metric="${m}"]`, el => ({ ...el.dataset }));
			const n = sv.metrics[m].filter(Number.isFinite).length, sum = d.counts.split(',').map(Number).reduce((a, b) => a + b, 0);
			assert(Number(d.n) === n && sum === n, `${m}: histogram n ${d.n}, counts sum ${sum}, samples ${n}`);
		}
		// P(hic15 > 35): the API's, shown with its interval; and it is the fraction of the samples above
		for (const p of r.probabilities) {
			const row = await page.$(`#rob-prob g.rob-prob-row[data-metric="${p.metric}"]`);
			assert(Number(await row.getAttribute('data-p')) === p.p, `${p.metric}: p ${await row.getAttribute('data-p')} vs ${p.p}`);
			const t = await row.$eval('.rob-p-text', e => e.textContent);
			assert(t.includes(fmt(p.p, 3)) && t.includes(`[${fmt(p.ci95[0], 3)}, ${fmt(p.ci95[1], 3)}]`), `${p.metric}: shown '${t}'`);
			const above = sv.metrics[p.metric].filter(v => v > p.max).length / sv.rows;
			near(above, p.p, 1e-12, `${p.metric}: the samples above ${p.max}`);
			assert(p.ci95[0] <= p.p && p.p <= p.ci95[1], `${p.metric}: p outside its interval`);
		}
		// the Sobol bars are the API's indices
		for (const [input, v] of Object.entries(r.sobol.hic15))
			for (const k of ['first', 'total']) {
				const val = Number(await page.getAttribute(`#rob-sobol rect.rob-sobol-bar[data-input="${input}"][data-kind="${k}"]`, 'data-value'));
				assert(val === v[k], `sobol ${input} ${k}: ${val} vs ${v[k]}`);
			}
		assert(await page.$$eval('#rob-sobol path.rob-sobol-ci', p => p.length) === 2 * Object.keys(r.sobol.hic15).length, 'a Sobol interval missing');
		// the samples as CSV: the inputs then the metrics, the result's mean
		const csv = await page.evaluate(async () => (await fetch(document.querySelector('#rob-download').href)).text());
		const lines = csv.trim().split('\n'), head = lines[0].split(',');
		assert(JSON.stringify(head) === '["sample","speed_kmh","vehicle_mass_kg","hic15","max_deformation_m"]', `CSV header ${head}`);
		assert(lines.length === sv.rows + 1, `${lines.length - 1} CSV rows`);
		const col = lines.slice(1).map(l => Number(l.split(',')[3]));
		near(col.reduce((a, b) => a + b, 0) / col.length, r.metrics.hic15.mean, 1e-9, 'CSV mean of hic15');
		const stat = await page.textContent('#rob-stats tr[data-metric="hic15"] .mean');
		assert(stat === fmtUnit(r.metrics.hic15.mean, '1'), `mean shown ${stat}`);
		await shot('robustness');
		await lwNoOverflow('#rob-sobol svg', [800, 1400]);
	});

	await test('robustness: a study reopened from its URL shows its problem and result; a zero spread is refused at its input; on a surface', async () => {
		if (!lwRob) throw new Skip('no robustness study');
		await page.goto('about:blank');
		await go(`/#/robustness?job=${lwRob.id}`);
		await page.waitForSelector('#rob-progress[data-status="done"]');
		await page.waitForSelector('#rob-summary');
		const dd = await page.textContent('#rob-summary dd[data-key="evaluations"]');
		assert(dd.startsWith(`${lwRob.result.evaluations} `), `evaluations '${dd}'`);
		assert(await page.inputValue('#rob-samples') === '128', 'samples not restored');
		const fields = await page.$$eval('#rob-inputs .rob-field', s => s.map(e => e.value));
		assert(JSON.stringify(fields) === JSON.stringify(Object.keys(lwRob.problem.uncertainty)), `inputs ${fields}`);
		await page.fill('#rob-inputs .rob-input[data-field="uncertainty.speed_kmh"] .rob-b', '0');
		await page.click('#rob-start');
		const msg = await page.waitForSelector('.rob-input[data-field="uncertainty.speed_kmh"] .field-error');
		assert(/uncertainty\.speed_kmh/.test(await msg.textContent()), `message '${await msg.textContent()}'`);
		// the same on a kriging surface: no runs per sample; the samples kept are the surface's predictions
		await page.fill('#rob-inputs .rob-input[data-field="uncertainty.speed_kmh"] .rob-b', '1.5');
		await page.selectOption('#rob-surface', 'kriging');
		await page.fill('#rob-surface-points', '20');
		await page.click('#rob-start');
		await page.waitForFunction(id => !location.hash.includes(id), lwRob.id);
		await page.waitForSelector('#rob-progress[data-status="done"]', { timeout: 60000 });
		await page.waitForSelector('#rob-summary dd[data-key="surface"]');
		const sj = (await api('GET', `/api/v1/jobs/${new URLSearchParams(page.url().split('?')[1]).get('job')}`)).body;
		assert(sj.problem.surface === 'kriging' && sj.problem.surface_points === 20 && sj.problem.sample_metrics, `problem ${JSON.stringify(sj.problem).slice(0, 160)}`);
		assert(sj.result.evaluations === 20, `${sj.result.evaluations} runs on the surface`);
		const ps = await page.$$eval('#rob-prob g.rob-prob-row', g => g.map(x => Number(x.dataset.p)));
		assert(JSON.stringify(ps) === JSON.stringify(sj.result.probabilities.map(p => p.p)), `P shown ${ps}`);
		assert((await page.$('.rob-hist')) && (await page.$('#rob-download')), 'no histograms or download of the samples on the surface');
	});

	// ---- room studyweb ----
	// Issue 23/25 in the Studies and Robustness views: a kriging or RBF
	// contour moves with a slider per other factor (the daemon's
	// predictions, POST /api/v1/jobs/{id}/predict); a sequential study's
	// iteration regions on the contour, the answer's marked; figures by
	// unit; histograms and the download of a robustness study on a surface.
	const swKrig = { model: 'kamal_eidv', vehicle_mass_kg: 1500, speed_kmh: 56,
		variables: { lambda2: [0.09, 0.11], mu2: [2.75, 4.12], lambda1: [0.27, 0.33], mu1: [1.8, 2.2] },
		strategy: 'surrogate', objectives: ['hic15'], algorithm: 'sqp', constraints: [{ metric: 'max_deformation_m', max: 0.25 }],
		surrogate: { design: { type: 'd-optimal', points: 30, seed: 1 }, surface: 'kriging', verify: true } };
	let swKrigJob = null;
	// the grid the view asks for: PRED_N x PRED_N over the region of x and y, the others at fixed
	const swGrid = (reg, x, y, fixed, n = 21) => {
		const pts = [];
		for (let j = 0; j < n; j++) for (let i = 0; i < n; i++)
			pts.push({ ...fixed, [x]: reg[x][0] + (reg[x][1] - reg[x][0]) * i / (n - 1), [y]: reg[y][0] + (reg[y][1] - reg[y][0]) * j / (n - 1) });
		return pts;
	};
	const swSlide = (v, value) => page.$eval(`#studies-sliders input[data-var="${v}"]`, (el, x) => { el.value = String(x); el.dispatchEvent(new Event('input', { bubbles: true })); }, value);

	await test('studies: a kriging contour moves with its sliders: the daemon\'s predictions at the sliders\' values', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		const job = await jobDone('optimizations', swKrig);
		assert(job.status === 'done', `job ${job.status}: ${JSON.stringify(job.error)}`);
		swKrigJob = job;
		const r = job.result, pr = r.fit.hic15.prediction, vars = Object.keys(job.problem.variables);
		await page.goto('about:blank');
		await go(`/#/studies?job=${job.id}`);
		await page.waitForSelector('#studies-surface[data-source="result"] svg.contour');
		const sl = await page.$$eval('#studies-sliders input[type=range]', s => s.map(e => e.dataset.var));
		assert(sl.join() === vars.slice(2).join(), `sliders for ${sl} on the kriging surface`);
		// a slider moved: the contour is the daemon's prediction over the grid at the sliders' values
		const before = await page.getAttribute('#studies-surface', 'data-min');
		const [lo, hi] = pr.region[vars[3]], target = lo + 0.3 * (hi - lo);
		await swSlide(vars[3], target);
		await page.waitForFunction(() => { const d = document.querySelector('#studies-surface').dataset; return d.source === 'predict' && !d.pending; });
		const fixed = { ...pr.at };
		for (const v of vars.slice(2)) fixed[v] = Number(await page.inputValue(`#studies-sliders input[data-var="${v}"]`));
		near(fixed[vars[3]], target, 1e-9, 'the slider\'s value');
		const a = (await api('POST', `/api/v1/jobs/${job.id}/predict`, { metric: 'hic15', points: swGrid(pr.region, vars[0], vars[1], fixed) })).body;
		let dm = await page.$eval('#studies-surface', el => ({ ...el.dataset }));
		near(Number(dm.min), Math.min(...a.mean), 1e-12, 'contour min at the slider');
		near(Number(dm.max), Math.max(...a.mean), 1e-12, 'contour max at the slider');
		assert(dm.min !== before, 'the contour did not move with the slider');
		const title = await page.textContent('#studies-surface .ct-title');
		assert(title.includes(`${vars[3]} ${fmtUnit(fixed[vars[3]], '1')}`), `title '${title}'`);
		// its deviation there, the same request's
		await page.selectOption('#studies-surface-layer', 'sd');
		await page.waitForFunction(() => { const d = document.querySelector('#studies-surface').dataset; return d.layer === 'sd' && !d.pending; });
		dm = await page.$eval('#studies-surface', el => ({ ...el.dataset }));
		near(Number(dm.max), Math.max(...a.sd), 1e-12, 'sd contour max at the slider');
		await page.selectOption('#studies-surface-layer', 'mean');
		// back at the optimum: the result's own grid
		await page.click('#studies-surface-reset');
		await page.waitForSelector('#studies-surface[data-source="result"]');
		const g = pr.grids.find(q => q.x === vars[0] && q.y === vars[1]);
		near(Number(await page.getAttribute('#studies-surface', 'data-min')), Math.min(...g.mean), 1e-12, 'contour min at the optimum');
		// other axes: the sliders follow, and one moved asks the daemon (to the end farther from the optimum)
		await page.selectOption('#studies-surface-y', vars[3]);
		await page.waitForSelector('#studies-surface[data-source="result"]');
		const [l1, h1] = pr.region[vars[1]];
		await swSlide(vars[1], Math.abs(pr.at[vars[1]] - l1) > Math.abs(pr.at[vars[1]] - h1) ? l1 : h1);
		await page.waitForFunction(() => { const d = document.querySelector('#studies-surface').dataset; return d.source === 'predict' && !d.pending; });
		await shot('studies-kriging-sliders');
	});

	await test('studies: a sequential study\'s iteration regions on the contour, the answer\'s marked', async () => {
		if (!lwSeqJob) throw new Skip('no sequential study');
		const r = lwSeqJob.result, its = r.iterations, vars = Object.keys(lwSeqJob.problem.variables);
		await page.goto('about:blank');
		await go(`/#/studies?job=${lwSeqJob.id}`);
		await page.waitForSelector('#studies-surface svg.contour');
		const rects = await page.$$eval('#studies-surface rect.ct-region', rs => rs.map(e => ({ label: e.dataset.label, best: e.classList.contains('best'),
			box: [e.dataset.x0, e.dataset.x1, e.dataset.y0, e.dataset.y1].map(Number) })));
		assert(rects.length === its.length, `${rects.length} regions drawn, ${its.length} iterations`);
		for (const it of its) {
			const q = rects.find(e => e.label === String(it.iteration));
			assert(q, `no region of iteration ${it.iteration}`);
			assert(JSON.stringify(q.box) === JSON.stringify([...it.region[vars[0]], ...it.region[vars[1]]]), `iteration ${it.iteration}: ${q.box} vs ${JSON.stringify(it.region)}`);
			assert(q.best === (it.iteration === r.best_iteration), `iteration ${it.iteration}: best ${q.best}`);
		}
		assert(rects.filter(q => q.best).length === 1, 'not one answer marked');
		// the frame spans every region: its x ticks reach the first iteration's bounds
		const first = its[0].region[vars[0]];
		const span = [Math.min(...its.map(it => it.region[vars[0]][0])), Math.max(...its.map(it => it.region[vars[0]][1]))];
		assert(span[0] === first[0] && span[1] === first[1], 'the first region is not the widest (a test premise)');
		await page.uncheck('#studies-surface-regions');
		await page.waitForFunction(() => !document.querySelector('#studies-surface rect.ct-region'));
		await page.check('#studies-surface-regions');
		await page.waitForSelector('#studies-surface rect.ct-region.best');
		await shot('studies-regions');
	});

	await test('studies and robustness: figures by unit (ui.js fmtUnit)', async () => {
		if (!swKrigJob) throw new Skip('no kriging study');
		const r = swKrigJob.result;
		await page.goto('about:blank');
		await go(`/#/studies?job=${swKrigJob.id}`);
		await page.waitForSelector('#studies-design tbody tr td[data-var]');
		const cells = await page.$$eval('#studies-design tbody tr:first-child td', t => t.map(e => ({ v: e.dataset.var, m: e.dataset.metric, t: e.textContent })));
		for (const c of cells.filter(q => q.v)) assert(c.t === fmtUnit(r.design[0][c.v], '1'), `design ${c.v}: '${c.t}' vs ${fmtUnit(r.design[0][c.v], '1')}`);
		const d = cells.find(q => q.m === 'max_deformation_m');
		assert(d && d.t === fmtUnit(r.responses[0].max_deformation_m, 'm'), `deformation '${d && d.t}' vs ${fmtUnit(r.responses[0].max_deformation_m, 'm')}`);
		const ver = await page.textContent('#studies-compare tr[data-metric="max_deformation_m"] .ver');
		assert(ver === fmtUnit(r.best.metrics.max_deformation_m, 'm'), `verified deformation '${ver}'`);
		const rmse = await page.textContent('#studies-fit tr[data-metric="max_deformation_m"] .rmse');
		assert(rmse === fmtUnit(r.fit.max_deformation_m.rmse, 'm'), `rmse '${rmse}'`);
		const wall = await page.textContent('#studies-summary dd[data-key="wall"]');
		assert(wall === `${fmtUnit(r.wall_s, 's')} ms`, `wall '${wall}'`);
		if (!lwRob) throw new Skip('no robustness study');
		await page.goto('about:blank');
		await go(`/#/robustness?job=${lwRob.id}`);
		await page.waitForSelector('#rob-stats tr[data-metric="max_deformation_m"]');
		const m = lwRob.result.metrics.max_deformation_m;
		const row = await page.$$eval('#rob-stats tr[data-metric="max_deformation_m"] td.num', t => t.map(e => e.textContent));
		assert(JSON.stringify(row) === JSON.stringify([m.mean, m.std, m.quantiles.p05, m.quantiles.p50, m.quantiles.p95].map(v => fmtUnit(v, 'm'))), `stats ${row}`);
		const ais = await page.$$eval('#rob-stats-all tr[data-metric="ais3_risk"] td', t => t.map(e => e.textContent));
		const a = lwRob.result.metrics.ais3_risk;
		assert(ais.length && ais[0].includes('%') && ais[1] === fmtUnit(a.mean * 100, '%'), `ais3_risk row ${ais}`);
	});

	await test('robustness on a surface: histograms and the download are the surface\'s predictions at the samples', async () => {
		await page.goto('about:blank');
		await go('/#/robustness');
		await page.waitForSelector('#rob-start');
		await page.fill('#rob-samples', '64');
		await page.selectOption('#rob-surface', 'kriging');
		await page.fill('#rob-surface-points', '20');
		await page.click('#rob-start');
		await page.waitForSelector('#rob-progress[data-status="done"]', { timeout: 60000 });
		await page.waitForSelector('.rob-hist[data-metric="hic15"] svg');
		const jid = new URLSearchParams(page.url().split('?')[1]).get('job');
		const job = (await api('GET', `/api/v1/jobs/${jid}`)).body, r = job.result, sv = r.sample_values;
		assert(job.problem.surface === 'kriging' && sv && sv.on_surface === true && sv.rows === 128, `sample_values ${sv && sv.rows} on_surface ${sv && sv.on_surface}`);
		assert(r.evaluations === 20, `${r.evaluations} runs`);
		for (const m of Object.keys(sv.metrics)) {
			const dd = await page.$eval(`.rob-hist[data-metric="${m}"]`, el => ({ ...el.dataset, title: el.querySelector('text').textContent }));
			const n = sv.metrics[m].filter(Number.isFinite).length, sum = dd.counts.split(',').map(Number).reduce((x, y) => x + y, 0);
			assert(Number(dd.n) === n && sum === n, `${m}: histogram n ${dd.n}, counts ${sum}, samples ${n}`);
			assert(dd.title.includes('on the kriging surface'), `${m}: title '${dd.title}'`);
			near(sv.metrics[m].reduce((x, y) => x + y, 0) / sv.rows, r.metrics[m].mean, 1e-9, `${m}: the samples' mean is the result's`);
		}
		const csv = await page.evaluate(async () => (await fetch(document.querySelector('#rob-download').href)).text());
		const lines = csv.trim().split('\n');
		assert(lines.length === sv.rows + 1, `${lines.length - 1} CSV rows`);
		assert(/kriging surface/.test(await page.textContent('#rob-download')), 'the link does not say the surface');
	});

	// ---- room units ----
	// Issue 25's numbers by unit (web/ui.js fmtUnit, the copy above) in the
	// Run cards, the Speeds table and the Optimise load-case table, each
	// exact in data-value; issue 21's per-case table from the API's "cases"
	// of a point (docs/optim.md), not from runs simulated by the browser.
	const unitCat = (await api('GET', '/api/v1/models')).body.metrics;
	const byMetric = (name, v) => {
		if (v == null) return '–';
		const m = unitCat.find(x => x.name === name);
		if (m && m.unit === '1' && /_(risk|error)$/.test(name)) return fmtUnit(v * 100, '%');
		return m ? fmtUnit(v, m.unit) : fmt(v);
	};

	await test('units: the Run cards print by unit (HIC whole, m to the mm, km/h to 0.1, J in kJ), exact in data-value', async () => {
		await go('/#/run?model=bl&speed_kmh=56');
		await page.waitForSelector('.mcard[data-metric="hic15"] .v');
		const res = (await api('POST', '/api/v1/simulations', { model: 'bl', speed_kmh: 56 })).body;
		const cards = await page.$$eval('.mcard[data-metric]', els => els.map(e => ({ m: e.dataset.metric, v: e.dataset.value,
			text: e.querySelector('.v').textContent, unit: (e.querySelector('.unit') || {}).textContent || '' })));
		assert(cards.length >= 10, `${cards.length} cards`);
		for (const c of cards) {
			const want = res.metrics[c.m];
			assert(c.v === String(want), `${c.m} data-value ${c.v}, API ${want}`);
			assert(c.text === byMetric(c.m, want), `${c.m} card '${c.text}', by unit '${byMetric(c.m, want)}' (API ${want})`);
		}
		const card = m => cards.find(c => c.m === m);
		const hic = res.metrics.hic15, def = res.metrics.max_deformation_m, reb = res.metrics.rebound_velocity_kmh;
		// the rules written out (docs/web.md "Numbers by unit") on bl at 56 km/h
		assert(hic > 100 && card('hic15').text === String(Math.round(hic)), `HIC15 '${card('hic15').text}' for ${hic}: its integer part, whole`);
		assert(card('max_deformation_m').text === String(+def.toFixed(3)) && card('max_deformation_m').unit === 'm', `deformation '${card('max_deformation_m').text}' for ${def}: to the mm`);
		assert(card('rebound_velocity_kmh').text === String(+reb.toFixed(1)), `rebound '${card('rebound_velocity_kmh').text}' for ${reb}: to 0.1 km/h`);
		assert(card('ais3_risk').unit === '%' && card('ais3_risk').text === fmtUnit(res.metrics.ais3_risk * 100, '%'), `AIS3+ '${card('ais3_risk').text}' ${card('ais3_risk').unit}`);
		const win = await page.textContent('.mcard[data-metric="hic15"] .msub');
		assert(win.includes(`${fmtUnit(res.metrics.hic15_t1_s, 's')}–${fmtUnit(res.metrics.hic15_t2_s, 's')} ms`), `HIC window '${win}'`);
		const e0 = res.metrics.energy_j.initial;
		const energy = await page.textContent('#run-energy');
		assert(energy.includes(`${fmtUnit(e0, 'J')} kJ initial`) && fmtUnit(e0, 'J') === String(Math.round(e0 / 1000)), `energy '${energy.slice(0, 80)}' for ${e0} J: 3 digits in kJ`);
	});

	await test('units: the Speeds table prints by unit, each cell exact in data-value as the API says', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		const job = await jobDone('optimizations', { model: 'eidv', speeds_kmh: [40, 56.25], speed_kmh: 40, variables: { mu2: [0.1, 0.9] },
			objectives: ['hic15'], algorithm: 'ga', population: 6, generations: 1, seed: 5 });
		assert(job.status === 'done', `job ${job.status}`);
		await go(`/#/speeds?job=${job.id}`);
		await page.waitForSelector('#speeds-table tbody tr td[data-metric]');
		const rows = await page.$$eval('#speeds-table tbody tr', trs => trs.map(tr => [...tr.querySelectorAll('td[data-value]')].map(td => ({
			key: td.dataset.metric || td.dataset.design || td.dataset.key, metric: td.dataset.metric, v: td.dataset.value, text: td.firstChild.textContent }))));
		const speeds = job.result.speeds;
		assert(rows.length === speeds.length, `${rows.length} rows, API ${speeds.length} speeds`);
		rows.forEach((cells, i) => {
			const s = speeds[i], best = s.best;
			const sp = cells.find(c => c.key === 'speed_kmh');
			assert(sp && sp.v === String(s.speed_kmh) && sp.text === fmtUnit(s.speed_kmh, 'km/h'), `speed cell '${sp && sp.text}' for ${s.speed_kmh}`);
			const mu2 = cells.find(c => c.key === 'mu2');
			assert(mu2 && mu2.v === String(best.design.mu2) && mu2.text === fmtUnit(best.design.mu2, '1'), `mu2 cell '${mu2 && mu2.text}' for ${best.design.mu2}`);
			for (const m of ['hic15', 'max_deformation_m', 'peak_occupant_decel_g']) {
				const c = cells.find(x => x.metric === m);
				assert(c && c.v === String(best.metrics[m]) && c.text === byMetric(m, best.metrics[m]), `${s.speed_kmh} km/h ${m}: '${c && c.text}' (${c && c.v}), API ${best.metrics[m]}`);
			}
			const d = cells.find(x => x.metric === 'max_deformation_m');
			assert(/^\d+(\.\d{1,3})?$/.test(d.text), `deformation '${d.text}' not to the mm`);
		});
	});

	await test('units + issue 21: the Optimise load-case table is the API\'s "cases" (no run in the browser), by unit', async () => {
		if (!optAvailable) throw new Skip('job kind \'optimization\' not available');
		const job = await jobDone('optimizations', { model: 'eidv', speed_kmh: 56, variables: { mu2: [0.1, 5] }, objectives: [{ metric: 'hic15', over: 'max' }],
			load_cases: [{ name: 'FW56', speed_kmh: 56 }, { name: 'VTV', speed_kmh: 56, load_case: { type: 'vehicle', speed_kmh: 40, partner: { model: 'bl', vehicle_mass_kg: 2000 } } }],
			algorithm: 'ga', population: 6, generations: 1, seed: 2 }, 180000);
		assert(job.status === 'done', `job ${job.status}`);
		const best = job.result.best;
		assert(best && Array.isArray(best.cases) && best.cases.length === 2, `API best.cases ${JSON.stringify(best && best.cases).slice(0, 120)}`);
		// every run the page asks for is refused: the table must not need one
		const sims = [];
		const isSim = u => new URL(u).pathname === '/api/v1/simulations';
		await page.route(isSim, r => {
			if (r.request().method() !== 'POST') return r.continue();
			sims.push(r.request().url());
			return r.fulfill({ status: 409, contentType: 'application/problem+json', body: JSON.stringify({ status: 409, title: 'refused by the test', detail: 'no runs here' }) });
		});
		try {
			await go(`/#/optimise?job=${job.id}`);
			await page.waitForSelector('#opt-progress[data-status="done"]');
			await page.waitForSelector('#opt-cases-table td[data-metric="hic15"]');
			const read = () => page.$$eval('#opt-cases-table tbody tr', trs => trs.map(tr => ({ name: tr.dataset.case,
				valid: (tr.querySelector('td[data-key="valid"]') || {}).dataset?.value,
				cells: [...tr.querySelectorAll('td[data-metric]')].map(td => ({ m: td.dataset.metric, v: td.dataset.value, text: td.textContent })) })));
			const check = (rows, what) => {
				assert(rows.length === best.cases.length, `${what}: ${rows.length} rows, API ${best.cases.length} cases`);
				rows.forEach((r, i) => {
					const c = best.cases[i];
					assert(r.name === c.name && r.valid === String(c.valid), `${what} row ${i}: ${r.name} valid ${r.valid}, API ${c.name} ${c.valid}`);
					assert(r.cells.length >= 3, `${what} ${c.name}: ${r.cells.length} metric cells`);
					for (const x of r.cells)
						assert(x.v === String(c.metrics[x.m]) && x.text === byMetric(x.m, c.metrics[x.m]), `${what} ${c.name} ${x.m}: '${x.text}' (${x.v}), API ${c.metrics[x.m]}`);
				});
			};
			check(await read(), 'on load');
			// a click keeps the API's figures, though the pulses cannot be run
			await page.click('#front-pareto circle');
			await page.waitForFunction(() => /cannot simulate the pulses/.test(document.querySelector('#opt-pulse-head').textContent)).catch(async e => {
				throw new Error(`pulse head '${await page.textContent('#opt-pulse-head')}' (${e.message.split('\n')[0]})`);
			});
			check(await read(), 'after a click');
			assert(sims.length === 2, `${sims.length} runs asked for (the pulses of 2 cases)`);
			const worst = Math.max(...best.cases.map(c => c.metrics.hic15));
			assert(worst === best.metrics.hic15, `worst case ${worst}, the API's point ${best.metrics.hic15}`);
		} finally {
			await page.unroute(isSim);
		}
	});

	// ---- room report ----
	// SPEC 13: a finished calibration to a stored test links the report of
	// its fitted run rated against that test (report.html?test=ID&cfc=N):
	// the page it opens carries the ISO/TS 18571 section, the plain page
	// does not
	await test('calibrate: the fitted run\'s report link carries the test and opens its rating', async () => {
		if (!calTest) throw new Skip('no test uploaded');
		const jobs = (await api('GET', '/api/v1/jobs?status=done&limit=100')).body.items;
		const job = jobs.find(j => j.kind === 'calibration');
		if (!job) throw new Skip('no finished calibration');
		await go(`/#/calibrate?job=${job.id}`);
		await page.waitForSelector('#cal-report', { timeout: 60000 });
		const href = await page.getAttribute('#cal-report', 'href');
		const q = new URLSearchParams(href.split('?')[1] || '');
		assert(/^\/api\/v1\/simulations\/[0-9a-f]{64}\/report\.html\?/.test(href) && q.get('test') === calTest.id && q.get('cfc'), `link ${href}`);
		assert(/rating/.test(await page.textContent('#cal-report')), 'the link does not say it rates');
		const rated = await (await fetch(new URL(href, base))).text();
		const plain = await (await fetch(new URL(href.split('?')[0], base))).text();
		assert(rated.includes('id="correlation"') && rated.includes(`test ${calTest.id}`), 'the linked page has no rating');
		assert(!plain.includes('id="correlation"'), 'the plain page has a rating');
	});

	// ---- room calrep ----
	// SPEC 13: a calibration case carries its fitted run's scenario; the
	// Calibrate view simulates that scenario (not one rebuilt from the
	// variables, which loses end_time_s and the case's "set" fields), so
	// its report link is the fitted run's own, the run /points/0 stores
	await test('calibrate: the report link is the fitted run of the case\'s scenario (end_time_s, set kept)', async () => {
		if (!calTest) throw new Skip('no test uploaded');
		const prob = { model: 'bl', speed_kmh: 50, end_time_s: 0.25,
			variables: { k_L: { min: 50000, max: 200000, start: 100000 } },
			cases: [{ speed_kmh: 50, set: { c_o: 3000 }, targets: [{ quantity: 'pulse', test: calTest.id }] }], max_evaluations: 40 };
		const sub = await api('POST', '/api/v1/calibrations', prob);
		assert(sub.status === 200 || sub.status === 202, `POST ${sub.status}`);
		let job;
		for (let i = 0; i < 600; i++) {
			job = (await api('GET', `/api/v1/jobs/${sub.body.id}`)).body;
			if (job.status !== 'queued' && job.status !== 'running') break;
			await page.waitForTimeout(100);
		}
		assert(job.status === 'done', `job ${job.status}`);
		const cs = job.result.cases[0];
		assert(cs.scenario && cs.scenario.end_time_s === 0.25 && cs.scenario.params.c_o === 3000, 'no fitted scenario');
		const own = await fetch(new URL(cs.href, base), { redirect: 'manual' });
		const sid = (own.headers.get('location') || '').split('/').pop();
		assert(own.status === 303 && /^[0-9a-f]{64}$/.test(sid), `points/0: ${own.status} ${own.headers.get('location')}`);
		await go(`/#/calibrate?job=${job.id}`);
		await page.waitForSelector('#cal-report', { timeout: 60000 });
		const href = await page.getAttribute('#cal-report', 'href');
		assert(href.startsWith(`/api/v1/simulations/${sid}/report.html?`), `link ${href}, the fitted run is ${sid}`);
		const rated = await fetch(new URL(cs.residuals[0].href, base), { redirect: 'manual' });
		assert(rated.status === 303 && rated.headers.get('location') === href, `the target's href goes to ${rated.headers.get('location')}, the view's link is ${href}`);
	});

	await test('no "SPEC n" references anywhere in the views', async () => {
		for (const v of ['run?model=eidv&speed_kmh=56', 'results', 'optimise', 'speeds', 'tests']) {
			await go(`/#/${v}`);
			await page.waitForSelector('main form');
			await page.waitForTimeout(300);
			const text = await page.evaluate(() => document.body.innerText + ' ' +
				[...document.querySelectorAll('[title], [placeholder]')].map(e => `${e.title} ${e.placeholder || ''}`).join(' '));
			assert(!/SPEC\s*§?\s*\d/.test(text), `view ${v} says ${/.{0,40}SPEC\s*§?\s*\d.{0,20}/.exec(text)}`);
		}
	});

	await test('no request goes to another origin', async () => {
		const foreign = requests.filter(u => !u.startsWith(origin + '/') && !/^(data|blob|about):/.test(u));
		assert(requests.length > 20, `only ${requests.length} requests seen`);
		assert(!foreign.length, `requests elsewhere: ${foreign.slice(0, 5).join(' ')}`);
	});

	await test('no uncaught errors in the page', async () => {
		assert(!pageErrors.length, pageErrors.slice(0, 3).join(' | '));
	});
} catch (e) {
	failed++;
	console.log(`FAIL harness: ${e.stack}`);
} finally {
	await ctx.close();
	fs.rmSync(userDir, { recursive: true, force: true });
}
if (skipped) console.log(`${skipped} skipped`);
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
