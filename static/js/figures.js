/* Plotly figures ({data, layout}) built from analysis payloads (see app/jobs/tasks.py).
   Pure functions: payload in, figure out. SI in the payloads; axes say their unit. */
"use strict";

(function () {
  const COLORS = { up: "#1f6fb2", down: "#d9641e", band: "rgba(40,160,80,0.14)", hyst: "rgba(200,60,60,0.12)",
    current: "#7a3db8", recommended: "#1a8f4c", slip: "#b22222" };
  const SWEEP_STYLE = {
    up: { line: { color: COLORS.up, dash: "solid", width: 2 }, marker: { symbol: "circle", size: 6 } },
    down: { line: { color: COLORS.down, dash: "dash", width: 2 }, marker: { symbol: "diamond-open", size: 8 } },
  };
  const MEASURE_LABEL = {
    A_theta1: "driving pulley angle amplitude A_θ1 [rad]",
    A_theta2: "driven pulley angle amplitude A_θ2 [rad]",
    A_K1: "equivalent stiffness amplitude A_K1 [N/m]",
  };

  const NO_SWEEP = "Amplitude-frequency sweeps need the paper's synthetic load (Eq. 22); " +
    "this report has none (a dynamometer-card load or a recommend-only analysis).";

  function layout(title, xTitle, yTitle, extra = {}) {
    return {
      title: { text: title, font: { size: 15 } },
      xaxis: { title: { text: xTitle }, zeroline: false },
      yaxis: { title: { text: yTitle }, zeroline: false },
      legend: { orientation: "h", y: -0.22 },
      margin: { t: 50, r: 30, l: 70, b: 80 },
      ...extra,
    };
  }

  /** y values kept where keep[i] is true, null elsewhere (so plotly breaks the line). */
  function masked(values, keep) {
    return values.map((v, i) => (keep[i] ? v : null));
  }

  function sweepTraces(result, measure) {
    const traces = [];
    for (const direction of ["up", "down"]) {
      const curve = (result.curves || {})[direction];
      if (!curve) continue;
      const y = curve.values[measure] || [];
      const style = SWEEP_STYLE[direction];
      const base = { type: "scatter", mode: "lines+markers", x: result.frequencies, ...style };
      if (Array.isArray(curve.stable)) {
        traces.push({ ...base, y: masked(y, curve.stable), name: `${direction} sweep (stable)` });
        traces.push({ ...base, y: masked(y, curve.stable.map((s) => !s)), name: `${direction} sweep (unstable)`,
          line: { ...style.line, dash: "dot", width: 1 }, marker: { ...style.marker, symbol: "x-thin-open" } });
      } else {
        traces.push({ ...base, y, name: `${direction} sweep` });
      }
      const jumps = (curve.jumps || {})[measure] || [];
      if (jumps.length) {
        const x = [], yj = [];
        for (const j of jumps) x.push(j.frequency_from, j.frequency_to, null), yj.push(j.amplitude_from, j.amplitude_to, null);
        traces.push({ type: "scatter", mode: "lines+markers", x, y: yj, name: `jump (${direction} sweep)`,
          line: { color: style.line.color, width: 4, dash: "solid" }, opacity: 0.45,
          marker: { symbol: "triangle-up", size: 9 } });
      }
    }
    return traces;
  }

  function hysteresisShapes(result, measure) {
    return ((result.hysteresis || {})[measure] || []).map((band, i) => ({
      type: "rect", xref: "x", yref: "paper", x0: band.frequency_low, x1: band.frequency_high, y0: 0, y1: 1,
      fillcolor: COLORS.hyst, line: { width: 0 }, layer: "below",
      name: "hysteresis band", showlegend: i === 0,
    }));
  }

  /** Amplitude against load frequency of one measure, up and down sweeps, jumps, bands. */
  function amplitudeFrequency(result, measure, title) {
    if (!result) return { data: [], empty: NO_SWEEP };
    const variable = result.variable === "omega_J" ? "inertia frequency ω_J" : "load frequency ω_f";
    const fig = { data: sweepTraces(result, measure),
      layout: layout(title, `${variable} [rad/s]`, MEASURE_LABEL[measure] || measure) };
    fig.layout.shapes = hysteresisShapes(result, measure);
    const bands = fig.layout.shapes.length;
    fig.layout.annotations = [{ text: bands ? `${bands} hysteresis band(s)` : "no hysteresis: up and down sweeps agree",
      xref: "paper", yref: "paper", x: 1, y: 1.06, showarrow: false, font: { size: 11, color: "#555" } }];
    return fig;
  }

  /** Loss % against preload: feasible band, slip threshold, current and recommended setting,
      and a top axis in centre distance [mm]. */
  function energyPreload(rec, sweep) {
    const points = rec && rec.points ? rec.points.map((p) => ({ ...p.point, feasible: p.feasible }))
      : ((sweep && sweep.points) || []).map((p) => ({ ...p, feasible: p.ok }));
    if (!points.length) return { data: [], empty: "The report has no energy-vs-preload data." };
    const F0 = points.map((p) => p.F0);
    const data = [
      { type: "scatter", mode: "lines+markers", x: F0, y: points.map((p) => p.loss_percent), name: "loss",
        line: { color: COLORS.up }, marker: { color: points.map((p) => (p.feasible ? COLORS.up : "#bbb")), size: 7 },
        text: points.map((p) => `a = ${(p.a * 1000).toFixed(1)} mm${p.feasible ? "" : " (not feasible)"}`),
        hovertemplate: "F0 %{x:.0f} N<br>loss %{y:.2f} %<br>%{text}<extra></extra>" },
    ];
    const shapes = [];
    const feasible = points.filter((p) => p.feasible).map((p) => p.F0);
    if (feasible.length) {
      shapes.push({ type: "rect", xref: "x", yref: "paper", x0: Math.min(...feasible), x1: Math.max(...feasible),
        y0: 0, y1: 1, fillcolor: COLORS.band, line: { width: 0 }, layer: "below", name: "feasible band", showlegend: true });
    }
    const losses = points.map((p) => p.loss_percent).filter((v) => v !== null);
    const yRange = [0, Math.max(...losses) * 1.08];
    const vertical = (x, name, color, dash) => ({ type: "scatter", mode: "lines", x: [x, x], y: yRange, name,
      line: { color, dash, width: 2 }, hovertemplate: `${name}: %{x:.0f} N<extra></extra>` });
    if (rec) {
      if (rec.slip_threshold_preload) data.push(vertical(rec.slip_threshold_preload, "slip threshold", COLORS.slip, "dot"));
      if (rec.current_preload) data.push({ type: "scatter", mode: "markers", x: [rec.current_preload],
        y: [rec.current_loss_percent], name: "current setting", marker: { color: COLORS.current, size: 13, symbol: "square" } });
      if (rec.feasible) data.push({ type: "scatter", mode: "markers", x: [rec.preload], y: [rec.loss_percent],
        name: "recommended", marker: { color: COLORS.recommended, size: 15, symbol: "star" } });
    }
    const fig = { data, layout: layout("Energy consumption against preload", "static preload per belt F0 [N]", "belt-drive loss [%]") };
    const ticks = logTicks(Math.min(...F0), Math.max(...F0), 6);
    const sorted = [...points].sort((p, q) => p.F0 - q.F0);
    fig.layout.xaxis = { ...fig.layout.xaxis, type: "log", tickmode: "array", tickvals: ticks, ticktext: ticks.map((f) => BDS.fmt(f, 0)) };
    fig.layout.xaxis2 = { overlaying: "x", side: "top", type: "log", matches: "x", tickmode: "array", tickangle: 0,
      tickvals: ticks, ticktext: ticks.map((f) => BDS.fmt(interpolate(sorted, f), 1, 1000)),
      title: { text: "centre distance a [mm]", standoff: 6 } };
    fig.data.push({ type: "scatter", x: [F0[0]], y: [null], xaxis: "x2", showlegend: false, hoverinfo: "skip" });
    fig.layout.title = { ...fig.layout.title, y: 0.98, yref: "container", yanchor: "top" };
    fig.layout.yaxis.range = yRange;
    fig.layout.shapes = shapes;
    fig.layout.margin.t = 110;
    fig.layout.legend.y = -0.3;
    return fig;
  }

  /** About n round values spread evenly on a log scale between lo and hi. */
  function logTicks(lo, hi, n) {
    const values = [];
    for (let i = 0; i < n; i += 1) {
      const v = lo * Math.pow(hi / lo, i / (n - 1));
      const step = Math.pow(10, Math.floor(Math.log10(v)) - 1);
      values.push(Math.round(v / step) * step);
    }
    return [...new Set(values)];
  }

  /** Centre distance a at preload f, linear between the grid points (sorted by F0). */
  function interpolate(sorted, f) {
    for (let i = 1; i < sorted.length; i += 1) {
      const p = sorted[i - 1], q = sorted[i];
      if (f <= q.F0) return p.a + ((q.a - p.a) * (f - p.F0)) / (q.F0 - p.F0 || 1);
    }
    return sorted[sorted.length - 1].a;
  }

  /** The preload grid as table rows: F0, a, loss, feasible and why not. */
  function preloadRows(rec) {
    return ((rec && rec.points) || []).map((p) => [
      BDS.fmt(p.point.F0, 0), BDS.fmt(p.point.a, 1, 1000), BDS.fmt(p.point.loss_percent, 2),
      BDS.fmt(p.point.slip_utilisation, 2), p.feasible ? "yes" : "no", (p.rejected_because || []).join("; "),
    ]);
  }

  function energyLoad(result) {
    const points = (result && result.points) || [];
    if (!points.length) return { data: [], empty: NO_SWEEP.replace("Amplitude-frequency sweeps", "Load sweeps") };
    const x = points.map((p) => p.value);
    const fig = { data: [
      { type: "scatter", mode: "lines+markers", x, y: points.map((p) => p.loss_percent), name: "loss", line: { color: COLORS.up } },
      { type: "scatter", mode: "lines+markers", x, y: points.map((p) => p.eta_ec_percent), name: "η_ec (paper Eq. 21)",
        yaxis: "y2", line: { color: COLORS.down, dash: "dash" } },
    ], layout: layout("Energy consumption against load torque", `maximum load torque ${result.parameter} [${result.unit}]`, "belt-drive loss [%]") };
    fig.layout.yaxis2 = { title: { text: "η_ec [%]" }, overlaying: "y", side: "right" };
    return fig;
  }

  function energyPreloadPaper(result) {
    const points = (result && result.points) || [];
    const fig = energyLoad(result);
    if (!points.length) return fig;
    fig.layout.title.text = "Energy consumption against preload (Fig. 18)";
    fig.layout.xaxis.title.text = "static preload per belt F0 [N]";
    return fig;
  }

  /** Speeds, belt tensions and slip angle over the last load cycle of a simulation. */
  function timeSeries(sim, period) {
    const s = sim && sim.series;
    if (!s || !s.t || !s.t.length) return { data: [], empty: "The report has no time series." };
    const tEnd = s.t[s.t.length - 1];
    const start = period ? Math.max(s.t[0], tEnd - period) : s.t[0];
    const keep = s.t.map((t) => t >= start);
    const pick = (key) => s[key].filter((_, i) => keep[i]);
    const t = pick("t").map((v) => v - start);
    const panel = (key, name, axis, color, dash = "solid") => ({ type: "scatter", mode: "lines", x: t, y: pick(key), name,
      xaxis: "x", yaxis: axis, line: { color, dash, width: 1.6 } });
    const data = [
      panel("omega1", "ω1 motor pulley", "y", COLORS.up), panel("omega2", "ω2 gearbox pulley", "y", COLORS.down, "dash"),
      panel("F1", "F1 tight side", "y2", COLORS.current), panel("F2", "F2 slack side", "y2", COLORS.recommended, "dash"),
      panel("alpha", "α slip angle", "y3", COLORS.slip),
    ];
    const fig = { data, layout: layout("One load cycle", "time in the cycle t [s]", "") };
    fig.layout.grid = { rows: 3, columns: 1, pattern: "coupled", roworder: "top to bottom" };
    fig.layout.yaxis = { title: { text: "speed [rad/s]" } };
    fig.layout.yaxis2 = { title: { text: "tension [N]" } };
    fig.layout.yaxis3 = { title: { text: "slip angle [rad]" } };
    fig.layout.legend.y = -0.12;
    return fig;
  }

  /** Loss against preload of several analyses on one chart (compare view). */
  function comparePreload(entries) {
    const data = entries.filter((e) => e.rec && e.rec.points).map((e) => ({
      type: "scatter", mode: "lines+markers", name: e.label,
      x: e.rec.points.map((p) => p.point.F0), y: e.rec.points.map((p) => p.point.loss_percent),
    }));
    for (const e of entries) {
      if (e.rec && e.rec.feasible) data.push({ type: "scatter", mode: "markers", x: [e.rec.preload], y: [e.rec.loss_percent],
        name: `${e.label}: recommended`, marker: { symbol: "star", size: 14 } });
    }
    const fig = { data, layout: layout("Loss against preload", "static preload per belt F0 [N]", "belt-drive loss [%]") };
    fig.layout.xaxis.type = "log";
    if (!data.length) fig.empty = "None of the compared analyses has a preload sweep.";
    return fig;
  }

  window.BDS.figures = { amplitudeFrequency, energyPreload, preloadRows, energyLoad, energyPreloadPaper, timeSeries, comparePreload };
})();
