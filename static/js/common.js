/* Shared helpers of the bds-energy pages: API calls, number formatting, plots, job progress.
   Everything hangs off window.BDS; no inline scripts anywhere (strict CSP). */
"use strict";

(function () {
  const API = "/api/v1";

  /** An API error carrying the problem+json body (status, detail, errors[]). */
  class ApiError extends Error {
    constructor(status, problem) {
      super((problem && (problem.detail || problem.title)) || `HTTP ${status}`);
      this.status = status;
      this.problem = problem || {};
    }
  }

  /** fetch() a JSON endpoint ("jobs/1" is under /api/v1, "/paper/..." absolute); non-2xx raises ApiError with the problem body. */
  async function api(path, options = {}) {
    const init = { headers: { Accept: "application/json" }, ...options };
    if (options.json !== undefined) {
      init.method = init.method || "POST";
      init.body = JSON.stringify(options.json);
      init.headers["Content-Type"] = "application/json";
      delete init.json;
    }
    const response = await fetch(path.startsWith("/") ? path : `${API}/${path}`, init);
    const text = await response.text();
    let body = null;
    try { body = text ? JSON.parse(text) : null; } catch (err) { body = { detail: text }; }
    if (!response.ok) throw new ApiError(response.status, body);
    return body;
  }

  /** A number with fixed digits and thousands separators; an em dash when missing. */
  function fmt(value, digits = 2, scale = 1) {
    if (value === null || value === undefined || Number.isNaN(value)) return "—";
    return (value * scale).toLocaleString("en-US", {
      minimumFractionDigits: digits, maximumFractionDigits: digits,
    });
  }

  function showMessage(el, text, kind = "error") {
    el.textContent = text;
    el.className = kind;
    el.hidden = !text;
  }

  /** A message inside a chart container instead of a blank chart. */
  function chartMessage(el, text, kind = "error") {
    el.replaceChildren();
    const p = document.createElement("p");
    p.className = `chart-msg ${kind}`;
    p.setAttribute("role", kind === "error" ? "alert" : "status");
    p.textContent = text;
    el.appendChild(p);
    el.dataset.state = kind;
  }

  const PLOT_CONFIG = { responsive: true, displaylogo: false, modeBarButtonsToRemove: ["select2d", "lasso2d"] };

  /** Draw a server-built figure {data, layout} into el; a figure without data shows the reason
      its layout.meta.empty gives, a failing one the error, never a blank chart. */
  async function plot(el, figure) {
    if (!el) return;
    if (!figure || !figure.data || figure.data.length === 0) {
      const reason = figure && figure.layout && figure.layout.meta && figure.layout.meta.empty;
      chartMessage(el, reason || "No data for this chart in the result.", "muted");
      return;
    }
    try {
      el.replaceChildren();
      await Plotly.newPlot(el, figure.data, figure.layout, PLOT_CONFIG);
      el.dataset.state = "drawn";
    } catch (err) {
      chartMessage(el, `This chart could not be drawn: ${err.message}`);
    }
  }

  /** Fetch figure JSON from a chart endpoint (see api()) and draw it; errors show in the chart. */
  async function drawChart(el, path) {
    if (!el) return;
    try {
      await plot(el, await api(path));
    } catch (err) {
      chartMessage(el, `Could not load this chart: ${problemText(err)}`);
    }
  }

  /** Follow a job through its server-sent events; resolves with the final JobPublic. */
  function watchJob(jobId, onProgress) {
    return new Promise((resolve) => {
      const source = new EventSource(`${API}/jobs/${jobId}/events`);
      let done = false;
      source.addEventListener("progress", (event) => onProgress(JSON.parse(event.data)));
      source.addEventListener("end", (event) => {
        done = true;
        source.close();
        resolve(JSON.parse(event.data));
      });
      source.onerror = () => {
        if (done) return;
        source.close();
        pollJob(jobId, onProgress).then(resolve);
      };
    });
  }

  /** Polling fallback when the event stream drops. */
  async function pollJob(jobId, onProgress) {
    const terminal = new Set(["succeeded", "failed", "cancelled"]);
    for (;;) {
      const job = await api(`jobs/${jobId}`);
      onProgress(job);
      if (terminal.has(job.status)) return job;
      await new Promise((r) => setTimeout(r, 500));
    }
  }

  /** Problem+json as one readable line. */
  function problemText(err) {
    if (!(err instanceof ApiError)) return err.message || String(err);
    const errors = (err.problem.errors || []).map((e) => `${(e.loc || []).slice(1).join(".")}: ${e.msg}`);
    return [err.message, ...errors].join("; ");
  }

  window.BDS = { API, ApiError, api, fmt, showMessage, chartMessage, plot, drawChart, watchJob, problemText };
})();
