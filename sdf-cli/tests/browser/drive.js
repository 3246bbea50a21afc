// Opens a page in headless Chromium with WebGPU (software adapter), waits for it to set
// `window.done`, and prints what it left: { error, compilation, pixels } as JSON.
// Usage: node drive.js PAGE.html   (PLAYWRIGHT: the playwright-core folder)
const { chromium } = require(process.env.PLAYWRIGHT);

(async () => {
  const browser = await chromium.launch({
    executablePath: process.env.CHROMIUM || '/usr/bin/chromium',
    args: ['--no-sandbox', '--enable-unsafe-webgpu', '--headless=new'],
  });
  try {
    const page = await browser.newPage();
    const console_lines = [];
    page.on('console', (m) => console_lines.push(m.text()));
    page.on('pageerror', (e) => console_lines.push('page error: ' + e.message));
    await page.goto('file://' + process.argv[2]);
    await page.waitForFunction(() => window.done === true, null, { timeout: 60000 });
    const result = await page.evaluate(() => ({
      error: window.error || null,
      compilation: window.compilation || [],
      pixels: window.pixels || null,
    }));
    result.console = console_lines;
    process.stdout.write(JSON.stringify(result));
  } finally {
    await browser.close();
  }
})().catch((e) => {
  process.stdout.write(JSON.stringify({ error: 'driver: ' + e.message, compilation: [], pixels: null, console: [] }));
});
