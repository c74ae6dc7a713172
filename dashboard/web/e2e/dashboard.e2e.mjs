// The dashboard driven by a real browser (Debian's chromium, headless, through playwright-core)
// against a running rig: tests/integration/test_web_dashboard.cpp starts the lockstep rig and
// the gateway, then runs this with the operator's and the viewer's URL. Each step prints what
// it saw; a failed step saves failure.png and exits 1 naming the step.
//
//   node dashboard.e2e.mjs --operator URL --viewer URL --out DIR [--chromium PATH]
import { existsSync, mkdirSync, rmSync } from 'node:fs';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { defaultChromium, launchChromium } from './browser.mjs';

const { values: opt } = parseArgs({
  options: {
    operator: { type: 'string' },
    viewer: { type: 'string' },
    out: { type: 'string' },
    chromium: { type: 'string', default: defaultChromium() },
    'step-timeout-s': { type: 'string', default: '60' },
  },
});
if (!opt.operator || !opt.viewer || !opt.out) {
  console.error('usage: node dashboard.e2e.mjs --operator URL --viewer URL --out DIR [--chromium PATH]');
  process.exit(2);
}
if (!existsSync(opt.chromium)) {
  // Never a silent skip: a machine without the browser cannot claim the dashboard works.
  console.error(
    `e2e: no Chromium at ${opt.chromium}: install Debian's chromium (deploy/install-deps.sh does) ` +
      'or point --chromium / MAGLEV_CHROMIUM at one',
  );
  process.exit(1);
}
// This run's screenshots only: a failure.png of an earlier run must not pass for this one's.
rmSync(opt.out, { recursive: true, force: true });
mkdirSync(opt.out, { recursive: true });
const timeout = Number(opt['step-timeout-s']) * 1000;

const browser = await launchChromium(opt.chromium);
let page;
let current = 'start';
const step = async (name, body) => {
  current = name;
  const t0 = Date.now();
  await body();
  console.log(`e2e: ${name} (${((Date.now() - t0) / 1000).toFixed(1)} s)`);
};
const text = (sel) => page.locator(sel).innerText();
/** The readout's figure for `label` ("gap[0]"), in its display unit. */
const readout = async (label) => {
  const m = new RegExp(`${label.replace(/[[\]]/g, '\\$&')} (-?[0-9.]+)`).exec(await text('#readout'));
  return m ? Number(m[1]) : NaN;
};
const until = async (what, predicate) => {
  const end = Date.now() + timeout;
  let last;
  while (Date.now() < end) {
    last = await predicate();
    if (last === true) return;
    await page.waitForTimeout(100);
  }
  throw new Error(`${what}: not within ${timeout / 1000} s (last: ${JSON.stringify(last)})`);
};
/** Clicks a control and waits for the supervisor's verdict on that request in the outcome list. */
const request = async (selector, action) => {
  await page.locator(selector).click();
  await until(`the supervisor's verdict on ${action}`, async () => {
    const row = page.locator(`#requests li[data-action="${action}"]`).first();
    if ((await row.count()) === 0) return 'no request listed';
    const cls = await row.getAttribute('class');
    if (cls.includes('accepted')) return true;
    // "no answer" may still turn into a late verdict: only a refusal ends the wait.
    if (/rejected|refused/.test(cls)) throw new Error(`${action}: ${await row.innerText()}`);
    // What the page knows of it: its outcome and reason, and the request id once the gateway sent it.
    return `${await row.innerText()} (request id ${(await row.getAttribute('data-request-id')) ?? 'none: never sent'})`;
  });
};
const near = (label, want, tol) =>
  until(`${label} at ${want}`, async () => {
    const v = await readout(label);
    return Math.abs(v - want) <= tol || v;
  });

