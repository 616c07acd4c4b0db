// Drives the dashboard in Debian's chromium against a running rheolab server that holds a
// finished sweep, finished pipe and collapse runs and water's oscillatory run
// (cases/newtonian_oscillatory.json) and water's in a Lees–Edwards box; every page kind is checked for its plots and
// screenshotted. Usage:
// node dashboard.mjs SITE_URL OUT_DIR SWEEP_ID OSC_RUN PIPE_RUN COLLAPSE_RUN WATER_RUN BULK_RUN
// Prints one JSON line of what it saw; exits non-zero on the first failed check.
import { chromium } from 'playwright-core';
import { mkdirSync } from 'node:fs';

const [site, out, sweep, oscRun, pipeRun, collapseRun, waterRun, bulkRun] = process.argv.slice(2);
mkdirSync(out, { recursive: true });
const seen = { pages: {}, foreign: [] };
const host = new URL(site).host;

function check(ok, what) {
  if (!ok) throw new Error('check failed: ' + what);
}

const browser = await chromium.launch({
  executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
  args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
    '--disable-component-update', '--disable-sync'],
});
try {
  const context = await browser.newContext({ viewport: { width: 1400, height: 1000 } });
  // No request may leave localhost: anything else is recorded and refused.
  await context.route('**/*', (route) => {
    const url = new URL(route.request().url());
    if (url.host === host || url.protocol === 'data:') return route.continue();
    seen.foreign.push(url.href);
    return route.abort();
  });
  const page = await context.newPage();
  const errors = [];
  page.on('pageerror', (e) => errors.push(String(e)));

  async function shot(name) {
    await page.screenshot({ path: `${out}/${name}.png`, fullPage: true });
  }
  async function points(selector) {
    return page.locator(`${selector} circle.point`).count();
  }

  // The list: the sweep and its runs with progress bars.
  await page.goto(`${site}/`);
  await page.waitForSelector(`#sweeps tr[data-sweep="${sweep}"]`);
  await page.waitForSelector(`#runs tr[data-run="${oscRun}"] .bar`);
  // The run list shows the parameters a rheologist reads a run by: γ0 in %, ω, the material.
  const strain = await page.locator(`#runs tr[data-run="${oscRun}"] td[data-param="drive.strain_amplitude"]`).textContent();
  const mu = await page.locator(`#runs tr[data-run="${oscRun}"] td[data-param="fluid.viscosity.mu"]`).textContent();
  check(Number(strain) > 0 && Number(mu) > 0, `the oscillatory run's γ0 (${strain} %) and µ (${mu} Pa s) are listed`);
  seen.pages.list = { sweeps: await page.locator('#sweeps tbody tr').count(), runs: await page.locator('#runs tbody tr').count(), strain, mu };
  await shot('list');
  // Filter by scene: only pipe runs stay.
  await page.selectOption('select[name=scene]', 'pipe');
  await page.click('#filters button');
  await page.waitForFunction(() => {
    const cells = [...document.querySelectorAll('#runs tbody tr td:nth-child(3)')];
    return cells.length > 0 && cells.every((td) => td.textContent === 'pipe');
  });

  // The sweep: table, moduli plot with data points, phase map, hover and click.
  await page.goto(`${site}/sweep.html?id=${sweep}`);
  await page.waitForSelector('svg[data-plot="moduli"] circle.point');
  await page.waitForSelector('svg[data-plot="phase-map"] circle.point');
  await page.waitForSelector('#moduli-table tr:nth-child(2)');
  const moduliPoints = await points('svg[data-plot="moduli"]');
  // LAOS: e3/e1 and v3/v1 of every oscillatory run against γ0.
  await page.waitForSelector('svg[data-plot="laos"] circle.point');
  const laosPoints = await points('svg[data-plot="laos"]');
  const rows = (await page.locator('#moduli-table tr').count()) - 1;
  // Log axes show the positive moduli only (a Newtonian fluid's G' may come out ≤ 0).
  const table = (await (await page.request.get(`${site}/api/v1/sweeps/${sweep}/moduli`)).json()).moduli;
  const positive = table.flatMap((m) => [m.g_storage, m.g_loss]).filter((g) => g > 0).length;
  check(rows === table.length && rows >= 3, `the table has a row per run (${rows})`);
  check(moduliPoints === positive, `the moduli plot has a point per positive G', G'' (${moduliPoints} of ${positive})`);
  const csv = await page.request.get(`${site}/api/v1/sweeps/${sweep}/moduli?format=csv`);
  check(csv.ok() && (await csv.text()).includes("G' (Pa)"), 'the table downloads as CSV');
  const first = page.locator('svg[data-plot="phase-map"] circle.point').first();
  await first.hover();
  const hover = await page.locator('#hover').textContent();
  check(/^run \d+/.test(hover), `hovering a point shows its run (${hover})`);
  let withLaos = 0;
  for (const m of table) {
    const run = await (await page.request.get(`${site}/api/v1/runs/${m.run_id}`)).json();
    const l = run.report && run.report.result.laos;
    if (l && [l.e1, l.e3, l.v1, l.v3].every(Number.isFinite)) withLaos += 1;
  }
  // A ratio whose denominator is within its error of zero is left out, and its legend counts it.
  const laosText = await page.locator('svg[data-plot="laos"]').textContent();
  const undefinedRatios = [...laosText.matchAll(/\((\d+) of \d+ not defined: [ev]1 within its error of zero\)/g)]
    .reduce((n, m) => n + Number(m[1]), 0);
  check(withLaos > 0 && laosPoints === 2 * withLaos - undefinedRatios,
    `the LAOS figure has e3/e1 and v3/v1 of every run with LAOS (${laosPoints} for ${withLaos}, ${undefinedRatios} not defined)`);
  seen.pages.sweep = { moduliPoints, laosPoints, rows, phaseMapPoints: await points('svg[data-plot="phase-map"]'), hover };
  await shot('sweep');
  await first.click();
  await page.waitForURL(/run\.html\?id=\d+/);
  seen.pages.sweep.clickedTo = page.url();

  // A run of each scene: its plots carry data; the verdict and the error are shown.
  for (const [name, run, figures] of [['oscillatory', oscRun, ['stress', 'lissajous-elastic', 'lissajous-viscous']], ['pipe', pipeRun, ['profile']],
    ['collapse', collapseRun, ['energy', 'front', 'snapshot-0']], ['bulk', bulkRun, ['stress', 'tensor']]]) {
    await page.goto(`${site}/run.html?id=${run}`);
    for (const f of figures) await page.waitForSelector(`svg[data-plot="${f}"] path, svg[data-plot="${f}"] circle.point`);
    await page.waitForSelector('#stable');
    const accuracy = await page.locator('#accuracy').textContent();
    check(accuracy.startsWith('Error against the exact answer'), `${name}: the error against the exact answer is shown`);
    const verdict = await page.locator('#verdict').textContent();
    check(verdict.includes('time step dt') && verdict.includes('verdict'), `${name}: the stability verdict is shown`);
    seen.pages[name] = { figures: await page.locator('svg.plot').count(), accuracy, stable: await page.locator('#stable').textContent() };
    await shot(`run-${name}`);
  }
  // The elastic Lissajous curve's title gives e3/e1 only where e1 is known to differ from
  // zero: the sweep's viscoelastic point (one fitted period, no exact solution) has it; water's
  // e1 (its G′, 7e-8 Pa) is within its 0.7 % error against the exact solution of zero.
  const lissajousTitle = () => page.locator('svg[data-plot="lissajous-elastic"] > title').textContent();
  await page.goto(`${site}/run.html?id=${oscRun}`);
  await page.waitForSelector('svg[data-plot="lissajous-elastic"] path');
  const elastic = await lissajousTitle();
  check(/: e3\/e1 = -?\d/.test(elastic), `the sweep point's elastic Lissajous curve gives e3/e1 (${elastic})`);
  await page.goto(`${site}/run.html?id=${waterRun}`);
  await page.waitForSelector('svg[data-plot="lissajous-elastic"] path');
  const water = await lissajousTitle();
  check(water.endsWith(': e3/e1 not defined: e1 is within its error of zero') && !water.includes('e3/e1 ='),
    `water's elastic Lissajous curve gives no e3/e1 (${water})`);
  const waterViscous = await page.locator('svg[data-plot="lissajous-viscous"] > title').textContent();
  check(/: v3\/v1 = -?\d/.test(waterViscous), `water's viscous Lissajous curve gives v3/v1 (${waterViscous})`);
  seen.pages.water = { elastic: water, viscous: waterViscous, sweepPoint: elastic };
  await shot('run-water');
  // The bulk run's facts come from its scene's summary: the box and its normal stresses.
  await page.goto(`${site}/run.html?id=${bulkRun}`);
  await page.waitForSelector('#facts');
  // The figures load after the facts: wait for the tensor figure's lines before counting them.
  await page.waitForSelector('svg[data-plot="tensor"] path');
  const facts = await page.locator('#facts').textContent();
  check(facts.includes('Lees–Edwards box') && facts.includes('N1 (mean) (Pa)') && facts.includes('G′ apparent (Pa)'),
    `the bulk run's facts name the box, N1 and G′ (${facts})`);
  const tensorSeries = await page.locator('svg[data-plot="tensor"] path').count();
  check(tensorSeries >= 3, `the tensor figure draws σ_yx, N1 and N2 (${tensorSeries} paths)`);
  seen.pages.bulk = { ...seen.pages.bulk, tensorSeries };

  // The form: check (pre-flight shown), submit, follow the new sweep to its end, find it in the list.
  await page.goto(`${site}/new.html`);
  // The tests as a rheometer names them: a frequency sweep's ramp expands to its ω values ...
  await page.selectOption('#test', 'frequency');
  const frequencyRamp = await page.locator('#ramp').textContent();
  check(frequencyRamp.includes('3 points of drive.angular_frequency: 2, 6.325, 20'), `the ω ramp expands (${frequencyRamp})`);
  // Flow curve, creep and relaxation: each a ramp of its own drive parameter, in its units.
  for (const [test, scene, expands, fixed] of [['flow', 'steady_shear', '3 points of drive.shear_rate: 0.5, 1.581, 5', false],
    ['creep', 'creep', '2 points of drive.stress: 0.001, 0.01', true], ['relaxation', 'stress_relaxation', '2 points of drive.strain: 0.01, 0.1', true]]) {
    await page.selectOption('#test', test);
    const text = await page.locator('#ramp').textContent();
    check(text.includes(expands), `the ${test} ramp expands (${text})`);
    const spec = JSON.parse(await page.locator('#base').inputValue());
    check(spec.scene === scene, `the ${test} test runs the ${scene} scene (${spec.scene})`);
    check((await page.locator('#fixed-label').isVisible()) === fixed, `the ${test} test ${fixed ? 'has' : 'has no'} fixed parameter`);
  }
  // ... and an amplitude sweep's, given in %, to γ0: 1 to 100 % at one point a decade.
  await page.selectOption('#test', 'amplitude');
  await page.fill('#ramp-per-decade', '1');
  await page.dispatchEvent('#ramp-per-decade', 'change');
  const ramp = await page.locator('#ramp').textContent();
  check(ramp.includes('3 points of drive.strain_amplitude: 0.01, 0.1, 1'), `the strain ramp in % expands to γ0 (${ramp})`);
  const axis = await page.locator('#axes .axis [name=values]').first().inputValue();
  check(axis === '0.01, 0.1, 1', `the ramp fills the sweep's axis (${axis})`);
  await page.fill('#ramp-per-decade', '0');
  await page.dispatchEvent('#ramp-per-decade', 'change');
  check((await page.locator('#ramp.bad').textContent()).includes('points per decade = 0'), 'a bad ramp names its field');
  await page.fill('#ramp-per-decade', '1');
  await page.dispatchEvent('#ramp-per-decade', 'change');
  const base = JSON.parse(await page.locator('#base').inputValue());
  check(base.fluid.modulus === 1.77e-3 && base.fluid.eps_cs === undefined, 'the material is its modulus G');
  await page.click('#check');
  await page.waitForSelector('#verdict dd[data-key="limiting term"]');
  const epsCs = await page.locator('#verdict dd[data-key="ε_CS"]').textContent();
  check(/e-1[5-6] J \(derived from G\)/.test(epsCs), `ε_CS is derived from G and shown (${epsCs})`);
  const stability = await page.locator('#verdict dd[data-key="linear stability"]').textContent();
  seen.pages.form = { limiting: await page.locator('#verdict dd[data-key="limiting term"]').textContent(), ramp, epsCs, stability };
  await shot('form');
  await page.fill('#lve', '10');
  await page.fill('#name', 'amplitude sweep from the form');
  await page.fill('#note', 'made by the browser test');
  await page.click('#submit');
  await page.waitForURL(/sweep\.html\?id=\d+/);
  const created = new URL(page.url()).searchParams.get('id');
  await page.waitForFunction(() => document.querySelector('#status .state')?.textContent === 'completed', null, { timeout: 120000 });
  await page.waitForSelector('svg[data-plot="moduli"] circle.point');
  await page.goto(`${site}/`);
  await page.waitForSelector(`#sweeps tr[data-sweep="${created}"] .state.completed`);
  const named = await page.locator(`#sweeps tr[data-sweep="${created}"] .sweep-name`).textContent();
  check(named === 'amplitude sweep from the form', `the sweep's name is in the list (${named})`);
  const noted = await page.locator(`#sweeps tr[data-sweep="${created}"] .sweep-note`).textContent();
  check(noted === 'made by the browser test', `the sweep's note is in the list (${noted})`);
  seen.pages.form.sweep = created;
  const stored = await (await page.request.get(`${site}/api/v1/sweeps/${created}`)).json();
  check(stored.lve_tolerance === 0.1, `the LVE tolerance of the form (10 %) is stored with the sweep (${stored.lve_tolerance})`);
  // A calibration from the page: the newest dataset and the page's base spec, followed to its end.
  await page.goto(`${site}/calibrate.html`);
  await page.waitForSelector('#dataset option', { state: 'attached' });
  await page.fill('#budget', '10');
  // One period, none discarded: the page's flow with an edited base, at half the cost of the
  // default's two periods (ten runs on two cores).
  const calibrationBase = JSON.parse(await page.locator('#cal-base').inputValue());
  Object.assign(calibrationBase.drive, { periods: 1, discard_periods: 0 });
  await page.fill('#cal-base', JSON.stringify(calibrationBase));
  await page.fill('#cal-name', 'calibration from the page');
  await page.click('#start');
  await page.waitForURL(/calibrate\.html\?id=\d+/);
  const calibration = new URL(page.url()).searchParams.get('id');
  await page.waitForSelector('#status dd[data-key="state"] .state.completed', { timeout: 180000 });
  const values = await page.locator('#parameters td.value').allTextContents();
  check(values.length === 2 && values.every((v) => Number(v) > 0), `the calibrated modulus and viscosity are shown (${values})`);
  await page.waitForSelector('#figure svg[data-plot="moduli"] circle.point');
  await page.waitForSelector(`#calibrations tr[data-calibration="${calibration}"] .state.completed`);
  seen.pages.calibration = { id: calibration, values, runs: await page.locator('#status dd[data-key="runs"]').textContent() };
  await shot('calibration');
  // The paper page, in a window 1,280 px wide: every figure row of docs/paper.md with its
  // case's buttons, its Markdown links as links, every table's last column in view.
  await page.setViewportSize({ width: 1280, height: 1000 });
  await page.goto(`${site}/paper.html`);
  await page.waitForSelector('#fig-23 button[data-case="fig23_newtonian_pipe"][data-size="reduced"]');
  const paperRows = await page.locator('table.paper-rows tr[id]').count();
  check(paperRows >= 30, `the paper page shows the rows of docs/paper.md (${paperRows})`);
  // The cells' links to pages of docs/ are <a> elements opening the doc page at their anchor;
  // no cell shows Markdown's brackets or backticks.
  const catalogue = await (await page.request.get(`${site}/api/v1/paper`)).json();
  const targets = catalogue.rows.flatMap((r) => r.cells).flatMap((c) => [...c.matchAll(/\]\(([^)]+)\)/g)].map((m) => m[1]));
  const toDocs = targets.filter((t) => /^([^/:#]+\.md)?(#.*)?$/.test(t));
  const links = await page.locator('table.paper-rows td a.doc-link').evaluateAll((as) => as.map((a) => a.getAttribute('href')));
  check(toDocs.length >= 1 && links.length === toDocs.length,
    `every link of a cell to a page of docs/ is an <a> (${links.length} of ${toDocs.length})`);
  // A link to another file of the repository shows its path (the dashboard does not serve it).
  const toRepository = targets.filter((t) => !toDocs.includes(t) && !t.includes('://'));
  const paths = await page.locator('table.paper-rows td .repo-path').count();
  check(paths === toRepository.length, `every link of a cell to a repository file shows its path (${paths} of ${toRepository.length})`);
  check(links.every((h) => /^\/doc\.html\?page=[^/]+\.md(#.+)?$/.test(h)), `the links open the doc page (${links.slice(0, 3)})`);
  const raw = await page.locator('table.paper-rows td').evaluateAll((tds) =>
    tds.map((td) => td.textContent).filter((t) => /\]\(|`/.test(t)));
  check(raw.length === 0, `no cell shows raw Markdown (${raw.slice(0, 2)})`);
  check(await page.locator('table.paper-rows td code').count() > 10, 'code spans are code');
  // Every table's last column lies inside the window and inside the box that scrolls it.
  const hiddenColumns = () => page.evaluate(() => {
    const hidden = [...document.querySelectorAll('table')].flatMap((table, k) => {
      const cells = table.rows[0].cells;
      const last = cells[cells.length - 1].getBoundingClientRect();
      let box = table.parentElement;
      while (box && getComputedStyle(box).overflowX === 'visible') box = box.parentElement;
      const right = Math.min(window.innerWidth, box ? box.getBoundingClientRect().right : Infinity);
      return last.right <= right + 0.5 ? [] : [`table ${k}: last column ends at ${last.right} px, its box at ${right} px`];
    });
    const page = document.documentElement;
    if (page.scrollWidth > window.innerWidth) hidden.push(`the page scrolls sideways (${page.scrollWidth} px)`);
    return hidden;
  });
  const paperTables = await page.locator('table.paper-rows').count();
  const paperHidden = await hiddenColumns();
  check(paperTables >= 5 && paperHidden.length === 0, `every table's last column is in view at 1,280 px: ${paperHidden.join('; ')}`);
  seen.pages.paper = { rows: paperRows, tables: paperTables, links: links.length, paths };
  await shot('paper');
  // A link opens the doc page at its heading, whose tables fit too.
  const eq3 = page.locator('table.paper-rows td a.doc-link[href*="#eq-3-and-4"]').first();
  await eq3.click();
  await page.waitForURL(/doc\.html\?page=model\.md#eq-3-and-4/);
  const heading = page.locator('#eq-3-and-4-the-labels-are-swapped');
  await heading.waitFor();
  check(await heading.evaluate((h) => h.tagName === 'H3' && h.getBoundingClientRect().top < window.innerHeight),
    'the link opens docs/model.md at its heading');
  const docHidden = await hiddenColumns();
  check(await page.locator('table.doc-table').count() > 0 && docHidden.length === 0, `the doc page's tables fit: ${docHidden.join('; ')}`);
  seen.pages.paper.opened = page.url();
  await shot('doc');
  check(errors.length === 0, 'no script errors: ' + errors.join('; '));
  check(seen.foreign.length === 0, 'no request left localhost: ' + seen.foreign.join(', '));
  console.log(JSON.stringify(seen));
} finally {
  await browser.close();
}
