// Opens a mocapreg report in Debian's Chromium (headless, driven by playwright-core) and checks
// what a user sees: no console error, no request off the page, the body drawn, one table row
// per marker, a click on a row selecting that marker, the tooltip on hovering a sphere.
// Usage: node report_test.js REPORT.html MARKERS SCREENSHOT.png
const path = require('path');
const { chromium } = require('playwright-core');

const [file, expected, shot] = process.argv.slice(2);

function check(ok, what) {
  if (!ok) throw new Error(what);
}

(async () => {
  const browser = await chromium.launch({
    executablePath: '/usr/bin/chromium',
    // Software WebGL, and none of the background connections this closed network refuses.
    args: ['--no-sandbox', '--disable-gpu', '--enable-unsafe-swiftshader', '--use-angle=swiftshader',
           '--disable-quic', '--no-first-run', '--disable-background-networking',
           '--disable-component-update', '--disable-sync'],
  });
  try {
    const page = await browser.newPage({ viewport: { width: 1400, height: 800 } });
    const problems = [];
    page.on('console', (m) => { if (m.type() === 'error') problems.push(`console: ${m.text()}`); });
    page.on('pageerror', (e) => problems.push(`page error: ${e.message}`));
    page.on('request', (r) => {
      if (!/^(file|data|blob):/.test(r.url())) problems.push(`request off the page: ${r.url()}`);
    });
    await page.goto(`file://${path.resolve(file)}`);
    await page.waitForFunction(() => window.pgmregReport && window.pgmregReport.frames > 5, null,
                               { timeout: 30000 });

    // The body and the marker spheres are drawn: pixels off the background, some of them in the
    // markers' colours.
    const pixels = await page.evaluate(() => {
      const c = document.querySelector('#view canvas');
      const t = document.createElement('canvas');
      t.width = c.width;
      t.height = c.height;
      const g = t.getContext('2d');
      g.drawImage(c, 0, 0);
      const d = g.getImageData(0, 0, t.width, t.height).data;
      let drawn = 0, marker = 0;
      for (let i = 0; i < d.length; i += 4) {
        const [r, gr, b] = [d[i], d[i + 1], d[i + 2]];
        if (Math.abs(r - 244) + Math.abs(gr - 245) + Math.abs(b - 247) > 30) drawn += 1;
        // The spheres are the only saturated colours (the body and background are greys).
        if (Math.max(r, gr, b) - Math.min(r, gr, b) > 80) marker += 1;
      }
      return { drawn: drawn / (d.length / 4), marker };
    });
    check(pixels.drawn > 0.02, `the body is not drawn (${(100 * pixels.drawn).toFixed(2)}% of pixels)`);
    check(pixels.marker > 50, `no marker spheres drawn (${pixels.marker} pixels)`);

    const rows = await page.locator('#markers tbody tr').count();
    check(rows === Number(expected), `the table has ${rows} rows, not ${expected}`);
    check(await page.evaluate(() => window.pgmregReport.markers) === Number(expected),
          'the page does not know every marker');

    // A click on a row (the third) selects its marker.
    const row = page.locator('#markers tbody tr').nth(2);
    const name = await row.getAttribute('data-marker');
    await row.click();
    check(await page.evaluate(() => window.pgmregReport.selected) === name,
          `a click on the ${name} row did not select it`);
    check(await page.locator('tr.selected').getAttribute('data-marker') === name,
          `the ${name} row is not highlighted`);

    // Hover the sternum marker's sphere (on the front, facing the camera): its tooltip.
    await page.evaluate(() => window.pgmregReport.select('STRN'));
    await page.waitForTimeout(200);
    const at = await page.evaluate(() => window.pgmregReport.screen('STRN'));
    await page.mouse.move(at.x, at.y);
    await page.waitForTimeout(100);
    const tip = await page.locator('#tip');
    check(await tip.isVisible(), 'no tooltip over the STRN sphere');
    check((await tip.textContent()).startsWith('STRN'), 'the tooltip does not name STRN');

    // Several frames: the slider shows a frame's own placements, and back to the answer.
    const framesInPage = await page.evaluate(() => window.pgmregReport.frames_in_page);
    if (framesInPage > 1) {
      const slider = page.locator('#frame');
      await slider.fill('1');
      check(await page.evaluate(() => window.pgmregReport.frame) === 1, 'the slider did not go to frame 1');
      check((await page.locator('#frame-label').textContent()).startsWith('frame '),
            'the slider does not name the frame');
      await slider.fill('0');
      check(await page.evaluate(() => window.pgmregReport.frame) === 0, 'the slider did not come back');
    }

    if (shot) await page.screenshot({ path: shot });
    check(problems.length === 0, problems.join('\n'));
    console.log(`report ok: ${rows} markers, ${framesInPage} frames, ` +
                `${(100 * pixels.drawn).toFixed(1)}% of the view drawn`);
  } finally {
    await browser.close();
  }
})().catch((e) => {
  console.error(`FAIL: ${e.message}`);
  process.exit(1);
});
