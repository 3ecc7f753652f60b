/* Well page: editor, "run full report" with live progress, and the report's results. */
"use strict";

(function () {
  const root = document.getElementById("well");
  const wellId = root.dataset.wellId;
  const $ = (id) => document.getElementById(id);
  // Chart slot -> chart endpoint (with options) of app/charts.py.
  const CHART_SLOTS = [
    ["chart-af-driving", "amplitude_frequency", "?measure=A_theta1"],
    ["chart-af-driven", "amplitude_frequency", "?measure=A_theta2"],
    ["chart-energy-preload", "energy_vs_preload", ""],
    ["chart-energy-load", "energy_vs_load", ""],
    ["chart-stiffness", "stiffness_amplitude", ""],
    ["chart-time-series", "time_series", "?span=last_cycle"],
  ];

  // Coarse grids for a first look (about 20 s on one core); "standard" uses the service defaults.
  const RESOLUTIONS = {
    quick: {
      simulate: { periods: 1, n_out: 800 },
      amplitude_frequency: { n_frequencies: 6, f_min: 2, f_max: 20 },
      energy_vs_load: { n_loads: 4 },
      recommend: { n_preloads: 12 },
    },
    standard: {},
  };

  function section(payload, kind) {
    if (!payload) return null;
    if (payload.kind === kind) return payload;
    return (payload.sections || {})[kind] || null;
  }

  function railPosition(rails, a) {
    if (!rails || !a) return null;
    const rise = rails.AA - rails.b;
    return Math.sqrt(a * a - rise * rise) - rails.UU;
  }

  function setRec(key, text) {
    for (const el of document.querySelectorAll(`[data-rec="${key}"]`)) el.textContent = text;
  }

  /** The recommendation card: every number straight from the API's Recommendation. */
  function renderCard(rec, inputs) {
    const card = $("rec-card");
    if (!rec) {
      card.hidden = true;
      return;
    }
    card.hidden = false;
    const economics = inputs.economics || {};
    const rail = railPosition(inputs.rails, rec.centre_distance);
    setRec("centre_distance", BDS.fmt(rec.centre_distance, 1, 1000));
    setRec("move", (rec.move > 0 ? "+" : "") + BDS.fmt(rec.move, 1, 1000));
    setRec("rail_position", rail === null ? "no slide rails configured" : `${BDS.fmt(rail, 1, 1000)} mm along the rail`);
    setRec("loss_percent", BDS.fmt(rec.loss_percent, 2));
    setRec("current_loss_percent", BDS.fmt(rec.current_loss_percent, 2));
    setRec("yearly_energy_saving", BDS.fmt(rec.yearly_energy_saving, 0));
    setRec("yearly_money_saving", BDS.fmt(rec.yearly_money_saving, 2));
    setRec("currency", economics.currency || "");
    setRec("slip_margin", BDS.fmt(rec.slip_margin, 2));
    setRec("safety_factor", BDS.fmt(rec.safety_factor, 2));
    setRec("preload", BDS.fmt(rec.preload, 0));
    setRec("current_preload", BDS.fmt(rec.current_preload, 0));
    const moveMm = rec.move * 1000;
    const direction = moveMm > 0 ? "away from the gearbox" : "towards the gearbox";
    $("rec-headline").textContent = !rec.feasible ? `No safe setting found: ${rec.reason}`
      : Math.abs(moveMm) < 0.5 ? `Keep the centre distance at ${BDS.fmt(rec.centre_distance, 1, 1000)} mm: it is already at the optimum.`
        : `Set the centre distance to ${BDS.fmt(rec.centre_distance, 1, 1000)} mm: move the motor ${BDS.fmt(Math.abs(moveMm), 1)} mm ${direction}.`;
    const [b0, b1] = rec.band_centre_distance || [];
    $("rec-why").textContent = rec.feasible
      ? `Why: of the ${rec.points.length} preloads simulated, F0 = ${BDS.fmt(rec.preload, 0)} N per belt has the lowest loss ` +
        `without gross slip, with slip utilisation at most 1/${BDS.fmt(rec.safety_factor, 2)} and both belt spans taut. ` +
        `Settings from ${BDS.fmt(b0, 1, 1000)} to ${BDS.fmt(b1, 1, 1000)} mm are within ${rec.tolerance_pp} percentage points of it. ` +
        `Below ${BDS.fmt(rec.slip_threshold_preload, 0)} N the belts slip; the Gates static-tension rule would give ${BDS.fmt(rec.gates_static_tension, 0)} N per belt.`
      : "";
  }

  /** The preload grid as table rows: F0, a, loss, slip utilisation, feasible and why not. */
  function preloadRows(rec) {
    return ((rec && rec.points) || []).map((p) => [
      BDS.fmt(p.point.F0, 0), BDS.fmt(p.point.a, 1, 1000), BDS.fmt(p.point.loss_percent, 2),
      BDS.fmt(p.point.slip_utilisation, 2), p.feasible ? "yes" : "no", (p.rejected_because || []).join("; "),
    ]);
  }

  function renderTable(rec) {
    const rows = preloadRows(rec);
    const holder = $("preload-table");
    holder.replaceChildren();
    if (!rows.length) return;
    const table = document.createElement("table");
    table.className = "data small";
    const head = ["F0 [N]", "a [mm]", "loss [%]", "slip utilisation [-]", "feasible", "why not"];
    table.createTHead().insertRow().append(...head.map((h) => Object.assign(document.createElement("th"), { scope: "col", textContent: h })));
    const body = table.createTBody();
    for (const row of rows) body.insertRow().append(...row.map((v) => Object.assign(document.createElement("td"), { textContent: v })));
    holder.appendChild(table);
  }

  async function showResult(jobId) {
    const result = await BDS.api(`jobs/${jobId}/result`);
    const payload = result.payload;
    const rec = (section(payload, "recommend") || {}).result || null;
    $("results").hidden = false;
    $("results").dataset.job = jobId;
    $("report-source").textContent = `Showing the ${result.kind.replace("_", " ")} of ${new Date(result.created_at).toLocaleString()} (job ${jobId}).`;
    renderCard(rec, result.inputs || {});
    renderTable(rec);
    await drawCharts(jobId);
    const warnings = $("report-warnings");
    warnings.replaceChildren(...(result.warnings || []).map((w) => Object.assign(document.createElement("p"), { className: "warning", textContent: w })));
  }

  /** Every chart slot from its endpoint; a chart the result cannot feed says why. */
  async function drawCharts(jobId) {
    const listing = await BDS.api(`jobs/${jobId}/charts`);
    const available = new Set(listing.charts.map((c) => c.name));
    const reasons = Object.fromEntries((listing.missing || []).map((m) => [m.name, m.reason]));
    await Promise.all(CHART_SLOTS.map(([id, chart, query]) => (available.has(chart)
      ? BDS.drawChart($(id), `jobs/${jobId}/charts/${chart}${query}`)
      : BDS.chartMessage($(id), reasons[chart] || "No data for this chart in the result.", "muted"))));
  }

  function showProgress(job) {
    $("report-status").hidden = false;
    $("report-progress").value = job.progress;
    $("report-text").textContent = `${job.status}: ${Math.round(job.progress * 100)} % ${job.message ? "· " + job.message : ""}`;
  }

  async function runReport() {
    const button = $("run-report");
    const error = $("report-error");
    BDS.showMessage(error, "");
    button.disabled = true;
    try {
      const options = RESOLUTIONS[$("report-resolution").value];
      const job = await BDS.api(`wells/${wellId}/analyses`, { json: { kind: "full_report", options } });
      $("cancel-report").hidden = false;
      $("cancel-report").dataset.job = job.id;
      showProgress(job);
      const final = await BDS.watchJob(job.id, showProgress);
      if (final.status === "succeeded") await showResult(job.id);
      else BDS.showMessage(error, `The report ${final.status}: ${final.error || final.message}`);
      await refreshHistory();
    } catch (err) {
      BDS.showMessage(error, `Could not run the report: ${BDS.problemText(err)}`);
    } finally {
      button.disabled = false;
      $("cancel-report").hidden = true;
    }
  }

  $("run-report").addEventListener("click", runReport);
  $("cancel-report").addEventListener("click", (event) =>
    BDS.api(`jobs/${event.target.dataset.job}`, { method: "DELETE" }).catch(() => {}));
  function bindHistory() {
    for (const button of document.querySelectorAll(".show-job")) {
      button.addEventListener("click", () => showResult(button.dataset.job).catch((err) =>
        BDS.showMessage($("report-error"), `Could not show the result: ${BDS.problemText(err)}`)));
    }
    const history = $("history-form");
    if (history) {
      history.addEventListener("submit", (event) => {
        const picked = [...history.querySelectorAll(".compare-pick:checked")].map((c) => c.value);
        if (picked.length < 2) {
          event.preventDefault();
          BDS.showMessage($("report-error"), "Tick two or more analyses in the history to compare them.");
          return;
        }
        $("compare-jobs").value = picked.join(",");
      });
    }
  }

  // The history is server-rendered: after a run, take the fresh section from the page itself.
  async function refreshHistory() {
    const response = await fetch(window.location.pathname, { headers: { Accept: "text/html" } });
    if (!response.ok) return;
    const page = new DOMParser().parseFromString(await response.text(), "text/html");
    const selector = 'section[aria-labelledby="history-title"]';
    const fresh = page.querySelector(selector);
    const current = document.querySelector(selector);
    if (fresh && current) {
      current.replaceWith(document.importNode(fresh, true));
      bindHistory();
    }
  }
  bindHistory();

  BDS.editor.init($("well-form"), wellId, (well) => { $("well-version").textContent = well.version; });
  if (root.dataset.latestJob) {
    showResult(root.dataset.latestJob).catch((err) =>
      BDS.showMessage($("report-error"), `Could not show the latest result: ${BDS.problemText(err)}`));
  }
})();
