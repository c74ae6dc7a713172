// Debian's chromium, headless, as the dashboard's scripts drive it (dashboard.e2e.mjs, watch.mjs).
import { chromium } from 'playwright-core';

/** The system browser: MAGLEV_CHROMIUM, or Debian's. Nothing is downloaded. */
export const defaultChromium = () => process.env.MAGLEV_CHROMIUM ?? '/usr/bin/chromium';

/** Launches `executablePath` headless. */
export function launchChromium(executablePath) {
  return chromium.launch({
    executablePath,
    headless: true,
    // As root in a container Chromium needs --no-sandbox; the rest keep it off the closed network.
    args: [
      '--no-sandbox',
      '--disable-gpu',
      '--disable-quic',
      '--no-first-run',
      '--disable-background-networking',
      '--disable-component-update',
      '--disable-sync',
    ],
  });
}
