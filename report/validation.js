// Validation page (validation_report.html, written by `lungdose validate`, src/io/validation.cpp):
// predicted against measured in-vivo deposition per dataset, with the tolerance each dataset
// declares. Inlined after report/common.js. Data:
//   {title, elapsed_s, quick, standard_error_target, case_file,
//    datasets: [{name, file, source, quantity, tolerance: {rms, max}, status ("pass", "fail" or
//      "not run"), error, rms, max_abs_error, points_run, points_total, keys: [condition keys],
//      x_key, points: [{row, conditions: {key: value}, measured, predicted, standard_error, error,
//      particles, breaths, error_text}]}]}

const datasets = Array.isArray(data.datasets) ? data.datasets : [];
const verdict = (d) => (d.status === 'pass' ? '<span class="pass">pass</span>' : `<span class="fail">${escapeHtml(d.status || 'fail')}</span>`);
const slug = (s) => String(s).replace(/[^A-Za-z0-9_-]/g, '_');

function renderSummary() {
  const card = section('sec-summary', 'Datasets',
    'Each dataset declares its tolerance: the root-mean-square error over its points (RMS) and the largest error of one point ' +
    '(max), both in units of the measured fraction. Predictions are steady-state per-breath deposition fractions, ' +
    '1 − exhaled / inhaled, with their Monte Carlo standard error.');
  table(add(card, ''), ['dataset', 'quantity', 'points', 'RMS', 'tolerance RMS', 'max |error|', 'tolerance max', 'verdict'],
    datasets.map((d) => [d.name, d.quantity, `${d.points_run ?? 0} / ${d.points_total ?? 0}`, fix(d.rms, 3), fix((d.tolerance || {}).rms, 3),
      fix(d.max_abs_error, 3), fix((d.tolerance || {}).max, 3), { html: verdict(d) }]), 2);
  const notes = [];
  if (isNum(data.elapsed_s)) notes.push(`run time ${data.elapsed_s.toFixed(1)} s`);
  if (isNum(data.standard_error_target)) notes.push(`target standard error per point ${data.standard_error_target}`);
  if (data.quick) notes.push('<strong>quick mode</strong>: a subset of the points, larger standard errors');
  if (notes.length) card.insertAdjacentHTML('beforeend', `<p class="muted">${notes.join(' · ')}</p>`);
}

const leaf = (key) => String(key).split('.').pop();

/// The conditions that label a group of points: those that vary over the dataset, except the x axis and
/// a key whose values repeat another key's at every point (e.g. exhalation flow = inhalation flow).
function labelKeys(d) {
  const pts = d.points || [];
  const value = (p, k) => String((p.conditions || {})[k]);
  const varying = (d.keys || []).filter((k) => k !== d.x_key && new Set(pts.map((p) => value(p, k))).size > 1);
  return varying.filter((k, i) => !varying.slice(0, i).some((j) => pts.every((p) => value(p, j) === value(p, k))));
}

/// Points of a dataset grouped by their label conditions.
function groups(d) {
  const out = new Map();
  const keys = labelKeys(d);
  for (const p of d.points || []) {
    const label = keys.map((k) => `${leaf(k)} = ${(p.conditions || {})[k]}`).join(', ') || 'all points';
    if (!out.has(label)) out.set(label, []);
    out.get(label).push(p);
  }
  return out;
}

