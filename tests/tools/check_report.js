#!/usr/bin/env node
// Opens a relume report (index.html) in headless Chromium through playwright-core (found via
// NODE_PATH or a node_modules folder) and fails on any console error, page error, failed
// request, or <img> that did not load (naturalWidth 0); saves a full-page screenshot.
//   check_report.js INDEX.html SCREENSHOT.png [CHROMIUM]
// Exit 0: clean; 1: problems (each printed); 2: cannot run.
'use strict';
const fs = require('fs');
const os = require('os');
const path = require('path');
const url = require('url');

if (process.argv.length < 4) {
  console.error('usage: check_report.js INDEX.html SCREENSHOT.png [CHROMIUM]');
  process.exit(2);
}
let chromium;
try {
  ({chromium} = require('playwright-core'));
} catch (e) {
  console.error('playwright-core is not installed (npm install playwright-core; set NODE_PATH)');
  process.exit(2);
}
const index = path.resolve(process.argv[2]);
const screenshot = path.resolve(process.argv[3]);
const executable = process.argv[4] || '/usr/bin/chromium';
if (!fs.existsSync(index)) {
  console.error(`${index}: not found`);
  process.exit(1);
}

(async () => {
  const profile = fs.mkdtempSync(path.join(os.tmpdir(), 'relume-chromium-'));
  const problems = [];
  let context;
  try {
    context = await chromium.launchPersistentContext(profile, {
      executablePath: executable,
      headless: true,
      args: ['--headless', '--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run',
             '--disable-background-networking', '--disable-component-update', '--disable-sync'],
      viewport: {width: 1280, height: 900},
    });
  } catch (e) {
    console.error(`cannot start ${executable}: ${e.message}`);
    fs.rmSync(profile, {recursive: true, force: true});
    process.exit(2);
  }
  try {
    const page = await context.newPage();
    page.on('console', (m) => {
      if (m.type() === 'error') problems.push(`console error: ${m.text()}`);
    });
    page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
    page.on('requestfailed', (r) => {
      problems.push(`request failed: ${r.url()} (${r.failure().errorText})`);
    });
    // An offline report requests nothing outside its folder.
    page.on('request', (r) => {
      if (!r.url().startsWith('file://')) problems.push(`network request: ${r.url()}`);
    });
    await page.goto(url.pathToFileURL(index).href, {waitUntil: 'load'});
    const images = await page.evaluate(() => Array.from(document.images).map((img) => ({
      src: img.getAttribute('src'),
      complete: img.complete,
      width: img.naturalWidth,
    })));
    for (const img of images) {
      if (!img.complete || img.width === 0) problems.push(`image did not load: ${img.src}`);
    }
    const sections = await page.evaluate(() => document.querySelectorAll('section').length);
    await page.screenshot({path: screenshot, fullPage: true});
    console.log(`${index}: ${sections} sections, ${images.length} images; screenshot ${screenshot}`);
  } finally {
    await context.close();
    fs.rmSync(profile, {recursive: true, force: true});
  }
  for (const p of problems) console.log(p);
  process.exit(problems.length ? 1 : 0);
})().catch((e) => {
  console.error(`check_report.js: ${e.message}`);
  process.exit(2);
});