try {
  const context = await browser.newContext({ viewport: { width: 1440, height: 900 } });
  page = await context.newPage();
  const consoleErrors = [];
  page.on('console', (m) => {
    if (m.type() === 'error') consoleErrors.push(m.text());
    if (m.type() === 'warning') console.log(`e2e:   page: ${m.text()}`);
  });
  page.on('pageerror', (e) => consoleErrors.push(String(e)));

  await step('the viewer sees the rig and cannot change it', async () => {
    await page.goto(opt.viewer);
    await until(
      'the viewer role',
      async () => (await text('#role')).startsWith('viewer') || (await text('#role')),
    );
    await until('the state ARMED', async () => (await text('#state')) === 'ARMED' || (await text('#state')));
    if (!(await page.locator('button[data-action="levitate"]').isDisabled())) {
      throw new Error('a viewer can press Levitate');
    }
    if (new URL(page.url()).searchParams.has('token')) throw new Error('the token stays in the address bar');
  });

  await context.clearCookies();
  await step('the operator presses Levitate and the gap moves to 1.6 mm', async () => {
    await page.goto(opt.operator);
    await until(
      'the operator role',
      async () => (await text('#role')) === 'operator' || (await text('#role')),
    );
    await until(
      'controllers servo and pd listed',
      async () => (await page.locator('tr[data-controller]').count()) >= 2 || (await text('#controllers')),
    );
    await request('button[data-action="levitate"]', 'levitate');
    await until('LEVITATING', async () => (await text('#state')) === 'LEVITATING' || (await text('#state')));
    await near('gap[0]', 1.6, 0.02);
  });

  await step("each controller's own command beside the applied voltage", async () => {
    await until('servo[0] and pd[0] in the voltage chart', async () => {
      const legend = await text('#plot-voltage .u-legend');
      return (legend.includes('servo[0]') && legend.includes('pd[0]')) || legend;
    });
    // The active servo's command is what the plant applies; the standby pd computes one too.
    await until('servo[0] on u[0], pd[0] a number', async () => {
      const [u, servo, pd] = [await readout('u[0]'), await readout('servo[0]'), await readout('pd[0]')];
      return (Math.abs(servo - u) <= 0.5 && Number.isFinite(pd)) || { u, servo, pd };
    });
  });

  await step('a 0.5 mm step under the servo, and back', async () => {
    await page.locator('#step-mm').fill('0.5');
    await request('button[data-action="step"]', 'step');
    await near('ref[0]', 2.1, 1e-3);
    await near('gap[0]', 2.1, 0.02);
    await page.locator('#step-mm').fill('0');
    await request('button[data-action="step"]', 'step');
    await near('gap[0]', 1.6, 0.02);
  });

  await step('a second recording for the PD run', async () => {
    await request('button[data-action="stop-recording"]', 'stop-recording');
    await until(
      'not recording',
      async () => (await text('#recording')).includes('not recording') || (await text('#recording')),
    );
    await request('button[data-action="start-recording"]', 'start-recording');
    await until(
      'recording',
      async () => (await text('#recording')).includes('recording ') || (await text('#recording')),
    );
  });

  await step('a live switch to pd, then the same step under it', async () => {
    await request('button[data-activate="pd"]', 'activate');
    await until(
      'pd active',
      async () =>
        (await page.locator('tr[data-controller="pd"]').getAttribute('class')).includes('active') ||
        (await text('#controllers')),
    );
    await page.locator('#step-mm').fill('0.5');
    await request('button[data-action="step"]', 'step');
    await near('gap[0]', 2.1, 0.03);
    await page.waitForTimeout(1500);
    await page.locator('#note-text').fill('pd step done');
    await request('button[data-action="note"]', 'note');
    await page.screenshot({ path: join(opt.out, 'live.png') });
  });

  await step('Esc stops the rig from the keyboard', async () => {
    await page.locator('#note-text').focus();
    await page.keyboard.press('Escape');
    await until('ESTOP', async () => (await text('#state')) === 'ESTOP' || (await text('#state')));
    await request('button[data-action="stop-recording"]', 'stop-recording');
    await page.screenshot({ path: join(opt.out, 'estop.png') });
  });

  await step('review: the PD run opened, zoomed in', async () => {
    // The header stays on top as the page scrolls; the panel screenshots below are of panels.
    await page.addStyleTag({ content: 'header { position: static !important; }' });
    await page.locator('#tab-review').click();
    await until(
      'two recordings listed',
      async () => (await page.locator('tr[data-recording]').count()) >= 2 || (await text('#review-section')),
    );
    const names = await page
      .locator('tr[data-recording]')
      .evaluateAll((rows) => rows.map((r) => r.dataset.recording));
    await page.locator(`button[data-open="${names[0]}"]`).click();
    await until(
      'the step metrics',
      async () => (await page.locator('#steps tr').count()) >= 2 || (await text('.detail')),
    );
    await until(
      'the series',
      async () => /buckets of/.test(await text('#review-range')) || (await text('#review-range')),
    );
    const whole = await text('#review-range');
    await page.locator('#review-gap').scrollIntoViewIfNeeded();
    const box = await page.locator('#review-gap .u-over').boundingBox();
    await page.mouse.move(box.x + box.width * 0.4, box.y + box.height / 2);
    await page.mouse.down();
    await page.mouse.move(box.x + box.width * 0.5, box.y + box.height / 2, { steps: 5 });
    await page.mouse.up();
    await until('a refetched, finer series', async () => {
      const now = await text('#review-range');
      return (now !== whole && /buckets of/.test(now)) || now;
    });
    console.log(`e2e:   whole run: ${whole}\ne2e:   zoomed:    ${await text('#review-range')}`);
    await page.locator('.detail').screenshot({ path: join(opt.out, 'review.png') });
  });

  await step('compare: the servo run and the PD run, aligned on the step', async () => {
    const boxes = page.locator('input[data-compare]');
    // The older (servo) run first: the first checked is the baseline.
    await boxes.nth(1).check();
    await boxes.nth(0).check();
    await page.locator('#compare').click();
    await until(
      'the comparison',
      async () => (await page.locator('#verdict').count()) > 0 || (await text('.compare')),
    );
    console.log(`e2e:   verdict: ${await text('#verdict')}`);
    await page.locator('.compare').screenshot({ path: join(opt.out, 'compare.png') });
  });

  await step('the rig selector opens the other rig the gateway serves', async () => {
    const options = await page.locator('#rig-select option').allInnerTexts();
    if (options.join() !== 'ball,ghost') throw new Error(`rig selector offers ${options.join()}`);
    await page.locator('#rig-select').selectOption('ghost');
    await page.waitForURL(/rig=ghost/);
    await until(
      'the ghost rig shown',
      async () =>
        (await page.locator('#rig-select').inputValue()) === 'ghost' ||
        (await page.locator('#rig-select').inputValue()),
    );
    await page.waitForTimeout(1500);
    const state = await text('#state');
    if (state !== '—') throw new Error(`the ghost rig shows the state ${state}`);
    if ((await page.locator('tr[data-controller]').count()) !== 0)
      throw new Error('the ghost rig lists controllers');
  });

  if (consoleErrors.length) throw new Error('the page logged errors: ' + consoleErrors.join(' | '));
  console.log('e2e: passed');
  await browser.close();
} catch (e) {
  console.error(`e2e: FAILED at "${current}": ${e.message}`);
  if (page) await page.screenshot({ path: join(opt.out, 'failure.png'), fullPage: true }).catch(() => {});
  await browser.close();
  process.exit(1);
}
