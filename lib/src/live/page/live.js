// The live viewer's page: sends the view the user drags to, shows the frames the server
// streams back, acknowledges each one, and plots the frame stats. window.sbLive holds
// what the browser tests and scripts/bench-live read.
'use strict';
(() => {
  const token = new URLSearchParams(location.search).get('token') || '';
  const canvas = document.getElementById('frame');
  const context = canvas.getContext('2d');
  const $ = (id) => document.getElementById(id);
  const clamp = (v, lo, hi) => Math.min(hi, Math.max(lo, v));

  const live = (window.sbLive = {
    connected: false,
    frames: 0,
    stills: 0,
    input: 0,
    lastHeader: null,
    latencies: [], // ms from the newest input a frame shows to the frame on screen
    firstLatencies: [], // the same from the oldest input merged into it
    errors: [],
    displayTimes: [],
    frameLog: [], // [display time, kind, encode ms, frame ms, input age ms at the server] per frame
  });
  let view = null;
  let startView = null;
  let lastStill = null; // {header, bytes}
  const inputTimes = new Map();
  const measured = new Set();
  let socket = null;
  let retry = 1000; // ms before the next reconnect
  const keepLast = (array, n) => { if (array.length > n) array.splice(0, array.length - n); };

  // --- the socket ------------------------------------------------------------------
  function connect() {
    const scheme = location.protocol === 'https:' ? 'wss' : 'ws';
    socket = new WebSocket(`${scheme}://${location.host}/ws?token=${encodeURIComponent(token)}`);
    socket.binaryType = 'arraybuffer';
    socket.onopen = () => { live.connected = true; retry = 1000; };
    socket.onclose = () => {
      live.connected = false;
      $('status').textContent = `disconnected; trying again in ${retry / 1000} s`;
      setTimeout(connect, retry);
      retry = Math.min(retry * 2, 10000);
    };
    socket.onmessage = (event) => {
      if (typeof event.data === 'string') onText(JSON.parse(event.data));
      else shown = shown.then(() => onFrame(event.data)).catch((e) => live.errors.push(String(e)));
    };
  }
  const send = (message) => { if (socket && socket.readyState === WebSocket.OPEN) socket.send(JSON.stringify(message)); };

  function onText(message) {
    if (message.type === 'hello') {
      view = { ...message.view };
      startView = { ...message.start_view };
      const select = $('size');
      select.innerHTML = '';
      for (const s of message.sizes) select.add(new Option(s, s, false, s === message.size));
      $('overlay').checked = message.settings.overlay;
      $('overlay').disabled = !message.overlay_available; // one process: no owners to show
      $('render_feedback').checked = message.settings.render_feedback;
      $('sparse').checked = message.settings.sparse;
      live.hello = message;
    } else if (message.type === 'saved') {
      $('message').textContent = `saved on the server as ${message.file}`;
      live.saved = message.file;
    } else if (message.type === 'error') {
      $('message').textContent = message.message;
      live.errors.push(message.message);
    }
  }

  // Frames are drawn in arrival order: each waits for the one before.
  let shown = Promise.resolve();
  async function onFrame(buffer) {
    const length = new DataView(buffer).getUint32(0, true);
    const header = JSON.parse(new TextDecoder().decode(new Uint8Array(buffer, 4, length)));
    const bytes = new Uint8Array(buffer, 4 + length);
    const bitmap = await createImageBitmap(new Blob([bytes], { type: header.kind === 'png' ? 'image/png' : 'image/jpeg' }));
    const [w, h] = header.size.split('x').map(Number);
    if (canvas.width !== w || canvas.height !== h) { canvas.width = w; canvas.height = h; }
    context.drawImage(bitmap, 0, 0, w, h);
    bitmap.close();
    const now = performance.now();
    send({ type: 'ack', frame: header.frame });
    live.frames += 1;
    live.lastHeader = header;
    live.displayTimes.push(now);
    live.frameLog.push([now, header.kind, header.encode_ms, header.frame_ms, header.input_age_ms]);
    if (header.kind === 'png') {
      live.stills += 1;
      lastStill = { header, bytes: bytes.slice() };
      if (header.saved) offerDownload(header.saved);
    }
    if (!measured.has(header.input) && inputTimes.has(header.input)) {
      measured.add(header.input);
      live.latencies.push(now - inputTimes.get(header.input));
      if (inputTimes.has(header.first_input)) live.firstLatencies.push(now - inputTimes.get(header.first_input));
    }
    for (const id of inputTimes.keys()) if (id < header.first_input) inputTimes.delete(id);
    for (const array of [live.latencies, live.firstLatencies, live.displayTimes, live.frameLog]) keepLast(array, 10000);
    if (measured.size > 10000) measured.clear();
    syncControls(header);
    showStatus(header);
    plot(header, now);
  }

  // The last lossless frame, base64 (for the tests), and its header.
  live.still = () => {
    if (!lastStill) return null;
    let text = '';
    for (let i = 0; i < lastStill.bytes.length; i += 0x8000) text += String.fromCharCode(...lastStill.bytes.subarray(i, i + 0x8000));
    return { header: lastStill.header, png: btoa(text) };
  };

  function offerDownload(exrName) {
    const link = $('download');
    if (link.href) URL.revokeObjectURL(link.href);
    link.href = URL.createObjectURL(new Blob([lastStill.bytes], { type: 'image/png' }));
    link.download = exrName.replace(/\.exr$/, '.png');
    link.textContent = `download ${link.download}`;
    link.hidden = false;
  }

  // Another page, or a refused setting, may have changed what the server renders.
  function syncControls(h) {
    if (document.activeElement && document.activeElement.tagName === 'SELECT') return; // the user is choosing
    $('overlay').checked = h.settings.overlay;
    $('render_feedback').checked = h.settings.render_feedback;
    $('sparse').checked = h.settings.sparse;
    $('size').value = h.size;
  }

  function showStatus(h) {
    const recent = live.displayTimes.slice(-100).filter((t) => t > performance.now() - 1000).length;
    const hello = live.hello || {};
    $('status').textContent =
      `mode ${hello.mode} · layout ${hello.layout} · schedule ${hello.schedule} · ${h.width}x${h.height}` +
      ` (${h.kind}) · ${recent} fps · frame ${h.frame_ms.toFixed(1)} ms`;
  }

  // --- input: sent at once (the server merges; no waiting for an animation frame), but
  // at most one message per 8 ms for very fast mice -----------------------------------
  let lastSent = -Infinity;
  let pendingSince = null;
  let timer = null;
  function sendView() {
    timer = null;
    live.input += 1;
    inputTimes.set(live.input, pendingSince);
    pendingSince = null;
    lastSent = performance.now();
    send({ type: 'view', input: live.input, ...view });
  }
  function queueView() {
    if (!view) return;
    if (pendingSince === null) pendingSince = performance.now();
    const wait = lastSent + 8 - performance.now();
    if (wait <= 0) sendView();
    else if (timer === null) timer = setTimeout(sendView, wait);
  }

  let drag = null;
  canvas.addEventListener('contextmenu', (e) => e.preventDefault());
  canvas.addEventListener('pointerdown', (e) => {
    try { canvas.setPointerCapture(e.pointerId); } catch (_) { /* a synthetic pointer (scripts/bench-live) */ }
    canvas.focus();
    drag = { x: e.clientX, y: e.clientY, pan: e.button === 2 || e.shiftKey };
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag || !view) return;
    const dx = e.clientX - drag.x;
    const dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (drag.pan) {
      const radiiPerPixel = (2 * view.distance) / Math.max(canvas.clientHeight, 1);
      view.pan_right = clamp(view.pan_right - dx * radiiPerPixel, -100, 100);
      view.pan_up = clamp(view.pan_up + dy * radiiPerPixel, -100, 100);
    } else {
      view.azimuth = (view.azimuth - dx * 0.4) % 360;
      view.elevation = clamp(view.elevation + dy * 0.4, -89, 89);
    }
    queueView();
  });
  const endDrag = () => { drag = null; };
  canvas.addEventListener('pointerup', endDrag);
  canvas.addEventListener('pointercancel', endDrag);
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    if (!view) return;
    view.distance = clamp(view.distance * Math.exp(e.deltaY * 0.001), 0.05, 50);
    queueView();
  }, { passive: false });
  window.addEventListener('keydown', (e) => {
    if ((e.key === 'r' || e.key === 'R') && startView && e.target.tagName !== 'SELECT') {
      view = { ...startView };
      queueView();
    }
  });

  const sendSettings = () => send({
    type: 'settings',
    overlay: $('overlay').checked,
    render_feedback: $('render_feedback').checked,
    sparse: $('sparse').checked,
    size: $('size').value,
  });
  for (const id of ['overlay', 'render_feedback', 'sparse', 'size']) $(id).addEventListener('change', sendSettings);
  $('save').addEventListener('click', () => send({ type: 'save' }));

  // --- plots (Chart.js, vendored) --------------------------------------------------------
  const history = 120;
  const axis = { ticks: { color: '#aaa' }, grid: { color: '#333' } };
  const chart = (id, type, title, datasets, stacked) => new Chart($(id), {
    type,
    data: { labels: [], datasets: datasets.map((label) => ({ label, data: [], borderWidth: 1, pointRadius: 0 })) },
    options: {
      animation: false,
      maintainAspectRatio: false,
      plugins: { title: { display: true, text: title, color: '#ddd' }, legend: { labels: { color: '#ccc', boxWidth: 10 } } },
      scales: { x: { ...axis, stacked }, y: { ...axis, stacked, beginAtZero: true } },
    },
  });
  const charts = {
    frame: chart('plot-frame', 'line', 'ms per frame', ['frame', 'encode', 'latency'], false),
    nodes: chart('plot-nodes', 'bar', 'render ms per node', ['render'], false),
    imbalance: chart('plot-imbalance', 'line', 'render imbalance (max-min)/mean', ['imbalance'], false),
    bytes: chart('plot-bytes', 'bar', 'KB per frame by link class', ['client to heads', 'heads to nodes', 'inside clusters', 'to display', 'to page'], true),
  };
  const push = (c, label, values) => {
    c.data.labels.push(label);
    values.forEach((v, i) => c.data.datasets[i].data.push(v));
    if (c.data.labels.length > history) {
      c.data.labels.shift();
      c.data.datasets.forEach((d) => d.data.shift());
    }
    c.update('none');
  };
  let lastPlot = 0;
  function plot(h, now) {
    if (now - lastPlot < 250) return; // at most 4 plot updates a second: plots must not slow the frames
    lastPlot = now;
    const latency = live.latencies.length ? live.latencies[live.latencies.length - 1] : null;
    push(charts.frame, h.frame, [h.frame_ms, h.encode_ms, latency]);
    charts.nodes.data.labels = h.node_render_ms.map((_, j) => `node ${j}`);
    charts.nodes.data.datasets[0].data = h.node_render_ms;
    charts.nodes.update('none');
    push(charts.imbalance, h.frame, [h.imbalance]);
    const kb = (b) => b / 1024;
    push(charts.bytes, h.frame, [kb(h.bytes.client_to_heads), kb(h.bytes.heads_to_nodes), kb(h.bytes.inside_clusters), kb(h.bytes.to_display), kb(h.image_bytes)]);
  }

  connect();
})();
