// celestim operator console: reads the live feed (/events, Server-Sent Events), shows the latest
// images when their version changes, and sends pause / resume / stop with the control token of
// the URL's fragment (#token=…). What the page has shown is kept in window.celestimConsole for
// tests and for anyone curious.
'use strict';

const token = new URLSearchParams(location.hash.slice(1)).get('token') || '';
const seen = {
  updates: 0,           // feed messages received
  lastState: null,      // the latest snapshot
  imageVersion: 0,      // version of the images on the page
  decoded: {},          // image name → images decoded (naturalWidth > 0)
  failed: {},           // image name → images that did not load
  controls: [],         // [action, HTTP status]
};
window.celestimConsole = seen;

const $ = (id) => document.getElementById(id);
const imageNames = ['rendered', 'shown', 'grabbed', 'difference'];

function seconds(s) {
  if (s === null || s === undefined) return '—';
  if (s < 1e-3) return (s * 1e6).toFixed(0) + ' µs';
  if (s < 1) return (s * 1e3).toFixed(s < 0.01 ? 2 : 1) + ' ms';
  if (s < 120) return s.toFixed(1) + ' s';
  if (s < 7200) return (s / 60).toFixed(1) + ' min';
  return (s / 3600).toFixed(1) + ' h';
}

function text(id, value) { $(id).textContent = value; }

function table(element, rows) {
  element.replaceChildren(...rows.map(([name, value, bad]) => {
    const tr = document.createElement('tr');
    const a = document.createElement('td');
    const b = document.createElement('td');
    a.textContent = name;
    b.textContent = value;
    if (bad) b.className = 'bad';
    tr.append(a, b);
    return tr;
  }));
}

for (const name of [...imageNames, 'residuals']) {
  const img = $('img-' + name);
  seen.decoded[name] = 0;
  seen.failed[name] = 0;
  img.addEventListener('load', () => {
    if (img.naturalWidth > 0) seen.decoded[name] += 1;
    img.parentElement.classList.remove('empty');
  });
  // A run without that image (no display, a calibration's patterns): the frame stays empty.
  img.addEventListener('error', () => {
    seen.failed[name] += 1;
    img.parentElement.classList.add('empty');
  });
}

function showImages(state) {
  if (state.image_version === seen.imageVersion) return;
  seen.imageVersion = state.image_version;
  for (const name of imageNames) $('img-' + name).src = `/image/${name}.png?v=${state.image_version}`;
}

function drawHistogram(canvas, histogram) {
  const ctx = canvas.getContext('2d');
  canvas.width = canvas.clientWidth || 200;
  canvas.height = canvas.clientHeight || 34;
  ctx.clearRect(0, 0, canvas.width, canvas.height);
  const peak = Math.max(1, ...histogram);
  const w = canvas.width / histogram.length;
  ctx.fillStyle = '#5fb3f9';
  histogram.forEach((count, i) => {
    if (count === 0) return;
    const h = Math.max(1, (canvas.height - 2) * Math.sqrt(count / peak));
    ctx.fillRect(i * w, canvas.height - h, Math.max(1, w - 1), h);
  });
  // Decade ticks: 0.1 ms, 1 ms, 10 ms, 100 ms, 1 s.
  ctx.fillStyle = '#56606b';
  for (let d = 0; d <= histogram.length; d += 10) ctx.fillRect(d * w, 0, 1, 4);
}

function showStages(state) {
  const box = $('stages');
  for (const stage of state.stage_order) {
    const s = state.stages[stage];
    let row = box.querySelector(`[data-stage="${stage}"]`);
    if (!row) {
      row = document.createElement('div');
      row.className = 'stage';
      row.dataset.stage = stage;
      row.innerHTML = `<span>${stage}</span><canvas></canvas><span class="numbers"></span>`;
      box.append(row);
    }
    drawHistogram(row.querySelector('canvas'), s.histogram);
    row.querySelector('.numbers').textContent =
        `p50 ${seconds(s.p50_s)} · p99 ${seconds(s.p99_s)} · n ${s.count}`;
  }
  text('recent', `p50 / p99 of the last ${state.recent_frames}; bins 0.1 ms … 10 s`);
}

