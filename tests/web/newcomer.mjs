// newcomer.mjs - a newcomer's path as one Chromium test, on a daemon of
// its own started the way README.md says: `make run PORT=... DB=...`.
//   node tests/web/newcomer.mjs [SCREENSHOT_DIR]
// Steps, each asserted on what the page shows against the API: make run
// (no package installed, nothing rebuilt when the tree is built), open the
// browser at it, run a scenario, optimise a small problem, upload a test
// (a bl crash with k_L = 130 kN/m exported as ISO-MME), calibrate bl to it
// from the Tests view (k_L found again within 0.5 %: the test is noise
// free), read the run's report.  The daemon's whole process group (make and
// crashpulsed) is stopped at the end.  Prints "ok NAME" / "FAIL NAME: why"
// per step and "N passed, N failed".
import { chromium } from 'playwright-core';
import fs from 'node:fs';
import os from 'node:os';
import net from 'node:net';
import path from 'node:path';
import { spawn, execFileSync } from 'node:child_process';
import { fileURLToPath } from 'node:url';

const root = path.resolve(path.dirname(fileURLToPath(import.meta.url)), '../..');
const shots = process.argv[2] || path.join(root, 'tests/web/screenshots');
const build = process.env.BUILD || 'build';
const chrome = process.env.CHROMIUM || '/usr/bin/chromium';
// `make run` on a built tree checks the packages (dpkg-query), finds every
// binary up to date and starts the daemon: well under this
const START_LIMIT_MS = 60000;
fs.mkdirSync(shots, { recursive: true });

let passed = 0, failed = 0;
function assert(cond, msg) { if (!cond) throw new Error(msg); }
function near(a, b, rel, msg) {
	assert(Number.isFinite(a) && Number.isFinite(b) && Math.abs(a - b) <= rel * Math.max(Math.abs(a), Math.abs(b)), `${msg}: ${a} vs ${b} (rel ${rel})`);
}
// a step that fails makes the later ones meaningless: they are not run
let broken = null;
async function step(name, fn) {
	const t0 = Date.now();
	if (broken) { failed++; console.log(`FAIL newcomer: ${name}: not reached (${broken} failed)`); return; }
	try {
		await fn();
		passed++;
		console.log(`ok   newcomer: ${name} (${Date.now() - t0} ms)`);
	} catch (e) {
		failed++;
		broken = name;
		console.log(`FAIL newcomer: ${name}: ${e.message.split('\n')[0]}`);
	}
}

// The page's number formatting (web/ui.js fmt) where the views call it.
function fmt(v, digits = 4) {
	if (v === 0) return '0';
	const a = Math.abs(v);
	if (a >= 1e6 || a < 1e-3) return v.toExponential(2);
	return Number(v.toPrecision(digits)).toString();
}

// The page's numbers by unit (web/ui.js fmtUnit), for the units read here.
const BY_UNIT = { '1': { sig: 3 }, 'g': { sig: 3 }, 'km/h': { dec: 1 }, 'N/m': { sig: 4 } };
function fmtUnit(v, unit) {
	const r = BY_UNIT[unit];
	if (v === 0) return '0';
	const a = Math.abs(v);
	if (r.sig) {
		if (a >= 1e6 || a < 1e-3) return v.toExponential(r.sig - 1).replace(/\.?0+e/, 'e');
		return String(Number(v.toFixed(Math.max(0, r.sig - 1 - Math.floor(Math.log10(a))))));
	}
	return String(Number(v.toFixed(r.dec)));
}

function freePort() {
	return new Promise((res, rej) => {
		const s = net.createServer();
		s.once('error', rej);
		s.listen(0, '127.0.0.1', () => { const p = s.address().port; s.close(() => res(p)); });
	});
}

const work = fs.mkdtempSync(path.join(os.tmpdir(), 'crashpulse-newcomer-'));
const port = await freePort();
const base = `http://127.0.0.1:${port}/`;
const db = path.join(work, 'newcomer.db');
// make as a user types it: none of an enclosing make's jobserver flags
const env = { ...process.env };
for (const k of ['MAKEFLAGS', 'MFLAGS', 'MAKELEVEL', 'MAKEOVERRIDES']) delete env[k];
let out = '';
const daemon = spawn('make', ['run', `PORT=${port}`, `DB=${db}`, `BUILD=${build}`], { cwd: root, env, detached: true, stdio: ['ignore', 'pipe', 'pipe'] });
daemon.stdout.on('data', d => { out += d; });
daemon.stderr.on('data', d => { out += d; });
let exited = null;
const gone = new Promise(res => daemon.on('exit', (code, sig) => { exited = { code, sig }; res(); }));
// make and crashpulsed are one process group (detached): signal it whole
function killGroup(sig) { try { process.kill(-daemon.pid, sig); } catch { /* already gone */ } }
process.on('exit', () => { if (!exited) killGroup('SIGKILL'); });

