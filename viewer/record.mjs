// `predyn view --video`: plays a viewer page in headless Chromium frame by frame and encodes the
// frames with ffmpeg. Usage: node record.mjs PAGE.html OUT.mp4 [FPS] [WIDTHxHEIGHT]
// Writes OUT.mp4 whole or not at all (ffmpeg writes a temporary file that is renamed at the end).
import { spawn } from 'node:child_process';
import { existsSync, renameSync, rmSync } from 'node:fs';
import { dirname, basename, join, resolve } from 'node:path';
import { pathToFileURL } from 'node:url';

const [page_path, out_path, fps_arg = '30', size_arg = '1280x720'] = process.argv.slice(2);
if (!page_path || !out_path) {
  console.error('usage: node record.mjs PAGE.html OUT.mp4 [FPS] [WIDTHxHEIGHT]');
  process.exit(2);
}
let puppeteer;
try {
  puppeteer = (await import('puppeteer-core')).default;
} catch {
  console.error(`record: puppeteer-core is not installed beside ${import.meta.url}: run \`npm ci\` in that folder `
    + '(scripts/setup does it for a source tree)');
  process.exit(1);
}
const fps = Number(fps_arg);
const [width, height] = size_arg.split('x').map(Number);
const chromium = process.env.PREDYN_CHROMIUM || '/usr/bin/chromium';
if (!existsSync(chromium)) {
  console.error(`record: no Chromium at ${chromium} (Debian's package chromium; scripts/setup installs it)`);
  process.exit(1);
}

const tmp = join(dirname(resolve(out_path)), `.${basename(out_path)}.tmp-${process.pid}.mp4`);
const ffmpeg = spawn('ffmpeg', ['-loglevel', 'error', '-y', '-f', 'image2pipe', '-framerate', String(fps), '-c:v', 'png', '-i', '-',
  '-c:v', 'libx264', '-pix_fmt', 'yuv420p', '-crf', '20', '-movflags', '+faststart', tmp], { stdio: ['pipe', 'inherit', 'inherit'] });
const ffmpegDone = new Promise((ok) => ffmpeg.on('close', ok));

const browser = await puppeteer.launch({
  executablePath: chromium,
  headless: true,
  args: ['--no-sandbox', '--use-angle=swiftshader', '--enable-unsafe-swiftshader', '--hide-scrollbars'],
});
let failed = null;
try {
  const page = await browser.newPage();
  page.on('pageerror', (e) => { failed = failed || `page error: ${e.message}`; });
  page.on('console', (m) => { if (m.type() === 'error') failed = failed || `console error: ${m.text()}`; });
  await page.setViewport({ width, height });
  await page.goto(pathToFileURL(resolve(page_path)).href + '?video', { waitUntil: 'load' });
  await page.waitForFunction('window.predynViewer && window.predynViewer.ready', { timeout: 60000 });
  const { startTime, endTime } = await page.evaluate(() => window.predynViewer);
  const frames = Math.max(2, Math.round((endTime - startTime) * fps) + 1);
  for (let k = 0; k < frames && !failed; ++k) {
    await page.evaluate((t) => window.predynViewer.setTime(t), startTime + (endTime - startTime) * k / (frames - 1));
    const png = await page.screenshot({ type: 'png' });
    if (!ffmpeg.stdin.write(png)) await new Promise((ok) => ffmpeg.stdin.once('drain', ok));
  }
  if (!failed) console.log(`record: ${frames} frames at ${fps} fps`);
} catch (e) {
  failed = String(e);
} finally {
  await browser.close();
  ffmpeg.stdin.end();
}
const code = await ffmpegDone;
if (failed || code !== 0) {
  rmSync(tmp, { force: true });
  console.error(`record: ${failed || `ffmpeg exited ${code}`}`);
  process.exit(1);
}
renameSync(tmp, out_path);
