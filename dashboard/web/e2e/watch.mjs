// One browser watching the live view for a while, for bench/gateway-bench.sh: Debian's chromium,
// headless, on the page the gateway serves. Prints the plot frames the page drew per second.
//   node watch.mjs URL SECONDS [--chromium PATH]
import { existsSync } from 'node:fs';
import { defaultChromium, launchChromium } from './browser.mjs';

const [url, seconds] = process.argv.slice(2);
const executablePath = defaultChromium();
if (!url || !seconds || !existsSync(executablePath)) {
  console.error(`usage: node watch.mjs URL SECONDS (needs chromium at ${executablePath})`);
  process.exit(2);
}
const browser = await launchChromium(executablePath);
const page = await (await browser.newContext({ viewport: { width: 1440, height: 900 } })).newPage();
await page.goto(url);
await page.waitForFunction(() => /^t = /.test(document.querySelector('#readout')?.textContent ?? ''), null, {
  timeout: 30000,
});
const frames = async () =>
  Number(/^(\d+) frames/.exec(await page.locator('#plot-stats').innerText())?.[1] ?? 0);
const f0 = await frames();
const t0 = Date.now();
await page.waitForTimeout(Number(seconds) * 1000);
const f1 = await frames();
const stats = await page.locator('#plot-stats').innerText();
console.log(`watch: ${((f1 - f0) / ((Date.now() - t0) / 1000)).toFixed(1)} frames/s drawn; ${stats}`);
await browser.close();