async function renderDataset(d) {
  const card = section(`sec-${slug(d.name)}`, d.name, `${escapeHtml(d.source || '')} <br>File: ${escapeHtml(d.file || '')}`);
  table(add(card, ''), null, [
    ['quantity', d.quantity], ['points', `${d.points_run ?? 0} of ${d.points_total ?? 0} run`], ['RMS error', `${fix(d.rms, 3)} (tolerance ${fix((d.tolerance || {}).rms, 3)})`],
    ['largest error', `${fix(d.max_abs_error, 3)} (tolerance ${fix((d.tolerance || {}).max, 3)})`], ['verdict', { html: verdict(d) }],
  ], 2);
  if (d.error) card.insertAdjacentHTML('beforeend', `<p class="fail">This dataset did not run completely:</p><div class="error-text">${escapeHtml(d.error)}</div>`);
  const pts = (d.points || []).filter((p) => isNum(p.predicted));
  if (!pts.length) {
    unavailable(add(card, ''), 'Predictions are');
    return;
  }
  const xOf = (p) => Number((p.conditions || {})[d.x_key]);
  const xs = pts.map(xOf);
  const logx = xs.every((x) => x > 0) && Math.max(...xs) / Math.min(...xs) > 10;
  const xaxis = { title: { text: d.x_key }, type: logx ? 'log' : 'linear' };
  const by = labelKeys(d).map((k) => escapeHtml(leaf(k))).join(', ');
  card.insertAdjacentHTML('beforeend', `<p class="muted">Open circles: measured; lines: lungdose with ± one standard error` +
    (by ? `; one curve per ${by}.` : '.') + '</p>');
  const traces = [];
  [...groups(d).entries()].forEach(([label, ps], i) => {
    const colour = SERIES_COLOURS[i % SERIES_COLOURS.length];
    const run = ps.filter((p) => isNum(p.predicted));
    traces.push({ type: 'scatter', mode: 'markers', name: label, legendgroup: label, showlegend: false, x: ps.map(xOf), y: ps.map((p) => p.measured),
      marker: { color: colour, symbol: 'circle-open', size: 9, line: { width: 2 } }, hovertemplate: `measured ${escapeHtml(label)}<br>%{x}: %{y:.3f}<extra></extra>` });
    traces.push({ type: 'scatter', mode: 'lines+markers', name: label, legendgroup: label, x: run.map(xOf), y: run.map((p) => p.predicted),
      error_y: { type: 'data', array: run.map((p) => p.standard_error), visible: true }, line: { color: colour }, marker: { color: colour, size: 5 },
      hovertemplate: `lungdose ${escapeHtml(label)}<br>%{x}: %{y:.3f}<extra></extra>` });
  });
  await plot(add(card, 'plot wide'), traces, {
    xaxis, yaxis: { title: { text: d.quantity }, rangemode: 'tozero' },
    legend: { orientation: 'v', x: 1.02, y: 1, xanchor: 'left', yanchor: 'top', font: { size: 11 } }, margin: { l: 60, r: 20, t: 10, b: 50 },
  });
  const cols = add(card, 'cols');
  const tol = (d.tolerance || {}).max;
  const hover = (p) => Object.entries(p.conditions || {}).map(([k, v]) => `${leaf(k)} = ${v}`).join('<br>');
  const parity = [
    { type: 'scatter', mode: 'markers', name: 'points', x: pts.map((p) => p.measured), y: pts.map((p) => p.predicted),
      error_y: { type: 'data', array: pts.map((p) => p.standard_error), visible: true }, text: pts.map(hover), marker: { color: SERIES_COLOURS[0] } },
    { type: 'scatter', mode: 'lines', name: 'identity', x: [0, 1], y: [0, 1], line: { color: '#555', dash: 'dot' } },
  ];
  if (isNum(tol))
    parity.push({ type: 'scatter', mode: 'lines', name: `± ${tol} (one point)`, x: [0, 1, null, 0, 1], y: [tol, 1 + tol, null, -tol, 1 - tol],
      line: { color: '#e15759', dash: 'dash', width: 1 } });
  await plot(add(cols, 'plot'), parity, {
    xaxis: { title: { text: `measured ${d.quantity}` }, range: [0, 1] }, yaxis: { title: { text: `predicted ${d.quantity}` }, range: [0, 1] },
    margin: { l: 60, r: 20, t: 30, b: 50 },
  });
  const residual = [{ type: 'scatter', mode: 'markers', name: 'predicted − measured', x: xs, y: pts.map((p) => p.predicted - p.measured),
    error_y: { type: 'data', array: pts.map((p) => p.standard_error), visible: true }, text: pts.map(hover), marker: { color: SERIES_COLOURS[1] } }];
  const band = (y, name) => ({ type: 'scatter', mode: 'lines', name, x: [Math.min(...xs), Math.max(...xs)], y: [y, y], line: { color: '#e15759', dash: 'dash', width: 1 } });
  if (isNum(tol)) residual.push(band(tol, `± ${tol} (one point)`), Object.assign(band(-tol, ''), { showlegend: false }));
  await plot(add(cols, 'plot'), residual, { xaxis, yaxis: { title: { text: 'error (predicted − measured)' }, zeroline: true }, margin: { l: 60, r: 20, t: 30, b: 50 } });
  const keys = d.keys || [];
  table(add(card, 'scroll'), ['row', ...keys.map(leaf), 'measured', 'predicted', 'SE', 'error', 'particles', 'breaths'],
    (d.points || []).map((p) => [p.row, ...keys.map((k) => String((p.conditions || {})[k])), fix(p.measured, 3),
      p.error_text ? { html: `<span class="fail">${escapeHtml(p.error_text)}</span>` } : fix(p.predicted, 3), fix(p.standard_error, 3),
      fix(p.error, 3), p.particles ?? '–', p.breaths ?? '–']), 1);
}

async function main() {
  const pass = datasets.filter((d) => d.status === 'pass').length;
  setTitle(`${datasets.length} dataset(s), ${pass} within tolerance`);
  await runSections([renderSummary, ...datasets.map((d) => Object.defineProperty(() => renderDataset(d), 'name', { value: `dataset ${d.name}` }))]);
  finish();
}

main();