async function api(method, p, body) {
	const r = await fetch(new URL(p, base), { method, headers: body ? { 'Content-Type': 'application/json' } : {}, body: body ? JSON.stringify(body) : undefined });
	const text = await r.text();
	return { status: r.status, body: text ? JSON.parse(text) : null };
}

let ctx = null, page = null;
const pageErrors = [];
const jobOf = () => new URLSearchParams(page.url().split('?')[1] || '').get('job');

try {
	await step('make run PORT=... DB=... starts the daemon without installing or building', async () => {
		const t0 = Date.now();
		for (;;) {
			assert(!exited, `make run exited (${JSON.stringify(exited)}): ${out.slice(-400)}`);
			const ok = await fetch(new URL('/healthz', base)).then(r => r.status === 200, () => false);
			if (ok) break;
			assert(Date.now() - t0 < START_LIMIT_MS, `no answer on ${base} after ${START_LIMIT_MS} ms: ${out.slice(-400)}`);
			await new Promise(r => setTimeout(r, 100));
		}
		const ms = Date.now() - t0;
		assert(out.includes(`http://127.0.0.1:${port}/`) && out.includes(`(database ${db})`), `make run did not say where: ${out.slice(0, 300)}`);
		assert(!/deps: installing|apt-get|npm ci/.test(out), `make run installed packages: ${out.slice(0, 300)}`);
		assert(!/^(cc|gcc|clang) .* -c /m.test(out), `make run compiled: ${/^(cc|gcc|clang) .*$/m.exec(out)}`);
		assert(fs.existsSync(db), `no database at ${db}`);
		console.log(`     make run answered after ${ms} ms`);
	});

	const models = (await api('GET', '/api/v1/models').catch(() => ({ body: { models: [] } }))).body.models;

	await step('open the browser at it: the Run view, every model, health ok', async () => {
		const userDir = fs.mkdtempSync(path.join(work, 'chromium-'));
		ctx = await chromium.launchPersistentContext(userDir, {
			executablePath: chrome,
			headless: true,
			viewport: { width: 1400, height: 1000 },
			args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
				'--disable-component-update', '--disable-sync', '--disable-default-apps', '--no-default-browser-check'],
		});
		page = ctx.pages()[0] || await ctx.newPage();
		page.setDefaultTimeout(20000);
		page.on('pageerror', e => pageErrors.push(`pageerror: ${e.message}`));
		page.on('console', m => { if (m.type() === 'error' && !/status of 4\d\d/.test(m.text())) pageErrors.push(`console: ${m.text()}`); });
		const r = await page.goto(base);
		assert(r.status() === 200, `GET / -> ${r.status()}`);
		await page.waitForSelector('#health.ok');
		await page.waitForSelector('#run-model option', { state: 'attached' });
		const opts = await page.$$eval('#run-model option', o => o.map(x => x.value));
		assert(models.length > 0 && opts.length === models.length, `${opts.length} models in the picker, the API has ${models.length}`);
		assert(await page.getAttribute('nav a.active', 'data-view') === 'run', 'Run tab not active');
	});

	let run = null;   // the API's result of the run the Run view made
	await step('run a scenario: eidv at 56 km/h, the HIC15 card is the API\'s', async () => {
		await page.selectOption('#run-model', 'eidv');
		await page.fill('[data-field="speed_kmh"]', '56');
		await page.click('#run-btn');
		await page.waitForSelector('.chip a[href$="/report.html"]');
		await page.waitForFunction(() => document.querySelector('#chart-decel')?._uplot);
		const href = await page.getAttribute('.chip a[href$="/report.html"]', 'href');
		const id = /simulations\/([^/]+)\/report\.html/.exec(href)[1];
		run = (await api('GET', `/api/v1/simulations/${id}`)).body;
		assert(run && run.scenario.model === 'eidv' && run.scenario.speed_kmh === 56, `stored run ${JSON.stringify(run).slice(0, 120)}`);
		const exact = +(await page.getAttribute('[data-metric="hic15"]', 'data-value'));
		assert(exact === run.metrics.hic15, `HIC15 data-value ${exact}, API ${run.metrics.hic15}`);
		const shown = await page.textContent('[data-metric="hic15"] .v');
		assert(shown === fmtUnit(run.metrics.hic15, '1'), `HIC15 shown ${shown}, API ${run.metrics.hic15}`);
		await page.screenshot({ path: path.join(shots, 'newcomer-run.png'), fullPage: true });
	});

	await step('optimise a small problem (eidv, NSGA-II 16 x 8): the front drawn is the API\'s', async () => {
		await page.click('nav a[data-view="optimise"]');
		await page.waitForSelector('#opt-pop');
		await page.selectOption('[data-field="model"]', 'eidv');
		await page.fill('#opt-speed', '56');
		await page.fill('#opt-pop', '16');
		await page.fill('#opt-gen', '8');
		await page.uncheck('#opt-anti');
		await page.click('#opt-start');
		await page.waitForSelector('#opt-progress[data-status="done"]', { timeout: 120000 });
		const jid = jobOf();
		assert(jid, `no job in the URL ${page.url()}`);
		const job = (await api('GET', `/api/v1/jobs/${jid}`)).body;
		assert(job.status === 'done' && job.problem.model === 'eidv', `job ${job.status} ${job.problem && job.problem.model}`);
		const n = (job.result.front || []).length;
		assert(n > 0, 'empty front');
		await page.waitForFunction(n => +document.querySelector('#front-pareto')?.dataset.points === n, n);
		if (job.result.hypervolume != null)
			assert((await page.textContent('#opt-stats')).includes(`hypervolume ${fmt(job.result.hypervolume)}`), `stats '${await page.textContent('#opt-stats')}'`);
	});

	// a bl crash with k_L = 130 kN/m at 50 km/h exported as an ISO-MME folder, tarred
	const bin = path.join(root, build, 'crashpulse');
	const tarPath = path.join(work, 'bl130.tar');
	let test = null;
	await step('upload a test through the Tests view: the figures shown are the API\'s', async () => {
		const r = execFileSync(bin, ['run', '-'], { input: '{"model":"bl","speed_kmh":50,"params":{"k_L":130000},"pulse":true}' });
		fs.writeFileSync(path.join(work, 'r.json'), r);
		execFileSync(bin, ['export', path.join(work, 'r.json'), '--isomme', path.join(work, 'BL130')]);
		execFileSync('tar', ['-cf', tarPath, '-C', work, 'BL130']);
		await page.click('nav a[data-view="tests"]');
		await page.waitForSelector('#tests-file');
		await page.setInputFiles('#tests-file', tarPath);
		await page.click('#tests-upload');
		await page.waitForSelector('#tests-title');
		const id = await page.getAttribute('#tests-title', 'data-id');
		test = (await api('GET', `/api/v1/tests/${id}`)).body;
		assert(test && test.format === 'isomme' && test.vehicle, `API test ${JSON.stringify(test).slice(0, 160)}`);
		assert(test.vehicle.speed_kmh === 50, `test speed ${test.vehicle.speed_kmh} (exported at 50)`);
		const shown = await page.$$eval('#tests-vehicle [data-figure]', els => els.map(e => ({ k: e.dataset.figure, v: +e.dataset.value, text: e.querySelector('.v').textContent })));
		for (const [k, unit] of [['peak_decel_g', 'g'], ['delta_v_kmh', 'km/h']]) {
			const s = shown.find(x => x.k === k);
			assert(s && s.v === test.vehicle[k] && s.text === fmtUnit(test.vehicle[k], unit), `${k}: shown ${s && s.text} (${s && s.v}), API ${test.vehicle[k]}`);
		}
		assert(await page.$(`#tests-list tr[data-id="${id}"]`), 'the test is not in the list');
	});

	await step('calibrate bl to it from the Tests view: k_L = 130 kN/m found again (0.5 %)', async () => {
		await page.click('#tests-calibrate');
		await page.waitForSelector('#cal-test');
		assert(await page.getAttribute('nav a.active', 'data-view') === 'calibrate', 'Calibrate tab not active');
		assert(await page.inputValue('#cal-test') === test.id, `test chosen ${await page.inputValue('#cal-test')}, uploaded ${test.id}`);
		await page.selectOption('#cal-model', 'bl');
		await page.waitForSelector('[data-var="k_L"]');
		for (const cb of await page.$$('[data-var]')) await cb.uncheck();
		await page.check('[data-var="k_L"]');
		await page.selectOption('#cal-test', test.id);
		await page.fill('[data-field="variables.k_L"]', '50000');
		await page.fill('[data-field="variables.k_L.max"]', '200000');
		await page.fill('[data-field="variables.k_L.start"]', '100000');
		await page.click('#cal-start');
		await page.waitForSelector('#cal-progress[data-status="done"]', { timeout: 120000 });
		await page.waitForSelector('#cal-params tr[data-param="k_L"]');
		const job = (await api('GET', `/api/v1/jobs/${jobOf()}`)).body;
		assert(job.status === 'done', `job ${job.status}`);
		const k = job.result.variables.k_L;
		near(k, 130000, 0.005, 'fitted k_L');
		const cell = await page.textContent('#cal-params tr[data-param="k_L"] .fitted');
		assert(cell === fmtUnit(k, 'N/m'), `fitted cell ${cell}, API ${k}`);
		await page.waitForFunction(() => document.querySelector('#cal-fit')?._uplot && document.querySelector('#cal-resid').dataset.rms);
		await page.screenshot({ path: path.join(shots, 'newcomer-calibrate.png'), fullPage: true });
	});

	await step('read the report of the run: opened from the Run view, the API\'s figures', async () => {
		await page.goto(new URL(`/#/run?id=${run.id}`, base).href);
		await page.waitForSelector('.chip a[href$="/report.html"]');
		const [rep] = await Promise.all([ctx.waitForEvent('page'), page.click('.chip a[href$="/report.html"]')]);
		await rep.waitForLoadState();
		assert(new URL(rep.url()).pathname === `/api/v1/simulations/${run.id}/report.html`, `report at ${rep.url()}`);
		assert(await rep.textContent('#result-id') === run.id, 'the report names another id');
		const cells = await rep.$$eval('#metrics tr', trs => Object.fromEntries(trs.map(tr => [tr.querySelector('td.mono')?.textContent,
			{ text: tr.querySelector('td.num')?.textContent, exact: tr.querySelector('td.num')?.dataset.value }]).filter(([k]) => k)));
		// the exact value in data-value, the text for reading within its
		// rounding: 3 significant digits (0.5 %) or to the mm
		for (const [name, half] of [['hic15', 0], ['peak_occupant_decel_g', 0], ['max_deformation_m', 5e-4]]) {
			const c = cells[name] || {}, v = run.metrics[name];
			assert(+c.exact === v, `report ${name} data-value ${c.exact}, API ${v}`);
			assert(Math.abs(+c.text - v) <= 5e-3 * Math.abs(v) + half && c.text.replace(/[-.]/g, '').replace(/^0+/, '').length <= 4,
				`report ${name} reads ${c.text}, API ${v}`);
		}
		assert(await rep.$$eval('svg polyline', p => p.length) >= 4, 'pulse plots missing');
		await rep.screenshot({ path: path.join(shots, 'newcomer-report.png'), fullPage: true });
		await rep.close();
	});

	await step('no uncaught errors in the page', async () => {
		assert(!pageErrors.length, pageErrors.slice(0, 3).join(' | '));
	});
} catch (e) {
	failed++;
	console.log(`FAIL newcomer harness: ${e.stack}`);
} finally {
	if (ctx) await ctx.close().catch(() => {});
	// SIGTERM to make and the daemon, SIGKILL after 10 s
	killGroup('SIGTERM');
	const t = setTimeout(() => killGroup('SIGKILL'), 10000);
	await gone;
	clearTimeout(t);
	fs.rmSync(work, { recursive: true, force: true });
}
// nothing of the group is left listening (the daemon may take a moment to close)
let still = true;
for (let i = 0; i < 100 && still; i++) {
	still = await fetch(new URL('/healthz', base)).then(() => true, () => false);
	if (still) await new Promise(r => setTimeout(r, 100));
}
if (still) { failed++; console.log(`FAIL newcomer: the daemon still answers on ${base} after the group was stopped`); }
else { passed++; console.log('ok   newcomer: make run\'s process group stopped'); }
// a sanitizer build (make asan) reports into make run's output
if (/Sanitizer|runtime error/.test(out)) { failed++; console.log(`FAIL newcomer: sanitizer report from make run: ${/.*(Sanitizer|runtime error).*/.exec(out)[0]}`); }
console.log(`${passed} passed, ${failed} failed`);
process.exit(failed ? 1 : 0);