function showCamera(camera) {
  if (!camera) return;
  const rows = [];
  for (const [key, value] of Object.entries(camera)) {
    if (value === null || typeof value === 'object') continue;
    rows.push([key.replaceAll('_', ' '), typeof value === 'number' ? +value.toPrecision(6) : value]);
  }
  if (camera.statistics) {
    for (const [key, value] of Object.entries(camera.statistics)) rows.push(['stream ' + key, value]);
  }
  table($('camera'), rows);
}

function showCalibration(calibration) {
  if (!calibration) return;
  const lines = [];
  if (calibration.folder) lines.push('folder: ' + calibration.folder);
  if (calibration.geometric_date_utc) lines.push('geometric: ' + calibration.geometric_date_utc);
  const check = calibration.last_check;
  if (check) {
    lines.push(`last check ${check.date_utc}: rms ${check.rms_px.toFixed(4)} px, max ` +
               `${check.max_px.toFixed(4)} px (tolerance ${check.tolerance_rms_px} px) — ` +
               (check.passed ? 'in tolerance' : 'THE BENCH MOVED: recalibrate'));
  } else {
    lines.push('no `calibrate check` on record');
  }
  $('calibration').textContent = lines.join('\n');
  $('calibration').style.whiteSpace = 'pre-wrap';
  const img = $('img-residuals');
  if (calibration.geometric_residuals_png && img.hidden) {
    img.hidden = false;
    img.src = '/image/residuals.png';
  }
}

function show(state) {
  seen.updates += 1;
  seen.lastState = state;
  text('kind', state.kind);
  const badge = $('state');
  badge.textContent = state.state;
  badge.className = 'badge ' + state.state;
  text('outcome', state.outcome || '');
  const about = Object.entries(state.about || {}).map(([k, v]) => `${k}: ${typeof v === 'string' ? v : JSON.stringify(v)}`);
  text('about', about.join('   '));

  const p = state.progress;
  const done = p.already_done + p.done;
  text('done', done);
  text('total', p.total || '?');
  text('rate', p.rate_hz.toFixed(1));
  text('elapsed', seconds(p.elapsed_s));
  text('eta', p.eta_s === null ? '—' : seconds(p.eta_s));
  $('bar-fill').style.width = p.total ? `${(100 * done / p.total).toFixed(1)}%` : '0';

  const frame = state.last_frame;
  if (frame) {
    text('frame-id', frame.frame_id);
    text('marker', frame.dropped ? 'dropped' : frame.marker ? `verified (${frame.attempts} grab${frame.attempts > 1 ? 's' : ''})` : 'not checked');
  }
  const c = state.counters;
  table($('counters'), [
    ['completed', c.frames],
    ['already there (resumed)', c.skipped],
    ['dropped', c.dropped, c.dropped > 0],
    ['marker of another frame', c.mismatched, c.mismatched > 0],
    ['marker unreadable', c.unreadable, c.unreadable > 0],
    ['camera faults', c.camera_faults, c.camera_faults > 0],
    ['camera reconnects', c.reconnects, c.reconnects > 0],
    ['console feeds', `${state.console.feeds} / ${state.console.max_feeds}`],
  ]);
  showImages(state);
  showStages(state);
  showCamera(state.camera);
  showCalibration(state.calibration);
  $('notes').replaceChildren(...state.notes.slice(-12).reverse().map((n) => {
    const li = document.createElement('li');
    li.className = n.level;
    li.textContent = `${seconds(n.t_s)}: ${n.message}`;
    return li;
  }));
  const live = state.state === 'running' || state.state === 'paused';
  $('pause').disabled = !token || state.state !== 'running';
  $('resume').disabled = !token || state.state !== 'paused';
  $('stop').disabled = !token || !live;
}

async function control(action) {
  const response = await fetch('/api/control', {
    method: 'POST',
    headers: {'Content-Type': 'application/json', 'X-Celestim-Token': token},
    body: JSON.stringify({action}),
  });
  seen.controls.push([action, response.status]);
}

$('pause').addEventListener('click', () => control('pause'));
$('resume').addEventListener('click', () => control('resume'));
$('stop').addEventListener('click', () => {
  if (confirm('Stop the run? Every sample written so far stays complete; the same command resumes it.')) {
    control('stop');
  }
});
if (token) {
  $('access').textContent = 'control enabled (token)';
  $('access').classList.add('control');
}

const feed = new EventSource('/events');
feed.onmessage = (event) => show(JSON.parse(event.data));
feed.onerror = () => {
  $('state').textContent = seen.lastState && seen.lastState.state === 'ended' ? 'ended' : 'disconnected';
};
